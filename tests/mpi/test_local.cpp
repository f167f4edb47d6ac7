// One-process parts of the distributed layer: the renderer's row-range extension, the band split
// and checkpoints.
#include <algorithm>
#include <atomic>
#include <cstring>

#include "tests/mpi/test_support.h"
#include "mpi/discrepancy_dist.h"
#include "mpi/render_dist.h"
#include "samplers/pointset.h"

namespace sph::test::mpi {
using namespace sph::mpi;
namespace {

render::RenderSettings small(int spp = 4) {
  render::RenderSettings s;
  s.width = 24, s.height = 21, s.spp = spp, s.threads = 2;
  return s;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(RowRange, RowsEqualTheSameRowsOfTheFullImage) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  render::RenderSettings st = small();
  const render::RenderOutput full = render::render(*scene, st);
  st.rowBegin = 8, st.rowEnd = 13;
  const render::RenderOutput part = render::render(*scene, st);
  ASSERT_EQ(part.image.width, 24);
  ASSERT_EQ(part.image.height, 5);
  const size_t off = size_t(8) * 24 * 3, n = size_t(5) * 24 * 3;
  EXPECT_TRUE(sameBits(part.image.rgb, {full.image.rgb.begin() + off, full.image.rgb.begin() + off + n}));
  EXPECT_TRUE(sameBits(part.variance.rgb, {full.variance.rgb.begin() + off, full.variance.rgb.begin() + off + n}));
  EXPECT_EQ(part.stats.paths, uint64_t(5) * 24 * 4);
}

TEST(RowRange, RangeOutsideTheImageIsRejected) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  render::RenderSettings st = small();
  st.rowBegin = 5, st.rowEnd = 22;
  EXPECT_THROW(render::render(*scene, st), std::invalid_argument);
  st.rowBegin = 6, st.rowEnd = 6;
  EXPECT_NO_THROW(render::render(*scene, small()));
  st.rowBegin = -1, st.rowEnd = 3;
  EXPECT_THROW(render::render(*scene, st), std::invalid_argument);
}

TEST(Bands, BandSplitEqualsOneRenderBitForBit) {
  const auto dir = tempDir();
  auto scene = render::loadScene(scenePath("glossy/glossy.json"));
  render::RenderSettings st = small();
  st.sampler = "fibonacci";
  st.rng = "halton";
  const render::RenderOutput one = render::render(*scene, st);
  st.threads = 1;  // and another thread count
  const render::RenderOutput bands = mpi::renderDistributed(*scene, st, nullptr, {}, (dir / "ck").string());
  EXPECT_TRUE(sameBits(one.image.rgb, bands.image.rgb));
  EXPECT_TRUE(sameBits(one.variance.rgb, bands.variance.rgb));
  EXPECT_EQ(one.stats.paths, bands.stats.paths);
  EXPECT_EQ(one.stats.rays, bands.stats.rays);
  EXPECT_FALSE(bands.stats.partial);
  auto ma = one.metadata, mb = bands.metadata;
  for (const char* k : {"renderSeconds", "renderCpuSeconds"}) ma.erase(k), mb.erase(k);
  EXPECT_EQ(ma, mb);
}

TEST(Checkpoint, ResumeAfterATornWriteGivesTheSameImage) {
  const auto dir = tempDir();
  const std::string ck = (dir / "render.ckpt").string();
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  const render::RenderSettings st = small();
  const render::RenderOutput first = mpi::renderDistributed(*scene, st, nullptr, {}, ck);
  // A complete checkpoint: nothing left to render, so even a cancelled call is complete.
  const std::atomic<bool> stop{true};
  const render::RenderOutput again = mpi::renderDistributed(*scene, st, &stop, {}, ck);
  EXPECT_FALSE(again.stats.partial);
  EXPECT_TRUE(sameBits(first.image.rgb, again.image.rgb));
  // Cut the file inside a record, as a crash during a write would: that band and the later ones
  // are rendered again.
  const auto size = std::filesystem::file_size(ck);
  std::filesystem::resize_file(ck, size * 3 / 5);
  const render::RenderOutput cancelled = mpi::renderDistributed(*scene, st, &stop, {}, ck);
  EXPECT_TRUE(cancelled.stats.partial);
  const render::RenderOutput resumed = mpi::renderDistributed(*scene, st, nullptr, {}, ck);
  EXPECT_FALSE(resumed.stats.partial);
  EXPECT_TRUE(sameBits(first.image.rgb, resumed.image.rgb));
  EXPECT_TRUE(sameBits(first.variance.rgb, resumed.variance.rgb));
  EXPECT_EQ(first.stats.paths, resumed.stats.paths);
  EXPECT_GT(std::filesystem::file_size(ck), size * 3 / 5);  // the re-rendered bands were stored again
}

TEST(Checkpoint, OtherSettingsAreAnError) {
  const auto dir = tempDir();
  const std::string ck = (dir / "render.ckpt").string();
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  (void)mpi::renderDistributed(*scene, small(4), nullptr, {}, ck);
  try {
    (void)mpi::renderDistributed(*scene, small(8), nullptr, {}, ck);
    FAIL() << "a checkpoint of 4 spp was accepted for 8 spp";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("other settings or another scene"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'spp' is '4' in the file, '8' here"), std::string::npos) << e.what();
  }
  // Every path-sampling choice is part of the key: each of these alone would mix bands of two images.
  render::RenderSettings ps = small(4), ls = small(4), dp = small(4);
  ps.pathSampler = PathSamplerKind::SobolOwen;
  ls.lightSampling = render::LightSampling::SolidAngle;
  dp.diffusePoints = render::DiffusePoints::PathSampler;
  for (const render::RenderSettings& other : {ps, ls, dp})
    EXPECT_THROW(mpi::renderDistributed(*scene, other, nullptr, {}, ck), std::runtime_error);
  { std::ofstream(dir / "junk") << "not a checkpoint\n"; }
  EXPECT_THROW(mpi::renderDistributed(*scene, small(4), nullptr, {}, (dir / "junk").string()), std::runtime_error);
  // A checkpoint of the earlier format, keyed by a hash alone, is refused as such.
  { std::ofstream(dir / "v1") << "spheresample-checkpoint 1 0123456789abcdef\n"; }
  try {
    (void)mpi::renderDistributed(*scene, small(4), nullptr, {}, (dir / "v1").string());
    FAIL() << "a checkpoint of format 1 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("earlier version of render (checkpoint format 1"), std::string::npos)
        << e.what();
  }
}

// With a progress callback one process sums the engine's row tasks in chunks: the same D bit for
// bit as the engine in one call, and the fractions rise to exactly 1.
TEST(Discrepancy, ProgressChunksGiveTheEngineValueBitForBit) {
  const std::vector<Vec3> p = generatePoints("fibonacci", "halton", 30000, 0, Domain::Sphere);
  std::vector<double> seen;
  const double chunked = mpi::discrepancy(p, {}, [&](double f) { seen.push_back(f); });
  const double whole = sph::discrepancy(p);
  EXPECT_EQ(std::memcmp(&chunked, &whole, sizeof(double)), 0) << chunked << " vs " << whole;
  ASSERT_GE(seen.size(), 10u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
}

}  // namespace
}  // namespace sph::test::mpi
