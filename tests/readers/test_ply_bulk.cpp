// PLY reader's bulk paths (binary float vertex rows, uchar-count 32-bit index faces): the same
// mesh as the general value-by-value path gives for the same data as ASCII, in both byte
// orders, and the same errors where a face leaves the usual layout or the file ends early.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "renderer/readers/ply.h"

namespace sph::test::readers {
using namespace sph::render;
using namespace sph::render::ply;
namespace {

enum class Fmt { Ascii, Little, Big };

struct Layout {
  bool normals = false, uv = false, extra = false;  // extra: a uchar property between y and z
  const char* indexType = "int";
};

struct Data {
  std::vector<float> v;  // 8 per vertex: x y z nx ny nz u v
  std::vector<std::vector<uint32_t>> faces;
};

template <class T>
void put(std::string& s, T x, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &x, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

std::string write(const Data& d, const Layout& l, Fmt f) {
  const size_t nv = d.v.size() / 8;
  std::string s = "ply\nformat ";
  s += f == Fmt::Ascii ? "ascii" : f == Fmt::Little ? "binary_little_endian" : "binary_big_endian";
  s += " 1.0\nelement vertex ";
  s += std::to_string(nv);
  s += "\nproperty float x\nproperty float y\n";
  if (l.extra) s += "property uchar flags\n";
  s += "property float z\n";
  if (l.normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (l.uv) s += "property float u\nproperty float v\n";
  s += "element face ";
  s += std::to_string(d.faces.size());
  s += "\nproperty list uchar ";
  s += l.indexType;
  s += " vertex_indices\nend_header\n";
  const bool big = f == Fmt::Big;
  for (size_t i = 0; i < nv; ++i) {
    std::vector<int> slots = {0, 1, -1, 2};
    if (!l.extra) slots.erase(slots.begin() + 2);
    if (l.normals) slots.insert(slots.end(), {3, 4, 5});
    if (l.uv) slots.insert(slots.end(), {6, 7});
    for (int k : slots) {
      if (f == Fmt::Ascii) {
        char b[64];
        std::snprintf(b, sizeof b, "%.9g ", k < 0 ? 7.0 : double(d.v[8 * i + size_t(k)]));
        s += b;
      } else if (k < 0) {
        s.push_back(char(7));
      } else {
        put(s, d.v[8 * i + size_t(k)], big);
      }
    }
    if (f == Fmt::Ascii) s += "\n";
  }
  for (const auto& face : d.faces) {
    if (f == Fmt::Ascii) {
      s += std::to_string(face.size());
      for (uint32_t x : face) {
        s += ' ';
        s += std::to_string(x);
      }
      s += "\n";
      continue;
    }
    s.push_back(char(face.size()));
    for (uint32_t x : face) put(s, x, big);
  }
  return s;
}

Data randomData(uint32_t seed, size_t nv, size_t nf) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-10, 10);
  Data d;
  for (size_t i = 0; i < 8 * nv; ++i) d.v.push_back(u(rng));
  for (size_t f = 0; f < nf; ++f) {
    const size_t n = f % 97 == 50 ? 5 : f % 5 == 0 ? 4 : 3;  // a pentagon now and then: skipped
    std::vector<uint32_t> face;
    for (size_t k = 0; k < n; ++k) face.push_back(uint32_t(rng() % nv));
    d.faces.push_back(face);
  }
  return d;
}

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(PlyBulk, BinaryRowsAndFacesEqualTheAsciiReading) {
  const Layout layouts[] = {{}, {true, true, false, "int"}, {false, false, true, "uint"}, {true, false, true, "int"}};
  for (const Layout& l : layouts) {
    const Data d = randomData(7, 500, 3000);
    const PlyMesh a = parsePly("a.ply", write(d, l, Fmt::Ascii));
    for (Fmt f : {Fmt::Little, Fmt::Big}) {
      const PlyMesh b = parsePly("b.ply", write(d, l, f));
      EXPECT_TRUE(sameBits(b.positions, a.positions));
      EXPECT_TRUE(sameBits(b.normals, a.normals));
      EXPECT_TRUE(sameBits(b.uv, a.uv));
      EXPECT_EQ(b.indices, a.indices);
      EXPECT_EQ(b.quads, a.quads);
      EXPECT_EQ(b.skippedFaces, a.skippedFaces);
      EXPECT_GT(b.skippedFaces, 0u);
    }
  }
}

std::string errorOf(const std::string& bytes) {
  try {
    parsePly("e.ply", bytes);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PlyBulk, ErrorsNameTheEntry) {
  Data d = randomData(3, 10, 20);
  d.faces[12] = {1, 10, 2};  // 10 vertices: index 10 is out of range
  for (Fmt f : {Fmt::Little, Fmt::Big})
    EXPECT_EQ(errorOf(write(d, {}, f)), "e.ply: element 'face' entry 12: vertex index 10 out of range (10 vertices)");
  d.faces[12] = {1, uint32_t(-1), 2};  // -1 as int, 2^32 - 1 as uint
  EXPECT_EQ(errorOf(write(d, {}, Fmt::Little)), "e.ply: element 'face' entry 12: vertex index -1 out of range (10 vertices)");
  EXPECT_EQ(errorOf(write(d, {false, false, false, "uint"}, Fmt::Big)),
            "e.ply: element 'face' entry 12: vertex index 4294967295 out of range (10 vertices)");
  d.faces[12] = {1, 2, 3};
  const std::string whole = write(d, {}, Fmt::Little);
  EXPECT_EQ(errorOf(whole), "");
  // Cut inside face 19 (the last): the general path reports where the file ends.
  EXPECT_EQ(errorOf(whole.substr(0, whole.size() - 2)), "e.ply: element 'face' entry 19: the file ends early (truncated)");
}

}  // namespace
}  // namespace sph::test::readers
