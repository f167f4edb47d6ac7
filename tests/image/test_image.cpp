// The image layer: EXR round trips are bit-exact with metadata, files written by the earlier
// OpenImageIO writer (the committed references) read back unchanged, headers are checked without
// decoding, non-EXR and malformed files are errors naming the file, PNG encodes as specified.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "image/image.h"
#include "image/metrics.h"

#ifdef SPH_HAVE_OIIO
#include <OpenImageIO/imageio.h>
#endif

namespace sph::test::image {
namespace fs = std::filesystem;
using namespace sph::image;

namespace {

class ImageFiles : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("sph-image-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string at(const std::string& name) const { return (dir / name).string(); }
};

// Random float bit patterns (finite ones: negative, denormal, huge), so exactness is tested on
// every part of the representation.
Image randomImage(int w, int h, uint64_t seed) {
  std::mt19937 rng{uint32_t(seed)};
  Image img{w, h, std::vector<float>(size_t(w) * h * 3), ""};
  for (float& v : img.rgb) {
    do {
      const uint32_t bits = rng();
      std::memcpy(&v, &bits, sizeof v);
    } while (!std::isfinite(v));
  }
  return img;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST_F(ImageFiles, ExrRoundTripIsBitExactWithMetadata) {
  const Image img = randomImage(37, 23, 1);
  const Metadata md = {{"spp", "64"}, {"scene", "a b/c.json"}, {"empty", ""}, {"utf8", "\xc3\xa9"}};
  writeExr(at("a.exr"), img, md);
  Metadata back;
  const Image r = readExr(at("a.exr"), &back);
  EXPECT_EQ(r.width, 37);
  EXPECT_EQ(r.height, 23);
  EXPECT_TRUE(sameBits(r.rgb, img.rgb));
  EXPECT_EQ(back, md);
  EXPECT_EQ(r.name, at("a.exr"));
  const ExrHeader h = readExrHeader(at("a.exr"));
  EXPECT_EQ(h.width, 37);
  EXPECT_EQ(h.channels, (std::vector<std::string>{"B", "G", "R"}));  // OpenEXR keeps channels sorted
  EXPECT_EQ(h.metadata, md);
}

TEST_F(ImageFiles, CommittedReferencesReadAndRewriteBitExactly) {
  // tests/references/*.exr were written by the OpenImageIO-based writer of earlier versions.
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SPH_SOURCE_DIR) / "tests" / "references")) {
    if (e.path().extension() != ".exr") continue;
    Metadata md;
    const Image img = readExr(e.path().string(), &md);
    EXPECT_GT(img.width, 0);
    EXPECT_FALSE(md.empty()) << e.path();
    EXPECT_TRUE(md.count("spp")) << e.path();
    writeExr(at("copy.exr"), img, md);
    Metadata md2;
    const Image again = readExr(at("copy.exr"), &md2);
    EXPECT_TRUE(sameBits(again.rgb, img.rgb)) << e.path();
    EXPECT_EQ(md2, md);
    ++n;
  }
  EXPECT_GE(n, 2);
}

#ifdef SPH_HAVE_OIIO
TEST_F(ImageFiles, PixelsAreBitIdenticalToTheOpenImageIOWriter) {
  const Image img = randomImage(19, 11, 2);
  // The earlier writer: float32 RGB, zip, through OpenImageIO.
  {
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B"};
    spec.attribute("compression", "zip");
    spec.attribute("sph:k", "v");
    auto out = OIIO::ImageOutput::create(at("oiio.exr"));
    ASSERT_TRUE(out && out->open(at("oiio.exr"), spec) && out->write_image(OIIO::TypeDesc::FLOAT, img.rgb.data()) &&
                out->close());
  }
  writeExr(at("openexr.exr"), img, {{"k", "v"}});
  auto readOiio = [](const std::string& p) {
    auto in = OIIO::ImageInput::open(p);
    std::vector<float> px(size_t(in->spec().width) * in->spec().height * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data());
    const std::string k = in->spec().get_string_attribute("sph:k");
    in->close();
    return std::make_pair(px, k);
  };
  const auto a = readOiio(at("oiio.exr")), b = readOiio(at("openexr.exr"));
  EXPECT_TRUE(sameBits(a.first, b.first));
  EXPECT_TRUE(sameBits(a.first, img.rgb));
  EXPECT_EQ(b.second, "v");
  Metadata md;
  EXPECT_TRUE(sameBits(readExr(at("oiio.exr"), &md).rgb, img.rgb));
  EXPECT_EQ(md.at("k"), "v");
}
#endif

