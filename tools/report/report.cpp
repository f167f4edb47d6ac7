#include "tools/report/report.h"

#include <unistd.h>
#include <zlib.h>

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tools/study/analysis.h"
#include "common/files.h"
#include "common/hash.h"
#include "common/strings.h"
#include "image/image.h"
#include "image/metrics.h"
#include "tools/study/store.h"
#include "web_assets.h"

namespace sph::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kGenerator = "<meta name=\"generator\" content=\"spheresample report\">";

// The header is checked before any pixel is decoded (a small file may declare a huge image); a
// NaN or Inf pixel makes the image unusable for the error maps and the colour scale. Throws
// std::runtime_error with the reason.
image::Image readLinear(const std::string& path, int w, int h) {
  const image::ExrHeader hd = image::readExrHeader(path);
  if (hd.width != w || hd.height != h)
    throw std::runtime_error(path + " is " + std::to_string(hd.width) + "x" + std::to_string(hd.height) + ", not " +
                             std::to_string(w) + "x" + std::to_string(h));
  image::Image im = image::readExr(path);
  try {
    image::checkFinite(im);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return im;
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot write '" + p.string() + "'");
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t b = (uint32_t(uint8_t(in[i])) << 16) | (i + 1 < in.size() ? uint32_t(uint8_t(in[i + 1])) << 8 : 0) |
                       (i + 2 < in.size() ? uint32_t(uint8_t(in[i + 2])) : 0);
    out += t[(b >> 18) & 63];
    out += t[(b >> 12) & 63];
    out += i + 1 < in.size() ? t[(b >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[b & 63] : '=';
  }
  return out;
}

// Half floats (or 32-bit floats when a value is beyond half's range, 65504), split into byte
// planes, low bytes first (the high bytes, sign and exponent, compress well on their own), then
// zlib-deflated: the page inflates them with DecompressionStream("deflate"). Returns {kind, base64}.
std::pair<char, std::string> packValues(const std::vector<float>& v) {
  const bool half = std::all_of(v.begin(), v.end(), [](float x) { return std::abs(x) <= 65504.f; });
  const size_t width = half ? 2 : 4, n = v.size();
  std::string raw(n * width, '\0');
  for (size_t i = 0; i < n; ++i) {
    uint32_t b = 0;
    if (half) b = Imath::half(v[i]).bits();
    else std::memcpy(&b, &v[i], 4);
    for (size_t k = 0; k < width; ++k) raw[k * n + i] = char((b >> (8 * k)) & 0xff);
  }
  uLongf zn = compressBound(uLong(raw.size()));
  std::string z(zn, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zn, reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()),
                9) != Z_OK)
    throw std::runtime_error("zlib compress failed");
  z.resize(zn);
  return {half ? 'h' : 'f', base64(z)};
}

// Box average by `f` (edge blocks average the pixels they have).
std::vector<float> downscale(const image::Image& im, int f, int pw, int ph) {
  if (f == 1) return im.rgb;
  std::vector<float> out(size_t(pw) * ph * 3, 0.f);
  for (int py = 0; py < ph; ++py)
    for (int px = 0; px < pw; ++px) {
      double s[3] = {0, 0, 0};
      int n = 0;
      for (int y = py * f; y < std::min(im.height, (py + 1) * f); ++y)
        for (int x = px * f; x < std::min(im.width, (px + 1) * f); ++x, ++n)
          for (int c = 0; c < 3; ++c) s[c] += im.rgb[(size_t(y) * im.width + x) * 3 + c];
      for (int c = 0; c < 3; ++c) out[(size_t(py) * pw + px) * 3 + c] = float(s[c] / std::max(n, 1));
    }
  return out;
}

std::string safeName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}

std::string listSome(const std::vector<std::string>& items, size_t shown = 6) {
  std::string s;
  for (size_t i = 0; i < items.size() && i < shown; ++i) s += (i ? "; " : "") + items[i];
  if (items.size() > shown) s += "; and " + std::to_string(items.size() - shown) + " more";
  return s;
}

struct RunsFile {
  std::vector<conv::RunRow> rows;
  std::vector<std::string> gaps;
};

