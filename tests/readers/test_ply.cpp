// PLY reader: ASCII and binary of both byte orders, quads, normals and texture coordinates,
// skipped properties and elements, gzip, and hostile files (huge counts, truncation, bad indices).
#include <gtest/gtest.h>
#include <zlib.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "renderer/readers/ply.h"

namespace sph::test::readers {
using namespace sph::render;
using namespace sph::render::ply;
namespace {

std::string errorOf(const std::string& name, const std::string& bytes) {
  try {
    parsePly(name, bytes);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Binary writer of one byte order.
struct Bin {
  bool big;
  std::string s;
  template <class T>
  Bin& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
    return *this;
  }
};

// A unit quad (4 vertices with normals and uv, one 4-gon) and a triangle, with an extra vertex
// property (double) and an extra face property, both to be skipped, and an edge element.
std::string quadBinary(bool big) {
  Bin b{big, std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                 " 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                 "property double quality\nproperty float nx\nproperty float ny\nproperty float nz\n"
                 "property float s\nproperty float t\nelement face 2\nproperty ushort flags\n"
                 "property list uchar uint vertex_indices\nelement edge 1\nproperty int a\nproperty list int short more\n"
                 "end_header\n"};
  const float p[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (auto& q : p) b.put(q[0]).put(q[1]).put(0.5f).put(7.0).put(0.f).put(0.f).put(1.f).put(q[0]).put(q[1]);
  b.put(uint16_t(9)).put(uint8_t(4)).put(0u).put(1u).put(2u).put(3u);
  b.put(uint16_t(9)).put(uint8_t(3)).put(3u).put(2u).put(1u);
  b.put(int32_t(5)).put(int32_t(2)).put(int16_t(1)).put(int16_t(2));
  return b.s;
}

void expectQuad(const PlyMesh& m) {
  ASSERT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.positions[2].x, 1.f);
  EXPECT_EQ(m.positions[2].y, 1.f);
  EXPECT_EQ(m.positions[2].z, 0.5f);
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_EQ(m.normals[3].z, 1.f);
  ASSERT_EQ(m.uv.size(), 8u);
  EXPECT_EQ(m.uv[2 * 1], 1.f);
  EXPECT_EQ(m.uv[2 * 3 + 1], 1.f);
  EXPECT_EQ(m.quads, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{3, 2, 1}));
  EXPECT_EQ(triangles(m), (std::vector<uint32_t>{3, 2, 1, 0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(nonPlanarQuads(m), 0u);
}

TEST(Ply, BinaryLittleEndian) { expectQuad(parsePly("q.ply", quadBinary(false))); }
TEST(Ply, BinaryBigEndian) { expectQuad(parsePly("q.ply", quadBinary(true))); }

TEST(Ply, AsciiWithSkippedPropertiesAndFaceOfFiveVertices) {
  const std::string a =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty float u\nproperty float v\nelement face 3\nproperty list uchar int vertex_index\n"
      "end_header\n0 0 0 255 0 0\n1 0 0 255 1 0\n1 1 0 255 1 1\n0 1 0 255 0 1\n"
      "2 2 2 1 0.5 0.5\n3 0 1 2\n4 0 1 2 3\n5 0 1 2 3 4\n";
  const PlyMesh m = parsePly("a.ply", a);
  EXPECT_EQ(m.positions.size(), 5u);
  EXPECT_TRUE(m.normals.empty());
  EXPECT_EQ(m.uv.size(), 10u);
  EXPECT_EQ(m.positions[4].z, 2.f);
  EXPECT_EQ(triangles(m).size(), 9u);  // the triangle and the quad's two
  EXPECT_EQ(m.skippedFaces, 1u);
  PlyMesh bent = m;
  bent.positions[3].z = 0.25f;
  EXPECT_EQ(nonPlanarQuads(bent), 1u);
}

TEST(Ply, GzipFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("sph-ply-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const std::string bytes = quadBinary(false), path = (dir / "q.ply.gz").string();
  gzFile g = gzopen(path.c_str(), "wb");
  ASSERT_TRUE(g);
  ASSERT_EQ(gzwrite(g, bytes.data(), unsigned(bytes.size())), int(bytes.size()));
  gzclose(g);
  expectQuad(readPly(path));
  std::ofstream(dir / "q.ply", std::ios::binary) << bytes;
  expectQuad(readPly((dir / "q.ply").string()));
  std::ofstream(dir / "bad.ply.gz", std::ios::binary) << "not gzip at all";
  EXPECT_NE(std::string(errorOf("x", "")).size(), 0u);
  EXPECT_THROW(readPly((dir / "bad.ply.gz").string()), std::runtime_error);
  EXPECT_THROW(readPly((dir / "missing.ply").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(Ply, HugeCountIsRefusedBeforeAllocating) {
  const std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n" + std::string(24, '\0');
  const std::string e = errorOf("big.ply", h);
  EXPECT_NE(e.find("big.ply:3"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex"), std::string::npos) << e;
  EXPECT_NE(e.find("1099511627776"), std::string::npos) << e;
  const std::string f = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 99999999999\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n";
  EXPECT_NE(errorOf("f.ply", f).find("'face' claims"), std::string::npos) << errorOf("f.ply", f);
}

TEST(Ply, TruncatedBinaryNamesElementAndEntry) {
  std::string b = quadBinary(false);
  b.resize(b.size() - 14);  // cuts into the second face
  const std::string e = errorOf("t.ply", b);
  EXPECT_NE(e.find("t.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("element 'face' entry 1"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
}

TEST(Ply, IndexOutOfRangeAndNegative) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  const std::string e = errorOf("i.ply", head + "3 0 1 3\n");
  EXPECT_NE(e.find("i.ply:13: element 'face' entry 0: vertex index 3 out of range (3 vertices)"), std::string::npos) << e;
  EXPECT_NE(errorOf("i.ply", head + "3 0 -1 2\n").find("vertex index -1 out of range"), std::string::npos);
  EXPECT_NE(errorOf("i.ply", head + "3 0 x 2\n").find("'x' is not an integer"), std::string::npos);
  EXPECT_NE(errorOf("i.ply", head + "3 0 1\n").find("truncated"), std::string::npos);
}

TEST(Ply, HeaderErrors) {
  EXPECT_NE(errorOf("h.ply", "plx\n").find("not a PLY file"), std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\n").find("no 'end_header'"), std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 2.0\nend_header\n").find("h.ply:2"), std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n").find("unknown property type 'quad'"),
            std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n").find("property before any element"),
            std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n").find("lacks one of"),
            std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n").find("no 'vertex' element"),
            std::string::npos);
  EXPECT_NE(errorOf("h.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\nend_header\n").find("integer type"),
            std::string::npos);
}

}  // namespace
}  // namespace sph::test::readers
