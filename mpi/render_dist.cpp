#include "mpi/render_dist.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "common/hash.h"
#include "common/strings.h"
#include "mpi/distributed.h"
#include "samplers/registry.h"

namespace sph::mpi {

namespace {


// One finished band, as sent to rank 0 and as stored in a checkpoint.
struct Band {
  std::vector<float> rgb, var;
  uint64_t paths = 0, rays = 0, nonFinite = 0;
  double seconds = 0, cpuSeconds = 0;
  bool partial = false;
  std::vector<render::NonFiniteSample> bad;
  std::map<std::string, std::string> metadata;
  std::string sceneHash, effectsSummary, variant;
};

std::string encode(const Band& b) {
  Writer w;
  w.putBytes(b.rgb.data(), b.rgb.size() * sizeof(float)).putBytes(b.var.data(), b.var.size() * sizeof(float));
  w.put(b.paths).put(b.rays).put(b.nonFinite).put(b.seconds).put(b.cpuSeconds).put(uint8_t(b.partial));
  w.putBytes(b.bad.data(), b.bad.size() * sizeof(render::NonFiniteSample));
  w.put(uint64_t(b.metadata.size()));
  for (const auto& [k, v] : b.metadata) w.putString(k).putString(v);
  w.putString(b.sceneHash).putString(b.effectsSummary).putString(b.variant);
  return w.bytes;
}
Band decode(const std::string& bytes) {
  Reader r(bytes);
  Band b;
  b.rgb = r.getVector<float>();
  b.var = r.getVector<float>();
  b.paths = r.get<uint64_t>(), b.rays = r.get<uint64_t>(), b.nonFinite = r.get<uint64_t>();
  b.seconds = r.get<double>(), b.cpuSeconds = r.get<double>(), b.partial = r.get<uint8_t>() != 0;
  b.bad = r.getVector<render::NonFiniteSample>();
  for (auto n = r.get<uint64_t>(); n > 0; --n) {
    std::string k = r.getString();
    b.metadata[k] = r.getString();
  }
  b.sceneHash = r.getString(), b.effectsSummary = r.getString(), b.variant = r.getString();
  if (!r.done()) throw std::runtime_error("distributed message: trailing bytes");
  return b;
}

// The fields of two checkpoint keys that differ, e.g. "'spp' is '4' in the file, '8' here".
std::string keyDifference(const std::string& file, const std::string& here) {
  auto fields = [](const std::string& key) {
    std::map<std::string, std::string> m;
    for (const std::string& f : splitTrimmed(key, ';', EmptyFields::Drop)) {
      const size_t eq = f.find('=');
      m[f.substr(0, eq)] = eq == std::string::npos ? "" : f.substr(eq + 1);
    }
    return m;
  };
  const auto a = fields(file), b = fields(here);
  std::set<std::string> names;
  for (const auto& m : {a, b})
    for (const auto& kv : m) names.insert(kv.first);
  auto shown = [](const std::map<std::string, std::string>& m, const std::string& n) {
    const auto it = m.find(n);
    return it == m.end() ? std::string("unset") : quotedForMessage(it->second, 40);
  };
  std::vector<std::string> diffs;
  for (const std::string& n : names)
    if (!(a.count(n) && b.count(n) && a.at(n) == b.at(n)))
      diffs.push_back(quotedForMessage(n, 40) + " is " + shown(a, n) + " in the file, " + shown(b, n) + " here");
  if (diffs.empty())  // the same fields, written otherwise
    return "key " + quotedForMessage(file, 80) + ", this render " + quotedForMessage(here, 80);
  std::string out;
  constexpr size_t kShown = 8;  // a foreign header may hold any number of fields
  for (size_t i = 0; i < std::min(diffs.size(), kShown); ++i) out += (i ? ", " : "") + diffs[i];
  if (diffs.size() > kShown) out += " and " + std::to_string(diffs.size() - kShown) + " more";
  return out;
}

// Checkpoint file: a header line naming the settings key (format 2: "name=value;..."), then records
//   "BAND" | band (int64) | length (uint64) | payload | FNV-1a of the payload (uint64),
// each written with one write(2) + fsync, so a crash leaves at most one torn record at the end,
// which loading ignores (that band is rendered again).
class Checkpoint {
 public:
  Checkpoint(std::string path, std::string key) : path_(std::move(path)), key_(std::move(key)) {}
  std::map<int64_t, Band> load(int nBands) {
    std::map<int64_t, Band> bands;
    std::ifstream in(path_, std::ios::binary);
    if (!in) return bands;  // absent: a fresh render
    // The header line, read to a bound (a foreign file need have no newline).
    std::string header;
    for (char c = 0; header.size() < kMaxHeader && in.get(c) && c != '\n';) header += c;
    checkHeader(header);
    good_ = size_t(in.tellg());
    for (;;) {
      char tag[4];
      int64_t band = 0;
      uint64_t len = 0, sum = 0;
      if (!in.read(tag, 4) || std::memcmp(tag, "BAND", 4) != 0) break;
      if (!in.read(reinterpret_cast<char*>(&band), 8) || !in.read(reinterpret_cast<char*>(&len), 8)) break;
      if (band < 0 || band >= nBands || len > (uint64_t(1) << 34)) break;
      std::string payload(size_t(len), '\0');
      if (!in.read(payload.data(), std::streamsize(len)) || !in.read(reinterpret_cast<char*>(&sum), 8)) break;
      if (sum != fnv1a64(payload)) break;
      bands[band] = decode(payload);
      good_ = size_t(in.tellg());
    }
    return bands;
  }
  void open() {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT, 0644);
    if (fd_ < 0) throw std::runtime_error("--checkpoint " + path_ + ": cannot open for writing: " + std::strerror(errno));
    if (good_ == 0) {  // new file
      const std::string h = kMagic + key_ + "\n";
      writeAll(h);
    } else if (::ftruncate(fd_, off_t(good_)) != 0 || ::lseek(fd_, off_t(good_), SEEK_SET) < 0) {
      throw std::runtime_error("--checkpoint " + path_ + ": cannot drop a torn last record");
    }
  }
  void append(int64_t band, const std::string& payload) {
    std::string rec = "BAND";
    const uint64_t len = payload.size(), sum = fnv1a64(payload);
    rec.append(reinterpret_cast<const char*>(&band), 8).append(reinterpret_cast<const char*>(&len), 8);
    rec += payload;
    rec.append(reinterpret_cast<const char*>(&sum), 8);
    writeAll(rec);
  }
  ~Checkpoint() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  static constexpr const char* kMagic = "spheresample-checkpoint 2 ";
  static constexpr size_t kMaxHeader = 1 << 16;
  // The header names every identifying setting, so a checkpoint of another render is refused
  // naming the settings that differ.
  void checkHeader(const std::string& header) const {
    if (header.rfind("spheresample-checkpoint 1 ", 0) == 0)
      throw std::runtime_error("--checkpoint " + path_ + ": written by an earlier version of render (checkpoint format "
                               "1, whose key names no setting, so it cannot be matched to this render); remove it or "
                               "give another file to start afresh");
    if (header.rfind(kMagic, 0) != 0)
      throw std::runtime_error("--checkpoint " + path_ + ": not a render checkpoint (first line " +
                               quotedForMessage(header, 60) + ")");
    const std::string theirs = header.substr(std::strlen(kMagic));
    if (theirs != key_)
      throw std::runtime_error("--checkpoint " + path_ + ": made for other settings or another scene (" +
                               keyDifference(theirs, key_) + "); remove it or give another file to start afresh");
  }
  void writeAll(const std::string& s) {
    if (::write(fd_, s.data(), s.size()) != ssize_t(s.size()) || ::fsync(fd_) != 0)
      throw std::runtime_error("--checkpoint " + path_ + ": write failed: " + std::strerror(errno));
  }
  std::string path_, key_;
  size_t good_ = 0;
  int fd_ = -1;
};

std::string fmtDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Everything that determines the pixels (threads and ranks do not), as the checkpoint's key:
// the scene, the render's identity (render::renderIdentity) and the band height.
std::string checkpointKey(const render::Scene& scene, const render::RenderSettings& st, int w, int h) {
  return "sceneHash=" + render::sceneHashOf(scene) + ";" + render::identityText(render::renderIdentity(st, w, h), ";") +
         ";bands=" + std::to_string(kBandRows);
}

// The bands of this render: those a checkpoint already holds (rank 0), and those that remain,
// which rank 0 tells every rank (an error ends the job).
struct BandPlan {
  std::map<int64_t, Band> bands;
  std::unique_ptr<Checkpoint> ckpt;
  std::vector<int64_t> todo;
};

BandPlan planBands(const std::string& checkpoint, const std::string& key, int nBands) {
  BandPlan p;
  std::string todoMsg;
  if (isRoot()) {
    if (!checkpoint.empty()) {
      p.ckpt = std::make_unique<Checkpoint>(checkpoint, key);
      p.bands = p.ckpt->load(nBands);
      p.ckpt->open();
      if (!p.bands.empty())
        std::fprintf(stderr, "render: checkpoint %s: %zu of %d bands already done\n", checkpoint.c_str(),
                     p.bands.size(), nBands);
    }
    Writer wr;
    for (int64_t b = 0; b < nBands; ++b)
      if (!p.bands.count(b)) wr.put(b);
    todoMsg = wr.bytes;
  }
  todoMsg = broadcast(todoMsg);
  p.todo.resize(todoMsg.size() / sizeof(int64_t));
  if (!todoMsg.empty()) std::memcpy(p.todo.data(), todoMsg.data(), todoMsg.size());
  return p;
}

Band bandOf(render::RenderOutput&& o) {
  return {std::move(o.image.rgb), std::move(o.variance.rgb), o.stats.paths, o.stats.rays, o.stats.nonFinite,
          o.stats.seconds, o.stats.cpuSeconds, o.stats.partial, std::move(o.nonFiniteSamples),
          std::move(o.metadata), o.sceneHash, o.effectsSummary, o.variant};
}

// The whole image as one band, and back (the broadcast of a render every rank needs).
Band wholeBand(const render::RenderOutput& out) {
  return {out.image.rgb, out.variance.rgb, out.stats.paths, out.stats.rays, out.stats.nonFinite,
          out.stats.seconds, out.stats.cpuSeconds, out.stats.partial, out.nonFiniteSamples,
          out.metadata, out.sceneHash, out.effectsSummary, out.variant};
}

render::RenderOutput outputOf(const Band& all, int w, int h) {
  render::RenderOutput out;
  out.image = {w, h, all.rgb, {}};
  out.variance = {w, h, all.var, {}};
  out.stats.paths = all.paths, out.stats.rays = all.rays, out.stats.nonFinite = all.nonFinite;
  out.stats.seconds = all.seconds, out.stats.cpuSeconds = all.cpuSeconds, out.stats.partial = all.partial;
  out.nonFiniteSamples = all.bad;
  out.metadata = all.metadata;
  out.sceneHash = all.sceneHash, out.effectsSummary = all.effectsSummary, out.variant = all.variant;
  return out;
}

// Rank 0: the bands' pixels and counts in one image; the first 32 non-finite samples in (y, x,
// sample) order, the same list for any split. Returns the last band (for the metadata), or null.
const Band* assemble(const std::map<int64_t, Band>& bands, int w, int h, render::RenderOutput& out) {
  out.image.width = out.variance.width = w;
  out.image.height = out.variance.height = h;
  out.image.rgb.assign(size_t(w) * h * 3, 0.0f);
  out.variance.rgb.assign(size_t(w) * h * 3, 0.0f);
  const Band* any = nullptr;
  for (const auto& [b, band] : bands) {
    const size_t off = size_t(b) * kBandRows * size_t(w) * 3;
    if (band.rgb.size() != band.var.size() || off + band.rgb.size() > out.image.rgb.size())
      throw std::runtime_error("distributed render: band " + std::to_string(b) + " has the wrong size");
    std::copy(band.rgb.begin(), band.rgb.end(), out.image.rgb.begin() + std::ptrdiff_t(off));
    std::copy(band.var.begin(), band.var.end(), out.variance.rgb.begin() + std::ptrdiff_t(off));
    out.stats.paths += band.paths, out.stats.rays += band.rays, out.stats.nonFinite += band.nonFinite;
    out.stats.cpuSeconds += band.cpuSeconds;
    out.nonFiniteSamples.insert(out.nonFiniteSamples.end(), band.bad.begin(), band.bad.end());
    any = &band;
  }
  std::sort(out.nonFiniteSamples.begin(), out.nonFiniteSamples.end(), [](const auto& a, const auto& b) {
    return std::tie(a.y, a.x, a.sample) < std::tie(b.y, b.x, b.sample);
  });
  if (out.nonFiniteSamples.size() > 32) out.nonFiniteSamples.resize(32);
  return any;
}

// The metadata of the whole render: a band's (the settings are the same in every band), or, when
// none finished, that of an empty render; with the whole render's time and counts.
void wholeMetadata(const render::Scene& scene, const render::RenderSettings& st, const Band* any,
                   render::RenderOutput& out) {
  if (any) {
    out.metadata = any->metadata;
    out.sceneHash = any->sceneHash, out.effectsSummary = any->effectsSummary, out.variant = any->variant;
  } else {  // cancelled before any band finished: the metadata of an empty render
    render::RenderSettings s = st;
    s.rowBegin = 0, s.rowEnd = 1;
    const std::atomic<bool> stop{true};
    render::RenderOutput o = render::render(scene, s, &stop);
    out.metadata = o.metadata;
    out.sceneHash = o.sceneHash, out.effectsSummary = o.effectsSummary, out.variant = o.variant;
  }
  auto& md = out.metadata;
  md["renderSeconds"] = fmtDouble(out.stats.seconds);
  md["renderCpuSeconds"] = fmtDouble(out.stats.cpuSeconds);  // summed over the ranks
  md["partial"] = out.stats.partial ? "true" : "false";
  md["paths"] = std::to_string(out.stats.paths);
  md["rays"] = std::to_string(out.stats.rays);
  md["nonFinite"] = std::to_string(out.stats.nonFinite);
}

}  // namespace

