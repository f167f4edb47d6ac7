// OBJ validation, tinyobjloader, and the mesh of an OBJ model.
#include "renderer/readers/obj.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "renderer/readers/mtl.h"
#include "renderer/readers/text_input.h"
#include "renderer/textures/imagemap.h"

namespace sph::render::readers {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxFaceVertices = 64;  // polygon triangulation costs O(n^2) per face

// The OBJ pass: checks every statement and reads, validates and keeps the material libraries in
// the order tinyobjloader loads them (for each 'mtllib' line, the first file not loaded yet), so
// 'usemtl' is checked against exactly the materials tinyobjloader will know at that line.
struct ObjPass {
  std::string file;
  fs::path dir;
  std::vector<std::string>& warnings;
  uint64_t& hash;
  std::map<std::string, std::string> mtlTexts;  // mtllib name -> text
  std::map<std::string, MtlSource> sources;     // material name -> where it was defined

  const std::string& loadMtl(const std::string& name, int line) {
    auto it = mtlTexts.find(name);
    if (it != mtlTexts.end()) return it->second;
    const std::string path = (dir / name).string();
    std::string text;
    try {
      text = readText(path, "MTL material library", "an", kMaxMtlBytes);
    } catch (const std::exception& e) {
      if (line > 0) failAt(file, line, std::string("material library: ") + e.what());
      throw;
    }
    hash = hashBytes(hash, text);
    validateMtl(path, text, warnings, sources);
    return mtlTexts.emplace(name, std::move(text)).first->second;
  }

  long faces = 0;  // face statements

  // One face statement: corners v, v/vt, v//vn or v/vt/vn with indices in range (negative:
  // relative to the end), 3 to kMaxFaceVertices corners, no vertex twice in a polygon.
  void face(const Statement& s, const std::array<long, 3>& counts) {
    std::vector<long> vertices;
    for (std::string_view w : words(s.rest)) {
      const std::string tok(w);
      std::vector<std::string> parts(1);
      for (char c : tok) {
        if (c == '/') parts.emplace_back();
        else parts.back() += c;
      }
      // tinyobjloader reads "1/" or "1/2/3/4" its own way (or fails with its own message).
      const bool shapeOk = parts.size() <= 3 && (parts.size() < 2 || !parts.back().empty()) &&
                           (parts.size() != 2 || !parts[1].empty());
      if (parts[0].empty()) failAt(file, s.line, "face corner " + shown(tok) + " has no vertex index");
      if (!shapeOk) failAt(file, s.line, "malformed face corner " + shown(tok) + " (expected v, v/vt, v//vn or v/vt/vn)");
      for (size_t k = 0; k < parts.size(); ++k) {
        if (parts[k].empty()) continue;
        char* end = nullptr;
        errno = 0;
        const long idx = std::strtol(parts[k].c_str(), &end, 10);
        if (*end != '\0' || idx == 0 || errno == ERANGE) failAt(file, s.line, "malformed face index " + shown(tok));
        const long resolved = idx < 0 ? counts[k] + idx + 1 : idx;
        if (resolved < 1 || resolved > counts[k])
          failAt(file, s.line, "face index " + shown(tok) + " out of range (" + std::to_string(counts[k]) + " defined so far)");
        if (k == 0) vertices.push_back(resolved);
      }
      if (vertices.size() > kMaxFaceVertices)
        failAt(file, s.line, "face has more than " + std::to_string(kMaxFaceVertices) + " vertices (the limit)");
    }
    if (vertices.size() < 3) failAt(file, s.line, "face needs at least 3 vertices, got " + std::to_string(vertices.size()));
    // A polygon that revisits a vertex triangulates to nothing (or to overlapping triangles).
    if (vertices.size() > 3)
      for (size_t i = 0; i < vertices.size(); ++i)
        for (size_t k = i + 1; k < vertices.size(); ++k)
          if (vertices[i] == vertices[k])
            failAt(file, s.line, "polygon of " + std::to_string(vertices.size()) + " vertices uses vertex " +
                                     std::to_string(vertices[i]) + " twice (split it into triangles)");
    ++faces;
  }