// runs.csv read with the study's own reader; what it leaves out becomes the page's gaps.
RunsFile readRuns(const fs::path& path) {
  RunsFile out;
  const std::string content = readFile(path.string());
  if (content.empty()) {
    out.gaps.push_back("runs.csv is empty: the study has not finished a run");
    return out;
  }
  conv::RunsCsvText text = conv::parseRunsCsv(content, "runs.csv");
  if (text.tornLine)
    out.gaps.push_back("runs.csv: line " + std::to_string(text.tornLine) +
                       " is incomplete (a torn write or a truncated file); that run is left out");
  if (!text.hasHeader) throw NotAStudy("'" + path.string() + "' has no header line");
  if (!text.headerMatches)
    throw NotAStudy("'" + path.string() + "' is not a convergence runs.csv: its header differs from '" +
                    conv::csvHeaderLine().substr(0, 40) + "...'");
  out.rows = std::move(text.rows);
  if (!text.malformed.empty())
    out.gaps.push_back(std::to_string(text.malformed.size()) + " malformed row(s) left out: " +
                       listSome(text.malformed, 3));
  return out;
}

// NOLINTNEXTLINE(bugprone-exception-escape): its implicit moves and destructor are nlohmann::json's, noexcept
struct BiasCell {
  json sigma, flag;
};

// summary.csv: the bias tests (they need the images of every seed, so the study's values are used).
std::map<std::string, BiasCell> readBias(const fs::path& path, std::vector<std::string>& gaps, std::string& costKind) {
  std::map<std::string, BiasCell> out;
  if (!fs::exists(path)) {
    gaps.push_back("summary.csv is missing: the table has no bias tests (the other columns come from runs.csv)");
    return out;
  }
  std::string content = readFile(path.string());
  if (!content.empty() && content.back() != '\n') {
    gaps.push_back("summary.csv: the last line is incomplete (a truncated file); bias tests of that row are left out");
    const size_t cut = content.rfind('\n');
    content.resize(cut == std::string::npos ? 0 : cut + 1);
  }
  std::istringstream in(content);
  std::string line;
  std::map<std::string, size_t> col;
  size_t lineNo = 0, bad = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    const auto f = conv::splitCsvLine(line, "summary.csv:" + std::to_string(lineNo));
    if (lineNo == 1) {
      for (size_t i = 0; i < f.size(); ++i) col[f[i]] = i;
      for (const char* need : {"scene_hash", "sampler", "rng", "spp", "bias_sigma", "bias_flag"})
        if (!col.count(need)) {
          gaps.push_back(std::string("summary.csv has no '") + need + "' column: no bias tests shown");
          return out;
        }
      continue;
    }
    if (f.size() != col.size()) {
      ++bad;
      continue;
    }
    const std::string k = f[col["scene_hash"]] + "|" + f[col["sampler"]] + "|" + f[col["rng"]] + "|" + f[col["spp"]];
    BiasCell c;
    if (!f[col["bias_sigma"]].empty()) c.sigma = std::strtod(f[col["bias_sigma"]].c_str(), nullptr);
    if (!f[col["bias_flag"]].empty()) c.flag = f[col["bias_flag"]] == "1";
    out[k] = c;
    if (col.count("cost_kind")) costKind = f[col["cost_kind"]];
  }
  if (bad) gaps.push_back("summary.csv: " + std::to_string(bad) + " row(s) with a wrong field count left out");
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

std::string quadratureLink(const PageOptions& o, const fs::path& dir) {
  auto pick = [](const fs::path& d) -> fs::path {
    for (const char* f : {"index.html", "report.md", "README.md"})
      if (fs::exists(d / f)) return d / f;
    return d;
  };
  if (!o.quadrature.empty()) return o.quadrature;
  if (fs::is_directory(dir / "quadrature")) return fs::relative(pick(dir / "quadrature"), dir).string();
  for (fs::path p = fs::absolute(dir).lexically_normal(); p.has_parent_path() && p != p.parent_path();
       p = p.parent_path())
    if (fs::is_directory(p / "docs" / "quadrature")) return fs::relative(pick(p / "docs" / "quadrature"), dir).string();
  return "";
}

struct Chunk {
  std::string file;  // relative to the study folder
  std::vector<float> data;
  int count = 0;
};

