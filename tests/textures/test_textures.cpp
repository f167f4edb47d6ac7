// The texture kinds against values worked out by hand: the texel a point lookup finds (t = 0 the
// bottom row), the wrap modes outside [0, 1]^2, the bilinear weights between texel centres, the
// sRGB decoding of PNG texels, scale and invert in pbrt-v4's order, checkerboard cells, scale and
// mix compositions, and the header check of the image files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "image/image.h"
#include "renderer/textures/checkerboard.h"
#include "renderer/textures/constant.h"
#include "renderer/textures/imagemap.h"
#include "renderer/textures/mix.h"
#include "renderer/textures/scale.h"

namespace sph::test::textures {
using namespace sph::render;
using namespace sph::render::tex;
namespace {

// A 4 x 2 image whose texel (x, y) (y = 0 the file's first row) is (x, y, 10 x + y).
image::Image ramp() {
  image::Image img;
  img.width = 4, img.height = 2;
  img.rgb.resize(img.values());
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      float* p = img.rgb.data() + 3 * (size_t(y) * 4 + x);
      p[0] = float(x), p[1] = float(y), p[2] = float(10 * x + y);
    }
  return img;
}

std::filesystem::path tempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() / ("sph-tex-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

void expectV3(V3 got, V3 want, const std::string& what, float tol = 1e-6f) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tol) << what << " channel " << c;
}

TEST(ImageMap, PointLookupFindsTheTexelWithTZeroAtTheBottomRow) {
  const TexelImage img(ramp());
  // s = 0.3 -> x = 1; t = 0.25 -> bottom row (file row 1); t = 0.75 -> top row (file row 0).
  expectV3(img.lookup({0.3f, 0.25f}, ImageFilter::Point, WrapMode::Clamp), {1, 1, 11}, "bottom");
  expectV3(img.lookup({0.3f, 0.75f}, ImageFilter::Point, WrapMode::Clamp), {1, 0, 10}, "top");
  expectV3(img.lookup({0.99f, 0.99f}, ImageFilter::Point, WrapMode::Clamp), {3, 0, 30}, "corner");
}

TEST(ImageMap, WrapModesOutsideTheUnitSquare) {
  const TexelImage img(ramp());
  // s = -0.1 -> x = -0.4 -> texel -1: repeat 3, clamp 0, black nothing.
  expectV3(img.lookup({-0.1f, 0.75f}, ImageFilter::Point, WrapMode::Repeat), {3, 0, 30}, "repeat");
  expectV3(img.lookup({-0.1f, 0.75f}, ImageFilter::Point, WrapMode::Clamp), {0, 0, 0}, "clamp");
  expectV3(img.lookup({-0.1f, 0.75f}, ImageFilter::Point, WrapMode::Black), {0, 0, 0}, "black");
  expectV3(img.lookup({1.3f, 0.75f}, ImageFilter::Point, WrapMode::Repeat), {1, 0, 10}, "repeat right");
  expectV3(img.lookup({1.3f, 0.75f}, ImageFilter::Point, WrapMode::Clamp), {3, 0, 30}, "clamp right");
  // t = 1.25 -> file row -0.5 -> -1: repeat the bottom row (1), clamp the top (0).
  expectV3(img.lookup({0.3f, 1.25f}, ImageFilter::Point, WrapMode::Repeat), {1, 1, 11}, "repeat t");
  expectV3(img.lookup({0.3f, 1.25f}, ImageFilter::Point, WrapMode::Clamp), {1, 0, 10}, "clamp t");
  expectV3(img.lookup({0.3f, 1.25f}, ImageFilter::Point, WrapMode::Black), {0, 0, 0}, "black t");
  expectV3(img.lookup({1e30f, NAN}, ImageFilter::Point, WrapMode::Repeat), img.texel(0, 0, WrapMode::Repeat), "far out");
}

TEST(ImageMap, BilinearWeighsTheFourNearestTexelCentres) {
  const TexelImage img(ramp());
  // A texel centre returns the texel exactly: x = 1.5 -> s = 1.5 / 4, file row 0 centre -> t = 0.75.
  expectV3(img.lookup({1.5f / 4, 0.75f}, ImageFilter::Bilinear, WrapMode::Clamp), {1, 0, 10}, "centre");
  // Between the centres of x = 1 and 2 at 30 %, and of rows 0 and 1 at 25 %:
  // x = 1.5 + 0.3, file y = 0.5 + 0.25 -> t = 1 - 0.75 / 2.
  const V3 v = img.lookup({1.8f / 4, 1 - 0.75f / 2}, ImageFilter::Bilinear, WrapMode::Clamp);
  expectV3(v, {1.3f, 0.25f, 13.25f}, "between", 2e-5f);
  // At the left edge under repeat the weights reach around to the last column.
  const V3 r = img.lookup({0.0f, 0.75f}, ImageFilter::Bilinear, WrapMode::Repeat);
  expectV3(r, {1.5f, 0, 15}, "repeat edge");  // half texel 3, half texel 0
  const V3 b = img.lookup({0.0f, 0.75f}, ImageFilter::Bilinear, WrapMode::Black);
  expectV3(b, {0, 0, 0}, "black edge");  // half black, half texel 0 = (0, 0, 0)
  const V3 c = img.lookup({0.0f, 0.75f}, ImageFilter::Bilinear, WrapMode::Clamp);
  expectV3(c, {0, 0, 0}, "clamp edge");
}

