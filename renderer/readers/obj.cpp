// OBJ models: one pass over the file's bytes checks every statement and builds the mesh as it
// goes (numbers by std::from_chars, no allocation per line); MTL libraries are validated by mtl.cpp
// and read by tinyobjloader's MTL reader.
#include "renderer/readers/obj.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <istream>
#include <set>
#include <streambuf>
#include <unordered_map>

#include "renderer/readers/mtl.h"
#include "renderer/readers/text_input.h"
#include "renderer/textures/imagemap.h"

namespace sph::render::readers {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxFaceVertices = 64;  // polygon triangulation costs O(n^2) per face

// A face corner: 0-based indices into the file's v, vt and vn (-1: not given).
struct Corner {
  int32_t v, vt, vn;
};

enum class NumberRead { Ok, Malformed, NonFinite };

// A token as strtod reads a whole-token number, then rounded to float: from_chars is correctly
// rounded to double like strtod; it takes no '+' sign (skipped here where strtod would take it)
// and no hexadecimal form (refused; tinyobjloader read "0x10" as 0). Out of double's range the
// token goes to strtod itself, which gives the zero or infinity as before.
NumberRead readCoordinate(std::string_view tok, float& out) {
  const char* a = tok.data();
  const char* const e = a + tok.size();
  if (e - a > 1 && *a == '+' && a[1] != '-' && a[1] != '+') ++a;
  double v = 0;
  const auto r = std::from_chars(a, e, v);
  if (r.ptr != e || r.ec == std::errc::invalid_argument) return NumberRead::Malformed;
  if (r.ec == std::errc::result_out_of_range) v = std::strtod(std::string(tok).c_str(), nullptr);
  if (!std::isfinite(v) || !std::isfinite(float(v))) return NumberRead::NonFinite;
  out = float(v);
  return NumberRead::Ok;
}

// A face index as strtol reads a whole token (an optional sign, decimal digits); false: malformed,
// zero or beyond a long.
bool readIndex(std::string_view tok, long& out) {
  const char* a = tok.data();
  const char* const e = a + tok.size();
  if (e - a > 1 && *a == '+' && a[1] >= '0' && a[1] <= '9') ++a;
  const auto r = std::from_chars(a, e, out);
  return r.ec == std::errc() && r.ptr == e && out != 0;
}

// The mesh of the OBJ's triangles as they are read: one vertex per distinct (v, vn) pair of the
// corners, numbered in order of first use; texture coordinates per corner once the file has any
// vt (earlier corners get pbrt-v4's default, as they have no vt to refer to); per triangle the
// index of its MTL material (UINT32_MAX: none), mapped to scene materials at the end.
class ObjMeshBuilder {
 public:
  ObjMeshBuilder(Mesh& mesh, const Transform& xf) : mesh_(mesh), xf_(xf) {}
  std::vector<float> pos, nrm, tex;  // the file's v, vn and vt: 3, 3 and 2 floats each

  void texcoordsAppear() {
    if (uvs_) return;
    uvs_ = true;
    mesh_.uvs.reserve(mesh_.indices.size());
    for (size_t i = 0; i < mesh_.indices.size(); ++i) mesh_.uvs.push_back(defaultUv(int(i % 3)));
  }

  void triangle(const Corner& a, const Corner& b, const Corner& c, uint32_t material) {
    const Corner* cs[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      mesh_.indices.push_back(vertex(cs[k]->v, cs[k]->vn));
      if (uvs_) {
        const int32_t t = cs[k]->vt;
        mesh_.uvs.push_back(t >= 0 ? tex::TexCoord{tex[2 * size_t(t)], tex[2 * size_t(t) + 1]} : defaultUv(k));
      }
    }
    mesh_.materials.push_back(material);
  }

  // A file with vn lines has a normal per vertex (0, the geometric normal, where its corners had none).
  void finish() {
    if (!nrm.empty()) mesh_.normals.resize(mesh_.positions.size(), V3(0.f));
  }

  // Frees the file's arrays and the vertex tables (the mesh is complete).
  void release() {
    std::vector<float>().swap(pos), std::vector<float>().swap(nrm), std::vector<float>().swap(tex);
    std::vector<uint32_t>().swap(firstOf_);
    std::vector<int32_t>().swap(vnOf_);
    normals_ = false;
    std::unordered_map<uint64_t, uint32_t>().swap(others_);
  }

 private:
  static tex::TexCoord defaultUv(int k) { return {k == 0 ? 0.0f : 1.0f, k == 2 ? 1.0f : 0.0f}; }