// index_data/ is written beside the old one (index_data.tmp-PID) and swapped in by renames once the
// page is complete; until then a failure removes the new folder and leaves the old page as it was.
class DataFolder {
 public:
  explicit DataFolder(const fs::path& dir) : tmp_(dir / ("index_data.tmp-" + std::to_string(::getpid()))) {
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
  }
  DataFolder(const DataFolder&) = delete;
  DataFolder& operator=(const DataFolder&) = delete;
  ~DataFolder() {
    std::error_code ec;
    if (!swapped_) fs::remove_all(tmp_, ec);
  }
  void write(const Chunk& c) const {
    const fs::path p = tmp_ / fs::path(c.file).lexically_relative("index_data");
    fs::create_directories(p.parent_path());
    const auto [kind, data] = packValues(c.data);
    writeFile(p, "SPH.chunk(" + json(c.file).dump() + "," + std::to_string(c.count) + ",\"" + kind + "\",\"" + data +
                     "\");\n");
  }
  // Renames the new folder over `dataDir` (the old one, if any, is removed after).
  void swapInto(const fs::path& dataDir, const fs::path& old) {
    if (fs::exists(dataDir)) fs::rename(dataDir, old);
    fs::rename(tmp_, dataDir);
    swapped_ = true;
  }

 private:
  fs::path tmp_;
  bool swapped_ = false;
};

// What the page reads of the study: runs.csv, summary.csv's bias tests and the cost kind.
struct StudyFiles {
  RunsFile runs;
  std::map<std::string, BiasCell> bias;
  std::string costKind = "cpu";
};

// Scene labels in the order of their first run, and each one's settings group of its latest run
// (a study folder may also hold runs of older code or other options).
struct SceneGroups {
  std::vector<std::string> order;
  std::map<std::string, std::string> latest;
  static std::string of(const conv::RunRow& r) {
    const conv::RunKey& k = r.key;
    return r.scene + "|" + k.sceneHash + "|" + std::to_string(k.width) + "x" + std::to_string(k.height) + "|" +
           std::to_string(k.maxDepth) + "|" + k.integrator + "|" + k.effects + "|" + k.reference + "|" + k.code;
  }
};

// One scene's runs of its latest settings, the grid's axes in the order the study ran them, and
// the preview size (box factor f, pw x ph).
struct SceneGrid {
  std::string label, dataDir;  // dataDir: "index_data/LABEL"
  std::vector<conv::RunRow> rows;
  int width = 0, height = 0, f = 1, pw = 0, ph = 0;
  std::vector<std::string> methods, rngs;
  std::vector<int> spps;
  std::vector<uint64_t> seeds;
};

// The reference as the page shows it: its chunk entry (null when absent) and its pixels (empty
// when the error maps cannot be made).
// NOLINTNEXTLINE(bugprone-exception-escape): as BiasCell's, its members' moves are noexcept
struct PageReference {
  json entry = nullptr;
  image::Image image;
};

// The run images of one scene: the manifest's run entries and chunk files, and the pixel errors of
// the first seed at the lowest spp (the largest errors), which set the error maps' colour scale.
struct RunImages {
  json runs = json::array(), chunkFiles = json::array();
  std::vector<std::string> missingFiles, missingRuns;
  std::vector<double> relErr, absErr;
};

void checkStudyFolder(const PageOptions& o, const fs::path& dir) {
  if (!fs::is_directory(dir)) throw NotAStudy("'" + o.studyDir + "' is not a directory");
  if (!fs::exists(dir / "runs.csv"))
    throw NotAStudy("'" + o.studyDir + "' is not a convergence study: it has no runs.csv (expected the --out folder of `convergence`)");
  if (o.maxPreview < 8) throw std::invalid_argument("--max-preview must be >= 8");
}

StudyFiles readStudyFiles(const fs::path& dir, std::vector<std::string>& gaps) {
  StudyFiles s;
  s.runs = readRuns(dir / "runs.csv");
  gaps.insert(gaps.end(), s.runs.gaps.begin(), s.runs.gaps.end());
  s.bias = readBias(dir / "summary.csv", gaps, s.costKind);
  return s;
}

SceneGroups latestSettings(const PageOptions& o, const std::vector<conv::RunRow>& rows,
                           std::vector<std::string>& gaps) {
  SceneGroups g;
  for (const conv::RunRow& r : rows) {
    if (!g.latest.count(r.scene)) g.order.push_back(r.scene);
    g.latest[r.scene] = SceneGroups::of(r);
  }
  if (rows.empty()) gaps.push_back("runs.csv holds no finished run: there is nothing to show");
  for (const auto& [label, path] : o.references)
    if (std::find(g.order.begin(), g.order.end(), label) == g.order.end()) {
      std::string all;
      for (const std::string& l : g.order) all += (all.empty() ? "" : ", ") + l;
      throw std::invalid_argument(std::string("--reference ").append(label).append("=").append(path)
                                      .append(": the study has no scene '").append(label).append("' (its scenes: ")
                                      .append(all.empty() ? "none" : all).append(")"));
    }
  return g;
}

