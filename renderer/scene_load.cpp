// Scene loading: JSON scene files (nlohmann-json) and OBJ/MTL models (tinyobjloader), with
// errors that name file:line. Format documented in docs/renderer.md.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "samplers/hash.h"
#include "scene.h"

namespace sph::render {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void failAt(const std::string& file, int line, const std::string& msg) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + msg);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ":0: cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

uint64_t hashBytes(uint64_t h, const std::string& s) {
  // FNV-1a over the bytes, folded through splitmix so the digest mixes well.
  uint64_t f = 0xcbf29ce484222325ull;
  for (unsigned char c : s) f = (f ^ c) * 0x100000001b3ull;
  return sph::mix64(h ^ f ^ sph::mix64(s.size()));
}

// Maps JSON pointers ("/materials/white/diffuse") to the line where that key or element starts.
// nlohmann-json does not keep positions, so a small structural scanner walks the (already
// validated) text once.
class LineMap {
 public:
  explicit LineMap(const std::string& text) : t_(text) {
    value("");
  }
  int line(const std::string& ptr) const {
    std::string p = ptr;
    while (true) {
      auto it = lines_.find(p);
      if (it != lines_.end()) return it->second;
      if (p.empty()) return 1;
      p = p.substr(0, p.rfind('/'));
    }
  }

 private:
  const std::string& t_;
  size_t i_ = 0;
  int line_ = 1;
  std::map<std::string, int> lines_;

