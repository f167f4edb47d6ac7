#include "tools/study/store.h"


#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "common/files.h"
#include "common/hash.h"
#include "common/strings.h"

namespace sph::conv {
namespace {

using sph::fmtDouble;

std::string quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

template <class T>
T parseInt(const std::string& s, const std::string& col, const std::string& where) {
  T v{};
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw std::invalid_argument(where + ": column '" + col + "': not an integer: '" + s + "'");
  return v;
}

double parseDouble(const std::string& s, const std::string& col, const std::string& where) {
  if (s.empty()) throw std::invalid_argument(where + ": column '" + col + "' is empty");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE)
    throw std::invalid_argument(where + ": column '" + col + "': not a number: '" + s + "'");
  return v;
}

std::string headerLine() {
  std::string h;
  for (const std::string& c : csvColumns()) {
    if (!h.empty()) h += ',';
    h += c;
  }
  return h;
}

}  // namespace

std::string RunKey::str() const {
  std::ostringstream os;
  os << sceneHash << '|' << sampler << '|' << rng << '|' << spp << '|' << seed << '|' << width << 'x' << height
     << '|' << maxDepth << '|' << integrator << '|' << effects << '|' << reference << '|' << code;
  return os.str();
}

const std::vector<std::string>& csvColumns() {
  static const std::vector<std::string> cols = {
      "key",     "scene",     "scene_hash", "sampler",   "rng",      "spp",         "seed",     "width",
      "height",  "max_depth", "integrator", "effects",   "reference", "code", "threads",    "rmse",     "rel_mse",
      "mse",     "mean",      "seconds",    "cpu_seconds", "paths",     "rays",     "paths_per_s", "non_finite", "dn",
      "dn_n",    "dn_domain", "image"};
  return cols;
}

std::string toCsvLine(const RunRow& r) {
  const RunKey& k = r.key;
  const std::vector<std::string> f = {
      k.str(), r.scene, k.sceneHash, k.sampler, k.rng, std::to_string(k.spp), std::to_string(k.seed),
      std::to_string(k.width), std::to_string(k.height), std::to_string(k.maxDepth), k.integrator, k.effects,
      k.reference, k.code, std::to_string(r.threads), fmtDouble(r.rmse), fmtDouble(r.relMse), fmtDouble(r.mse),
      fmtDouble(r.mean), fmtDouble(r.seconds), fmtDouble(r.cpuSeconds), std::to_string(r.paths), std::to_string(r.rays),
      fmtDouble(r.pathsPerSec), std::to_string(r.nonFinite), fmtDouble(r.dn), std::to_string(r.dnN), r.dnDomain,
      r.image};
  std::string line;
  for (size_t i = 0; i < f.size(); ++i) {
    if (i) line += ',';
    line += quote(f[i]);
  }
  return line + "\n";
}

std::vector<std::string> splitCsvLine(const std::string& line, const std::string& where) {
  std::vector<std::string> out;
  std::string cur;
  bool inQuotes = false, wasQuoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (inQuotes) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          inQuotes = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      if (!cur.empty() || wasQuoted) throw std::invalid_argument(where + ": stray quote in field");
      inQuotes = wasQuoted = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
      wasQuoted = false;
    } else {
      if (wasQuoted) throw std::invalid_argument(where + ": text after closing quote");
      cur += c;
    }
  }
  if (inQuotes) throw std::invalid_argument(where + ": unterminated quoted field");
  out.push_back(std::move(cur));
  return out;
}

RunRow fromCsvFields(const std::vector<std::string>& f, const std::string& where) {
  const auto& cols = csvColumns();
  if (f.size() != cols.size())
    throw std::invalid_argument(where + ": " + std::to_string(f.size()) + " fields, expected " +
                                std::to_string(cols.size()));
  RunRow r;
  size_t i = 0;
  auto next = [&]() -> const std::string& { return f[i++]; };
  auto col = [&]() -> const std::string& { return cols[i - 1]; };
  const std::string& key = next();
  r.scene = next();
  r.key.sceneHash = next();
  r.key.sampler = next();
  r.key.rng = next();
  r.key.spp = parseInt<int>(next(), col(), where);
  r.key.seed = parseInt<uint64_t>(next(), col(), where);
  r.key.width = parseInt<int>(next(), col(), where);
  r.key.height = parseInt<int>(next(), col(), where);
  r.key.maxDepth = parseInt<int>(next(), col(), where);
  r.key.integrator = next();
  r.key.effects = next();
  r.key.reference = next();
  r.key.code = next();
  r.threads = parseInt<int>(next(), col(), where);
  r.rmse = parseDouble(next(), col(), where);
  r.relMse = parseDouble(next(), col(), where);
  r.mse = parseDouble(next(), col(), where);
  r.mean = parseDouble(next(), col(), where);
  r.seconds = parseDouble(next(), col(), where);
  r.cpuSeconds = parseDouble(next(), col(), where);
  r.paths = parseInt<uint64_t>(next(), col(), where);
  r.rays = parseInt<uint64_t>(next(), col(), where);
  r.pathsPerSec = parseDouble(next(), col(), where);
  r.nonFinite = parseInt<uint64_t>(next(), col(), where);
  r.dn = parseDouble(next(), col(), where);
  r.dnN = parseInt<int>(next(), col(), where);
  r.dnDomain = next();
  r.image = next();
  if (key != r.key.str())
    throw std::invalid_argument(where + ": key column '" + key + "' does not match the row's fields ('" +
                                r.key.str() + "')");
  return r;
}