template <class T>
void addOnce(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

template <class V, class T>
size_t indexOf(const V& v, const T& x) {
  return size_t(std::find(v.begin(), v.end(), x) - v.begin());
}

SceneGrid sceneGrid(const PageOptions& o, const std::string& label, const std::vector<conv::RunRow>& all,
                    const SceneGroups& groups, std::vector<std::string>& notes) {
  SceneGrid g;
  g.label = label;
  g.dataDir = "index_data/" + safeName(label);
  size_t other = 0;
  for (const conv::RunRow& r : all)
    if (r.scene == label) (SceneGroups::of(r) == groups.latest.at(label) ? g.rows.push_back(r) : void(++other));
  if (other)
    notes.push_back(label + ": runs.csv also holds " + std::to_string(other) +
                    " run(s) of other settings or older code; the page shows the latest settings");
  g.width = g.rows.front().key.width;
  g.height = g.rows.front().key.height;
  while ((g.width + g.f - 1) / g.f > o.maxPreview || (g.height + g.f - 1) / g.f > o.maxPreview) ++g.f;
  g.pw = (g.width + g.f - 1) / g.f;
  g.ph = (g.height + g.f - 1) / g.f;
  std::set<int> sppSet;
  std::set<uint64_t> seedSet;
  for (const conv::RunRow& r : g.rows) {
    addOnce(g.methods, r.key.sampler);
    addOnce(g.rngs, r.key.rng);
    sppSet.insert(r.key.spp);
    seedSet.insert(r.key.seed);
  }
  g.spps.assign(sppSet.begin(), sppSet.end());
  g.seeds.assign(seedSet.begin(), seedSet.end());
  return g;
}

// The reference file: the one given with --reference, else the study's cached rendered reference
// (found by its cache key in the reference folders). "" with a gap when there is none.
std::string referencePath(const PageOptions& o, const SceneGrid& g, const std::vector<fs::path>& refDirs,
                          std::vector<std::string>& gaps) {
  const conv::RunKey& k0 = g.rows.front().key;
  if (o.references.count(g.label)) return o.references.at(g.label);
  if (k0.reference.rfind("render:", 0) != 0) {
    gaps.push_back(g.label + ": the study used a supplied reference (" + k0.reference + "); pass --reference " +
                   g.label + "=FILE for error maps");
    return "";
  }
  const std::string stem =
      conv::referenceCacheStem(g.label, conv::referenceCacheKey(k0.sceneHash, g.width, g.height, k0.maxDepth,
                                                                k0.integrator, k0.effects, k0.reference.substr(7))) +
      ".exr";
  std::string path;
  for (const fs::path& d : refDirs)
    if (fs::exists(d / stem)) path = (d / stem).string();
  if (path.empty())
    gaps.push_back(g.label + ": reference image " + stem + " not found in " + refDirs.front().string() +
                   " (pass --reference " + g.label + "=FILE): no error maps");
  return path;
}

PageReference pageReference(const PageOptions& o, const fs::path& dir, const SceneGrid& g,
                            const std::vector<fs::path>& refDirs, const DataFolder& data,
                            std::vector<std::string>& gaps) {
  PageReference ref;
  const std::string path = referencePath(o, g, refDirs, gaps);
  if (path.empty()) return ref;
  const std::string& id = g.rows.front().key.reference;
  try {
    ref.image = readLinear(path, g.width, g.height);
    const std::vector<float>& rgb = ref.image.rgb;
    if (id.rfind("file:", 0) == 0 && id != "file:" + hex64(fnv1a64Bytes(rgb.data(), rgb.size() * sizeof(float)), 16))
      throw std::runtime_error("reference '" + path + "' is not the image the study measured against (" + id + ")");
    Chunk c{g.dataDir + "/reference.js", downscale(ref.image, g.f, g.pw, g.ph), 1};
    data.write(c);
    ref.entry = {{"chunk", c.file}, {"exr", fs::relative(path, dir).string()}};
    if (g.f > 1) {
      Chunk full{g.dataDir + "/full/reference.js", rgb, 1};
      data.write(full);
      ref.entry["full"] = full.file;
    }
  } catch (const std::runtime_error& e) {
    gaps.push_back(g.label + ": " + e.what() + ": no error maps");
    ref.image = {};
  }
  return ref;
}

// A run's image, or "" in `why` with the reason it is unavailable. runs.csv names images inside
// the study folder; a path that leaves it (absolute, "..", a symlink out) is not the study's and
// is not read.
image::Image runImage(const fs::path& dir, const conv::RunRow& r, const SceneGrid& g, std::string& why) {
  if (r.image.empty()) why = "the study kept no image of this run";
  else if (fs::path(r.image).is_absolute() || !insideFolder((dir / r.image).string(), dir.string()))
    why = "image path " + quotedForMessage(r.image, 80) + " lies outside the study folder; not read";
  else if (!fs::exists(dir / r.image)) why = "image file " + r.image + " is missing";
  else {
    try {
      return readLinear((dir / r.image).string(), g.width, g.height);
    } catch (const std::runtime_error& e) {
      why = e.what();
    }
  }
  return {};
}

// Per pixel, the relative squared error (the study's relative MSE) and the absolute error, each
// averaged over the channels.
void pixelErrors(const image::Image& im, const image::Image& ref, RunImages& out) {
  for (size_t px = 0; px < ref.rgb.size() / 3; ++px) {
    double rs = 0, as = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double d = double(im.rgb[px * 3 + ch]) - ref.rgb[px * 3 + ch];
      rs += d * d / (double(ref.rgb[px * 3 + ch]) * ref.rgb[px * 3 + ch] + image::kRelMseEpsilon);
      as += std::abs(d);
    }
    out.relErr.push_back(rs / 3);
    out.absErr.push_back(as / 3);
  }
}