  int32_t vnOfVertex(uint32_t i) const { return normals_ ? vnOf_[i] : -1; }

  uint32_t vertex(int32_t v, int32_t vn) {
    if (size_t(v) >= firstOf_.size()) firstOf_.resize(pos.size() / 3, UINT32_MAX);
    uint32_t& first = firstOf_[size_t(v)];
    if (first == UINT32_MAX) return first = newVertex(v, vn);
    if (vnOfVertex(first) == vn) return first;
    const uint64_t key = uint64_t(uint32_t(v)) << 32 | uint32_t(vn + 1);
    const auto [it, inserted] = others_.try_emplace(key, 0u);
    if (inserted) it->second = newVertex(v, vn);
    return it->second;
  }

  uint32_t newVertex(int32_t v, int32_t vn) {
    const uint32_t id = uint32_t(mesh_.positions.size());
    const float* p = &pos[3 * size_t(v)];
    mesh_.positions.push_back(xf_.apply({p[0], p[1], p[2]}));
    if (vn >= 0 && !normals_) {  // the first corner with a normal: normals from now on
      normals_ = true;
      vnOf_.assign(id, -1);
      mesh_.normals.assign(id, V3(0.f));
    }
    if (normals_) {
      vnOf_.push_back(vn);
      V3 n(0.f);  // 0: use the geometric normal
      if (vn >= 0) {
        const float* q = &nrm[3 * size_t(vn)];
        const V3 nn{q[0], q[1], q[2]};
        n = length(nn) > 0 ? normalize(nn) : V3(0.f);
      }
      mesh_.normals.push_back(n);
    }
    return id;
  }

  Mesh& mesh_;
  const Transform& xf_;
  bool uvs_ = false, normals_ = false;
  std::vector<uint32_t> firstOf_;                  // v -> the vertex of its first corner
  std::vector<int32_t> vnOf_;                      // vertex -> its vn, once a corner had one (normals_)
  std::unordered_map<uint64_t, uint32_t> others_;  // (v, vn) pairs other than their v's first
};

// The triangles of a polygon of n > 4 corners as tinyobjloader 2.0.0rc10 (Debian's, built without
// earcut) makes them, so models triangulate as they always did: ear clipping in the coordinate
// plane of the first corner that is not straight, in float.
void clipEars(const std::vector<float>& pos, const Corner* c, size_t n, std::vector<std::array<Corner, 3>>& out) {
  auto at = [&](const Corner& k, size_t axis) { return pos[3 * size_t(k.v) + axis]; };
  size_t ax0 = 1, ax1 = 2;
  for (size_t k = 0; k < n; ++k) {
    const Corner &a = c[k], &b = c[(k + 1) % n], &d = c[(k + 2) % n];
    const float e0x = at(b, 0) - at(a, 0), e0y = at(b, 1) - at(a, 1), e0z = at(b, 2) - at(a, 2);
    const float e1x = at(d, 0) - at(b, 0), e1y = at(d, 1) - at(b, 1), e1z = at(d, 2) - at(b, 2);
    const float cx = std::fabs(e0y * e1z - e0z * e1y), cy = std::fabs(e0z * e1x - e0x * e1z),
                cz = std::fabs(e0x * e1y - e0y * e1x);
    if (cx > FLT_EPSILON || cy > FLT_EPSILON || cz > FLT_EPSILON) {
      if (!(cx > cy && cx > cz)) {
        ax0 = 0;
        if (cz > cx && cz > cy) ax1 = 1;
      }
      break;
    }
  }
  std::vector<Corner> rest(c, c + n);
  size_t guess = 0, tries = n, lastSize = n;
  while (rest.size() > 3 && tries > 0) {
    const size_t m = rest.size();
    if (guess >= m) guess -= m;
    if (lastSize != m) lastSize = m, tries = m;
    else --tries;
    Corner ear[3];
    float x[3], y[3];
    for (size_t k = 0; k < 3; ++k) {
      ear[k] = rest[(guess + k) % m];
      x[k] = at(ear[k], ax0), y[k] = at(ear[k], ax1);
    }
    const float turn = (x[1] - x[0]) * (y[2] - y[1]) - (y[1] - y[0]) * (x[2] - x[1]);
    const float area = (x[0] * y[1] - y[0] * x[1]) * 0.5f;
    if (turn * area < 0.0f) {  // a reflex corner (by tinyobjloader's sign test)
      ++guess;
      continue;
    }
    bool inside = false;  // another corner inside the ear (even-odd crossing test)
    for (size_t o = 3; o < m && !inside; ++o) {
      const Corner& q = rest[(guess + o) % m];
      const float tx = at(q, ax0), ty = at(q, ax1);
      bool odd = false;
      for (size_t i = 0, j = 2; i < 3; j = i++)
        if ((y[i] > ty) != (y[j] > ty) && tx < (x[j] - x[i]) * (ty - y[i]) / (y[j] - y[i]) + x[i]) odd = !odd;
      inside = odd;
    }
    if (inside) {
      ++guess;
      continue;
    }
    out.push_back({ear[0], ear[1], ear[2]});
    rest.erase(rest.begin() + std::ptrdiff_t((guess + 1) % m));
  }
  if (rest.size() == 3) out.push_back({rest[0], rest[1], rest[2]});
}

// An istream over a string without copying it.
class StringViewBuf : public std::streambuf {
 public:
  explicit StringViewBuf(const std::string& s) {
    char* p = const_cast<char*>(s.data());  // read-only: the get area is never written
    setg(p, p, p + s.size());
  }
};

// The one pass over an OBJ text: checks every statement (the error names the line) and feeds the
// mesh builder. Material libraries are read, validated and kept in the order tinyobjloader's
// rule loads them (for each 'mtllib' line, the first file not loaded yet), so 'usemtl' is checked
// against exactly the materials known at that line.
struct ObjPass {
  ObjPass(std::string f, fs::path d, std::vector<std::string>& w, uint64_t& h, ObjMeshBuilder& m)
      : file(std::move(f)), dir(std::move(d)), warnings(w), hash(h), mesh(m) {}
  std::string file;
  fs::path dir;
  std::vector<std::string>& warnings;
  uint64_t& hash;
  ObjMeshBuilder& mesh;
  std::map<std::string, std::string> mtlTexts;  // mtllib name -> text
  std::map<std::string, MtlSource> sources;     // material name -> where it was defined
  std::vector<tinyobj::material_t> mtls;        // in load order
  std::map<std::string, int> mtlIds;            // name -> index in mtls
  long faces = 0;                               // face statements
  uint32_t material = UINT32_MAX;               // of the faces that follow (UINT32_MAX: none)
  std::vector<Corner> corners;                  // of the current face
  std::vector<std::array<Corner, 3>> ears;      // of the current polygon

