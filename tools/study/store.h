// The study's CSV: one row per finished run, appended as it finishes, so an interrupted study
// resumes by skipping every key already present.
//
// Append safety: each row is one write(2) of the whole line on an O_APPEND descriptor followed by
// fsync, so a crash leaves at most one torn last line; loading drops a torn last line (one without
// its newline) and rewrites the file without it (common/files.h: temporary file + rename) before
// appending again.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

namespace sph::conv {

// Everything that determines a run's image (and its reference). Threads are not part of it: the
// renderer is deterministic for any thread count.
struct RunKey {
  std::string sceneHash, sampler, rng;
  int spp = 0;
  uint64_t seed = 0;
  int width = 0, height = 0, maxDepth = 0;
  std::string integrator, effects;
  std::string reference;  // identity of the reference the errors are measured against
  std::string code;       // identity of the renderer + sampler code that made the image
  // "hash|sampler|rng|spp|seed|WxH|depth|integrator|effects|reference|code"
  std::string str() const;
};

struct RunRow {
  RunKey key;
  std::string scene;        // scene path or name as given (for the report)
  int threads = 0;
  double rmse = 0, relMse = 0, mse = 0;
  double mean = 0;          // mean of all image values (a quick sanity column)
  double seconds = 0;       // render wall time reported by the renderer
  double cpuSeconds = 0;    // process CPU time (user + system, all threads) spent in the render
  uint64_t paths = 0, rays = 0, nonFinite = 0;
  double pathsPerSec = 0;
  double dn = 0;            // D(N') of the sampler's direction set
  int dnN = 0;              // N' = smallest full set size >= spp
  std::string dnDomain;     // "hemisphere" | "sphere"
  std::string image;        // run image, relative to the study directory ("" if not kept)
};

// Column names, in file order.
const std::vector<std::string>& csvColumns();
std::string toCsvLine(const RunRow& row);  // with trailing '\n'
// Parse one line (without newline); throws std::invalid_argument naming `where` on error.
RunRow fromCsvFields(const std::vector<std::string>& fields, const std::string& where);
// Split one CSV line, honouring double-quoted fields ("" escapes a quote).
std::vector<std::string> splitCsvLine(const std::string& line, const std::string& where);

// The rendered reference's cache: its key (everything that determines the reference image) and
// the file stem "LABEL-HASH" of its EXRs in the reference folder. `renderId` is the part of the
// run key's reference after "render:".
std::string referenceCacheKey(const std::string& sceneHash, int width, int height, int maxDepth,
                              const std::string& integrator, const std::string& effects, const std::string& renderId);
std::string referenceCacheStem(const std::string& label, const std::string& cacheKey);

// A runs.csv's text as read, without changing the file: the store (which then repairs the file)
// and the study page (which only reads it) share it. A last line without its newline is a torn
// append and is left out; reading stops at a header of another column layout.
struct RunsCsvText {
  bool hasHeader = false;      // a complete first line is there
  bool headerMatches = false;  // ... and it names this tool's columns
  size_t tornLine = 0;         // line number of the torn last line (0: none)
  size_t completeBytes = 0;    // bytes of the complete lines (the file without its torn line)
  std::vector<RunRow> rows;    // the first row of each key, in file order
  size_t duplicates = 0;       // later rows of a key already read
  std::vector<std::string> malformed;  // one message per malformed row, naming "NAME:LINE"
};
RunsCsvText parseRunsCsv(const std::string& content, const std::string& name);
// The header line of csvColumns(), without its newline.
std::string csvHeaderLine();

class CsvStore {
 public:
  // Opens (creating with a header if absent) and loads `path`. Throws std::runtime_error with the
  // file and line on a malformed row or a header from another column layout.
  explicit CsvStore(std::string path);
  bool has(const std::string& key) const { return index_.count(key) != 0; }
  const std::vector<RunRow>& rows() const { return rows_; }
  // Appends one row; throws std::invalid_argument if its key is already present.
  void append(const RunRow& row);
  // Lines dropped while loading: a torn last line, and later duplicates of a key.
  size_t droppedTorn() const { return droppedTorn_; }
  size_t droppedDuplicates() const { return droppedDup_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<RunRow> rows_;
  std::unordered_map<std::string, size_t> index_;
  size_t droppedTorn_ = 0, droppedDup_ = 0;
};

// Runs, in plan order, every key of `plan` that `store` does not hold yet, appending each row as
// soon as `run` returns it (so an exception or a kill loses at most the run in progress). `run`
// gets the key, the index of this run among the pending ones and their count. A key listed twice
// in the plan runs once. Returns the number of runs executed.
using RunFn = std::function<RunRow(const RunKey& key, size_t pendingIndex, size_t pendingCount)>;
std::vector<RunKey> pendingRuns(const CsvStore& store, const std::vector<RunKey>& plan);
size_t runPending(CsvStore& store, const std::vector<RunKey>& plan, const RunFn& run);

}  // namespace sph::conv