// One series (seed, sampler, rng): its spp ladder's previews in one chunk, full-size images in
// chunks of their own when the previews are reduced.
void seriesImages(const fs::path& dir, const SceneGrid& g, const std::map<std::string, const conv::RunRow*>& cell,
                  uint64_t seed, const std::string& m, const std::string& rng, const image::Image& ref,
                  const DataFolder& data, RunImages& out, size_t& images) {
  Chunk c{g.dataDir + "/" + safeName(m + "_" + rng) + "_seed" + std::to_string(seed) + ".js", {}, 0};
  for (int spp : g.spps) {
    auto it = cell.find(std::string(m).append("|").append(rng).append("|").append(std::to_string(spp)).append("|")
                            .append(std::to_string(seed)));
    if (it == cell.end()) {
      out.missingRuns.push_back(std::string(m).append(" × ").append(rng).append(" ").append(std::to_string(spp))
                                    .append(" spp seed ").append(std::to_string(seed)));
      continue;
    }
    const conv::RunRow& r = *it->second;
    json jr = {{"m", indexOf(g.methods, m)}, {"g", indexOf(g.rngs, rng)}, {"s", indexOf(g.spps, spp)},
               {"k", indexOf(g.seeds, seed)}, {"rmse", r.rmse},           {"rel", r.relMse},
               {"cpu", r.cpuSeconds},         {"wall", r.seconds},        {"exr", r.image}};
    std::string why;
    const image::Image im = runImage(dir, r, g, why);
    if (!why.empty()) {
      jr["missing"] = why;
      out.missingFiles.push_back(why);
    } else {
      const std::vector<float> p = downscale(im, g.f, g.pw, g.ph);
      jr["chunk"] = out.chunkFiles.size();
      jr["slot"] = c.count++;
      c.data.insert(c.data.end(), p.begin(), p.end());
      if (g.f > 1) {
        Chunk full{g.dataDir + "/full/" +
                       safeName(std::string(m).append("_").append(rng).append("_spp").append(std::to_string(spp))
                                    .append("_seed").append(std::to_string(seed))) + ".js",
                   im.rgb, 1};
        data.write(full);
        jr["full"] = full.file;
      }
      ++images;
      if (!ref.rgb.empty() && seed == g.seeds.front() && spp == g.spps.front()) pixelErrors(im, ref, out);
    }
    out.runs.push_back(std::move(jr));
  }
  if (c.count) {
    data.write(c);
    out.chunkFiles.push_back(c.file);
  }
}