  void loadMtl(const std::string& name, int line) {
    if (mtlTexts.count(name)) return;
    const std::string path = (dir / name).string();
    std::string text;
    try {
      text = readText(path, "MTL material library", "an", kMaxMtlBytes);
    } catch (const std::exception& e) {
      failAt(file, line, std::string("material library: ") + e.what());
    }
    hash = hashBytes(hash, text);
    validateMtl(path, text, warnings, sources);
    StringViewBuf buf(text);
    std::istream in(&buf);
    std::string warn, err;
    tinyobj::LoadMtl(&mtlIds, &mtls, &in, &warn, &err);
    mtlTexts.emplace(name, std::move(text));
  }

  // v, vn, vt: at least 3 (vt: 1) finite numbers; the first 3 (vt: 2, v defaulting to 0) are kept.
  void vertexData(const Statement& s, std::vector<float>& out, int need, int keep) {
    std::string_view rest = s.rest;
    float v[3] = {0, 0, 0};
    int n = 0;
    for (std::string_view tok = nextWord(rest); !tok.empty(); tok = nextWord(rest), ++n) {
      float x = 0;
      const NumberRead r = readCoordinate(tok, x);
      if (r == NumberRead::Malformed) failAt(file, s.line, "malformed number " + shown(tok) + " in '" + std::string(s.key) + "' line");
      if (r == NumberRead::NonFinite) failAt(file, s.line, "non-finite coordinate " + shown(tok) + " in '" + std::string(s.key) + "' line");
      if (n < 3) v[n] = x;
    }
    if (n < need) failAt(file, s.line, "'" + std::string(s.key) + "' needs " + std::to_string(need) + " numbers, got " + std::to_string(n));
    for (int k = 0; k < keep; ++k) out.push_back(v[k]);
  }