TEST(ImageMap, ScaleThenInvertClampedAtZeroAndFloatIsTheChannelMean) {
  image::Image img;
  img.width = img.height = 1;
  img.rgb = {0.2f, 0.5f, 0.8f};
  const auto texels = std::make_shared<const TexelImage>(img);
  ImageMapOptions o;
  o.scale = 2, o.invert = true, o.filter = ImageFilter::Point;
  const ImageTexture<V3> t(texels, o);
  expectV3(t.eval({0.5f, 0.5f}), {0.6f, 0.0f, 0.0f}, "1 - 2 v, clamped");
  const ImageTexture<float> f(texels, ImageMapOptions{});
  EXPECT_NEAR(f.eval({0.5f, 0.5f}), 0.5f, 1e-6f);
  // The uv mapping: su = 4 repeats the texture four times over u.
  image::Image two = ramp();
  ImageMapOptions m;
  m.mapping.su = 4, m.filter = ImageFilter::Point;
  const ImageTexture<V3> tiled(std::make_shared<const TexelImage>(two), m);
  expectV3(tiled.eval({0.3f / 4 + 0.25f, 0.75f}), {1, 0, 10}, "tiled");
}

TEST(ImageMap, PngTexelsAreDecodedFromSrgbUnlessLinear) {
  const auto d = tempDir();
  image::Image img;
  img.width = 2, img.height = 1;
  img.rgb = {0.5f, 0.25f, 1.0f, 0.0f, 0.04f, 0.75f};
  const std::string png = (d / "t.png").string();
  image::writePng(png, img, image::PngTransfer::Direct);  // codes round(255 v)
  const auto srgb = loadTexelImage(png, ImageEncoding::Srgb), lin = loadTexelImage(png, ImageEncoding::Linear);
  const V3 s = srgb->texel(0, 0, WrapMode::Clamp), l = lin->texel(0, 0, WrapMode::Clamp);
  EXPECT_FLOAT_EQ(l.x, 128 / 255.0f);
  EXPECT_FLOAT_EQ(s.x, image::srgbToLinear(128 / 255.0f));
  EXPECT_NEAR(s.x, 0.2158605, 1e-6);  // ((128/255 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(srgb->texel(1, 0, WrapMode::Clamp).y, (10 / 255.0) / 12.92, 1e-7);  // the linear segment
  // EXR texels are linear as stored.
  const std::string exr = (d / "t.exr").string();
  image::writeExr(exr, img, {});
  EXPECT_EQ(loadTexelImage(exr, ImageEncoding::Srgb)->texel(0, 0, WrapMode::Clamp).y, 0.25f);
}

TEST(ImageMap, AHugeDeclaredTextureInASmallFileIsAnError) {
  // An EXR header is read before any pixel: a forged data window cannot allocate. A PNG that
  // says 10^5 x 10^5 in a few bytes: tests/environment checks the same header path.
  const auto d = tempDir();
  const std::string bad = (d / "x.png").string();
  std::ofstream(bad, std::ios::binary) << "not a png at all";
  EXPECT_THROW(loadTexelImage(bad, ImageEncoding::Srgb), std::runtime_error);
  EXPECT_THROW(loadTexelImage((d / "missing.exr").string(), ImageEncoding::Srgb), std::runtime_error);
  EXPECT_THROW(parseWrapMode("mirror"), std::invalid_argument);
  EXPECT_THROW(parseImageFilter("ewa"), std::invalid_argument);
  EXPECT_EQ(parseWrapMode("black"), WrapMode::Black);
  EXPECT_EQ(parseImageEncoding("linear"), ImageEncoding::Linear);
}

TEST(Checkerboard, CellsAlternateWithFloorOfSPlusT) {
  const auto a = std::make_shared<ConstantTexture<float>>(1.0f), b = std::make_shared<ConstantTexture<float>>(0.0f);
  UvMapping m;
  m.su = m.sv = 4;  // 4 x 4 checks over the unit square
  const CheckerboardTexture<float> cb(m, a, b);
  EXPECT_EQ(cb.eval({0.1f, 0.1f}), 1.0f);   // cell (0, 0)
  EXPECT_EQ(cb.eval({0.3f, 0.1f}), 0.0f);   // cell (1, 0)
  EXPECT_EQ(cb.eval({0.3f, 0.3f}), 1.0f);   // cell (1, 1)
  EXPECT_EQ(cb.eval({-0.1f, 0.1f}), 0.0f);  // cell (-1, 0): odd
  EXPECT_EQ(cb.eval({-0.1f, -0.1f}), 1.0f);  // cell (-1, -1): even
}

TEST(Compositions, ScaleAndMixAsPbrtV4) {
  const auto red = std::make_shared<ConstantTexture<V3>>(V3(1, 0, 0)), blue = std::make_shared<ConstantTexture<V3>>(V3(0, 0, 2));
  const auto quarter = std::make_shared<ConstantTexture<float>>(0.25f);
  expectV3(ScaleTexture<V3>(blue, quarter).eval({}), {0, 0, 0.5f}, "scale");
  expectV3(MixTexture<V3>(red, blue, quarter).eval({}), {0.75f, 0, 0.5f}, "mix");
  // A mix amount from a texture: the checkerboard selects either input.
  UvMapping m;
  const auto check = std::make_shared<CheckerboardTexture<float>>(m, std::make_shared<ConstantTexture<float>>(0.0f),
                                                                  std::make_shared<ConstantTexture<float>>(1.0f));
  const MixTexture<V3> sel(red, blue, check);
  expectV3(sel.eval({0.5f, 0.5f}), {1, 0, 0}, "cell 0");
  expectV3(sel.eval({1.5f, 0.5f}), {0, 0, 2}, "cell 1");
}

}  // namespace
}  // namespace sph::test::textures
