// The study page: `report` on folders that are not studies (exit 1), on a study with missing
// images and a truncated runs.csv (a page that names the gaps), and `convergence --html` on a
// small study opened in headless Chromium (e2e.mjs), whose screenshots must show the pixels
// computed here from the run EXRs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Imath/half.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "image/image.h"
#include "tests/support/support.h"

namespace sph::test::report {
namespace fs = std::filesystem;

namespace {

using Result = sph::test::support::CommandResult;
Result sh(const std::string& cmd) { return sph::test::support::runCommand(cmd + " 2>&1"); }

nlohmann::json manifestOf(const fs::path& index) {
  const std::string html = sph::test::support::readText(index);
  const std::string open = "<script id=\"study\" type=\"application/json\">";
  const size_t a = html.find(open), b = html.find("</script>", a);
  if (a == std::string::npos || b == std::string::npos) return nullptr;
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// One small study for every test: 2 samplers x 2 rngs x 2 spp x 2 seeds on two scenes at 24x18.
const fs::path& study() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("sph_report_" + std::to_string(::getpid()));
    fs::remove_all(d);
    const Result r = sh(std::string(CONVERGENCE_EXE) + " " SPH_SOURCE_DIR "/scenes/cornell-box/cornell-box.json" +
                        " " SPH_SOURCE_DIR "/scenes/glass-sphere/glass-sphere.json --samplers cosine,uniform --rngs halton,mt19937 --spp 1,16 --seeds 2 --reference-spp 256" +
                        " --width 24 --height 18 --threads 2 --no-plots --html --out " + (d / "study").string());
    if (r.status != 0) ADD_FAILURE() << r.out;
    return d / "study";
  }();
  return dir;
}

class Env : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(study().parent_path()); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new Env);

std::string report(const std::string& args) { return std::string(REPORT_EXE) + " " + args; }

}  // namespace

TEST(Report, NotAStudyIsAnErrorWithExit1) {
  const fs::path d = study().parent_path() / "not-a-study";
  fs::create_directories(d);
  std::ofstream(d / "notes.txt") << "hello\n";
  Result r = sh(report(d.string()));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("no runs.csv"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "index.html"));

  r = sh(report((d / "missing").string()));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("not a directory"), std::string::npos) << r.out;

  std::ofstream(d / "runs.csv") << "a,b,c\n1,2,3\n";
  r = sh(report(d.string()));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("not a convergence runs.csv"), std::string::npos) << r.out;
}

TEST(Report, ConvergenceHtmlWritesThePage) {
  const nlohmann::json m = manifestOf(study() / "index.html");
  ASSERT_TRUE(m.is_object());
  ASSERT_EQ(m["scenes"].size(), 2u);
  const auto& sc = m["scenes"][0];
  EXPECT_EQ(sc["runs"].size(), 16u);
  EXPECT_FALSE(sc["reference"].is_null());
  EXPECT_EQ(sc["table"].size(), 8u);  // 2 samplers x 2 rngs x 2 spp
  for (const auto& run : sc["runs"]) EXPECT_FALSE(run.contains("missing")) << run.dump();
  // The study ran with --no-plots: the page says so (per scene) instead of showing an empty plot.
  ASSERT_EQ(m["gaps"].size(), 2u) << m["gaps"].dump();
  EXPECT_NE(m["gaps"][0].get<std::string>().find("no convergence plot"), std::string::npos);
  EXPECT_FALSE(m["links"].contains("quadrature report"));
}

TEST(Report, LinksTheQuadratureReportWhenPresent) {
  const fs::path d = study().parent_path() / "with-quadrature";
  fs::remove_all(d);
  fs::copy(study(), d, fs::copy_options::recursive);
  fs::create_directories(d / "quadrature");
  std::ofstream(d / "quadrature" / "report.md") << "# Quadrature\n";
  const Result r = sh(report(d.string()));
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json m = manifestOf(d / "index.html");
  EXPECT_EQ(m["links"].value("quadrature report", ""), "quadrature/report.md") << m["links"].dump();
}