std::string referenceCacheKey(const std::string& sceneHash, int width, int height, int maxDepth,
                              const std::string& integrator, const std::string& effects, const std::string& renderId) {
  return sceneHash + "|" + std::to_string(width) + "x" + std::to_string(height) + "|" + std::to_string(maxDepth) +
         "|" + integrator + "|" + effects + "|" + renderId;
}

std::string referenceCacheStem(const std::string& label, const std::string& cacheKey) {
  return label + "-" + hex64(fnv1a64(cacheKey), 12);
}

RunsCsvText parseRunsCsv(const std::string& content, const std::string& name) {
  RunsCsvText out;
  out.completeBytes = content.size();
  if (!content.empty() && content.back() != '\n') {
    const size_t cut = content.rfind('\n');
    out.completeBytes = cut == std::string::npos ? 0 : cut + 1;  // npos: even the header is incomplete
    out.tornLine = size_t(std::count(content.begin(), content.end(), '\n')) + 1;
  }
  std::istringstream lines(content.substr(0, out.completeBytes));
  std::string line;
  size_t lineNo = 0;
  std::unordered_set<std::string> seen;
  while (std::getline(lines, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineNo == 1) {
      out.hasHeader = true;
      out.headerMatches = line == headerLine();
      if (!out.headerMatches) return out;
      continue;
    }
    if (line.empty()) continue;
    const std::string where = name + ":" + std::to_string(lineNo);
    try {
      RunRow row = fromCsvFields(splitCsvLine(line, where), where);
      if (seen.insert(row.key.str()).second) out.rows.push_back(std::move(row));
      else ++out.duplicates;
    } catch (const std::invalid_argument& e) {
      out.malformed.push_back(e.what());
    }
  }
  return out;
}

std::string csvHeaderLine() { return headerLine(); }

CsvStore::CsvStore(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  if (!fs::exists(path_)) {
    if (fs::path(path_).has_parent_path()) fs::create_directories(fs::path(path_).parent_path());
    writeFileAtomically(path_, headerLine() + "\n");
    return;
  }
  const std::string content = readFile(path_);
  if (content.empty()) {
    writeFileAtomically(path_, headerLine() + "\n");
    return;
  }
  RunsCsvText text = parseRunsCsv(content, path_);
  if (text.hasHeader && !text.headerMatches)
    throw std::runtime_error(path_ + ":1: header does not match this tool's columns (expected '" + headerLine() +
                             "'); use another --out directory or remove the file");
  if (!text.malformed.empty()) throw std::runtime_error("malformed row: " + text.malformed.front());
  droppedTorn_ = text.tornLine ? 1 : 0;
  droppedDup_ = text.duplicates;
  rows_ = std::move(text.rows);
  for (size_t i = 0; i < rows_.size(); ++i) index_.emplace(rows_[i].key.str(), i);
  // A torn append is dropped by rewriting the file without it; a file without a header gets one.
  if (!text.hasHeader) writeFileAtomically(path_, headerLine() + "\n");
  else if (text.tornLine) writeFileAtomically(path_, content.substr(0, text.completeBytes));
}

void CsvStore::append(const RunRow& row) {
  const std::string k = row.key.str();
  if (index_.count(k)) throw std::invalid_argument("run '" + k + "' is already in " + path_);
  appendDurably(path_, toCsvLine(row));
  index_.emplace(k, rows_.size());
  rows_.push_back(row);
}

std::vector<RunKey> pendingRuns(const CsvStore& store, const std::vector<RunKey>& plan) {
  std::vector<RunKey> out;
  std::unordered_set<std::string> seen;
  for (const RunKey& k : plan) {
    const std::string s = k.str();
    if (store.has(s) || !seen.insert(s).second) continue;
    out.push_back(k);
  }
  return out;
}

size_t runPending(CsvStore& store, const std::vector<RunKey>& plan, const RunFn& run) {
  const std::vector<RunKey> todo = pendingRuns(store, plan);
  size_t done = 0;
  for (size_t i = 0; i < todo.size(); ++i) {
    RunRow row = run(todo[i], i, todo.size());
    if (row.key.str() != todo[i].str())
      throw std::logic_error("run function returned a row for '" + row.key.str() + "' instead of '" +
                             todo[i].str() + "'");
    store.append(row);
    ++done;
  }
  return done;
}

}  // namespace sph::conv