  void run(const std::string& text) {
    long nv = 0, nvn = 0, nvt = 0;
    std::set<std::string, std::less<>> unknown;
    Warnings warn(warnings, file);
    forEachStatement(text, [&](const Statement& s) {
      const std::string_view key = s.key;
      if (key == "v" || key == "vn" || key == "vt") {
        const int need = key == "vt" ? 1 : 3;
        int n = 0;
        for (std::string_view w : words(s.rest)) {
          const std::string tok(w);
          char* end = nullptr;
          const double v = std::strtod(tok.c_str(), &end);
          if (end == tok.c_str() || *end != '\0') failAt(file, s.line, "malformed number " + shown(tok) + " in '" + std::string(key) + "' line");
          if (!std::isfinite(v) || !std::isfinite(float(v)))
            failAt(file, s.line, "non-finite coordinate " + shown(tok) + " in '" + std::string(key) + "' line");
          ++n;
        }
        if (n < need) failAt(file, s.line, "'" + std::string(key) + "' needs " + std::to_string(need) + " numbers, got " + std::to_string(n));
        (key == "v" ? nv : key == "vn" ? nvn : nvt)++;
      } else if (key == "f") {
        face(s, {nv, nvt, nvn});
      } else if (key.substr(0, 6) == "usemtl") {
        // tinyobjloader takes the first word after "usemtl" (even without a blank after it).
        std::string_view after = s.text.substr(6);
        const auto ws = words(after);
        const std::string name = ws.empty() ? std::string() : std::string(ws[0]);
        if (!sources.count(name))
          failAt(file, s.line, "usemtl " + shown(name) + ": no material of that name" +
                                   (mtlTexts.empty() ? " (no 'mtllib' before this line)" : " in the material libraries read so far"));
      } else if (key == "mtllib") {
        // tinyobjloader: names separated by single spaces, '\' escapes the next character; the
        // first one not yet loaded is loaded.
        std::vector<std::string> names;
        std::string cur;
        bool escaping = false;
        for (char c : s.rest) {
          if (escaping) {
            escaping = false;
          } else if (c == '\\') {
            escaping = true;
            continue;
          } else if (c == ' ') {
            if (!cur.empty()) names.push_back(cur);
            cur.clear();
            continue;
          }
          cur += c;
        }
        names.push_back(cur);
        bool loaded = false;
        for (const std::string& name : names) {
          if (name.empty()) continue;
          if (mtlTexts.count(name)) continue;
          if (loaded) {
            warn.add(s.line, "material library " + shown(name) + " not read (only the first new file of an 'mtllib' line is)");
            continue;
          }
          loadMtl(name, s.line);
          loaded = true;
        }
      } else if (key == "o" || key == "g" || key == "s" || key == "l" || key == "p") {
      } else if (unknown.insert(std::string(key)).second) {
        warn.add(s.line, "ignoring unsupported OBJ statement " + shown(key));
      }
    });
  }
};

// An istream over a string without copying it (an OBJ may be 1 GiB).
class StringViewBuf : public std::streambuf {
 public:
  explicit StringViewBuf(const std::string& s) {
    char* p = const_cast<char*>(s.data());  // read-only: the get area is never written
    setg(p, p, p + s.size());
  }
};

// Serves tinyobjloader the material libraries the OBJ pass read and validated (the same bytes).
class PassMaterialReader : public tinyobj::MaterialReader {
 public:
  explicit PassMaterialReader(ObjPass& pass) : pass_(pass) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
    StringViewBuf buf(pass_.loadMtl(name, 0));
    std::istream in(&buf);
    tinyobj::LoadMtl(matMap, materials, &in, warn, err);
    return true;
  }

 private:
  ObjPass& pass_;
};


struct ParsedObj {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mtls;
};

// The OBJ pass over the text, then tinyobjloader on the same bytes (and the same MTL texts).
ParsedObj parseObj(const std::string& file, const std::string& text, ObjPass& pass) {
  pass.run(text);
  ParsedObj p;
  std::string warn, err;
  StringViewBuf buf(text);
  std::istream in(&buf);
  PassMaterialReader reader(pass);
  if (!tinyobj::LoadObj(&p.attrib, &p.shapes, &p.mtls, &warn, &err, &in, &reader, /*triangulate=*/true,
                        /*default_vcols_fallback=*/false))
    failFile(file, "cannot parse OBJ: " + err);
  return p;
}