TEST_F(ImageFiles, HeaderIsReadWithoutDecodingThePixels) {
  // A file cut after its header: the header still tells size and channels; decoding fails
  // with the file named.
  writeExr(at("full.exr"), randomImage(64, 64, 3), {{"spp", "1"}});
  std::ifstream in(at("full.exr"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(at("cut.exr"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const ExrHeader h = readExrHeader(at("cut.exr"));
  EXPECT_EQ(h.width, 64);
  EXPECT_EQ(h.metadata.at("spp"), "1");
  try {
    readExr(at("cut.exr"));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.exr"), std::string::npos) << e.what();
  }
}

TEST_F(ImageFiles, NonExrFilesAndMissingChannelsAreErrorsNamingTheFile) {
  writePng(at("p.png"), randomImage(4, 4, 4));
  std::ofstream(at("text.exr")) << "not an image\n";
  for (const std::string& p : {at("p.png"), at("text.exr"), at("missing.exr")}) {
    for (int header = 0; header < 2; ++header) {
      try {
        if (header) readExrHeader(p); else readExr(p);
        FAIL() << p;
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      }
    }
  }
  // A luminance-only EXR has no R, G, B.
  {
    Imf::Header hd(2, 2);
    hd.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    std::vector<float> y(4, 0.5f);
    Imf::OutputFile out(at("y.exr").c_str(), hd);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, (char*)y.data(), sizeof(float), 2 * sizeof(float)));
    out.setFrameBuffer(fb);
    out.writePixels(2);
  }
  try {
    readExr(at("y.exr"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no channel R"), std::string::npos) << e.what();
  }
}

TEST_F(ImageFiles, PngEncodesSrgbOrDirectValuesClamped) {
  Image img{4, 1, {0.0f, 0.5f, 1.0f, 0.0031308f, 2.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), 0.35f, 0.214f,
                   0.04f, 0.9f, 0.1f},
            ""};
  writePng(at("s.png"), img);
  writePng(at("d.png"), img, PngTransfer::Direct);
  const Image s = readPng(at("s.png")), d = readPng(at("d.png"));
  ASSERT_EQ(s.width, 4);
  auto byte = [](const Image& im, size_t i) { return int(std::lround(im.rgb[i] * 255)); };
  // sRGB: 0.5 -> 0.7354 -> 188; 0.0031308 -> 0.04045 -> 10; clamped 2 -> 255, -1 and NaN -> 0.
  const int srgb[12] = {0, 188, 255, 10, 255, 0, 0, 160, 127, 56, 243, 89};
  const int direct[12] = {0, 128, 255, 1, 255, 0, 0, 89, 55, 10, 230, 26};
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(byte(s, i), srgb[i]) << i;
    EXPECT_EQ(byte(d, i), direct[i]) << i;
  }
}

TEST_F(ImageFiles, WritersFailCleanlyAndAtomically) {
  const Image img = randomImage(3, 2, 5);
  EXPECT_THROW(writeExr(at("no/such/dir/x.exr"), img, {}), std::runtime_error);
  EXPECT_THROW(writePng(at("no/such/dir/x.png"), img), std::runtime_error);
  Image bad = img;
  bad.rgb.pop_back();
  EXPECT_THROW(writeExr(at("bad.exr"), bad, {}), std::runtime_error);
  EXPECT_FALSE(fs::exists(at("bad.exr")));
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(ImageMetrics, RmseNamesImagesAndNonFinitePixels) {
  Image a{2, 1, {0, 0, 0, 1, 1, 1}, "a.exr"}, b{2, 1, {0, 0, 0, 0, 0, 0}, "b.exr"};
  EXPECT_DOUBLE_EQ(rmse(a, b), std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(mse(a, b), 0.5);
  EXPECT_DOUBLE_EQ(meanValue(a), 0.5);
  b.rgb[4] = NAN;
  try {
    rmse(a, b);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("b.exr"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(1, 0) channel G"), std::string::npos) << e.what();
  }
}

}  // namespace sph::test::image