RunImages runImages(const fs::path& dir, const SceneGrid& g, const image::Image& ref, const DataFolder& data,
                    std::vector<std::string>& gaps, size_t& images) {
  std::map<std::string, const conv::RunRow*> cell;
  for (const conv::RunRow& r : g.rows)
    cell[r.key.sampler + "|" + r.key.rng + "|" + std::to_string(r.key.spp) + "|" + std::to_string(r.key.seed)] = &r;
  RunImages out;
  for (uint64_t seed : g.seeds)
    for (const std::string& m : g.methods)
      for (const std::string& rng : g.rngs) seriesImages(dir, g, cell, seed, m, rng, ref, data, out, images);
  if (!out.missingRuns.empty())
    gaps.push_back(g.label + ": " + std::to_string(out.missingRuns.size()) + " of " +
                   std::to_string(g.methods.size() * g.rngs.size() * g.spps.size() * g.seeds.size()) +
                   " runs of the grid are not in runs.csv: " + listSome(out.missingRuns));
  if (!out.missingFiles.empty())
    gaps.push_back(g.label + ": " + std::to_string(out.missingFiles.size()) + " run image(s) unavailable: " +
                   listSome(out.missingFiles));
  return out;
}

// The table: the study's aggregation of these rows, with its bias tests.
json sceneTable(const SceneGrid& g, const StudyFiles& study) {
  const auto series =
      conv::aggregate(g.rows, 1, study.costKind == "wall" ? conv::CostKind::Wall : conv::CostKind::Cpu);
  json table = json::array();
  for (const conv::Series& s : series)
    for (const conv::ConfigPoint& p : s.points) {
      auto b = study.bias.find(s.sceneHash + "|" + s.sampler + "|" + s.rng + "|" + std::to_string(p.spp));
      auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
      table.push_back({s.sampler, s.rng, p.spp, p.seeds, num(p.dn), p.dnN, num(p.rmse), num(p.rmseMin),
                       num(p.rmseMax), num(p.relMse), num(p.seconds), num(p.efficiency), num(s.slope),
                       b == study.bias.end() ? json(nullptr) : b->second.sigma,
                       b == study.bias.end() ? json(nullptr) : b->second.flag});
    }
  return table;
}

json scenePlots(const fs::path& dir, const std::string& label, std::vector<std::string>& gaps) {
  json plots = json::object();
  for (const char* ext : {"png", "svg"})
    if (fs::exists(dir / "plots" / (label + "." + ext))) plots[ext] = "plots/" + label + "." + ext;
  if (plots.empty())
    gaps.push_back(label + ": no convergence plot in plots/ (the study ran with --no-plots, or the plot failed)");
  return plots;
}

json sceneManifest(const fs::path& dir, const SceneGrid& g, const PageReference& ref, const RunImages& runs,
                   const StudyFiles& study, std::vector<std::string>& gaps) {
  const conv::RunKey& k0 = g.rows.front().key;
  const json table = sceneTable(g, study);
  const json plots = scenePlots(dir, g.label, gaps);
  return {{"label", g.label},
          {"hash", k0.sceneHash},
          {"width", g.width},
          {"height", g.height},
          {"factor", g.f},
          {"pw", g.pw},
          {"ph", g.ph},
          {"integrator", k0.integrator},
          {"methods", g.methods},
          {"rngs", g.rngs},
          {"spps", g.spps},
          {"seeds", g.seeds},
          {"reference", ref.entry},
          {"chunks", runs.chunkFiles},
          {"runs", runs.runs},
          {"table", table},
          {"plots", plots},
          {"relHi", runs.relErr.empty() ? 1.0 : std::max(1e-12, percentile(runs.relErr, 0.99))},
          {"absHi", runs.absErr.empty() ? 1.0 : std::max(1e-12, percentile(runs.absErr, 0.99))}};
}

// Title, command lines and links, from the study's own files.
struct PageText {
  std::string title = "Convergence study";
  json invocations = json::array(), links = json::object();
};