// An MTL material's map_Kd and map_Ks: image textures (sRGB PNG or linear EXR, relative to the
// MTL file) bound to the lobe parameters of Kd and Ks, in place of Kd and Ks (as importers of the
// format do; the MTL text says the map multiplies them). -s and -o scale and offset (u, v),
// -clamp on clamps instead of repeating.
void bindMtlMaps(Scene& scene, Material& mat, const tinyobj::material_t& m, const MtlSource* src) {
  struct Map {
    const char* statement;
    const char* mtlKey;
    const std::string& file;
    const tinyobj::texture_option_t& opt;
  };
  for (const Map& map : {Map{"map_Kd", "Kd", m.diffuse_texname, m.diffuse_texopt}, Map{"map_Ks", "Ks", m.specular_texname, m.specular_texopt}}) {
    if (map.file.empty()) continue;
    const std::string where = src ? src->file : std::string("(MTL)");
    const int line = src && src->keyLines.count(map.statement) ? src->keyLines.at(map.statement) : 0;
    const fs::path path = fs::path(where).parent_path() / map.file;
    tex::ImageMapOptions o;
    o.mapping = {float(map.opt.scale[0]), float(map.opt.scale[1]), float(map.opt.origin_offset[0]), float(map.opt.origin_offset[1])};
    o.wrap = map.opt.clamp ? tex::WrapMode::Clamp : tex::WrapMode::Repeat;
    const bool png = path.extension() == ".png" || path.extension() == ".PNG";
    std::shared_ptr<const tex::TexelImage> img;
    try {
      img = tex::loadTexelImage(path.string(), png ? tex::ImageEncoding::Srgb : tex::ImageEncoding::Linear);
    } catch (const std::exception& e) {
      failAt(where, line, std::string(map.statement) + ": " + e.what());
    }
    scene.inputs.push_back(path.string());
    const tex::TexturePtr<V3> t = std::make_shared<tex::ImageTexture<V3>>(img, o);
    std::string key;  // the scene key of the requested lobe's parameter with this MTL key
    forEachParam(mat, [&](const ParamInfo& info, Param<V3>* colour, Param<float>*) {
      if (colour && info.mtlKey && std::string_view(info.mtlKey) == map.mtlKey && ((mat.requested >> info.lobe) & 1u)) key = info.key;
    });
    if (key.empty() || !mat.bind(key, t))
      failAt(where, line, "material " + shown(m.name) + ": " + map.statement + ": its illumination model has no lobe for " + map.mtlKey);
  }
  mat.finalize();
}

// MTL materials -> scene materials (only those not overridden): the scene material of each.
std::vector<int> mapMaterials(Scene& scene, const std::string& file, const ObjOptions& opt, const ParsedObj& p,
                              const ObjPass& pass) {
  std::vector<int> matMap(p.mtls.size(), -1);
  std::set<std::string> usedOverrides;
  for (size_t i = 0; i < p.mtls.size(); ++i) {
    auto it = opt.overrides.find(p.mtls[i].name);
    if (opt.overrideAll >= 0) {
      matMap[i] = opt.overrideAll;
    } else if (it != opt.overrides.end()) {
      matMap[i] = it->second;
      usedOverrides.insert(it->first);
    } else {
      auto src = pass.sources.find(p.mtls[i].name);
      const MtlSource* where = src != pass.sources.end() ? &src->second : nullptr;
      Material m = fromMtl(p.mtls[i], where);
      if (where) checkMtlMaterial(m, p.mtls[i], *where);
      bindMtlMaps(scene, m, p.mtls[i], where);
      m.name = fs::path(file).filename().string() + ":" + m.name;
      matMap[i] = int(scene.materials.size());
      scene.materials.push_back(m);
    }
  }
  for (const auto& [name, id] : opt.overrides)
    if (!usedOverrides.count(name) && opt.overrideAll < 0 && opt.failOverride) opt.failOverride(name);
  return matMap;
}