  // One corner v, v/vt, v//vn or v/vt/vn, indices in range (negative: relative to the end).
  Corner corner(const Statement& s, std::string_view tok) {
    std::string_view parts[3];
    size_t nParts = 1;
    bool tooMany = false;
    for (size_t a = 0;;) {
      const size_t b = tok.find('/', a);
      if (nParts <= 3) parts[nParts - 1] = tok.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a);
      if (b == std::string_view::npos) break;
      a = b + 1;
      if (++nParts > 3) tooMany = true;
    }
    const bool shapeOk = !tooMany && (nParts < 2 || !parts[nParts - 1].empty()) && (nParts != 2 || !parts[1].empty());
    if (parts[0].empty()) failAt(file, s.line, "face corner " + shown(tok) + " has no vertex index");
    if (!shapeOk) failAt(file, s.line, "malformed face corner " + shown(tok) + " (expected v, v/vt, v//vn or v/vt/vn)");
    const long counts[3] = {long(mesh.pos.size() / 3), long(mesh.tex.size() / 2), long(mesh.nrm.size() / 3)};
    int32_t idx[3] = {-1, -1, -1};
    for (size_t k = 0; k < nParts; ++k) {
      if (parts[k].empty()) continue;
      long i = 0;
      if (!readIndex(parts[k], i)) failAt(file, s.line, "malformed face index " + shown(tok));
      const long resolved = i < 0 ? counts[k] + i + 1 : i;
      if (resolved < 1 || resolved > counts[k])
        failAt(file, s.line, "face index " + shown(tok) + " out of range (" + std::to_string(counts[k]) + " defined so far)");
      idx[k] = int32_t(resolved - 1);
    }
    return {idx[0], idx[1], idx[2]};
  }

  // One face statement: 3 to kMaxFaceVertices corners, no vertex twice in a polygon; triangles
  // as tinyobjloader made them (a quad split along its shorter diagonal, larger polygons by
  // clipEars).
  void face(const Statement& s) {
    corners.clear();
    std::string_view rest = s.rest;
    for (std::string_view tok = nextWord(rest); !tok.empty(); tok = nextWord(rest)) {
      corners.push_back(corner(s, tok));
      if (corners.size() > kMaxFaceVertices)
        failAt(file, s.line, "face has more than " + std::to_string(kMaxFaceVertices) + " vertices (the limit)");
    }
    const size_t n = corners.size();
    if (n < 3) failAt(file, s.line, "face needs at least 3 vertices, got " + std::to_string(n));
    // A polygon that revisits a vertex triangulates to nothing (or to overlapping triangles).
    if (n > 3)
      for (size_t i = 0; i < n; ++i)
        for (size_t k = i + 1; k < n; ++k)
          if (corners[i].v == corners[k].v)
            failAt(file, s.line, "polygon of " + std::to_string(n) + " vertices uses vertex " +
                                     std::to_string(corners[i].v + 1) + " twice (split it into triangles)");
    ++faces;
    const Corner* c = corners.data();
    if (n == 3) {
      mesh.triangle(c[0], c[1], c[2], material);
    } else if (n == 4) {
      auto p = [&](const Corner& k, int axis) { return mesh.pos[3 * size_t(k.v) + size_t(axis)]; };
      const float e02x = p(c[2], 0) - p(c[0], 0), e02y = p(c[2], 1) - p(c[0], 1), e02z = p(c[2], 2) - p(c[0], 2);
      const float e13x = p(c[3], 0) - p(c[1], 0), e13y = p(c[3], 1) - p(c[1], 1), e13z = p(c[3], 2) - p(c[1], 2);
      if (e02x * e02x + e02y * e02y + e02z * e02z < e13x * e13x + e13y * e13y + e13z * e13z) {
        mesh.triangle(c[0], c[1], c[2], material);
        mesh.triangle(c[0], c[2], c[3], material);
      } else {
        mesh.triangle(c[0], c[1], c[3], material);
        mesh.triangle(c[1], c[2], c[3], material);
      }
    } else {
      ears.clear();
      clipEars(mesh.pos, c, n, ears);
      for (const auto& t : ears) mesh.triangle(t[0], t[1], t[2], material);
    }
  }

  void useMaterial(const Statement& s) {
    // The first word after "usemtl" (even without a blank after it), as tinyobjloader reads it.
    std::string_view after = s.text.substr(6);
    const std::string name(nextWord(after));
    if (!sources.count(name))
      failAt(file, s.line, "usemtl " + shown(name) + ": no material of that name" +
                               (mtlTexts.empty() ? " (no 'mtllib' before this line)" : " in the material libraries read so far"));
    const auto it = mtlIds.find(name);
    material = it == mtlIds.end() ? UINT32_MAX : uint32_t(it->second);
  }

