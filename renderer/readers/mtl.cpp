// MTL validation and the MTL -> lobe mapping.
#include "renderer/readers/mtl.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <set>

#include "renderer/readers/material_rules.h"
#include "renderer/readers/text_input.h"

namespace sph::render::readers {

namespace {

// The MTL illumination models some lobe of the list means.
std::set<int> supportedIllum() {
  std::set<int> out;
  for (const LobeInfo& l : lobeInfos()) out.insert(l.mtlIllum.begin(), l.mtlIllum.end());
  return out;
}

// The values of one statement as the MTL format defines them, refused with the key the user
// wrote (tinyobjloader would take any number: illum 99 as diffuse, Tr 2 as dissolve -1).
void checkMtlValues(const std::string& file, int line, const std::string& material, const std::string& key,
                    const std::vector<double>& v) {
  const std::string who = "material " + shown(material) + ": ";
  const bool colour = key == "Ka" || key == "Kd" || key == "Ks" || key == "Ke" || key == "Tf";
  if (colour && v.size() != 1 && v.size() != 3)
    failAt(file, line, who + "'" + key + "' takes 1 number (grey) or 3 (r g b), got " + std::to_string(v.size()));
  if (!colour && key != "Tf" && v.size() != 1 && (key == "Ns" || key == "Ni" || key == "d" || key == "Tr" || key == "illum"))
    failAt(file, line, who + "'" + key + "' takes 1 number, got " + std::to_string(v.size()));
  if (key == "illum") {
    static const std::set<int> supported = supportedIllum();
    if (v[0] != std::floor(v[0]) || !supported.count(int(v[0]))) {
      std::string list;
      for (int i : supported) list += (list.empty() ? "" : ", ") + std::to_string(i);
      failAt(file, line, who + "illum " + fmtNum(v[0]) + " is not a supported illumination model (supported: " + list + ")");
    }
  } else if (key == "Ns" && v[0] < 0) {
    failAt(file, line, who + "Ns: specular exponent " + fmtNum(v[0]) + " is negative");
  } else if (key == "d" && !(v[0] >= 0 && v[0] <= 1)) {
    failAt(file, line, who + "dissolve " + fmtNum(v[0]) + " is out of range [0, 1]");
  } else if (key == "Tr" && !(v[0] >= 0 && v[0] <= 1)) {
    failAt(file, line, who + "Tr: transparency " + fmtNum(v[0]) + " is out of range [0, 1]");
  }
}

}  // namespace

// Validates one MTL text; adds its material names (as tinyobjloader spells them) to `sources`.
void validateMtl(const std::string& file, const std::string& text, std::vector<std::string>& warnings,
                 std::map<std::string, MtlSource>& sources) {
  static const std::set<std::string, std::less<>> numeric = {"Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum"};
  static const std::set<std::string, std::less<>> ignoredNumeric = {"Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "sharpness"};
  Warnings warn(warnings, file);
  bool warnedTex = false;
  MtlSource* current = nullptr;
  std::string currentName;
  std::set<std::string> own;
  forEachStatement(text, [&](const Statement& s) {
    const std::string key(s.key);
    if (key == "newmtl") {
      // tinyobjloader: the name is the rest of the line, trailing blanks dropped.
      std::string name(s.rest);
      name.erase(name.find_last_not_of(" \t") + 1);
      if (name.empty()) failAt(file, s.line, "'newmtl' without a material name");
      if (!own.insert(name).second || sources.count(name))
        failAt(file, s.line, "material " + shown(name) + " is defined twice");
      current = &sources[name];
      currentName = name;
      current->file = file;
      current->newmtlLine = s.line;
      return;
    }
    // A file that does not start with 'newmtl' is not a material library: say so without
    // echoing it (mtllib may point at any file).
    if (!current) failAt(file, s.line, "not an MTL material library (its first statement is not 'newmtl')");
    current->keyLines[key] = s.line;
    if (key == "map_Kd" || key == "map_Ks") {  // image textures of Kd and Ks (obj.cpp binds them)
      const auto ws = words(s.rest);
      if (ws.empty()) failAt(file, s.line, "'" + key + "' without a file name");
      static const std::set<std::string, std::less<>> options = {"-o", "-s", "-clamp", "-blendu", "-blendv"};
      for (std::string_view w : ws)
        if (w.size() > 1 && w[0] == '-' && !std::isdigit(static_cast<unsigned char>(w[1])) && w[1] != '.' && !options.count(w))
          failAt(file, s.line, "'" + key + "' option " + shown(w) + " is not supported (supported: -o, -s, -clamp; -blendu, -blendv ignored)");
      return;
    }
    if (key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" || key == "refl" || key == "norm") {
      if (!warnedTex) warn.add(s.line, "only map_Kd and map_Ks textures are supported; " + shown(key) + " ignored");
      warnedTex = true;
      return;
    }
    if (numeric.count(key) || ignoredNumeric.count(key)) {
      int n = 0;
      std::vector<double> values;
      for (std::string_view w : words(s.rest)) {
        const std::string tok(w);
        if (key == "Tf" && (tok == "spectral" || tok == "xyz")) failAt(file, s.line, "unsupported Tf form " + shown(tok));
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') failAt(file, s.line, "malformed number " + shown(tok) + " for '" + key + "'");
        if (!std::isfinite(v) || !std::isfinite(float(v)))
          failAt(file, s.line, "value " + shown(tok) + " for '" + key + "' is not finite as a 32-bit float (the renderer's type)");
        values.push_back(v);
        ++n;
      }
      if (n == 0) failAt(file, s.line, "material parameter '" + key + "' has no value");
      checkMtlValues(file, s.line, currentName, key, values);
      current->keyCounts[key] = n;
      if (ignoredNumeric.count(key)) warn.add(s.line, "PBR parameter '" + key + "' ignored");
      return;
    }
    failAt(file, s.line, "unknown material parameter " + shown(key));
  });
}

namespace {

// The value of an MTL colour statement; one number is a grey (the format repeats r into g, b).
V3 mtlColour(const tinyobj::material_t& m, std::string_view key, const MtlSource* src) {
  const float* c = key == "Kd" ? m.diffuse : key == "Ks" ? m.specular : key == "Ke" ? m.emission
                   : key == "Tf" ? m.transmittance : m.ambient;
  if (src) {
    auto it = src->keyCounts.find(std::string(key));
    if (it != src->keyCounts.end() && it->second == 1) return V3(c[0]);
  }
  return {c[0], c[1], c[2]};
}

float mtlScalar(const tinyobj::material_t& m, std::string_view key) {
  return key == "Ns" ? m.shininess : key == "Ni" ? m.ior : 0.0f;
}

bool given(const MtlSource* src, std::string_view key) { return src && src->keyLines.count(std::string(key)); }

}  // namespace

// MTL -> lobes: the illumination model selects the lobes whose kMtlIllum lists it (d < 1 or
// Tr > 0: a transparent model, 4); their parameters come from their tables' MTL keys (a key not
// given: the table's default; a required one: the MTL format's default as tinyobjloader reads
// it). Ke is the emission.
Material fromMtl(const tinyobj::material_t& m, const MtlSource* src) {
  Material mat;
  mat.name = m.name;
  mat.emission = mtlColour(m, "Ke", src);
  const int illum = m.dissolve < 1.0f ? 4 : m.illum;
  const auto lobes = lobeInfos();
  for (size_t i = 0; i < lobes.size(); ++i)
    for (int model : lobes[i].mtlIllum)
      if (model == illum) mat.requested |= 1u << i;
  forEachParam(mat, [&](const ParamInfo& info, Param<V3>* colour, Param<float>* scalar) {
    if (!info.mtlKey || !((mat.requested >> info.lobe) & 1u)) return;
    if (!given(src, info.mtlKey) && info.role != ParamRole::Required) return;
    if (colour) colour->value = mtlColour(m, info.mtlKey, src);
    if (scalar) {
      const float v = mtlScalar(m, info.mtlKey);
      scalar->value = info.fromMtl ? info.fromMtl(v) : v;
    }
  });
  mat.finalize();
  return mat;
}

// The material rules on an MTL material, reported at the line that set the value.
void checkMtlMaterial(const Material& mat, const tinyobj::material_t& m, const MtlSource& src) {
  checkMaterial(mat, [&](std::string_view sceneKey, const std::string& msg) {
    std::string key = sceneKey == "emission" ? "Ke" : "";
    forEachParam(mat, [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
      if (key.empty() && info.mtlKey && sceneKey == info.key && ((mat.requested >> info.lobe) & 1u)) key = info.mtlKey;
    });
    auto it = src.keyLines.find(key);
    const int line = it != src.keyLines.end() ? it->second : src.newmtlLine;
    std::string extra;
    if (key == "Ns") extra = " (from Ns " + fmtNum(m.shininess) + "; Ns must be <= 1999998)";
    failAt(src.file, line, "material " + shown(m.name) + ": " + (key.empty() ? "" : key + ": ") + msg + extra);
  });
}

}  // namespace sph::render::readers
