// OBJ reader: the mesh it builds is the one tinyobjloader's parse gave (positions, normals, the
// triangulation of quads and polygons, per-corner texture coordinates, vertex numbering), numbers
// read as strtod reads them, and the line splitter's cost stays linear whatever the line ends.
#include <gtest/gtest.h>
#include <tiny_obj_loader.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "renderer/readers/obj.h"
#include "tests/readers/scene_files.h"

namespace sph::test::readers {
using namespace sph::render;
using namespace sph::render::readers;
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path p;
  TempDir() : p(fs::temp_directory_path() / ("sph-test-obj-" + std::to_string(std::random_device{}()))) {
    fs::create_directories(p);
  }
  ~TempDir() { fs::remove_all(p); }
};

// The mesh of tinyobjloader's parse as the reader built it before it had a parser of its own: a
// vertex per (v, vn) pair in order of first use, normals normalized (0 for a corner without vn
// in a file with vn), texture coordinates per corner (pbrt-v4's defaults without vt).
Mesh referenceMesh(const std::string& path) {
  tinyobj::attrib_t at;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mtls;
  std::string warn, err;
  EXPECT_TRUE(tinyobj::LoadObj(&at, &shapes, &mtls, &warn, &err, path.c_str(), nullptr, true)) << err;
  Mesh m;
  const bool hasN = !at.normals.empty(), hasUv = !at.texcoords.empty();
  std::map<std::pair<int, int>, uint32_t> ids;
  for (const auto& sh : shapes) {
    size_t off = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      EXPECT_EQ(sh.mesh.num_face_vertices[f], 3);
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t ix = sh.mesh.indices[off + size_t(k)];
        const auto [it, inserted] = ids.emplace(std::make_pair(ix.vertex_index, ix.normal_index), uint32_t(m.positions.size()));
        if (inserted) {
          const float* v = &at.vertices[3 * size_t(ix.vertex_index)];
          m.positions.push_back(Transform{}.apply({v[0], v[1], v[2]}));  // as loadObj did: -0 becomes 0
          if (hasN) {
            V3 n(0.f);
            if (ix.normal_index >= 0) {
              const float* q = &at.normals[3 * size_t(ix.normal_index)];
              const V3 nn{q[0], q[1], q[2]};
              n = length(nn) > 0 ? normalize(nn) : V3(0.f);
            }
            m.normals.push_back(n);
          }
        }
        m.indices.push_back(it->second);
        if (hasUv) {
          const int t = ix.texcoord_index;
          m.uvs.push_back(t >= 0 ? tex::TexCoord{at.texcoords[2 * size_t(t)], at.texcoords[2 * size_t(t) + 1]}
                                 : tex::TexCoord{k == 0 ? 0.0f : 1.0f, k == 2 ? 1.0f : 0.0f});
        }
      }
      off += 3;
    }
  }
  return m;
}

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectSameMesh(const std::string& path) {
  const Mesh ref = referenceMesh(path);
  const auto scene = readObjScene(path);
  ASSERT_EQ(scene->meshes.size(), 1u);
  const Mesh& m = scene->meshes[0];
  EXPECT_EQ(m.indices, ref.indices) << path;
  EXPECT_TRUE(sameBits(m.positions, ref.positions)) << path;
  EXPECT_TRUE(sameBits(m.normals, ref.normals)) << path << ": " << m.normals.size() << " vs " << ref.normals.size();
  EXPECT_TRUE(sameBits(m.uvs, ref.uvs)) << path << ": " << m.uvs.size() << " vs " << ref.uvs.size();
  EXPECT_EQ(m.materials.size(), m.indices.size() / 3);
}

// Random polygons of 3 to 12 corners (star-shaped, so many concave; in random planes), quads
// among them, corners in all four forms with absolute and relative indices, normals of random
// length (some zero), and texture coordinates that first appear after some faces (seed fixed).
std::string randomObj(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::string s;
  char b[128];
  int nv = 0, nvt = 0, nvn = 0;
  for (int poly = 0; poly < 60; ++poly) {
    const int n = poly % 4 == 0 ? 4 : 3 + int(rng() % 10);
    const V3 a = normalize(V3(u(rng), u(rng), u(rng))), t = normalize(cross(a, V3(u(rng), u(rng), u(rng))));
    const V3 bt = cross(a, t), c(3 * u(rng), 3 * u(rng), 3 * u(rng));
    for (int k = 0; k < n; ++k) {
      const double phi = 2 * M_PI * k / n;
      const float r = rng() % 3 == 0 ? 0.4f : 1.0f;
      const V3 p = c + float(r * std::cos(phi)) * t + float(r * std::sin(phi)) * bt;
      std::snprintf(b, sizeof b, "v %.6f %.6f %.6f\n", double(p.x), double(p.y), double(p.z));
      s += b;
      const float len = rng() % 7 == 0 ? 0.0f : 0.5f + float(rng() % 4);
      std::snprintf(b, sizeof b, "vn %.5f %.5f %.5f\n", double(len * a.x), double(len * a.y), double(len * a.z));
      s += b;
      if (poly >= 10) {
        std::snprintf(b, sizeof b, "vt %.4f %.4f\n", double(0.5f + 0.5f * u(rng)), double(0.5f + 0.5f * u(rng)));
        s += b;
        ++nvt;
      }
    }
    nv += n, nvn += n;
    s += "f";
    for (int k = 0; k < n; ++k) {  // forms: v, v/vt, v//vn, v/vt/vn (without vt yet: v, v//vn)
      const int v = nv - n + 1 + k, form = int(rng() % 4);
      const bool rel = rng() % 2;
      const std::string vs = rel ? std::to_string(v - nv - 1) : std::to_string(v);
      const std::string ns = rel ? std::to_string(v - nvn - 1) : std::to_string(v);
      const std::string ts = nvt ? std::to_string(1 + int(rng() % uint32_t(nvt))) : "";
      if (form == 0 || (form == 1 && ts.empty())) s += " " + vs;
      else if (form == 1) s += " " + vs + "/" + ts;
      else if (form == 2 || ts.empty()) s += " " + vs + "//" + ns;
      else s += " " + vs + "/" + ts + "/" + ns;
    }
    s += "\n";
    if (poly == 30) s += "g second\no third\ns 1\n";
  }
  return s;
}