TEST(Report, UnknownSceneInReferenceOptionIsAnError) {
  const Result r = sh(report(study().string() + " --reference no-such-scene=x.exr"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("the study has no scene 'no-such-scene' (its scenes: cornell-box, glass-sphere)"),
            std::string::npos)
      << r.out;
}

TEST(Report, RefusesToOverwriteAForeignIndexHtml) {
  const fs::path d = study().parent_path() / "foreign";
  fs::remove_all(d);
  fs::copy(study(), d, fs::copy_options::recursive);
  std::ofstream(d / "index.html") << "<html>someone else's page</html>\n";
  const Result r = sh(report(d.string()));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("not written by `report`"), std::string::npos) << r.out;
  EXPECT_EQ(sph::test::support::readText(d / "index.html"), "<html>someone else's page</html>\n");
}

// A copy of the study with one image deleted and runs.csv cut in the middle of a line.
fs::path gappyStudy(std::string* deleted) {
  const fs::path d = study().parent_path() / "gappy";
  if (fs::exists(d / "index.html")) {
    *deleted = sph::test::support::readText(d / "deleted.txt");
    return d;
  }
  fs::remove_all(d);
  fs::copy(study(), d, fs::copy_options::recursive);
  fs::remove(d / "index.html");
  std::string csv = sph::test::support::readText(d / "runs.csv");
  std::istringstream lines(csv);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  *deleted = first.substr(first.rfind(',') + 1);
  fs::remove(d / *deleted);
  csv.resize(csv.size() - 40);  // the last row loses its end
  std::ofstream(d / "runs.csv", std::ios::trunc) << csv;
  std::ofstream(d / "deleted.txt") << *deleted;
  const Result r = sh(report(d.string()));
  EXPECT_EQ(r.status, 0) << r.out;
  return d;
}

TEST(Report, MissingImagesAndTruncatedCsvAreNamed) {
  std::string deleted;
  const fs::path d = gappyStudy(&deleted);
  const nlohmann::json m = manifestOf(d / "index.html");
  ASSERT_TRUE(m.is_object());
  const std::string gaps = m["gaps"].dump();
  EXPECT_NE(gaps.find("line 33 is incomplete"), std::string::npos) << gaps;
  EXPECT_NE(gaps.find("1 of 16 runs of the grid are not in runs.csv"), std::string::npos) << gaps;
  EXPECT_NE(gaps.find(deleted + " is missing"), std::string::npos) << gaps;
  size_t missing = 0;
  for (const auto& run : m["scenes"][0]["runs"]) missing += run.contains("missing");
  EXPECT_EQ(missing, 1u);
  EXPECT_EQ(m["scenes"][0]["runs"].size() + m["scenes"][1]["runs"].size(), 31u);
}

// A run image with a NaN pixel is a gap naming it (not a page with a hole in its colour scale), and
// runs.csv rows naming images outside the study folder (an absolute path, "../") are gaps, never read.
TEST(Report, NonFiniteAndOutsideImagesAreGaps) {
  const fs::path d = study().parent_path() / "hostile";
  fs::remove_all(d);
  fs::copy(study(), d, fs::copy_options::recursive);
  fs::remove(d / "index.html");
  std::istringstream lines(sph::test::support::readText(d / "runs.csv"));
  std::vector<std::string> rows;
  for (std::string l; std::getline(lines, l);) rows.push_back(l);
  ASSERT_GT(rows.size(), 4u);
  auto imageOf = [](const std::string& row) { return row.substr(row.rfind(',') + 1); };
  auto withImage = [](const std::string& row, const std::string& img) { return row.substr(0, row.rfind(',') + 1) + img; };
  // Row 1: a NaN pixel in its image.
  sph::image::Metadata md;
  sph::image::Image im = sph::image::readExr((d / imageOf(rows[1])).string(), &md);
  im.rgb[4] = std::nanf("");
  sph::image::writeExr((d / imageOf(rows[1])).string(), im, md);
  // Rows 2 and 3: the same images, named by an absolute path and by one that leaves the folder.
  fs::copy_file(d / imageOf(rows[3]), d.parent_path() / "outside.exr", fs::copy_options::overwrite_existing);
  rows[2] = withImage(rows[2], (study() / imageOf(rows[2])).string());
  rows[3] = withImage(rows[3], "../outside.exr");
  std::ofstream csv(d / "runs.csv", std::ios::trunc);
  for (const std::string& r : rows) csv << r << "\n";
  csv.close();
  const Result r = sh(report(d.string()));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string gaps = manifestOf(d / "index.html")["gaps"].dump();
  EXPECT_NE(gaps.find("non-finite value(s); first at pixel (1, 0) channel G"), std::string::npos) << gaps;
  EXPECT_NE(gaps.find("lies outside the study folder; not read"), std::string::npos) << gaps;
  EXPECT_NE(gaps.find("../outside.exr"), std::string::npos) << gaps;
  EXPECT_NE(gaps.find(study().string()), std::string::npos) << gaps;
  EXPECT_NE(gaps.find("3 run image(s) unavailable"), std::string::npos) << gaps;
}

