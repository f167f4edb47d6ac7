// MTL validation and the MTL -> lobe mapping.
#include "renderer/readers/mtl.h"

#include <cmath>
#include <cstdlib>
#include <set>

#include "renderer/readers/material_rules.h"
#include "renderer/readers/text_input.h"

namespace sph::render::readers {

// Validates one MTL text; adds its material names (as tinyobjloader spells them) to `sources`.
void validateMtl(const std::string& file, const std::string& text, std::vector<std::string>& warnings,
                 std::map<std::string, MtlSource>& sources) {
  static const std::set<std::string, std::less<>> numeric = {"Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum"};
  static const std::set<std::string, std::less<>> ignoredNumeric = {"Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "sharpness"};
  Warnings warn(warnings, file);
  bool warnedTex = false;
  MtlSource* current = nullptr;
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
      current->file = file;
      current->newmtlLine = s.line;
      return;
    }
    // A file that does not start with 'newmtl' is not a material library: say so without
    // echoing it (mtllib may point at any file).
    if (!current) failAt(file, s.line, "not an MTL material library (its first statement is not 'newmtl')");
    current->keyLines[key] = s.line;
    if (key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" || key == "refl" || key == "norm") {
      if (!warnedTex) warn.add(s.line, "textures are not supported; " + shown(key) + " ignored");
      warnedTex = true;
      return;
    }
    if (numeric.count(key) || ignoredNumeric.count(key)) {
      int n = 0;
      for (std::string_view w : words(s.rest)) {
        const std::string tok(w);
        if (key == "Tf" && (tok == "spectral" || tok == "xyz")) failAt(file, s.line, "unsupported Tf form " + shown(tok));
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') failAt(file, s.line, "malformed number " + shown(tok) + " for '" + key + "'");
        if (!std::isfinite(v) || !std::isfinite(float(v)))
          failAt(file, s.line, "value " + shown(tok) + " for '" + key + "' is not finite as a 32-bit float (the renderer's type)");
        ++n;
      }
      if (n == 0) failAt(file, s.line, "material parameter '" + key + "' has no value");
      if (ignoredNumeric.count(key)) warn.add(s.line, "PBR parameter '" + key + "' ignored");
      return;
    }
    failAt(file, s.line, "unknown material parameter " + shown(key));
  });
}

// MTL -> lobes. illum: 0/1 diffuse; 2 diffuse + glossy (Ks, Ns); 3/5 diffuse + mirror (Ks);
// 4/6/7, or d < 1 (Tr > 0): smooth dielectric with index Ni.
// Ns -> GGX alpha = sqrt(2 / (Ns + 2)) (Walter et al. 2007, Blinn-Phong exponent to roughness).
Material fromMtl(const tinyobj::material_t& m) {
  Material mat;
  mat.name = m.name;
  mat.diffuse = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
  mat.emission = {m.emission[0], m.emission[1], m.emission[2]};
  const V3 ks{m.specular[0], m.specular[1], m.specular[2]};
  const int illum = m.illum;
  const bool glass = illum == 4 || illum == 6 || illum == 7 || m.dissolve < 1.0f;
  if (glass) {
    mat.dielectric = true;
    mat.ior = m.ior > 0 ? m.ior : 1.5f;
    const V3 tf{m.transmittance[0], m.transmittance[1], m.transmittance[2]};
    mat.tint = isBlack(tf) ? V3(1.f) : tf;
    mat.diffuse = V3(0.f);
  } else if (illum == 3 || illum == 5) {
    mat.mirror = ks;
  } else if (illum == 2 && !isBlack(ks)) {
    mat.glossy = ks;
    mat.alpha = std::sqrt(2.0f / (std::max(m.shininess, 0.0f) + 2.0f));
  }
  mat.finalize();
  return mat;
}

// The material rules on an MTL material, reported at the line that set the value.
void checkMtlMaterial(const Material& mat, const tinyobj::material_t& m, const MtlSource& src) {
  checkMaterial(mat, [&](Field f, const std::string& msg) {
    const char* key = f == Field::Diffuse ? "Kd" : f == Field::Glossy || f == Field::Mirror ? "Ks"
                      : f == Field::Emission ? "Ke" : f == Field::Tint ? "Tf" : f == Field::Ior ? "Ni"
                      : f == Field::Roughness ? "Ns" : "";
    auto it = src.keyLines.find(key);
    const int line = it != src.keyLines.end() ? it->second : src.newmtlLine;
    std::string extra;
    if (f == Field::Roughness) extra = " (from Ns " + fmtNum(m.shininess) + "; Ns must be <= 1999998)";
    failAt(src.file, line, "material " + shown(m.name) + ": " + (*key ? std::string(key) + ": " : "") + msg + extra);
  });
  if (m.dissolve < 0 || m.dissolve > 1) {
    auto it = src.keyLines.find(src.keyLines.count("d") ? "d" : "Tr");
    failAt(src.file, it != src.keyLines.end() ? it->second : src.newmtlLine,
           "material " + shown(m.name) + ": dissolve " + fmtNum(m.dissolve) + " is out of range [0, 1]");
  }
}

}  // namespace sph::render::readers