TEST(ObjReader, MeshEqualsTinyobjloadersOnRandomPolygons) {
  TempDir d;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    std::string name = "r";
    name += std::to_string(seed);
    name += ".obj";
    expectSameMesh(sph::test::readers::write(d.p, name, randomObj(seed)));
  }
}

TEST(ObjReader, MeshEqualsTinyobjloadersOnTheBundledModels) {
  for (const char* f : {"scenes/cornell-box/cornell-box.obj", "scenes/hard/shading-normals.obj"})
    expectSameMesh(std::string(SPH_SOURCE_DIR) + "/" + f);
}

// The first vertex of the file gets its normal too (a lazily started normal array once lost it),
// and a file with vn lines that no face uses has zero normals (the geometric normal).
TEST(ObjReader, NormalsOfEveryVertex) {
  TempDir d;
  auto s = readObjScene(sph::test::readers::write(d.p, "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n"));
  ASSERT_EQ(s->meshes[0].normals.size(), 3u);
  for (V3 n : s->meshes[0].normals) EXPECT_TRUE(n.x == 0 && n.y == 0 && n.z == 1) << n.x << " " << n.y << " " << n.z;
  s = readObjScene(sph::test::readers::write(d.p, "b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nvn 0 0 1\n"));
  ASSERT_EQ(s->meshes[0].normals.size(), 3u);
  for (V3 n : s->meshes[0].normals) EXPECT_TRUE(n.x == 0 && n.y == 0 && n.z == 0);
}

// Coordinates are strtod's double rounded to float (then the model transform, here the identity,
// which makes -0 a 0 as it always did); what strtod takes whole, the reader takes
// ('+', a leading '.', exponents, underflow to 0), and a hexadecimal float, which tinyobjloader
// read as 0, is refused.
TEST(ObjReader, NumbersAsStrtodReadsThem) {
  TempDir d;
  const char* tokens[] = {"+1.5", ".25", "-0", "1e-400", "3.4028234e38", "0.1", "123456789.123456789", "-7.0e-3", "1E2",
                          "0.30000000000000004", "1.00000005960464477539062"};
  for (const char* t : tokens) {
    const auto s = readObjScene(sph::test::readers::write(d.p, "n.obj", std::string("v ") + t + " 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    const float want = Transform{}.apply(V3(float(std::strtod(t, nullptr)), 0, 0)).x;
    const float got = s->meshes[0].positions[0].x;
    EXPECT_EQ(std::memcmp(&got, &want, 4), 0) << t << ": " << got << " vs " << want;
  }
  auto err = [&](const char* t) {
    return sph::test::readers::errorOf(sph::test::readers::write(d.p, "e.obj", std::string("v 1 ") + t + " 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  };
  EXPECT_NE(err("0x10").find("e.obj:1: malformed number '0x10' in 'v' line"), std::string::npos) << err("0x10");
  EXPECT_NE(err("1e39").find("e.obj:1: non-finite coordinate '1e39' in 'v' line"), std::string::npos) << err("1e39");
  EXPECT_NE(err("1e400").find("e.obj:1: non-finite coordinate '1e400'"), std::string::npos) << err("1e400");
  EXPECT_NE(err("+-1").find("e.obj:1: malformed number '+-1'"), std::string::npos) << err("+-1");
  EXPECT_NE(err("nan").find("e.obj:1: non-finite coordinate 'nan'"), std::string::npos) << err("nan");
}

// Lines that end in a lone CR (old Mac files): each line end is found once. A splitter that
// searched for the next LF from every line would scan the whole remaining file per line (here
// 400,000 lines of 3.2 MB: about 6.4e11 bytes, minutes, against milliseconds).
TEST(ObjReader, LoneCrLinesCostLinearTime) {
  TempDir d;
  std::string s;
  for (int i = 0; i < 399999; ++i) s += "v 0 0 0\r";
  s += "f 1 2 3\r";
  const auto t0 = std::chrono::steady_clock::now();
  const auto scene = readObjScene(sph::test::readers::write(d.p, "cr.obj", s));
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(scene->meshes[0].indices.size(), 3u);
  EXPECT_LT(sec, 20.0);
}

}  // namespace
}  // namespace sph::test::readers