PageText pageText(const PageOptions& o, const fs::path& dir, std::vector<std::string>& gaps) {
  PageText t;
  if (fs::exists(dir / "report.md")) {
    std::istringstream md(readFile((dir / "report.md").string()));
    std::string l;
    if (std::getline(md, l) && l.rfind("# ", 0) == 0) t.title = l.substr(2);
  } else {
    gaps.push_back("report.md is missing (the study did not finish its report)");
  }
  if (fs::exists(dir / "invocations.log")) {
    std::istringstream log(readFile((dir / "invocations.log").string()));
    for (std::string l; std::getline(log, l);)
      if (!l.empty()) t.invocations.push_back(l);
  }
  for (const char* f : {"report.md", "runs.csv", "summary.csv"})
    if (fs::exists(dir / f)) t.links[f] = f;
  const std::string quad = quadratureLink(o, dir);
  if (!quad.empty()) t.links["quadrature report"] = quad;
  return t;
}

// The page: the template with the viewer's style and script and the manifest (with "</" escaped,
// so the study's text cannot close the script element).
std::string pageHtml(const PageText& t, const json& scenes, const std::vector<std::string>& gaps,
                     const std::vector<std::string>& notes, const std::string& costKind) {
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  const json manifest = {{"title", t.title}, {"generated", when}, {"scenes", scenes},
                         {"gaps", gaps},     {"notes", notes},    {"links", t.links},
                         {"invocations", t.invocations},          {"relEps", image::kRelMseEpsilon},
                         {"cost", costKind}};
  std::string mj = manifest.dump();
  for (size_t p = 0; (p = mj.find("</", p)) != std::string::npos; p += 3) mj.replace(p, 2, "<\\/");

  std::string html = web::kPageHtml;
  auto fill = [&](const std::string& slot, const std::string& text) {
    const size_t p = html.find(slot);
    if (p == std::string::npos) throw std::logic_error("page template lacks " + slot);
    html.replace(p, slot.size(), text);
  };
  std::string escTitle;
  for (char c : t.title)
    escTitle += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '@' ? "&#64;" : std::string(1, c);
  // Our own text first, the study's text last, so no placeholder is looked for inside it.
  fill("@GENERATOR@", kGenerator);
  fill("@STYLE@", web::kViewerCss);
  fill("@SCRIPT@", web::kViewerJs);
  fill("@TITLE@", escTitle);
  fill("@MANIFEST@", mj);
  return html;
}

// Replaces the old page only if this tool wrote it; swaps index_data/ in by renames.
void publish(const fs::path& dir, const std::string& html, DataFolder& data, PageResult& result) {
  const fs::path index = dir / "index.html", dataDir = dir / "index_data";
  if (fs::exists(index) && readFile(index.string()).find(kGenerator) == std::string::npos)
    throw std::runtime_error("'" + index.string() + "' exists and was not written by `report`; not overwriting it");
  writeFile(dir / "index.html.tmp", html);
  const fs::path old = dir / ("index_data.old-" + std::to_string(::getpid()));
  data.swapInto(dataDir, old);
  fs::rename(dir / "index.html.tmp", index);
  fs::remove_all(old);
  result.indexPath = index.string();
  result.bytes = fs::file_size(index);
  for (const auto& e : fs::recursive_directory_iterator(dataDir))
    if (e.is_regular_file()) result.bytes += e.file_size();
}

}  // namespace

PageResult writeStudyPage(const PageOptions& o) {
  const fs::path dir = o.studyDir;
  checkStudyFolder(o, dir);
  PageResult result;
  std::vector<std::string>& gaps = result.gaps;
  std::vector<std::string> notes;
  const StudyFiles study = readStudyFiles(dir, gaps);
  const SceneGroups groups = latestSettings(o, study.runs.rows, gaps);
  std::vector<fs::path> refDirs(o.referenceDirs.begin(), o.referenceDirs.end());
  if (refDirs.empty()) refDirs.push_back(dir / "reference");

  DataFolder data(dir);
  json scenes = json::array();
  for (const std::string& label : groups.order) {
    const SceneGrid g = sceneGrid(o, label, study.runs.rows, groups, notes);
    const PageReference ref = pageReference(o, dir, g, refDirs, data, gaps);
    const RunImages runs = runImages(dir, g, ref.image, data, gaps, result.images);
    scenes.push_back(sceneManifest(dir, g, ref, runs, study, gaps));
  }
  const PageText text = pageText(o, dir, gaps);
  publish(dir, pageHtml(text, scenes, gaps, notes, study.costKind), data, result);
  return result;
}

}  // namespace sph::report