  // Names separated by single spaces, '\' escapes the next character (tinyobjloader's rule); the
  // first one not yet loaded is loaded.
  void materialLibraries(const Statement& s, Warnings& warn) {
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
      if (name.empty() || mtlTexts.count(name)) continue;
      if (loaded) {
        warn.add(s.line, "material library " + shown(name) + " not read (only the first new file of an 'mtllib' line is)");
        continue;
      }
      loadMtl(name, s.line);
      loaded = true;
    }
  }

  void run(std::string_view text) {
    std::set<std::string, std::less<>> unknown;
    Warnings warn(warnings, file);
    forEachStatement(text, [&](const Statement& s) {
      const std::string_view key = s.key;
      if (key == "v") {
        vertexData(s, mesh.pos, 3, 3);
      } else if (key == "f") {
        face(s);
      } else if (key == "vn") {
        vertexData(s, mesh.nrm, 3, 3);
      } else if (key == "vt") {
        vertexData(s, mesh.tex, 1, 2);
        mesh.texcoordsAppear();
      } else if (key.substr(0, 6) == "usemtl") {
        useMaterial(s);
      } else if (key == "mtllib") {
        materialLibraries(s, warn);
      } else if (key == "o" || key == "g" || key == "s" || key == "l" || key == "p") {
      } else if (unknown.insert(std::string(key)).second) {
        warn.add(s.line, "ignoring unsupported OBJ statement " + shown(key));
      }
    });
    mesh.finish();
  }
};

// Room for the arrays at one statement per line (the bound for vertices and triangle faces), so
// they never move while they grow; pages not written are not resident.
void reserveFor(std::string_view text, ObjMeshBuilder& b, Mesh& mesh) {
  const size_t lines = size_t(std::count(text.begin(), text.end(), '\n')) + 1;
  reserveHuge(b.pos, 3 * lines);
  reserveHuge(mesh.positions, lines + 1);
  reserveHuge(mesh.indices, 3 * lines);
  reserveHuge(mesh.materials, lines);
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
std::vector<int> mapMaterials(Scene& scene, const std::string& file, const ObjOptions& opt, const ObjPass& pass) {
  const std::vector<tinyobj::material_t>& mtls = pass.mtls;
  std::vector<int> matMap(mtls.size(), -1);
  std::set<std::string> usedOverrides;
  for (size_t i = 0; i < mtls.size(); ++i) {
    auto it = opt.overrides.find(mtls[i].name);
    if (opt.overrideAll >= 0) {
      matMap[i] = opt.overrideAll;
    } else if (it != opt.overrides.end()) {
      matMap[i] = it->second;
      usedOverrides.insert(it->first);
    } else {
      auto src = pass.sources.find(mtls[i].name);
      const MtlSource* where = src != pass.sources.end() ? &src->second : nullptr;
      Material m = fromMtl(mtls[i], where);
      if (where) checkMtlMaterial(m, mtls[i], *where);
      bindMtlMaps(scene, m, mtls[i], where);
      m.name = fs::path(file).filename().string() + ":" + m.name;
      matMap[i] = int(scene.materials.size());
      scene.materials.push_back(m);
    }
  }
  for (const auto& [name, id] : opt.overrides)
    if (!usedOverrides.count(name) && opt.overrideAll < 0 && opt.failOverride) opt.failOverride(name);
  return matMap;
}

}  // namespace

void loadObj(Scene& scene, const std::string& file, const ObjOptions& opt, uint64_t& hash) {
  Mesh mesh;
  mesh.name = fs::path(file).filename().string();
  ObjMeshBuilder builder(mesh, opt.xf);
  ObjPass pass{file, fs::path(file).parent_path(), scene.warnings, hash, builder};
  {
    const ByteBuffer bytes = [&] {
      try {
        return readTextBuffer(file, "OBJ file", "an", kMaxObjBytes);
      } catch (const std::exception& e) {
        if (opt.failRead) opt.failRead(e.what());
        throw;
      }
    }();
    const std::string_view text = bytes.view();
    hash = hashBytes(hash, text);
    reserveFor(text, builder, mesh);
    pass.run(text);
  }  // the text is freed before the materials and the BVH need memory
  builder.release();
  scene.inputs.push_back(file);
  for (const auto& lib : pass.mtlTexts) scene.inputs.push_back((pass.dir / lib.first).string());
  const std::vector<int> matMap = mapMaterials(scene, file, opt, pass);
  int defaultMat = opt.overrideAll;
  for (uint32_t& m : mesh.materials) {
    if (m < matMap.size()) {
      m = uint32_t(matMap[m]);
      continue;
    }
    if (defaultMat < 0) {  // faces before any usemtl
      Material d;
      d.name = "default";
      d.set("diffuse", V3(0.8f));
      d.finalize();
      defaultMat = int(scene.materials.size());
      scene.materials.push_back(d);
    }
    m = uint32_t(defaultMat);
  }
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
