// Scene loading: JSON scene files (nlohmann-json) and OBJ/MTL models (tinyobjloader), with
// errors that name file:line. Format and input limits documented in docs/renderer.md.
#include <fcntl.h>
#include <sys/stat.h>
#include <tiny_obj_loader.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "common/hash.h"
#include "samplers/hash.h"
#include "renderer/readers/pbrt_scene.h"
#include "renderer/scene.h"

namespace sph::render {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void failAt(const std::string& file, int line, const std::string& msg) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + msg);
}
[[noreturn]] void failFile(const std::string& file, const std::string& msg) {
  throw std::runtime_error(file + ": " + msg);
}

// A token of the input, quoted for a message: at most 40 bytes, bytes outside printable ASCII as
// \xNN, so no message carries control characters or a megabyte-long name.
std::string shown(std::string_view s) {
  std::string r = "'";
  const size_t n = std::min<size_t>(s.size(), 40);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      r += char(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      r += b;
    }
  }
  if (s.size() > n) r += "...";
  return r + "'";
}

std::string fmtNum(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Size caps of the text inputs (docs/renderer.md, "Input limits"). Geometry beyond a few hundred
// triangles belongs in OBJ files, so the JSON cap is lower.
constexpr uint64_t kMaxJsonBytes = uint64_t(64) << 20;
constexpr uint64_t kMaxObjBytes = uint64_t(1) << 30;
constexpr uint64_t kMaxMtlBytes = uint64_t(16) << 20;
constexpr int kMaxJsonDepth = 64;       // the format itself needs 5 levels
constexpr size_t kMaxFaceVertices = 64;  // polygon triangulation costs O(n^2) per face
constexpr size_t kMaxWarningsPerFile = 20;

// Reads a whole text input. Only regular files are read (a directory, FIFO, device or socket is
// refused by what it is, before any byte is read: /dev/zero or a FIFO would never end), at most
// `cap` bytes. A UTF-8 byte-order mark is dropped; UTF-16/32 text and NUL bytes are refused (both
// parsers would read them differently and neither as the user meant).
std::string readText(const std::string& path, const char* what, const char* article, uint64_t cap) {
  const std::string aWhat = std::string(article) + " " + what;
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) failFile(path, std::string("cannot open ") + what + ": " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) failFile(path, std::string("cannot stat ") + what + ": " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) failFile(path, "is a directory (expected " + aWhat + ")");
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISCHR(st.st_mode) ? "a character device"
                       : S_ISBLK(st.st_mode) ? "a block device" : S_ISSOCK(st.st_mode) ? "a socket" : "a special file";
    failFile(path, std::string("is ") + kind + " (expected " + aWhat + "; only regular files are read)");
  }
  if (uint64_t(st.st_size) > cap)
    failFile(path, std::string(what) + " is " + std::to_string(st.st_size) + " bytes; the limit is " +
                       std::to_string(cap) + " bytes");
  std::string s(size_t(st.st_size), '\0');
  size_t got = 0;
  while (true) {  // the file may change while read: never past the cap
    if (got == s.size()) {
      if (s.size() > cap) failFile(path, std::string(what) + " grew beyond the limit of " + std::to_string(cap) + " bytes while read");
      s.resize(std::min<uint64_t>(cap + 1, s.size() + 65536));
    }
    const ssize_t n = ::read(fd, s.data() + got, s.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) failFile(path, std::string("cannot read ") + what + ": " + std::strerror(errno));
    if (n == 0) break;
    got += size_t(n);
  }
  s.resize(got);
  if (s.size() > cap) failFile(path, std::string(what) + " is larger than the limit of " + std::to_string(cap) + " bytes");
  if (s.size() >= 2 && ((s[0] == '\xff' && s[1] == '\xfe') || (s[0] == '\xfe' && s[1] == '\xff')))
    failFile(path, std::string(what) + " is UTF-16 or UTF-32 text; save it as UTF-8");
  if (s.size() >= 3 && s.compare(0, 3, "\xef\xbb\xbf") == 0) s.erase(0, 3);
  if (const size_t z = s.find('\0'); z != std::string::npos)
    failAt(path, 1 + int(std::count(s.begin(), s.begin() + long(z), '\n')),
           std::string("NUL byte: not a text file (") + what + " must be UTF-8 text)");
  return s;
}

uint64_t hashBytes(uint64_t h, const std::string& s) {
  // FNV-1a over the bytes, folded through splitmix so the digest mixes well.
  const uint64_t f = sph::fnv1a64(s);
  return sph::mix64(h ^ f ^ sph::mix64(s.size()));
}

// ---------------------------------------------------------------- JSON structure

// Before nlohmann-json sees the text: nesting depth (capped, so no recursion anywhere can run
// deep) and numbers a double cannot hold (nlohmann reports those without a position).
void prescanJson(const std::string& file, const std::string& t) {
  int depth = 0, line = 1;
  for (size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      for (++i; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\') ++i;
        else if (t[i] == '\n') ++line;
      }
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth)
        failAt(file, line, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (the limit)");
    } else if (c == '}' || c == ']') {
      --depth;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      size_t j = i;
      while (j < t.size() && std::strchr("+-.eE0123456789", t[j]) && t[j] != '\0') ++j;
      const std::string tok = t.substr(i, j - i);
      if (std::isinf(std::strtod(tok.c_str(), nullptr)))
        failAt(file, line, "number " + shown(tok) + " is too large for a double");
      i = j - 1;
    }
  }
}

// Positions of JSON values: nlohmann-json keeps none, so this walks the (already validated) text
// iteratively — memory is the current path, never the document — and reports where the value at
// a JSON pointer ("/materials/white/diffuse", keys unescaped) starts (for a member: its key's
// line). A pointer that does not exist reports its deepest existing ancestor. The constructor's
// walk also finds duplicate keys (nlohmann-json would silently keep the last).
class LineMap {
 public:
  LineMap(std::string file, const std::string& text) : file_(std::move(file)), t_(text) {
    walk(true, [](const std::string&, int) { return false; });
  }
  int line(const std::string& ptr) const {
    int best = 1;
    walk(false, [&](const std::string& p, int ln) {
      if (p == ptr) {
        best = ln;
        return true;
      }
      if (ptr.size() > p.size() && ptr.compare(0, p.size(), p) == 0 && ptr[p.size()] == '/') best = ln;
      return false;
    });
    return best;
  }