// The triangles of the parsed OBJ as one mesh (vertices shared per (position, normal) pair).
Mesh buildMesh(Scene& scene, const std::string& file, const ObjOptions& opt, const ParsedObj& p,
               const std::vector<int>& matMap) {
  int defaultMat = opt.overrideAll;
  auto getDefault = [&] {
    if (defaultMat < 0) {
      Material m;
      m.name = "default";
      m.set("diffuse", V3(0.8f));
      m.finalize();
      defaultMat = int(scene.materials.size());
      scene.materials.push_back(m);
    }
    return defaultMat;
  };
  const tinyobj::attrib_t& attrib = p.attrib;
  Mesh mesh;
  mesh.name = fs::path(file).filename().string();
  const bool hasNormals = !attrib.normals.empty(), hasUv = !attrib.texcoords.empty();
  // (v, vn) -> vertex, numbered in order of first use. Without normals a table indexed by v
  // (4 bytes per position) replaces the map (about 50 bytes per node).
  std::map<std::pair<int, int>, uint32_t> vmap;
  std::vector<uint32_t> byPosition(hasNormals ? 0 : attrib.vertices.size() / 3, UINT32_MAX);
  for (const auto& sh : p.shapes) {
    size_t off = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      const int fv = sh.mesh.num_face_vertices[f];
      if (fv != 3) {
        off += fv;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t ix = sh.mesh.indices[off + k];
        // The validator checked every face; this guards the indexing should the two parsers
        // ever disagree on what a face is.
        if (ix.vertex_index < 0 || 3 * size_t(ix.vertex_index) + 2 >= attrib.vertices.size() ||
            (hasNormals && ix.normal_index >= 0 && 3 * size_t(ix.normal_index) + 2 >= attrib.normals.size()))
          failFile(file, "face refers to a vertex or normal the file does not define");
        uint32_t vertex;
        bool inserted;
        if (hasNormals) {
          const auto r = vmap.emplace(std::make_pair(ix.vertex_index, ix.normal_index), uint32_t(mesh.positions.size()));
          vertex = r.first->second, inserted = r.second;
        } else {
          uint32_t& slot = byPosition[size_t(ix.vertex_index)];
          inserted = slot == UINT32_MAX;
          if (inserted) slot = uint32_t(mesh.positions.size());
          vertex = slot;
        }
        if (inserted) {
          const float* v = &attrib.vertices[size_t(3) * size_t(ix.vertex_index)];
          mesh.positions.push_back(opt.xf.apply({v[0], v[1], v[2]}));
          if (hasNormals) {
            if (ix.normal_index >= 0) {
              const float* n = &attrib.normals[size_t(3) * size_t(ix.normal_index)];
              const V3 nn{n[0], n[1], n[2]};
              mesh.normals.push_back(length(nn) > 0 ? normalize(nn) : V3(0.f));
            } else {
              mesh.normals.push_back(V3(0.f));  // 0 = use the geometric normal
            }
          }
        }
        mesh.indices.push_back(vertex);
        // vt has its own index stream: texture coordinates per corner (none: pbrt-v4's default).
        if (hasUv) {
          const int t = ix.texcoord_index;
          const bool ok = t >= 0 && 2 * size_t(t) + 1 < attrib.texcoords.size();
          mesh.uvs.push_back(ok ? tex::TexCoord{attrib.texcoords[2 * size_t(t)], attrib.texcoords[2 * size_t(t) + 1]}
                                : tex::TexCoord{k == 0 ? 0.0f : 1.0f, k == 2 ? 1.0f : 0.0f});
        }
      }
      const int mid = sh.mesh.material_ids[f];
      mesh.materials.push_back(mid >= 0 && size_t(mid) < matMap.size() ? uint32_t(matMap[mid]) : uint32_t(getDefault()));
      off += 3;
    }
  }
  return mesh;
}

}  // namespace

void loadObj(Scene& scene, const std::string& file, const ObjOptions& opt, uint64_t& hash) {
  const std::string text = [&] {
    try {
      return readText(file, "OBJ file", "an", kMaxObjBytes);
    } catch (const std::exception& e) {
      if (opt.failRead) opt.failRead(e.what());
      throw;
    }
  }();
  hash = hashBytes(hash, text);
  ObjPass pass{file, fs::path(file).parent_path(), scene.warnings, hash, {}, {}, 0};
  const ParsedObj parsed = parseObj(file, text, pass);
  scene.inputs.push_back(file);
  for (const auto& lib : pass.mtlTexts) scene.inputs.push_back((pass.dir / lib.first).string());
  const std::vector<int> matMap = mapMaterials(scene, file, opt, parsed, pass);
  Mesh mesh = buildMesh(scene, file, opt, parsed, matMap);
  if (mesh.indices.empty() && pass.faces > 0)
    failFile(file, "OBJ has " + std::to_string(pass.faces) + " face(s), but their triangulation gave no triangles");
  if (mesh.indices.empty()) failFile(file, "OBJ has no faces");
  scene.meshes.push_back(std::move(mesh));
}

void frameBareModel(Scene& s) {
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
  s.width = s.height = 256;
  s.hasEnv = true;
  s.envRadiance = V3(1.0f);
}

std::shared_ptr<Scene> readObjScene(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  scene->path = path;
  uint64_t hash = 0;
  loadObj(*scene, path, ObjOptions{}, hash);
  frameBareModel(*scene);
  scene->hash = hashHex(hash);
  return scene;
}

}  // namespace sph::render::readers