// Linear values as the page stores them (half floats), for the browser test's expected pixels.
std::vector<float> halves(const fs::path& exr) {
  const sph::image::Image im = sph::image::readExr(exr.string());
  std::vector<float> out;
  out.reserve(im.rgb.size());
  for (float v : im.rgb) out.push_back(float(Imath::half(v)));
  return out;
}

TEST(Report, BrowserShowsTheRightPixels) {
  const fs::path tests = REPORT_TEST_DIR;
  if (std::string(NODE_EXE).empty() || !fs::exists(tests / "node_modules" / "playwright-core"))
    GTEST_SKIP() << "node or " << (tests / "node_modules").string()
                 << " is absent: run `npm ci` in tests/report to run the browser test";
  if (!fs::exists("/usr/bin/chromium") && !std::getenv("CHROMIUM"))
    GTEST_SKIP() << "no Chromium at /usr/bin/chromium (set CHROMIUM)";
  std::string deleted;
  const fs::path gappy = gappyStudy(&deleted);
  // Previews of 8x6 (3x3 box averages), full resolution loaded on zoom.
  const fs::path preview = study().parent_path() / "preview";
  fs::remove_all(preview);
  fs::copy(study(), preview, fs::copy_options::recursive);
  const Result rp = sh(report(preview.string() + " --max-preview 8"));
  ASSERT_EQ(rp.status, 0) << rp.out;
  // A pixel beyond half's range: that series is stored as 32-bit floats.
  const fs::path bright = study().parent_path() / "bright";
  fs::remove_all(bright);
  fs::copy(study(), bright, fs::copy_options::recursive);
  const nlohmann::json m = manifestOf(study() / "index.html");
  const auto& sc = m["scenes"][0];
  std::string brightExr;
  for (const auto& run : sc["runs"])
    if (run["m"] == 0 && run["g"] == 0 && run["s"] == 1 && run["k"] == 0) brightExr = run["exr"];
  sph::image::Metadata md;
  sph::image::Image bi = sph::image::readExr((bright / brightExr).string(), &md);
  bi.rgb[size_t(5 * bi.width + 5) * 3 + 1] = 1e6f;
  sph::image::writeExr((bright / brightExr).string(), bi, md);
  const Result rb = sh(report(bright.string()));
  ASSERT_EQ(rb.status, 0) << rb.out;
  EXPECT_NE(sph::test::support::readText(bright / "index_data" / "cornell-box" / "cosine_halton_seed0.js").find(",2,\"f\","), std::string::npos);
  nlohmann::json expect = {{"brightPage", (bright / "index.html").string()},{"page", (study() / "index.html").string()},
                           {"gapsPage", (gappy / "index.html").string()},
                           {"previewPage", (preview / "index.html").string()},
                           {"gapsMustMention", {deleted, "incomplete"}},
                           {"width", sc["width"]},
                           {"height", sc["height"]},
                           {"images", nlohmann::json::object()}};
  const std::string csv = sph::test::support::readText(study() / "runs.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    // Columns: key, scene, scene_hash, sampler, rng, spp, seed, ... image (last).
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    expect["images"][f[1] + "|" + f[3] + "|" + f[4] + "|" + f[5] + "|" + f[6]] = halves(study() / f.back());
  }
  for (const auto& s : m["scenes"])
    expect["images"][s["label"].get<std::string>() + "|reference"] = halves(study() / s["reference"]["exr"].get<std::string>());
  const fs::path ej = study().parent_path() / "expect.json";
  std::ofstream(ej) << expect.dump();
  const Result r = sh(std::string(NODE_EXE) + " " + (tests / "e2e.mjs").string() + " " + ej.string());
  EXPECT_EQ(r.status, 0) << r.out;
  std::printf("%s", r.out.c_str());
}

}  // namespace sph::test::report
