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
constexpr double kRelEps = 1e-2;  // the epsilon of the study's relative MSE (metrics.h kRelMseEpsilon)

// The one place that reads an EXR: linear RGB, 3 floats per pixel (the image layer's type).
struct Linear {
  int w = 0, h = 0;
  std::vector<float> rgb;
};
// The header is checked before any pixel is decoded (a small file may declare a huge image); a
// NaN or Inf pixel makes the image unusable for the error maps and the colour scale. Throws
// std::runtime_error with the reason.
Linear readLinear(const std::string& path, int w, int h) {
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
  return Linear{im.width, im.height, std::move(im.rgb)};
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + p.string() + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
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
std::vector<float> downscale(const Linear& im, int f, int pw, int ph) {
  if (f == 1) return im.rgb;
  std::vector<float> out(size_t(pw) * ph * 3, 0.f);
  for (int py = 0; py < ph; ++py)
    for (int px = 0; px < pw; ++px) {
      double s[3] = {0, 0, 0};
      int n = 0;
      for (int y = py * f; y < std::min(im.h, (py + 1) * f); ++y)
        for (int x = px * f; x < std::min(im.w, (px + 1) * f); ++x, ++n)
          for (int c = 0; c < 3; ++c) s[c] += im.rgb[(size_t(y) * im.w + x) * 3 + c];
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

RunsFile readRuns(const fs::path& path) {
  RunsFile out;
  std::string content = readFile(path);
  std::string header;
  for (const std::string& c : conv::csvColumns()) header += (header.empty() ? "" : ",") + c;
  if (content.empty()) {
    out.gaps.push_back("runs.csv is empty: the study has not finished a run");
    return out;
  }
  if (content.back() != '\n') {
    const size_t cut = content.rfind('\n');
    const size_t lines = size_t(std::count(content.begin(), content.end(), '\n')) + 1;
    out.gaps.push_back("runs.csv: line " + std::to_string(lines) +
                       " is incomplete (a torn write or a truncated file); that run is left out");
    content.resize(cut == std::string::npos ? 0 : cut + 1);
  }
  std::istringstream in(content);
  std::string line;
  size_t lineNo = 0;
  std::set<std::string> seen;
  std::vector<std::string> malformed;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineNo == 1) {
      if (line != header)
        throw NotAStudy("'" + path.string() + "' is not a convergence runs.csv: its header differs from '" +
                        header.substr(0, 40) + "...'");
      continue;
    }
    if (line.empty()) continue;
    const std::string where = "runs.csv:" + std::to_string(lineNo);
    try {
      conv::RunRow r = conv::fromCsvFields(conv::splitCsvLine(line, where), where);
      if (seen.insert(r.key.str()).second) out.rows.push_back(std::move(r));
    } catch (const std::invalid_argument& e) {
      malformed.push_back(e.what());
    }
  }
  if (lineNo == 0) throw NotAStudy("'" + path.string() + "' has no header line");
  if (!malformed.empty())
    out.gaps.push_back(std::to_string(malformed.size()) + " malformed row(s) left out: " + listSome(malformed, 3));
  return out;
}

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
  std::string content = readFile(path);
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

}  // namespace