  void ws() {
    while (i_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[i_]))) {
      if (t_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  std::string str() {
    std::string out;
    ++i_;  // opening quote
    while (i_ < t_.size() && t_[i_] != '"') {
      if (t_[i_] == '\\') {
        ++i_;
        if (i_ < t_.size() && t_[i_] == 'u') {
          out += '?';
          i_ += 4;
        } else if (i_ < t_.size()) {
          const char c = t_[i_];
          out += c == 'n' ? '\n' : c == 't' ? '\t' : c;
        }
      } else {
        out += t_[i_];
      }
      ++i_;
    }
    ++i_;
    return out;
  }
  static std::string esc(const std::string& k) {
    std::string r;
    for (char c : k) r += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return r;
  }
  void value(const std::string& ptr) {
    ws();
    lines_.emplace(ptr, line_);
    if (i_ >= t_.size()) return;
    if (t_[i_] == '{') {
      ++i_;
      while (true) {
        ws();
        if (i_ >= t_.size() || t_[i_] == '}') break;
        if (t_[i_] == ',') { ++i_; continue; }
        const int keyLine = line_;
        const std::string key = str();
        ws();
        ++i_;  // ':'
        const std::string child = ptr + "/" + esc(key);
        lines_[child] = keyLine;
        ws();
        const int save = line_;
        value(child);
        lines_[child] = std::min(keyLine, save);
      }
      ++i_;
    } else if (t_[i_] == '[') {
      ++i_;
      int idx = 0;
      while (true) {
        ws();
        if (i_ >= t_.size() || t_[i_] == ']') break;
        if (t_[i_] == ',') { ++i_; continue; }
        value(ptr + "/" + std::to_string(idx++));
      }
      ++i_;
    } else if (t_[i_] == '"') {
      str();
    } else {
      while (i_ < t_.size() && !std::strchr(",}] \t\r\n", t_[i_])) ++i_;
    }
  }
};

class JsonCtx {
 public:
  JsonCtx(std::string file, const LineMap& lines) : file_(std::move(file)), lines_(lines) {}
  [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const {
    failAt(file_, lines_.line(ptr), msg);
  }
  void allowKeys(const json& j, const std::string& ptr, std::initializer_list<const char*> keys,
                 const char* what) const {
    if (!j.is_object()) fail(ptr, std::string(what) + " must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* k : keys) ok |= it.key() == k;
      if (!ok) {
        std::string valid;
        for (const char* k : keys) valid += std::string(valid.empty() ? "" : ", ") + k;
        fail(ptr + "/" + it.key(), "unknown " + std::string(what) + " parameter '" + it.key() + "' (valid: " + valid + ")");
      }
    }
  }
  float num(const json& j, const std::string& ptr, float lo = -INFINITY, float hi = INFINITY) const {
    if (!j.is_number()) fail(ptr, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || !std::isfinite(float(v))) fail(ptr, "number is not finite in float");
    if (v < lo || v > hi) fail(ptr, "value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return float(v);
  }
  int integer(const json& j, const std::string& ptr, int lo, int hi) const {
    if (!j.is_number_integer()) fail(ptr, "expected an integer");
    const auto v = j.get<int64_t>();
    if (v < lo || v > hi) fail(ptr, "value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
  }
  V3 vec(const json& j, const std::string& ptr, float lo = -INFINITY) const {
    if (j.is_number()) {  // a single number means a grey colour / uniform vector
      const float v = num(j, ptr, lo);
      return V3(v);
    }
    if (!j.is_array() || j.size() != 3) fail(ptr, "expected an array of 3 numbers");
    return {num(j[0], ptr + "/0", lo), num(j[1], ptr + "/1", lo), num(j[2], ptr + "/2", lo)};
  }
  std::string string(const json& j, const std::string& ptr) const {
    if (!j.is_string()) fail(ptr, "expected a string");
    return j.get<std::string>();
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  const LineMap& lines_;
};

// ---------------------------------------------------------------- OBJ / MTL

// tinyobjloader is lenient (it silently reads "nan" or garbage as 0), so a line-level pass
// checks what it would accept: numeric, finite vertices; in-range face indices; known MTL keys.
// Calls fn(line number, first word, rest of the line) for every non-blank, non-comment line of an
// OBJ or MTL text (CRLF tolerated).
template <class Fn>
void forEachStatement(const std::string& text, Fn fn) {
  // Lines end at "\n", "\r\n" or a lone "\r", as tinyobjloader splits them: a validator that kept
  // "#...\rf 1 2 3" as one comment line let tinyobjloader parse a face it had never checked.
  int ln = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = text.find_first_of("\r\n", pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? text.size() : end + ((text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ? 2 : 1);
    ++ln;
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key[0] == '#') continue;
    fn(ln, key, ls);
  }
}

void validateObj(const std::string& file, const std::string& text, std::vector<std::string>& warnings) {
  long nv = 0, nvn = 0, nvt = 0;
  std::set<std::string> unknown;
  forEachStatement(text, [&](int ln, const std::string& key, std::istringstream& ls) {
    if (key == "v" || key == "vn" || key == "vt") {
      const int need = key == "vt" ? 1 : 3;
      std::string tok;
      int n = 0;
      while (ls >> tok) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') failAt(file, ln, "malformed number '" + tok + "' in '" + key + "' line");
        if (!std::isfinite(v) || !std::isfinite(float(v))) failAt(file, ln, "non-finite coordinate '" + tok + "' in '" + key + "' line");
        ++n;
      }
      if (n < need) failAt(file, ln, "'" + key + "' needs " + std::to_string(need) + " numbers, got " + std::to_string(n));
      (key == "v" ? nv : key == "vn" ? nvn : nvt)++;
    } else if (key == "f") {
      std::string tok;
      int n = 0;
      while (ls >> tok) {
        long idx[3] = {0, 0, 0};
        const long counts[3] = {nv, nvt, nvn};
        size_t pos = 0;
        for (int k = 0; k < 3 && pos <= tok.size(); ++k) {
          const size_t slash = tok.find('/', pos);
          const std::string part = tok.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
          if (!part.empty()) {
            char* end = nullptr;
            idx[k] = std::strtol(part.c_str(), &end, 10);
            if (*end != '\0' || idx[k] == 0) failAt(file, ln, "malformed face index '" + tok + "'");
            const long resolved = idx[k] < 0 ? counts[k] + idx[k] + 1 : idx[k];
            if (resolved < 1 || resolved > counts[k])
              failAt(file, ln, "face index '" + tok + "' out of range (" + std::to_string(counts[k]) + " defined so far)");
          } else if (k == 0) {
            failAt(file, ln, "face corner '" + tok + "' has no vertex index");
          }
          if (slash == std::string::npos) break;
          pos = slash + 1;
        }
        ++n;
      }
      if (n < 3) failAt(file, ln, "face needs at least 3 vertices, got " + std::to_string(n));
    } else if (key == "o" || key == "g" || key == "s" || key == "usemtl" || key == "mtllib" || key == "l" || key == "p") {
    } else if (unknown.insert(key).second) {
      warnings.push_back(file + ":" + std::to_string(ln) + ": ignoring unsupported OBJ statement '" + key + "'");
    }
  });
}

void validateMtl(const std::string& file, const std::string& text, std::vector<std::string>& warnings) {
  static const std::set<std::string> numeric = {"Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum"};
  static const std::set<std::string> ignoredNumeric = {"Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "sharpness"};
  bool warnedTex = false;
  forEachStatement(text, [&](int ln, const std::string& key, std::istringstream& ls) {
    if (key == "newmtl") return;
    if (key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" || key == "refl" || key == "norm") {
      if (!warnedTex) warnings.push_back(file + ":" + std::to_string(ln) + ": textures are not supported; '" + key + "' ignored");
      warnedTex = true;
      return;
    }
    if (numeric.count(key) || ignoredNumeric.count(key)) {
      std::string tok;
      int n = 0;
      while (ls >> tok) {
        if (key == "Tf" && (tok == "spectral" || tok == "xyz")) failAt(file, ln, "unsupported Tf form '" + tok + "'");
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') failAt(file, ln, "malformed number '" + tok + "' for '" + key + "'");
        if (!std::isfinite(v)) failAt(file, ln, "non-finite value for '" + key + "'");
        ++n;
      }
      if (n == 0) failAt(file, ln, "material parameter '" + key + "' has no value");
      if (ignoredNumeric.count(key)) warnings.push_back(file + ":" + std::to_string(ln) + ": PBR parameter '" + key + "' ignored");
      return;
    }
    failAt(file, ln, "unknown material parameter '" + key + "'");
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

struct Transform {
  float scale = 1;
  V3 translate{0.f};
  V3 apply(V3 p) const { return scale * p + translate; }
};

// Loads one OBJ into a mesh; MTL materials are appended to scene.materials unless overridden.
void loadObj(Scene& scene, const std::string& file, const Transform& xf, int overrideAll,
             const std::map<std::string, int>& overrides, uint64_t& hash, const JsonCtx* ctx,
             const std::string& ptr) {
  const std::string text = [&] {
    try {
      return readFile(file);
    } catch (const std::exception& e) {
      if (ctx) ctx->fail(ptr, "cannot open OBJ file '" + file + "'");
      throw;
    }
  }();
  hash = hashBytes(hash, text);
  validateObj(file, text, scene.warnings);
  const fs::path dir = fs::path(file).parent_path();
  // Validate every referenced MTL file (line numbers), then let tinyobjloader read them.
  {
    std::istringstream in(text);
    std::string line;
    int ln = 0;
    while (std::getline(in, line)) {
      ++ln;
      std::istringstream ls(line);
      std::string key, name;
      if (ls >> key && key == "mtllib") {
        while (ls >> name) {
          const std::string mtl = (dir / name).string();
          std::string mt;
          try {
            mt = readFile(mtl);
          } catch (const std::exception&) {
            failAt(file, ln, "cannot open material library '" + mtl + "'");
          }
          hash = hashBytes(hash, mt);
          validateMtl(mtl, mt, scene.warnings);
        }
      }
    }
  }
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  cfg.mtl_search_path = dir.string();
  tinyobj::ObjReader fileReader;
  if (!fileReader.ParseFromFile(file, cfg)) failAt(file, 0, "cannot parse OBJ: " + fileReader.Error());
  const auto& attrib = fileReader.GetAttrib();
  const auto& shapes = fileReader.GetShapes();
  const auto& mtls = fileReader.GetMaterials();

  // MTL materials -> scene materials (only those not overridden).
  std::vector<int> matMap(mtls.size(), -1);
  std::set<std::string> usedOverrides;
  for (size_t i = 0; i < mtls.size(); ++i) {
    auto it = overrides.find(mtls[i].name);
    if (overrideAll >= 0) {
      matMap[i] = overrideAll;
    } else if (it != overrides.end()) {
      matMap[i] = it->second;
      usedOverrides.insert(it->first);
    } else {
      Material m = fromMtl(mtls[i]);
      m.name = fs::path(file).filename().string() + ":" + m.name;
      matMap[i] = int(scene.materials.size());
      scene.materials.push_back(m);
    }
  }
  for (const auto& [name, id] : overrides)
    if (!usedOverrides.count(name) && overrideAll < 0 && ctx)
      ctx->fail(ptr + "/overrides/" + name, "override for material '" + name + "' which " + file + " does not define");
  int defaultMat = overrideAll;
  auto getDefault = [&] {
    if (defaultMat < 0) {
      Material m;
      m.name = "default";
      m.diffuse = V3(0.8f);
      m.finalize();
      defaultMat = int(scene.materials.size());
      scene.materials.push_back(m);
    }
    return defaultMat;
  };

  Mesh mesh;
  mesh.name = fs::path(file).filename().string();
  const bool hasNormals = !attrib.normals.empty();
  std::map<std::pair<int, int>, uint32_t> vmap;  // (v, vn) -> vertex
  bool missingNormal = false;
  for (const auto& sh : shapes) {
    size_t off = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      const int fv = sh.mesh.num_face_vertices[f];
      if (fv != 3) {
        off += fv;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t ix = sh.mesh.indices[off + k];
        if (ix.normal_index < 0) missingNormal = true;
        const auto key = std::make_pair(ix.vertex_index, hasNormals ? ix.normal_index : -1);
        auto [it, inserted] = vmap.emplace(key, uint32_t(mesh.positions.size()));
        // The validator checked every face; this guards the indexing should the two parsers
        // ever disagree on what a face is.
        if (ix.vertex_index < 0 || 3 * size_t(ix.vertex_index) + 2 >= attrib.vertices.size() ||
            (hasNormals && ix.normal_index >= 0 && 3 * size_t(ix.normal_index) + 2 >= attrib.normals.size()))
          failAt(file, 0, "face refers to a vertex or normal the file does not define");
        if (inserted) {
          const float* p = &attrib.vertices[3 * ix.vertex_index];
          mesh.positions.push_back(xf.apply({p[0], p[1], p[2]}));
          if (hasNormals) {
            if (ix.normal_index >= 0) {
              const float* n = &attrib.normals[3 * ix.normal_index];
              const V3 nn{n[0], n[1], n[2]};
              mesh.normals.push_back(length(nn) > 0 ? normalize(nn) : V3(0.f));
            } else {
              mesh.normals.push_back(V3(0.f));  // 0 = use the geometric normal
            }
          }
        }
        mesh.indices.push_back(it->second);
      }
      const int mid = sh.mesh.material_ids[f];
      mesh.materials.push_back(mid >= 0 && size_t(mid) < matMap.size() ? uint32_t(matMap[mid]) : uint32_t(getDefault()));
      off += 3;
    }
  }
  (void)missingNormal;
  if (mesh.indices.empty()) failAt(file, 0, "OBJ has no faces");
  scene.meshes.push_back(std::move(mesh));
}

// ---------------------------------------------------------------- JSON

Material parseMaterial(const JsonCtx& c, const json& j, const std::string& ptr, const std::string& name) {
  c.allowKeys(j, ptr,
              {"diffuse", "translucent", "glossy", "roughness", "mirror", "ior", "tint", "emission"},
              "material");
  Material m;
  m.name = name;
  if (j.contains("diffuse")) m.diffuse = c.vec(j["diffuse"], ptr + "/diffuse", 0);
  if (j.contains("translucent")) m.translucent = c.vec(j["translucent"], ptr + "/translucent", 0);
  if (j.contains("glossy")) m.glossy = c.vec(j["glossy"], ptr + "/glossy", 0);
  if (j.contains("roughness")) m.alpha = c.num(j["roughness"], ptr + "/roughness", 1e-3f, 1.0f);
  else if (j.contains("glossy")) c.fail(ptr + "/glossy", "a glossy lobe needs 'roughness' (GGX alpha in [0.001, 1])");
  if (j.contains("mirror")) m.mirror = c.vec(j["mirror"], ptr + "/mirror", 0);
  if (j.contains("emission")) m.emission = c.vec(j["emission"], ptr + "/emission", 0);
  if (j.contains("ior")) {
    m.dielectric = true;
    m.ior = c.num(j["ior"], ptr + "/ior", 1.0f / 4, 4);
    if (j.contains("diffuse") || j.contains("translucent") || j.contains("glossy") || j.contains("mirror"))
      c.fail(ptr + "/ior", "a smooth dielectric ('ior') cannot be combined with diffuse/translucent/glossy/mirror lobes");
  }
  if (j.contains("tint")) {
    if (!m.dielectric) c.fail(ptr + "/tint", "'tint' applies only to a dielectric (set 'ior')");
    m.tint = c.vec(j["tint"], ptr + "/tint", 0);
  }
  const V3 total = m.diffuse + m.translucent + m.glossy + m.mirror;
  if (maxComp(total) > 1.0f + 1e-6f)
    c.fail(ptr, "material '" + name + "' reflects/transmits more than it receives (diffuse+translucent+glossy+mirror > 1 in a channel)");
  m.finalize();
  return m;
}

void parseCamera(const JsonCtx& c, const json& j, const std::string& ptr, Camera& cam) {
  c.allowKeys(j, ptr, {"position", "look_at", "up", "fov"}, "camera");
  if (j.contains("position")) cam.position = c.vec(j["position"], ptr + "/position");
  if (j.contains("look_at")) cam.lookAt = c.vec(j["look_at"], ptr + "/look_at");
  if (j.contains("up")) cam.up = c.vec(j["up"], ptr + "/up");
  if (j.contains("fov")) cam.fovDeg = c.num(j["fov"], ptr + "/fov", 0.01f, 179);
  const V3 f = cam.lookAt - cam.position;
  if (!(length(f) > 0)) c.fail(ptr, "camera position equals look_at");
  if (!(length(cross(f, cam.up)) > 1e-6f * length(f) * length(cam.up))) c.fail(ptr + "/up", "camera up is parallel to the view direction");
}

void finishDefaults(Scene& s) {
  // Default camera framing the bounds (used for bare OBJ files).
  V3 lo(INFINITY), hi(-INFINITY);
  for (const Mesh& m : s.meshes)
    for (V3 p : m.positions) lo = vmin(lo, p), hi = vmax(hi, p);
  const V3 c = 0.5f * (lo + hi);
  const float r = std::max(0.5f * length(hi - lo), 1e-30f);
  s.camera.fovDeg = 40;
  const float dist = r / std::sin(0.5f * s.camera.fovDeg * kPi / 180) * 1.05f;
  s.camera.lookAt = c;
  s.camera.position = c + V3(0, 0.25f * r, dist);
  s.camera.up = {0, 1, 0};
}

std::shared_ptr<Scene> loadJson(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  Scene& s = *scene;
  s.path = path;
  const std::string text = readFile(path);
  uint64_t hash = hashBytes(0, text);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // Byte offset -> line.
    const size_t at = std::min<size_t>(e.byte, text.size());
    const int line = 1 + int(std::count(text.begin(), text.begin() + long(at == 0 ? 0 : at - 1), '\n'));
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    failAt(path, line, "JSON " + (pos == std::string::npos ? what : what.substr(pos)));
  }
  const LineMap lines(text);
  const JsonCtx c(path, lines);
  c.allowKeys(root, "", {"image", "camera", "materials", "meshes", "spheres", "lights", "comment"}, "scene");
  const fs::path dir = fs::path(path).parent_path();

  if (root.contains("image")) {
    const json& im = root["image"];
    c.allowKeys(im, "/image", {"width", "height"}, "image");
    if (im.contains("width")) s.width = c.integer(im["width"], "/image/width", 1, 1 << 15);
    if (im.contains("height")) s.height = c.integer(im["height"], "/image/height", 1, 1 << 15);
  }
  if (!root.contains("camera")) c.fail("", "scene needs a 'camera'");
  parseCamera(c, root["camera"], "/camera", s.camera);

  std::map<std::string, int> matIds;
  if (root.contains("materials")) {
    const json& mats = root["materials"];
    if (!mats.is_object()) c.fail("/materials", "'materials' must be an object of name -> material");
    for (auto it = mats.begin(); it != mats.end(); ++it) {
      matIds[it.key()] = int(s.materials.size());
      s.materials.push_back(parseMaterial(c, it.value(), "/materials/" + it.key(), it.key()));
    }
  }
  auto matRef = [&](const json& j, const std::string& ptr) {
    const std::string name = c.string(j, ptr);
    auto it = matIds.find(name);
    if (it == matIds.end()) c.fail(ptr, "unknown material '" + name + "'");
    return it->second;
  };

  if (root.contains("meshes")) {
    const json& meshes = root["meshes"];
    if (!meshes.is_array()) c.fail("/meshes", "'meshes' must be an array");
    for (size_t i = 0; i < meshes.size(); ++i) {
      const std::string ptr = "/meshes/" + std::to_string(i);
      const json& m = meshes[i];
      c.allowKeys(m, ptr, {"file", "material", "overrides", "scale", "translate", "vertices", "triangles", "name"}, "mesh");
      Transform xf;
      if (m.contains("scale")) xf.scale = c.num(m["scale"], ptr + "/scale", 1e-30f);
      if (m.contains("translate")) xf.translate = c.vec(m["translate"], ptr + "/translate");
      const int all = m.contains("material") ? matRef(m["material"], ptr + "/material") : -1;
      std::map<std::string, int> ov;
      if (m.contains("overrides")) {
        const json& o = m["overrides"];
        if (!o.is_object()) c.fail(ptr + "/overrides", "'overrides' must map MTL material names to scene materials");
        for (auto it = o.begin(); it != o.end(); ++it) ov[it.key()] = matRef(it.value(), ptr + "/overrides/" + it.key());
      }
      if (m.contains("file")) {
        if (m.contains("vertices") || m.contains("triangles")) c.fail(ptr, "a mesh has either 'file' or inline 'vertices'/'triangles'");
        const std::string f = c.string(m["file"], ptr + "/file");
        const fs::path fp = fs::path(f).is_absolute() ? fs::path(f) : dir / f;
        loadObj(s, fp.string(), xf, all, ov, hash, &c, ptr + "/file");
        if (m.contains("name")) s.meshes.back().name = c.string(m["name"], ptr + "/name");
      } else {
        if (!m.contains("vertices") || !m.contains("triangles")) c.fail(ptr, "a mesh needs 'file', or 'vertices' and 'triangles'");
        if (all < 0) c.fail(ptr, "an inline mesh needs a 'material'");
        if (!ov.empty()) c.fail(ptr + "/overrides", "'overrides' applies only to OBJ files");
        Mesh mesh;
        mesh.name = m.contains("name") ? c.string(m["name"], ptr + "/name") : "mesh" + std::to_string(i);
        const json& vs = m["vertices"];
        if (!vs.is_array()) c.fail(ptr + "/vertices", "'vertices' must be an array of [x,y,z]");
        for (size_t k = 0; k < vs.size(); ++k) mesh.positions.push_back(xf.apply(c.vec(vs[k], ptr + "/vertices/" + std::to_string(k))));
        const json& ts = m["triangles"];
        if (!ts.is_array()) c.fail(ptr + "/triangles", "'triangles' must be an array of [a,b,c] or [a,b,c,d] (quad)");
        for (size_t k = 0; k < ts.size(); ++k) {
          const std::string tp = ptr + "/triangles/" + std::to_string(k);
          if (!ts[k].is_array() || (ts[k].size() != 3 && ts[k].size() != 4)) c.fail(tp, "expected 3 or 4 vertex indices");
          uint32_t id[4];
          for (size_t q = 0; q < ts[k].size(); ++q)
            id[q] = uint32_t(c.integer(ts[k][q], tp + "/" + std::to_string(q), 0, int(mesh.positions.size()) - 1));
          for (uint32_t q : {id[0], id[1], id[2]}) mesh.indices.push_back(q);
          mesh.materials.push_back(uint32_t(all));
          if (ts[k].size() == 4) {
            for (uint32_t q : {id[0], id[2], id[3]}) mesh.indices.push_back(q);
            mesh.materials.push_back(uint32_t(all));
          }
        }
        s.meshes.push_back(std::move(mesh));
      }
    }
  }
  if (root.contains("spheres")) {
    const json& sp = root["spheres"];
    if (!sp.is_array()) c.fail("/spheres", "'spheres' must be an array");
    for (size_t i = 0; i < sp.size(); ++i) {
      const std::string ptr = "/spheres/" + std::to_string(i);
      c.allowKeys(sp[i], ptr, {"center", "radius", "material"}, "sphere");
      Sphere sph;
      if (!sp[i].contains("center") || !sp[i].contains("radius") || !sp[i].contains("material"))
        c.fail(ptr, "a sphere needs 'center', 'radius' and 'material'");
      sph.center = c.vec(sp[i]["center"], ptr + "/center");
      sph.radius = c.num(sp[i]["radius"], ptr + "/radius", 1e-30f);
      sph.material = uint32_t(matRef(sp[i]["material"], ptr + "/material"));
      s.spheres.push_back(sph);
    }
  }
  if (root.contains("lights")) {
    const json& ls = root["lights"];
    if (!ls.is_array()) c.fail("/lights", "'lights' must be an array");
    for (size_t i = 0; i < ls.size(); ++i) {
      const std::string ptr = "/lights/" + std::to_string(i);
      const json& l = ls[i];
      if (!l.is_object() || !l.contains("type")) c.fail(ptr, "a light needs a 'type' (point | environment)");
      const std::string type = c.string(l["type"], ptr + "/type");
      if (type == "point") {
        c.allowKeys(l, ptr, {"type", "position", "intensity"}, "point light");
        if (!l.contains("position") || !l.contains("intensity")) c.fail(ptr, "a point light needs 'position' and 'intensity'");
        s.pointLights.push_back({c.vec(l["position"], ptr + "/position"), c.vec(l["intensity"], ptr + "/intensity", 0)});
      } else if (type == "environment") {
        c.allowKeys(l, ptr, {"type", "radiance"}, "environment light");
        if (!l.contains("radiance")) c.fail(ptr, "an environment light needs 'radiance'");
        if (s.hasEnv) c.fail(ptr, "only one environment light is supported");
        s.hasEnv = true;
        s.envRadiance = c.vec(l["radiance"], ptr + "/radiance", 0);
      } else {
        c.fail(ptr + "/type", "unknown light type '" + type + "' (valid: point, environment; area lights are emissive materials)");
      }
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  s.hash = buf;
  return scene;
}

}  // namespace

std::shared_ptr<const Scene> loadScene(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error(path + ":0: no such file");
  const std::string ext = fs::path(path).extension().string();
  std::shared_ptr<Scene> scene;
  if (ext == ".obj" || ext == ".OBJ") {
    scene = std::make_shared<Scene>();
    scene->path = path;
    uint64_t hash = 0;
    loadObj(*scene, path, Transform{}, -1, {}, hash, nullptr, "");
    finishDefaults(*scene);
    scene->width = scene->height = 256;
    scene->hasEnv = true;
    scene->envRadiance = V3(1.0f);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
    scene->hash = buf;
  } else if (ext == ".json") {
    scene = loadJson(path);
  } else {
    throw std::runtime_error(path + ":0: unknown scene type '" + ext + "' (expected .json or .obj)");
  }
  scene->build();
  return scene;
}

}  // namespace sph::render