render::RenderOutput renderDistributed(const render::Scene& scene, const render::RenderSettings& st,
                                       const std::atomic<bool>* cancel, std::function<void(double)> progress,
                                       const std::string& checkpoint, bool everywhere) {
  if (st.debugX >= 0) {  // one traced pixel: no work to share
    if (!checkpoint.empty()) throw std::runtime_error("--checkpoint and --debug-pixel do not combine");
    return render::render(scene, st, cancel, std::move(progress));
  }
  if (size() == 1 && checkpoint.empty()) return render::render(scene, st, cancel, std::move(progress));
  if (st.rowEnd > 0) throw std::invalid_argument("distributed render: the row range is chosen by the band split");
  const int w = st.width > 0 ? st.width : render::sceneWidth(scene);
  const int h = st.height > 0 ? st.height : render::sceneHeight(scene);
  const int nBands = (h + kBandRows - 1) / kBandRows;
  // Known names only in a checkpoint's header (which names them): the render would refuse others.
  if (!checkpoint.empty()) (void)findMethod(st.sampler), (void)findGenerator(st.rng);
  const auto t0 = std::chrono::steady_clock::now();
  BandPlan plan = planBands(checkpoint, checkpointKey(scene, st, w, h), nBands);

  const size_t restored = plan.bands.size();
  uint64_t resumedPaths = 0, resumedRays = 0;
  for (const auto& kv : plan.bands) resumedPaths += kv.second.paths, resumedRays += kv.second.rays;
  const uint64_t bytes0 = bytesExchanged();
  size_t done = restored;
  bool anyPartial = false;
  const size_t received = farm(
      plan.todo,
      [&](int64_t b) {
        render::RenderSettings s = st;
        s.rowBegin = int(b) * kBandRows;
        s.rowEnd = std::min(h, s.rowBegin + kBandRows);
        return encode(bandOf(render::render(scene, s, cancel)));
      },
      [&](int64_t b, const std::string& bytes) {
        Band band = decode(bytes);
        if (band.partial) anyPartial = true;
        else if (plan.ckpt) plan.ckpt->append(b, bytes);
        plan.bands[b] = std::move(band);
        ++done;
        if (progress) progress(double(done) / nBands);
      },
      cancel);

  if (!isRoot()) {
    render::RenderOutput out;
    if (everywhere) out = outputOf(decode(broadcast(std::string())), w, h);
    else out.stats.partial = cancel && cancel->load();
    return out;
  }
  render::RenderOutput out;
  // On rank 0: complete exactly when every band is there, whole.
  out.stats.partial = anyPartial || received + restored < size_t(nBands);
  const Band* any = assemble(plan.bands, w, h, out);
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.resumedPaths = resumedPaths, out.stats.resumedRays = resumedRays;
  wholeMetadata(scene, st, any, out);
  if (size() > 1) {
    out.metadata["ranks"] = std::to_string(size());
    const double moved = double(bytesExchanged() - bytes0);
    std::fprintf(stderr, "render: %d ranks, %zu bands rendered, %.3f MB exchanged by rank 0 (%.1f bytes per pixel)\n",
                 size(), size_t(received), moved / 1e6, moved / (double(w) * h));
  }
  if (everywhere) (void)broadcast(encode(wholeBand(out)));
  return out;
}

}  // namespace sph::mpi