PageResult writeStudyPage(const PageOptions& o) {
  const fs::path dir = o.studyDir;
  if (!fs::is_directory(dir)) throw NotAStudy("'" + o.studyDir + "' is not a directory");
  if (!fs::exists(dir / "runs.csv"))
    throw NotAStudy("'" + o.studyDir + "' is not a convergence study: it has no runs.csv (expected the --out folder of `convergence`)");
  if (o.maxPreview < 8) throw std::invalid_argument("--max-preview must be >= 8");
  PageResult result;
  std::vector<std::string>& gaps = result.gaps;
  std::vector<std::string> notes;

  RunsFile runs = readRuns(dir / "runs.csv");
  gaps.insert(gaps.end(), runs.gaps.begin(), runs.gaps.end());
  std::string costKind = "cpu";
  const std::map<std::string, BiasCell> bias = readBias(dir / "summary.csv", gaps, costKind);

  // Per scene label, the rows of the settings of its latest run (a study folder may also hold runs
  // of older code or other options).
  auto groupOf = [](const conv::RunRow& r) {
    const conv::RunKey& k = r.key;
    return r.scene + "|" + k.sceneHash + "|" + std::to_string(k.width) + "x" + std::to_string(k.height) + "|" +
           std::to_string(k.maxDepth) + "|" + k.integrator + "|" + k.effects + "|" + k.reference + "|" + k.code;
  };
  std::vector<std::string> sceneOrder;
  std::map<std::string, std::string> latestGroup;
  for (const conv::RunRow& r : runs.rows) {
    if (!latestGroup.count(r.scene)) sceneOrder.push_back(r.scene);
    latestGroup[r.scene] = groupOf(r);
  }
  if (runs.rows.empty()) gaps.push_back("runs.csv holds no finished run: there is nothing to show");
  for (const auto& [label, path] : o.references)
    if (std::find(sceneOrder.begin(), sceneOrder.end(), label) == sceneOrder.end()) {
      std::string all;
      for (const std::string& l : sceneOrder) all += (all.empty() ? "" : ", ") + l;
      throw std::invalid_argument("--reference " + label + "=" + path + ": the study has no scene '" + label +
                                  "' (its scenes: " + (all.empty() ? "none" : all) + ")");
    }

  std::vector<fs::path> refDirs;
  for (const std::string& d : o.referenceDirs) refDirs.push_back(d);
  if (refDirs.empty()) refDirs.push_back(dir / "reference");

  const fs::path dataDir = dir / "index_data";
  const fs::path tmpData = dir / ("index_data.tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmpData);
  fs::create_directories(tmpData);
  auto writeChunk = [&](const Chunk& c) {
    const fs::path p = tmpData / fs::path(c.file).lexically_relative("index_data");
    fs::create_directories(p.parent_path());
    const auto [kind, data] = packValues(c.data);
    writeFile(p, "SPH.chunk(" + json(c.file).dump() + "," + std::to_string(c.count) + ",\"" + kind + "\",\"" + data +
                     "\");\n");
  };

  json jscenes = json::array();
  try {
    for (const std::string& label : sceneOrder) {
      std::vector<conv::RunRow> rows;
      size_t other = 0;
      for (const conv::RunRow& r : runs.rows)
        if (r.scene == label) (groupOf(r) == latestGroup[label] ? rows.push_back(r) : void(++other));
      if (other)
        notes.push_back(label + ": runs.csv also holds " + std::to_string(other) +
                        " run(s) of other settings or older code; the page shows the latest settings");
      const conv::RunKey& k0 = rows.front().key;
      const int W = k0.width, H = k0.height;
      int f = 1;
      while ((W + f - 1) / f > o.maxPreview || (H + f - 1) / f > o.maxPreview) ++f;
      const int pw = (W + f - 1) / f, ph = (H + f - 1) / f;

      // Axes in the order the study ran them.
      std::vector<std::string> methods, rngs;
      std::set<int> sppSet;
      std::set<uint64_t> seedSet;
      for (const conv::RunRow& r : rows) {
        if (std::find(methods.begin(), methods.end(), r.key.sampler) == methods.end()) methods.push_back(r.key.sampler);
        if (std::find(rngs.begin(), rngs.end(), r.key.rng) == rngs.end()) rngs.push_back(r.key.rng);
        sppSet.insert(r.key.spp);
        seedSet.insert(r.key.seed);
      }
      const std::vector<int> spps(sppSet.begin(), sppSet.end());
      const std::vector<uint64_t> seeds(seedSet.begin(), seedSet.end());
      auto idx = [](const auto& v, const auto& x) { return size_t(std::find(v.begin(), v.end(), x) - v.begin()); };

      // The reference.
      const std::string sd = "index_data/" + safeName(label);
      json jref = nullptr;
      Linear ref;
      std::string refPath;
      if (o.references.count(label)) {
        refPath = o.references.at(label);
      } else if (k0.reference.rfind("render:", 0) == 0) {
        const std::string refKey = k0.sceneHash + "|" + std::to_string(W) + "x" + std::to_string(H) + "|" +
                                   std::to_string(k0.maxDepth) + "|" + k0.integrator + "|" + k0.effects + "|" +
                                   k0.reference.substr(7);
        const std::string stem = label + "-" + hex64(fnv1a64(refKey), 12) + ".exr";
        for (const fs::path& d : refDirs)
          if (fs::exists(d / stem)) refPath = (d / stem).string();
        if (refPath.empty())
          gaps.push_back(label + ": reference image " + stem + " not found in " + refDirs.front().string() +
                         " (pass --reference " + label + "=FILE): no error maps");
      } else {
        gaps.push_back(label + ": the study used a supplied reference (" + k0.reference +
                       "); pass --reference " + label + "=FILE for error maps");
      }
      if (!refPath.empty()) {
        try {
          ref = readLinear(refPath, W, H);
          if (k0.reference.rfind("file:", 0) == 0 &&
              k0.reference != "file:" + hex64(fnv1a64Bytes(ref.rgb.data(), ref.rgb.size() * sizeof(float)), 16))
            throw std::runtime_error("reference '" + refPath + "' is not the image the study measured against (" +
                                     k0.reference + ")");
          Chunk c{sd + "/reference.js", downscale(ref, f, pw, ph), 1};
          writeChunk(c);
          jref = {{"chunk", c.file}, {"exr", fs::relative(refPath, dir).string()}};
          if (f > 1) {
            Chunk full{sd + "/full/reference.js", ref.rgb, 1};
            writeChunk(full);
            jref["full"] = full.file;
          }
        } catch (const std::runtime_error& e) {
          gaps.push_back(label + ": " + e.what() + ": no error maps");
          ref = {};
        }
      }

      // Run images, one chunk per (seed, sampler, rng): the spp ladder of one series.
      std::map<std::string, const conv::RunRow*> cell;
      for (const conv::RunRow& r : rows)
        cell[r.key.sampler + "|" + r.key.rng + "|" + std::to_string(r.key.spp) + "|" + std::to_string(r.key.seed)] = &r;
      json jruns = json::array(), chunkFiles = json::array();
      std::vector<std::string> missingFiles, missingRuns;
      std::vector<double> relErr, absErr;
      for (uint64_t seed : seeds)
        for (const std::string& m : methods)
          for (const std::string& g : rngs) {
            Chunk c{sd + "/" + safeName(m + "_" + g) + "_seed" + std::to_string(seed) + ".js", {}, 0};
            for (int spp : spps) {
              auto it = cell.find(m + "|" + g + "|" + std::to_string(spp) + "|" + std::to_string(seed));
              if (it == cell.end()) {
                missingRuns.push_back(m + " × " + g + " " + std::to_string(spp) + " spp seed " + std::to_string(seed));
                continue;
              }
              const conv::RunRow& r = *it->second;
              json jr = {{"m", idx(methods, m)}, {"g", idx(rngs, g)},        {"s", idx(spps, spp)},
                         {"k", idx(seeds, seed)}, {"rmse", r.rmse},         {"rel", r.relMse},
                         {"cpu", r.cpuSeconds},   {"wall", r.seconds},      {"exr", r.image}};
              Linear im;
              std::string why;
              // runs.csv names images inside the study folder; a path that leaves it (absolute, "..", a
              // symlink out) is not the study's and is not read.
              if (r.image.empty()) why = "the study kept no image of this run";
              else if (fs::path(r.image).is_absolute() || !insideFolder((dir / r.image).string(), dir.string()))
                why = "image path " + quotedForMessage(r.image, 80) + " lies outside the study folder; not read";
              else if (!fs::exists(dir / r.image)) why = "image file " + r.image + " is missing";
              else {
                try {
                  im = readLinear((dir / r.image).string(), W, H);
                } catch (const std::runtime_error& e) {
                  why = e.what();
                }
              }
              if (!why.empty()) {
                jr["missing"] = why;
                missingFiles.push_back(why);
              } else {
                const std::vector<float> p = downscale(im, f, pw, ph);
                jr["chunk"] = chunkFiles.size();
                jr["slot"] = c.count++;
                c.data.insert(c.data.end(), p.begin(), p.end());
                if (f > 1) {
                  Chunk full{sd + "/full/" + safeName(m + "_" + g + "_spp" + std::to_string(spp) + "_seed" + std::to_string(seed)) + ".js", im.rgb, 1};
                  writeChunk(full);
                  jr["full"] = full.file;
                }
                ++result.images;
                // Colour-scale statistics from the first seed at the lowest spp (the largest errors).
                if (!ref.rgb.empty() && seed == seeds.front() && spp == spps.front())
                  for (size_t px = 0; px < ref.rgb.size() / 3; ++px) {
                    double rs = 0, as = 0;
                    for (int ch = 0; ch < 3; ++ch) {
                      const double d = double(im.rgb[px * 3 + ch]) - ref.rgb[px * 3 + ch];
                      rs += d * d / (double(ref.rgb[px * 3 + ch]) * ref.rgb[px * 3 + ch] + kRelEps);
                      as += std::abs(d);
                    }
                    relErr.push_back(rs / 3);
                    absErr.push_back(as / 3);
                  }
              }
              jruns.push_back(std::move(jr));
            }
            if (c.count) {
              writeChunk(c);
              chunkFiles.push_back(c.file);
            }
          }
      if (!missingRuns.empty())
        gaps.push_back(label + ": " + std::to_string(missingRuns.size()) + " of " +
                       std::to_string(methods.size() * rngs.size() * spps.size() * seeds.size()) +
                       " runs of the grid are not in runs.csv: " + listSome(missingRuns));
      if (!missingFiles.empty())
        gaps.push_back(label + ": " + std::to_string(missingFiles.size()) + " run image(s) unavailable: " +
                       listSome(missingFiles));

      // The table: the study's aggregation of these rows, with its bias tests.
      const auto series = conv::aggregate(rows, 1, costKind == "wall" ? conv::CostKind::Wall : conv::CostKind::Cpu);
      json table = json::array();
      for (const conv::Series& s : series)
        for (const conv::ConfigPoint& p : s.points) {
          auto b = bias.find(s.sceneHash + "|" + s.sampler + "|" + s.rng + "|" + std::to_string(p.spp));
          auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
          table.push_back({s.sampler, s.rng, p.spp, p.seeds, num(p.dn), p.dnN, num(p.rmse), num(p.rmseMin),
                           num(p.rmseMax), num(p.relMse), num(p.seconds), num(p.efficiency), num(s.slope),
                           b == bias.end() ? json(nullptr) : b->second.sigma,
                           b == bias.end() ? json(nullptr) : b->second.flag});
        }

      json plots = json::object();
      for (const char* ext : {"png", "svg"})
        if (fs::exists(dir / "plots" / (label + "." + ext))) plots[ext] = "plots/" + label + "." + ext;
      if (plots.empty()) gaps.push_back(label + ": no convergence plot in plots/ (the study ran with --no-plots, or the plot failed)");

      jscenes.push_back({{"label", label},
                         {"hash", k0.sceneHash},
                         {"width", W},
                         {"height", H},
                         {"factor", f},
                         {"pw", pw},
                         {"ph", ph},
                         {"integrator", k0.integrator},
                         {"methods", methods},
                         {"rngs", rngs},
                         {"spps", spps},
                         {"seeds", seeds},
                         {"reference", jref},
                         {"chunks", chunkFiles},
                         {"runs", jruns},
                         {"table", table},
                         {"plots", plots},
                         {"relHi", relErr.empty() ? 1.0 : std::max(1e-12, percentile(relErr, 0.99))},
                         {"absHi", absErr.empty() ? 1.0 : std::max(1e-12, percentile(absErr, 0.99))}});
    }
  } catch (...) {
    fs::remove_all(tmpData);
    throw;
  }

  // Title and command lines from the study's own files.
  std::string title = "Convergence study";
  if (fs::exists(dir / "report.md")) {
    std::istringstream md(readFile(dir / "report.md"));
    std::string l;
    if (std::getline(md, l) && l.rfind("# ", 0) == 0) title = l.substr(2);
  } else {
    gaps.push_back("report.md is missing (the study did not finish its report)");
  }
  json invocations = json::array();
  if (fs::exists(dir / "invocations.log")) {
    std::istringstream log(readFile(dir / "invocations.log"));
    for (std::string l; std::getline(log, l);)
      if (!l.empty()) invocations.push_back(l);
  }
  json links = json::object();
  for (const char* f : {"report.md", "runs.csv", "summary.csv"})
    if (fs::exists(dir / f)) links[f] = f;
  const std::string quad = quadratureLink(o, dir);
  if (!quad.empty()) links["quadrature report"] = quad;

  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  const json manifest = {{"title", title},   {"generated", when}, {"scenes", jscenes},     {"gaps", gaps},
                         {"notes", notes},   {"links", links},    {"invocations", invocations}, {"relEps", kRelEps},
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
  for (char c : title)
    escTitle += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '@' ? "&#64;" : std::string(1, c);
  // Our own text first, the study's text last, so no placeholder is looked for inside it.
  fill("@GENERATOR@", kGenerator);
  fill("@STYLE@", web::kViewerCss);
  fill("@SCRIPT@", web::kViewerJs);
  fill("@TITLE@", escTitle);
  fill("@MANIFEST@", mj);

  // Replace the old page only if this tool wrote it; swap index_data/ in by renames.
  const fs::path index = dir / "index.html";
  try {
    if (fs::exists(index) && readFile(index).find(kGenerator) == std::string::npos)
      throw std::runtime_error("'" + index.string() + "' exists and was not written by `report`; not overwriting it");
    writeFile(dir / "index.html.tmp", html);
  } catch (...) {
    fs::remove_all(tmpData);
    throw;
  }
  const fs::path old = dir / ("index_data.old-" + std::to_string(::getpid()));
  if (fs::exists(dataDir)) fs::rename(dataDir, old);
  fs::rename(tmpData, dataDir);
  fs::rename(dir / "index.html.tmp", index);
  fs::remove_all(old);

  result.indexPath = index.string();
  result.bytes = fs::file_size(index);
  for (const auto& e : fs::recursive_directory_iterator(dataDir))
    if (e.is_regular_file()) result.bytes += e.file_size();
  return result;
}

}  // namespace sph::report