 private:
  std::string file_;
  const std::string& t_;

  // JSON string at t_[i] (the opening quote), decoded; i ends after the closing quote.
  std::string str(size_t& i) const {
    std::string out;
    auto hex4 = [&](size_t at) {
      unsigned v = 0;
      for (size_t k = at; k < at + 4 && k < t_.size(); ++k) {
        const char h = t_[k];
        v = v * 16 + unsigned(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
      }
      return v;
    };
    auto utf8 = [&](unsigned cp) {
      if (cp < 0x80) {
        out += char(cp);
      } else if (cp < 0x800) {
        out += char(0xc0 | (cp >> 6)), out += char(0x80 | (cp & 0x3f));
      } else if (cp < 0x10000) {
        out += char(0xe0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3f)), out += char(0x80 | (cp & 0x3f));
      } else {
        out += char(0xf0 | (cp >> 18)), out += char(0x80 | ((cp >> 12) & 0x3f));
        out += char(0x80 | ((cp >> 6) & 0x3f)), out += char(0x80 | (cp & 0x3f));
      }
    };
    ++i;
    while (i < t_.size() && t_[i] != '"') {
      if (t_[i] != '\\') {
        out += t_[i++];
        continue;
      }
      const char e = i + 1 < t_.size() ? t_[i + 1] : '\\';
      i += 2;
      if (e == 'u') {
        unsigned cp = hex4(i);
        i += 4;
        if (cp >= 0xd800 && cp < 0xdc00 && i + 6 <= t_.size() && t_[i] == '\\' && t_[i + 1] == 'u') {
          cp = 0x10000 + ((cp - 0xd800) << 10) + (hex4(i + 2) - 0xdc00);
          i += 6;
        }
        utf8(cp);
      } else {
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
      }
    }
    ++i;
    return out;
  }

  // Calls visit(pointer, line) for every value in document order; stops when it returns true.
  template <class Visit>
  void walk(bool checkDuplicates, Visit visit) const {
    struct Frame {
      bool object;
      size_t ptrLen;
      long index = 0;
      std::map<std::string, int> keys;  // key -> line (duplicate check only)
    };
    std::vector<Frame> stack;
    std::string ptr;
    size_t i = 0;
    int line = 1;
    auto ws = [&] {
      while (i < t_.size() && std::isspace(static_cast<unsigned char>(t_[i]))) {
        if (t_[i] == '\n') ++line;
        ++i;
      }
    };
    ws();
    if (visit(ptr, line)) return;
    bool needValue = true;
    while (true) {
      if (needValue) {
        ws();
        if (i >= t_.size()) return;
        const char c = t_[i];
        if (c == '{' || c == '[') {
          stack.push_back({c == '{', ptr.size(), 0, {}});
          ++i;
        } else if (c == '"') {
          (void)str(i);
        } else {
          while (i < t_.size() && !std::strchr(",}] \t\r\n", t_[i])) ++i;
        }
        needValue = false;
      }
      if (stack.empty()) return;
      Frame& f = stack.back();
      ws();
      if (i >= t_.size()) return;
      const char c = t_[i];
      if (c == ',') {
        ++i;
        continue;
      }
      if (c == '}' || c == ']') {
        ++i;
        ptr.resize(f.ptrLen);
        stack.pop_back();
        continue;
      }
      ptr.resize(f.ptrLen);
      int at = line;
      if (f.object) {
        const std::string key = str(i);
        ws();
        ++i;  // ':'
        if (checkDuplicates) {
          auto [it, fresh] = f.keys.emplace(key, at);
          if (!fresh)
            failAt(file_, at, "duplicate key " + shown(key) + " (first at line " + std::to_string(it->second) + ")");
        }
        ptr += '/';
        ptr += key;
      } else {
        ws();
        at = line;
        ptr += '/';
        ptr += std::to_string(f.index++);
      }
      if (visit(ptr, at)) return;
      needValue = true;
    }
  }
};

// "/materials/white/diffuse/0" -> "'materials/white/diffuse/0'": the key a message names.
std::string keyOf(const std::string& ptr) { return shown(ptr.empty() ? std::string("(root)") : ptr.substr(1)); }

class JsonCtx {
 public:
  JsonCtx(std::string file, const LineMap& lines) : file_(std::move(file)), lines_(lines) {}
  [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const {
    failAt(file_, lines_.line(ptr), msg);
  }
  void allowKeys(const json& j, const std::string& ptr, std::initializer_list<const char*> keys,
                 const char* what) const {
    if (!j.is_object()) fail(ptr, std::string(what) + " must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* k : keys) ok |= it.key() == k;
      if (!ok) {
        std::string valid;
        for (const char* k : keys) valid += std::string(valid.empty() ? "" : ", ") + k;
        fail(ptr + "/" + it.key(), "unknown " + std::string(what) + " parameter " + shown(it.key()) + " (valid: " + valid + ")");
      }
    }
  }
  float num(const json& j, const std::string& ptr, float lo = -INFINITY, float hi = INFINITY) const {
    if (!j.is_number()) fail(ptr, keyOf(ptr) + ": expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || !std::isfinite(float(v)))
      fail(ptr, keyOf(ptr) + ": " + fmtNum(v) + " is not finite as a 32-bit float (the renderer's type)");
    if (float(v) < lo || float(v) > hi)
      fail(ptr, keyOf(ptr) + ": " + fmtNum(v) + " is out of range [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
    return float(v);
  }
  int integer(const json& j, const std::string& ptr, int lo, int hi) const {
    if (!j.is_number_integer()) fail(ptr, keyOf(ptr) + ": expected an integer");
    if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(INT64_MAX))
      fail(ptr, keyOf(ptr) + ": out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const auto v = j.get<int64_t>();
    if (v < lo || v > hi)
      fail(ptr, keyOf(ptr) + ": " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
  }
  V3 vec(const json& j, const std::string& ptr, float lo = -INFINITY, float hi = INFINITY) const {
    if (j.is_number()) {  // a single number means a grey colour / uniform vector
      const float v = num(j, ptr, lo, hi);
      return V3(v);
    }
    if (!j.is_array() || j.size() != 3) fail(ptr, keyOf(ptr) + ": expected an array of 3 numbers");
    return {num(j[0], ptr + "/0", lo, hi), num(j[1], ptr + "/1", lo, hi), num(j[2], ptr + "/2", lo, hi)};
  }
  std::string string(const json& j, const std::string& ptr) const {
    if (!j.is_string()) fail(ptr, keyOf(ptr) + ": expected a string");
    return j.get<std::string>();
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  const LineMap& lines_;
};

// ---------------------------------------------------------------- material rules

// Largest radiance, emission or intensity component accepted. The renderer works in float
// (FLT_MAX ~ 3.4e38) and multiplies an emitted value by throughput, geometry terms and inverse
// pdfs, and sums components for light selection; at 1e12 those products keep more than 20 orders
// of magnitude of headroom for scenes within the supported scale (coordinates up to 1e5). Larger
// values overflowed to inf and rendered black.
constexpr float kMaxEmitted = 1e12f;

// One set of rules for every material, whatever file it came from: checked on the float values
// the renderer uses. fail(field, message) reports at the field's source (JSON key or MTL line).
enum class Field { Diffuse, Translucent, Glossy, Roughness, Mirror, Ior, Tint, Emission, Whole };
using FieldFail = std::function<void(Field, const std::string&)>;

void checkMaterial(const Material& m, const FieldFail& fail) {
  auto range = [&](Field f, V3 v, float lo, float hi, const char* what) {
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(v[c]) || v[c] < lo || v[c] > hi)
        fail(f, std::string(what) + " component " + fmtNum(v[c]) + " is out of range [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
  };
  range(Field::Diffuse, m.diffuse, 0, 1, "diffuse");
  range(Field::Translucent, m.translucent, 0, 1, "translucent");
  range(Field::Glossy, m.glossy, 0, 1, "glossy");
  range(Field::Mirror, m.mirror, 0, 1, "mirror");
  range(Field::Tint, m.tint, 0, 1, "tint");
  range(Field::Emission, m.emission, 0, kMaxEmitted, "emission");
  if (!isBlack(m.glossy) && !(m.alpha >= 1e-3f && m.alpha <= 1.0f))
    fail(Field::Roughness, "GGX roughness " + fmtNum(m.alpha) + " is out of range [0.001, 1]");
  if (m.dielectric && !(m.ior >= 0.25f && m.ior <= 4.0f))
    fail(Field::Ior, "index of refraction " + fmtNum(m.ior) + " is out of range [0.25, 4]");
  const V3 total = m.diffuse + m.translucent + m.glossy + m.mirror;
  if (maxComp(total) > 1.0f + 1e-6f)
    fail(Field::Whole, "reflects/transmits more than it receives (diffuse+translucent+glossy+mirror = " +
                           fmtNum(maxComp(total)) + " > 1 in a channel)");
}

// ---------------------------------------------------------------- OBJ / MTL

// tinyobjloader is lenient (it silently reads "nan" or garbage as 0), so a line-level pass
// checks what it would accept: numeric, finite vertices; in-range face indices; known MTL keys.
// Both that pass and the statement scans below see the text through this one splitter, and
// tinyobjloader gets the very same bytes (never re-reads the files), so they cannot disagree.
struct Statement {
  int line;
  std::string_view text;  // the line without leading blanks; starts with the keyword
  std::string_view key;
  std::string_view rest;  // after the keyword and one separator (what tinyobjloader parses)
};

// Calls fn(statement) for every non-blank, non-comment line of an OBJ or MTL text. Lines end at
// "\n", "\r\n" or a lone "\r", as tinyobjloader splits them (a validator that kept "#...\rf 1 2 3"
// as one comment line let tinyobjloader parse a face it had never checked); words are separated
// by spaces and tabs only, as in tinyobjloader.
template <class Fn>
void forEachStatement(const std::string& text, Fn fn) {
  int ln = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = std::min(text.find_first_of("\r\n", pos), text.size());
    std::string_view line(text.data() + pos, end - pos);
    pos = end == text.size() ? end : end + ((text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ? 2 : 1);
    ++ln;
    const size_t a = line.find_first_not_of(" \t");
    if (a == std::string_view::npos || line[a] == '#') continue;
    line.remove_prefix(a);
    const size_t k = std::min(line.find_first_of(" \t"), line.size());
    fn(Statement{ln, line, line.substr(0, k), line.substr(std::min(k + 1, line.size()))});
  }
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  for (size_t i = 0; i < s.size();) {
    const size_t a = s.find_first_not_of(" \t", i);
    if (a == std::string_view::npos) break;
    const size_t b = std::min(s.find_first_of(" \t", a), s.size());
    out.push_back(s.substr(a, b - a));
    i = b;
  }
  return out;
}

// Where each value of each MTL material was given (for messages about the material's rules).
struct MtlSource {
  std::string file;
  int newmtlLine = 0;
  std::map<std::string, int> keyLines;
};

// Collects warnings of one file, at most kMaxWarningsPerFile (then one line saying how many more).
class Warnings {
 public:
  Warnings(std::vector<std::string>& out, std::string file) : out_(out), file_(std::move(file)) {}
  ~Warnings() {
    if (dropped_) out_.push_back(file_ + ": " + std::to_string(dropped_) + " more warning(s) not shown");
  }
  void add(int line, const std::string& msg) {
    if (n_++ < kMaxWarningsPerFile) out_.push_back(file_ + ":" + std::to_string(line) + ": " + msg);
    else ++dropped_;
  }

 private:
  std::vector<std::string>& out_;
  std::string file_;
  size_t n_ = 0, dropped_ = 0;
};

// Validates one MTL text; adds its material names (as tinyobjloader spells them) to `sources`.
void validateMtl(const std::string& file, const std::string& text, std::vector<std::string>& warnings,
                 std::map<std::string, MtlSource>& sources) {
  static const std::set<std::string, std::less<>> numeric = {"Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum"};
  static const std::set<std::string, std::less<>> ignoredNumeric = {"Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "sharpness"};
  Warnings warn(warnings, file);
  bool warnedTex = false;
  MtlSource* current = nullptr;
  std::set<std::string> own;
  forEachStatement(text, [&](const Statement& s) {
    const std::string key(s.key);
    if (key == "newmtl") {
      // tinyobjloader: the name is the rest of the line, trailing blanks dropped.
      std::string name(s.rest);
      name.erase(name.find_last_not_of(" \t") + 1);
      if (name.empty()) failAt(file, s.line, "'newmtl' without a material name");
      if (!own.insert(name).second || sources.count(name))
        failAt(file, s.line, "material " + shown(name) + " is defined twice");
      current = &sources[name];
      current->file = file;
      current->newmtlLine = s.line;
      return;
    }
    // A file that does not start with 'newmtl' is not a material library: say so without
    // echoing it (mtllib may point at any file).
    if (!current) failAt(file, s.line, "not an MTL material library (its first statement is not 'newmtl')");
    current->keyLines[key] = s.line;
    if (key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" || key == "refl" || key == "norm") {
      if (!warnedTex) warn.add(s.line, "textures are not supported; " + shown(key) + " ignored");
      warnedTex = true;
      return;
    }
    if (numeric.count(key) || ignoredNumeric.count(key)) {
      int n = 0;
      for (std::string_view w : words(s.rest)) {
        const std::string tok(w);
        if (key == "Tf" && (tok == "spectral" || tok == "xyz")) failAt(file, s.line, "unsupported Tf form " + shown(tok));
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') failAt(file, s.line, "malformed number " + shown(tok) + " for '" + key + "'");
        if (!std::isfinite(v) || !std::isfinite(float(v)))
          failAt(file, s.line, "value " + shown(tok) + " for '" + key + "' is not finite as a 32-bit float (the renderer's type)");
        ++n;
      }
      if (n == 0) failAt(file, s.line, "material parameter '" + key + "' has no value");
      if (ignoredNumeric.count(key)) warn.add(s.line, "PBR parameter '" + key + "' ignored");
      return;
    }
    failAt(file, s.line, "unknown material parameter " + shown(key));
  });
}

// MTL -> lobes. illum: 0/1 diffuse; 2 diffuse + glossy (Ks, Ns); 3/5 diffuse + mirror (Ks);
// 4/6/7, or d < 1 (Tr > 0): smooth dielectric with index Ni.
// Ns -> GGX alpha = sqrt(2 / (Ns + 2)) (Walter et al. 2007, Blinn-Phong exponent to roughness).
Material fromMtl(const tinyobj::material_t& m) {
  Material mat;
  mat.name = m.name;
  mat.diffuse = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
  mat.emission = {m.emission[0], m.emission[1], m.emission[2]};
  const V3 ks{m.specular[0], m.specular[1], m.specular[2]};
  const int illum = m.illum;
  const bool glass = illum == 4 || illum == 6 || illum == 7 || m.dissolve < 1.0f;
  if (glass) {
    mat.dielectric = true;
    mat.ior = m.ior > 0 ? m.ior : 1.5f;
    const V3 tf{m.transmittance[0], m.transmittance[1], m.transmittance[2]};
    mat.tint = isBlack(tf) ? V3(1.f) : tf;
    mat.diffuse = V3(0.f);
  } else if (illum == 3 || illum == 5) {
    mat.mirror = ks;
  } else if (illum == 2 && !isBlack(ks)) {
    mat.glossy = ks;
    mat.alpha = std::sqrt(2.0f / (std::max(m.shininess, 0.0f) + 2.0f));
  }
  mat.finalize();
  return mat;
}

// The material rules on an MTL material, reported at the line that set the value.
void checkMtlMaterial(const Material& mat, const tinyobj::material_t& m, const MtlSource& src) {
  checkMaterial(mat, [&](Field f, const std::string& msg) {
    const char* key = f == Field::Diffuse ? "Kd" : f == Field::Glossy || f == Field::Mirror ? "Ks"
                      : f == Field::Emission ? "Ke" : f == Field::Tint ? "Tf" : f == Field::Ior ? "Ni"
                      : f == Field::Roughness ? "Ns" : "";
    auto it = src.keyLines.find(key);
    const int line = it != src.keyLines.end() ? it->second : src.newmtlLine;
    std::string extra;
    if (f == Field::Roughness) extra = " (from Ns " + fmtNum(m.shininess) + "; Ns must be <= 1999998)";
    failAt(src.file, line, "material " + shown(m.name) + ": " + (*key ? std::string(key) + ": " : "") + msg + extra);
  });
  if (m.dissolve < 0 || m.dissolve > 1) {
    auto it = src.keyLines.find(src.keyLines.count("d") ? "d" : "Tr");
    failAt(src.file, it != src.keyLines.end() ? it->second : src.newmtlLine,
           "material " + shown(m.name) + ": dissolve " + fmtNum(m.dissolve) + " is out of range [0, 1]");
  }
}

// The OBJ pass: checks every statement and reads, validates and keeps the material libraries in
// the order tinyobjloader loads them (for each 'mtllib' line, the first file not loaded yet), so
// 'usemtl' is checked against exactly the materials tinyobjloader will know at that line.
struct ObjPass {
  std::string file;
  fs::path dir;
  std::vector<std::string>& warnings;
  uint64_t& hash;
  std::map<std::string, std::string> mtlTexts;  // mtllib name -> text
  std::map<std::string, MtlSource> sources;     // material name -> where it was defined

  const std::string& loadMtl(const std::string& name, int line) {
    auto it = mtlTexts.find(name);
    if (it != mtlTexts.end()) return it->second;
    const std::string path = (dir / name).string();
    std::string text;
    try {
      text = readText(path, "MTL material library", "an", kMaxMtlBytes);
    } catch (const std::exception& e) {
      if (line > 0) failAt(file, line, std::string("material library: ") + e.what());
      throw;
    }
    hash = hashBytes(hash, text);
    validateMtl(path, text, warnings, sources);
    return mtlTexts.emplace(name, std::move(text)).first->second;
  }

  void run(const std::string& text) {
    long nv = 0, nvn = 0, nvt = 0;
    std::set<std::string, std::less<>> unknown;
    Warnings warn(warnings, file);
    forEachStatement(text, [&](const Statement& s) {
      const std::string_view key = s.key;
      if (key == "v" || key == "vn" || key == "vt") {
        const int need = key == "vt" ? 1 : 3;
        int n = 0;
        for (std::string_view w : words(s.rest)) {
          const std::string tok(w);
          char* end = nullptr;
          const double v = std::strtod(tok.c_str(), &end);
          if (end == tok.c_str() || *end != '\0') failAt(file, s.line, "malformed number " + shown(tok) + " in '" + std::string(key) + "' line");
          if (!std::isfinite(v) || !std::isfinite(float(v)))
            failAt(file, s.line, "non-finite coordinate " + shown(tok) + " in '" + std::string(key) + "' line");
          ++n;
        }
        if (n < need) failAt(file, s.line, "'" + std::string(key) + "' needs " + std::to_string(need) + " numbers, got " + std::to_string(n));
        (key == "v" ? nv : key == "vn" ? nvn : nvt)++;
      } else if (key == "f") {
        size_t n = 0;
        for (std::string_view w : words(s.rest)) {
          const std::string tok(w);
          long idx[3] = {0, 0, 0};
          const long counts[3] = {nv, nvt, nvn};
          size_t pos = 0;
          for (int k = 0; k < 3 && pos <= tok.size(); ++k) {
            const size_t slash = tok.find('/', pos);
            const std::string part = tok.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
            if (!part.empty()) {
              char* end = nullptr;
              errno = 0;
              idx[k] = std::strtol(part.c_str(), &end, 10);
              if (*end != '\0' || idx[k] == 0 || errno == ERANGE) failAt(file, s.line, "malformed face index " + shown(tok));
              const long resolved = idx[k] < 0 ? counts[k] + idx[k] + 1 : idx[k];
              if (resolved < 1 || resolved > counts[k])
                failAt(file, s.line, "face index " + shown(tok) + " out of range (" + std::to_string(counts[k]) + " defined so far)");
            } else if (k == 0) {
              failAt(file, s.line, "face corner " + shown(tok) + " has no vertex index");
            }
            if (slash == std::string::npos) break;
            pos = slash + 1;
          }
          if (++n > kMaxFaceVertices)
            failAt(file, s.line, "face has more than " + std::to_string(kMaxFaceVertices) + " vertices (the limit)");
        }
        if (n < 3) failAt(file, s.line, "face needs at least 3 vertices, got " + std::to_string(n));
      } else if (key.substr(0, 6) == "usemtl") {
        // tinyobjloader takes the first word after "usemtl" (even without a blank after it).
        std::string_view after = s.text.substr(6);
        const auto ws = words(after);
        const std::string name = ws.empty() ? std::string() : std::string(ws[0]);
        if (!sources.count(name))
          failAt(file, s.line, "usemtl " + shown(name) + ": no material of that name" +
                                   (mtlTexts.empty() ? " (no 'mtllib' before this line)" : " in the material libraries read so far"));
      } else if (key == "mtllib") {
        // tinyobjloader: names separated by single spaces, '\' escapes the next character; the
        // first one not yet loaded is loaded.
        std::vector<std::string> names;
        std::string cur;
        bool escaping = false;
        for (char c : s.rest) {
          if (escaping) {
            escaping = false;
          } else if (c == '\\') {
            escaping = true;
            continue;
          } else if (c == ' ') {
            if (!cur.empty()) names.push_back(cur);
            cur.clear();
            continue;
          }
          cur += c;
        }
        names.push_back(cur);
        bool loaded = false;
        for (const std::string& name : names) {
          if (name.empty()) continue;
          if (mtlTexts.count(name)) continue;
          if (loaded) {
            warn.add(s.line, "material library " + shown(name) + " not read (only the first new file of an 'mtllib' line is)");
            continue;
          }
          loadMtl(name, s.line);
          loaded = true;
        }
      } else if (key == "o" || key == "g" || key == "s" || key == "l" || key == "p") {
      } else if (unknown.insert(std::string(key)).second) {
        warn.add(s.line, "ignoring unsupported OBJ statement " + shown(key));
      }
    });
  }
};

// An istream over a string without copying it (an OBJ may be 1 GiB).
class StringViewBuf : public std::streambuf {
 public:
  explicit StringViewBuf(const std::string& s) {
    char* p = const_cast<char*>(s.data());  // read-only: the get area is never written
    setg(p, p, p + s.size());
  }
};

// Serves tinyobjloader the material libraries the OBJ pass read and validated (the same bytes).
class PassMaterialReader : public tinyobj::MaterialReader {
 public:
  explicit PassMaterialReader(ObjPass& pass) : pass_(pass) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
    StringViewBuf buf(pass_.loadMtl(name, 0));
    std::istream in(&buf);
    tinyobj::LoadMtl(matMap, materials, &in, warn, err);
    return true;
  }

 private:
  ObjPass& pass_;
};

struct Transform {
  float scale = 1;
  V3 translate{0.f};
  V3 apply(V3 p) const { return scale * p + translate; }
};

// Loads one OBJ into a mesh; MTL materials are appended to scene.materials unless overridden.
void loadObj(Scene& scene, const std::string& file, const Transform& xf, int overrideAll,
             const std::map<std::string, int>& overrides, uint64_t& hash, const JsonCtx* ctx,
             const std::string& ptr) {
  const std::string text = [&] {
    try {
      return readText(file, "OBJ file", "an", kMaxObjBytes);
    } catch (const std::exception& e) {
      if (ctx) ctx->fail(ptr, std::string("mesh file: ") + e.what());
      throw;
    }
  }();
  hash = hashBytes(hash, text);
  ObjPass pass{file, fs::path(file).parent_path(), scene.warnings, hash, {}, {}};
  pass.run(text);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mtls;
  {
    std::string warn, err;
    StringViewBuf buf(text);
    std::istream in(&buf);
    PassMaterialReader reader(pass);
    if (!tinyobj::LoadObj(&attrib, &shapes, &mtls, &warn, &err, &in, &reader, /*triangulate=*/true,
                          /*default_vcols_fallback=*/false))
      failFile(file, "cannot parse OBJ: " + err);
  }

  // MTL materials -> scene materials (only those not overridden).
  std::vector<int> matMap(mtls.size(), -1);
  std::set<std::string> usedOverrides;
  for (size_t i = 0; i < mtls.size(); ++i) {
    auto it = overrides.find(mtls[i].name);
    if (overrideAll >= 0) {
      matMap[i] = overrideAll;
    } else if (it != overrides.end()) {
      matMap[i] = it->second;
      usedOverrides.insert(it->first);
    } else {
      Material m = fromMtl(mtls[i]);
      auto src = pass.sources.find(mtls[i].name);
      if (src != pass.sources.end()) checkMtlMaterial(m, mtls[i], src->second);
      m.name = fs::path(file).filename().string() + ":" + m.name;
      matMap[i] = int(scene.materials.size());
      scene.materials.push_back(m);
    }
  }
  for (const auto& [name, id] : overrides)
    if (!usedOverrides.count(name) && overrideAll < 0 && ctx)
      ctx->fail(ptr + "/overrides/" + name, "override for material " + shown(name) + " which " + file + " does not define");
  int defaultMat = overrideAll;
  auto getDefault = [&] {
    if (defaultMat < 0) {
      Material m;
      m.name = "default";
      m.diffuse = V3(0.8f);
      m.finalize();
      defaultMat = int(scene.materials.size());
      scene.materials.push_back(m);
    }
    return defaultMat;
  };
  Mesh mesh;
  mesh.name = fs::path(file).filename().string();
  const bool hasNormals = !attrib.normals.empty();
  std::map<std::pair<int, int>, uint32_t> vmap;  // (v, vn) -> vertex
  bool missingNormal = false;
  for (const auto& sh : shapes) {
    size_t off = 0;
    for (size_t f = 0; f < sh.mesh.num_face_vertices.size(); ++f) {
      const int fv = sh.mesh.num_face_vertices[f];
      if (fv != 3) {
        off += fv;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t ix = sh.mesh.indices[off + k];
        if (ix.normal_index < 0) missingNormal = true;
        const auto key = std::make_pair(ix.vertex_index, hasNormals ? ix.normal_index : -1);
        auto [it, inserted] = vmap.emplace(key, uint32_t(mesh.positions.size()));
        // The validator checked every face; this guards the indexing should the two parsers
        // ever disagree on what a face is.
        if (ix.vertex_index < 0 || 3 * size_t(ix.vertex_index) + 2 >= attrib.vertices.size() ||
            (hasNormals && ix.normal_index >= 0 && 3 * size_t(ix.normal_index) + 2 >= attrib.normals.size()))
          failFile(file, "face refers to a vertex or normal the file does not define");
        if (inserted) {
          const float* p = &attrib.vertices[3 * ix.vertex_index];
          mesh.positions.push_back(xf.apply({p[0], p[1], p[2]}));
          if (hasNormals) {
            if (ix.normal_index >= 0) {
              const float* n = &attrib.normals[3 * ix.normal_index];
              const V3 nn{n[0], n[1], n[2]};
              mesh.normals.push_back(length(nn) > 0 ? normalize(nn) : V3(0.f));
            } else {
              mesh.normals.push_back(V3(0.f));  // 0 = use the geometric normal
            }
          }
        }
        mesh.indices.push_back(it->second);
      }
      const int mid = sh.mesh.material_ids[f];
      mesh.materials.push_back(mid >= 0 && size_t(mid) < matMap.size() ? uint32_t(matMap[mid]) : uint32_t(getDefault()));
      off += 3;
    }
  }
  (void)missingNormal;
  if (mesh.indices.empty()) failFile(file, "OBJ has no faces");
  scene.meshes.push_back(std::move(mesh));
}

// ---------------------------------------------------------------- JSON

Material parseMaterial(const JsonCtx& c, const json& j, const std::string& ptr, const std::string& name) {
  c.allowKeys(j, ptr,
              {"diffuse", "translucent", "glossy", "roughness", "mirror", "ior", "tint", "emission"},
              "material");
  Material m;
  m.name = name;
  if (j.contains("diffuse")) m.diffuse = c.vec(j["diffuse"], ptr + "/diffuse", 0, 1);
  if (j.contains("translucent")) m.translucent = c.vec(j["translucent"], ptr + "/translucent", 0, 1);
  if (j.contains("glossy")) m.glossy = c.vec(j["glossy"], ptr + "/glossy", 0, 1);
  if (j.contains("roughness")) m.alpha = c.num(j["roughness"], ptr + "/roughness", 1e-3f, 1.0f);
  else if (j.contains("glossy")) c.fail(ptr + "/glossy", "a glossy lobe needs 'roughness' (GGX alpha in [0.001, 1])");
  if (j.contains("mirror")) m.mirror = c.vec(j["mirror"], ptr + "/mirror", 0, 1);
  if (j.contains("emission")) m.emission = c.vec(j["emission"], ptr + "/emission", 0, kMaxEmitted);
  if (j.contains("ior")) {
    m.dielectric = true;
    m.ior = c.num(j["ior"], ptr + "/ior", 1.0f / 4, 4);
    if (j.contains("diffuse") || j.contains("translucent") || j.contains("glossy") || j.contains("mirror"))
      c.fail(ptr + "/ior", "a smooth dielectric ('ior') cannot be combined with diffuse/translucent/glossy/mirror lobes");
  }
  if (j.contains("tint")) {
    if (!m.dielectric) c.fail(ptr + "/tint", "'tint' applies only to a dielectric (set 'ior')");
    m.tint = c.vec(j["tint"], ptr + "/tint", 0, 1);
  }
  m.finalize();
  checkMaterial(m, [&](Field f, const std::string& msg) {
    const char* key = f == Field::Diffuse ? "/diffuse" : f == Field::Translucent ? "/translucent"
                      : f == Field::Glossy ? "/glossy" : f == Field::Roughness ? "/roughness" : f == Field::Mirror ? "/mirror"
                      : f == Field::Ior ? "/ior" : f == Field::Tint ? "/tint" : f == Field::Emission ? "/emission" : "";
    c.fail(ptr + key, (*key ? keyOf(ptr + key) + ": " : "material " + shown(name) + " ") + msg);
  });
  m.finalize();
  return m;
}

void parseCamera(const JsonCtx& c, const json& j, const std::string& ptr, Camera& cam) {
  c.allowKeys(j, ptr, {"position", "look_at", "up", "fov"}, "camera");
  if (j.contains("position")) cam.position = c.vec(j["position"], ptr + "/position");
  if (j.contains("look_at")) cam.lookAt = c.vec(j["look_at"], ptr + "/look_at");
  if (j.contains("up")) cam.up = c.vec(j["up"], ptr + "/up");
  if (j.contains("fov")) cam.fovDeg = c.num(j["fov"], ptr + "/fov", 0.01f, 179);
  const V3 f = cam.lookAt - cam.position;
  if (!(length(f) > 0)) c.fail(ptr, "camera position equals look_at");
  if (!(length(cross(f, cam.up)) > 1e-6f * length(f) * length(cam.up))) c.fail(ptr + "/up", "camera up is parallel to the view direction");
}

void finishDefaults(Scene& s) {
  // Default camera framing the bounds (used for bare OBJ files).
  V3 lo(INFINITY), hi(-INFINITY);
  for (const Mesh& m : s.meshes)
    for (V3 p : m.positions) lo = vmin(lo, p), hi = vmax(hi, p);
  const V3 c = 0.5f * (lo + hi);
  const float r = std::max(0.5f * length(hi - lo), 1e-30f);
  s.camera.fovDeg = 40;
  const float dist = r / std::sin(0.5f * s.camera.fovDeg * kPi / 180) * 1.05f;
  s.camera.lookAt = c;
  s.camera.position = c + V3(0, 0.25f * r, dist);
  s.camera.up = {0, 1, 0};
}

std::shared_ptr<Scene> loadJson(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  Scene& s = *scene;
  s.path = path;
  const std::string text = readText(path, "scene file", "a", kMaxJsonBytes);
  uint64_t hash = hashBytes(0, text);
  prescanJson(path, text);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // Byte offset -> line.
    const size_t at = std::min<size_t>(e.byte, text.size());
    const int line = 1 + int(std::count(text.begin(), text.begin() + long(at == 0 ? 0 : at - 1), '\n'));
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    what = pos == std::string::npos ? what : what.substr(pos);
    // nlohmann quotes the whole token it was reading (unbounded, raw bytes): shorten it.
    const std::string mark = "; last read: '";
    if (const size_t lr = what.find(mark); lr != std::string::npos) {
      const size_t end = what.rfind('\'');
      const size_t from = lr + mark.size();
      what = what.substr(0, lr) + "; last read: " + shown(what.substr(from, end > from ? end - from : 0));
    }
    failAt(path, line, "JSON " + what);
  } catch (const json::exception& e) {
    failFile(path, std::string("JSON: ") + e.what());
  }
  const LineMap lines(path, text);
  const JsonCtx c(path, lines);
  c.allowKeys(root, "", {"image", "camera", "materials", "meshes", "spheres", "lights", "comment"}, "scene");
  const fs::path dir = fs::path(path).parent_path();

  if (root.contains("image")) {
    const json& im = root["image"];
    c.allowKeys(im, "/image", {"width", "height"}, "image");
    if (im.contains("width")) s.width = c.integer(im["width"], "/image/width", 1, 1 << 15);
    if (im.contains("height")) s.height = c.integer(im["height"], "/image/height", 1, 1 << 15);
  }
  if (!root.contains("camera")) c.fail("", "scene needs a 'camera'");
  parseCamera(c, root["camera"], "/camera", s.camera);

  std::map<std::string, int> matIds;
  if (root.contains("materials")) {
    const json& mats = root["materials"];
    if (!mats.is_object()) c.fail("/materials", "'materials' must be an object of name -> material");
    for (auto it = mats.begin(); it != mats.end(); ++it) {
      matIds[it.key()] = int(s.materials.size());
      s.materials.push_back(parseMaterial(c, it.value(), "/materials/" + it.key(), it.key()));
    }
  }
  auto matRef = [&](const json& j, const std::string& ptr) {
    const std::string name = c.string(j, ptr);
    auto it = matIds.find(name);
    if (it == matIds.end()) c.fail(ptr, "unknown material " + shown(name));
    return it->second;
  };

  if (root.contains("meshes")) {
    const json& meshes = root["meshes"];
    if (!meshes.is_array()) c.fail("/meshes", "'meshes' must be an array");
    for (size_t i = 0; i < meshes.size(); ++i) {
      const std::string ptr = "/meshes/" + std::to_string(i);
      const json& m = meshes[i];
      c.allowKeys(m, ptr, {"file", "material", "overrides", "scale", "translate", "vertices", "triangles", "name"}, "mesh");
      Transform xf;
      if (m.contains("scale")) xf.scale = c.num(m["scale"], ptr + "/scale", 1e-30f);
      if (m.contains("translate")) xf.translate = c.vec(m["translate"], ptr + "/translate");
      const int all = m.contains("material") ? matRef(m["material"], ptr + "/material") : -1;
      std::map<std::string, int> ov;
      if (m.contains("overrides")) {
        const json& o = m["overrides"];
        if (!o.is_object()) c.fail(ptr + "/overrides", "'overrides' must map MTL material names to scene materials");
        for (auto it = o.begin(); it != o.end(); ++it) ov[it.key()] = matRef(it.value(), ptr + "/overrides/" + it.key());
      }
      if (m.contains("file")) {
        if (m.contains("vertices") || m.contains("triangles")) c.fail(ptr, "a mesh has either 'file' or inline 'vertices'/'triangles'");
        const std::string f = c.string(m["file"], ptr + "/file");
        const fs::path fp = fs::path(f).is_absolute() ? fs::path(f) : dir / f;
        loadObj(s, fp.string(), xf, all, ov, hash, &c, ptr + "/file");
        if (m.contains("name")) s.meshes.back().name = c.string(m["name"], ptr + "/name");
      } else {
        if (!m.contains("vertices") || !m.contains("triangles")) c.fail(ptr, "a mesh needs 'file', or 'vertices' and 'triangles'");
        if (all < 0) c.fail(ptr, "an inline mesh needs a 'material'");
        if (!ov.empty()) c.fail(ptr + "/overrides", "'overrides' applies only to OBJ files");
        Mesh mesh;
        mesh.name = m.contains("name") ? c.string(m["name"], ptr + "/name") : "mesh" + std::to_string(i);
        const json& vs = m["vertices"];
        if (!vs.is_array()) c.fail(ptr + "/vertices", "'vertices' must be an array of [x,y,z]");
        for (size_t k = 0; k < vs.size(); ++k) mesh.positions.push_back(xf.apply(c.vec(vs[k], ptr + "/vertices/" + std::to_string(k))));
        const json& ts = m["triangles"];
        if (!ts.is_array()) c.fail(ptr + "/triangles", "'triangles' must be an array of [a,b,c] or [a,b,c,d] (quad)");
        for (size_t k = 0; k < ts.size(); ++k) {
          const std::string tp = ptr + "/triangles/" + std::to_string(k);
          if (!ts[k].is_array() || (ts[k].size() != 3 && ts[k].size() != 4)) c.fail(tp, "expected 3 or 4 vertex indices");
          uint32_t id[4];
          for (size_t q = 0; q < ts[k].size(); ++q)
            id[q] = uint32_t(c.integer(ts[k][q], tp + "/" + std::to_string(q), 0, int(mesh.positions.size()) - 1));
          for (uint32_t q : {id[0], id[1], id[2]}) mesh.indices.push_back(q);
          mesh.materials.push_back(uint32_t(all));
          if (ts[k].size() == 4) {
            for (uint32_t q : {id[0], id[2], id[3]}) mesh.indices.push_back(q);
            mesh.materials.push_back(uint32_t(all));
          }
        }
        s.meshes.push_back(std::move(mesh));
      }
    }
  }
  if (root.contains("spheres")) {
    const json& sp = root["spheres"];
    if (!sp.is_array()) c.fail("/spheres", "'spheres' must be an array");
    for (size_t i = 0; i < sp.size(); ++i) {
      const std::string ptr = "/spheres/" + std::to_string(i);
      c.allowKeys(sp[i], ptr, {"center", "radius", "material"}, "sphere");
      Sphere sph;
      if (!sp[i].contains("center") || !sp[i].contains("radius") || !sp[i].contains("material"))
        c.fail(ptr, "a sphere needs 'center', 'radius' and 'material'");
      sph.center = c.vec(sp[i]["center"], ptr + "/center");
      sph.radius = c.num(sp[i]["radius"], ptr + "/radius", 1e-30f);
      sph.material = uint32_t(matRef(sp[i]["material"], ptr + "/material"));
      s.spheres.push_back(sph);
    }
  }
  if (root.contains("lights")) {
    const json& ls = root["lights"];
    if (!ls.is_array()) c.fail("/lights", "'lights' must be an array");
    for (size_t i = 0; i < ls.size(); ++i) {
      const std::string ptr = "/lights/" + std::to_string(i);
      const json& l = ls[i];
      if (!l.is_object() || !l.contains("type")) c.fail(ptr, "a light needs a 'type' (point | environment)");
      const std::string type = c.string(l["type"], ptr + "/type");
      if (type == "point") {
        c.allowKeys(l, ptr, {"type", "position", "intensity"}, "point light");
        if (!l.contains("position") || !l.contains("intensity")) c.fail(ptr, "a point light needs 'position' and 'intensity'");
        s.pointLights.push_back({c.vec(l["position"], ptr + "/position"), c.vec(l["intensity"], ptr + "/intensity", 0, kMaxEmitted)});
      } else if (type == "environment") {
        c.allowKeys(l, ptr, {"type", "radiance"}, "environment light");
        if (!l.contains("radiance")) c.fail(ptr, "an environment light needs 'radiance'");
        if (s.hasEnv) c.fail(ptr, "only one environment light is supported");
        s.hasEnv = true;
        s.envRadiance = c.vec(l["radiance"], ptr + "/radiance", 0, kMaxEmitted);
      } else {
        c.fail(ptr + "/type", "unknown light type " + shown(type) + " (valid: point, environment; area lights are emissive materials)");
      }
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  s.hash = buf;
  return scene;
}

}  // namespace

std::shared_ptr<const Scene> loadScene(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(path + ":0: no such file");
  if (fs::is_directory(st)) failFile(path, "is a directory (expected a scene file: .json or .obj)");
  const std::string ext = fs::path(path).extension().string();
  std::shared_ptr<Scene> scene;
  if (ext == ".obj" || ext == ".OBJ") {
    scene = std::make_shared<Scene>();
    scene->path = path;
    uint64_t hash = 0;
    loadObj(*scene, path, Transform{}, -1, {}, hash, nullptr, "");
    finishDefaults(*scene);
    scene->width = scene->height = 256;
    scene->hasEnv = true;
    scene->envRadiance = V3(1.0f);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
    scene->hash = buf;
  } else if (ext == ".json") {
    scene = loadJson(path);
  } else if (ext == ".pbrt") {
    scene = pbrt::loadPbrtScene(path);
  } else if (ext == ".ply" || (path.size() > 7 && path.compare(path.size() - 7, 7, ".ply.gz") == 0)) {
    scene = std::make_shared<Scene>();  // a bare model, framed and lit as an OBJ model is
    scene->path = path;
    pbrt::loadPlyModel(*scene, path);
    finishDefaults(*scene);
    scene->width = scene->height = 256;
    scene->hasEnv = true;
    scene->envRadiance = V3(1.0f);
    scene->hash = std::string("ply-") + std::to_string(std::filesystem::file_size(path));
  } else {
    throw std::runtime_error(path + ":0: unknown scene type '" + ext + "' (expected .json, .pbrt, .obj or .ply)");
  }
  scene->build();
  return scene;
}

}  // namespace sph::render
