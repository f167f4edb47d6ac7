#include "renderer/readers/ply.h"
#include "renderer/readers/text_input.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <sys/stat.h>
#include <unistd.h>

namespace sph::render::ply {
namespace {

enum class Type : uint8_t { I8, U8, I16, U16, I32, U32, F32, F64 };
constexpr size_t sizeOf(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 0;
}
bool isFloat(Type t) { return t == Type::F32 || t == Type::F64; }

bool parseType(std::string_view s, Type& t) {
  static constexpr std::pair<std::string_view, Type> kNames[] = {
      {"char", Type::I8},    {"int8", Type::I8},     {"uchar", Type::U8},   {"uint8", Type::U8},
      {"short", Type::I16},  {"int16", Type::I16},   {"ushort", Type::U16}, {"uint16", Type::U16},
      {"int", Type::I32},    {"int32", Type::I32},   {"uint", Type::U32},   {"uint32", Type::U32},
      {"float", Type::F32},  {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [name, type] : kNames)
    if (s == name) return t = type, true;
  return false;
}

// What a vertex property feeds (the slots of a vertex) or the face's index list.
enum Slot : int8_t { kNone = -1, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kSlots };
Slot slotOf(std::string_view n) {
  if (n == "x") return kX;
  if (n == "y") return kY;
  if (n == "z") return kZ;
  if (n == "nx") return kNx;
  if (n == "ny") return kNy;
  if (n == "nz") return kNz;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return kU;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return kV;
  return kNone;
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type countType = Type::U8;
  Slot slot = kNone;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
  int line = 0;
  bool isVertex() const { return name == "vertex"; }
  bool isFace() const { return name == "face"; }
  bool isIndexList(const Property& p) const {
    return isFace() && p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
  }
};

enum class Format { Ascii, Little, Big };

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  size_t dataStart = 0;
  int lines = 0;  // lines of the header (ASCII data starts on line lines + 1)
};

[[noreturn]] void fail(const std::string& file, const std::string& msg) {
  throw std::runtime_error(file + ": " + msg);
}
[[noreturn]] void failLine(const std::string& file, int line, const std::string& msg) {
  fail(file + ":" + std::to_string(line), msg);
}

std::vector<std::string_view> splitWords(std::string_view s) {
  std::vector<std::string_view> w;
  for (size_t i = 0; i < s.size();) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) w.push_back(s.substr(i, j - i));
    i = j;
  }
  return w;
}

void headerLine(const std::string& file, int line, const std::vector<std::string_view>& w, Header& h) {
  if (w.empty() || w[0] == "comment" || w[0] == "obj_info") return;
  if (w[0] == "format") {
    if (w.size() != 3 || w[2] != "1.0") failLine(file, line, "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
    if (w[1] == "ascii") h.format = Format::Ascii;
    else if (w[1] == "binary_little_endian") h.format = Format::Little;
    else if (w[1] == "binary_big_endian") h.format = Format::Big;
    else failLine(file, line, "unknown format '" + std::string(w[1]) + "'");
  } else if (w[0] == "element") {
    if (w.size() != 3) failLine(file, line, "expected 'element <name> <count>'");
    Element e;
    e.name = std::string(w[1]);
    e.line = line;
    const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
    if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size())
      failLine(file, line, "element '" + e.name + "': count '" + std::string(w[2]) + "' is not a non-negative integer");
    h.elements.push_back(std::move(e));
  } else if (w[0] == "property") {
    if (h.elements.empty()) failLine(file, line, "property before any element");
    Property p;
    const bool list = w.size() >= 2 && w[1] == "list";
    if (list ? w.size() != 5 : w.size() != 3) failLine(file, line, "expected 'property <type> <name>' or 'property list <count type> <index type> <name>'");
    p.list = list;
    if (list && !parseType(w[2], p.countType)) failLine(file, line, "unknown property type '" + std::string(w[2]) + "'");
    if (list && isFloat(p.countType)) failLine(file, line, "a list count must have an integer type");
    if (!parseType(w[list ? 3 : 1], p.type)) failLine(file, line, "unknown property type '" + std::string(w[list ? 3 : 1]) + "'");
    p.name = std::string(w.back());
    Element& e = h.elements.back();
    if (e.isVertex() && !list) p.slot = slotOf(p.name);
    if (e.isIndexList(p) && isFloat(p.type)) failLine(file, line, "face vertex indices must have an integer type");
    e.props.push_back(std::move(p));
  } else {
    failLine(file, line, "unknown header keyword '" + std::string(w[0]) + "'");
  }
}

Header parseHeader(const std::string& file, std::string_view b) {
  Header h;
  size_t pos = 0;
  for (int line = 1;; ++line) {
    const size_t nl = b.find('\n', pos);
    if (nl == std::string_view::npos || line > 100000) fail(file, "the header has no 'end_header' line");
    const std::string_view text = b.substr(pos, nl - pos);
    pos = nl + 1;
    const auto w = splitWords(text);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply") fail(file, "not a PLY file (it does not start with 'ply')");
      continue;
    }
    if (w.size() == 1 && w[0] == "end_header") {
      h.dataStart = pos;
      h.lines = line;
      return h;
    }
    headerLine(file, line, w, h);
  }
}

template <class T>
T loadRaw(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (swap) {
    if constexpr (sizeof(T) == 2) v = std::bit_cast<T>(__builtin_bswap16(std::bit_cast<uint16_t>(v)));
    if constexpr (sizeof(T) == 4) v = std::bit_cast<T>(__builtin_bswap32(std::bit_cast<uint32_t>(v)));
    if constexpr (sizeof(T) == 8) v = std::bit_cast<T>(__builtin_bswap64(std::bit_cast<uint64_t>(v)));
  }
  return v;
}

double loadNumber(const char* p, Type t, bool swap) {
  switch (t) {
    case Type::I8: return double(int8_t(*p));
    case Type::U8: return double(uint8_t(*p));
    case Type::I16: return double(loadRaw<int16_t>(p, swap));
    case Type::U16: return double(loadRaw<uint16_t>(p, swap));
    case Type::I32: return double(loadRaw<int32_t>(p, swap));
    case Type::U32: return double(loadRaw<uint32_t>(p, swap));
    case Type::F32: return double(loadRaw<float>(p, swap));
    case Type::F64: return loadRaw<double>(p, swap);
  }
  return 0;
}

// Integer value (indices, counts) as int64 so negative indices are seen as out of range.
int64_t loadInt(const char* p, Type t, bool swap) {
  switch (t) {
    case Type::I8: return int8_t(*p);
    case Type::U8: return uint8_t(*p);
    case Type::I16: return loadRaw<int16_t>(p, swap);
    case Type::U16: return loadRaw<uint16_t>(p, swap);
    case Type::I32: return loadRaw<int32_t>(p, swap);
    case Type::U32: return loadRaw<uint32_t>(p, swap);
    default: return -1;
  }
}

// The reader of the data section: the element values in file order, binary or ASCII.
class Data {
 public:
  Data(const std::string& file, std::string_view b, const Header& h)
      : file_(file), b_(b), pos_(h.dataStart), format_(h.format), swap_(swapFor(h.format)), line_(h.lines + 1) {}

  size_t remaining() const { return b_.size() - pos_; }
  bool ascii() const { return format_ == Format::Ascii; }
  // Where the current entry is, for messages.
  std::string where(const Element& e, uint64_t i) const {
    std::string w = ascii() ? file_ + ":" + std::to_string(line_) : file_;
    return w + ": element '" + e.name + "' entry " + std::to_string(i);
  }

  double number(Type t, const Element& e, uint64_t i) { return value<double>(t, e, i, "a number"); }
  int64_t integer(Type t, const Element& e, uint64_t i) { return value<int64_t>(t, e, i, "an integer"); }
  void skip(Type t, const Element& e, uint64_t i) {
    if (!ascii()) {
      need(sizeOf(t), e, i);
      pos_ += sizeOf(t);
    } else {
      token(e, i);
    }
  }
  // Binary fast path: a pointer to the next n bytes (checked), advancing past them.
  const char* take(size_t n, const Element& e, uint64_t i) {
    need(n, e, i);
    const char* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  bool swap() const { return swap_; }
  // Bulk reads: the bytes from the read position on, and a move past n of them (checked by the
  // caller against remaining()).
  const char* cursor() const { return b_.data() + pos_; }
  void advance(size_t n) { pos_ += n; }

 private:
  // The next value as T (double or int64_t): binary in the file's byte order, or an ASCII token
  // that must be entirely `what`.
  template <class T>
  T value(Type t, const Element& e, uint64_t i, const char* what) {
    if (!ascii()) {
      need(sizeOf(t), e, i);
      T v;
      if constexpr (std::is_same_v<T, double>) v = loadNumber(b_.data() + pos_, t, swap_);
      else v = loadInt(b_.data() + pos_, t, swap_);
      pos_ += sizeOf(t);
      return v;
    }
    const std::string_view tok = token(e, i);
    T v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      throw std::runtime_error(where(e, i) + ": '" + std::string(tok) + "' is not " + what);
    return v;
  }
  const std::string& file_;
  std::string_view b_;
  size_t pos_;
  Format format_;
  bool swap_;
  int line_;

  static bool swapFor(Format f) {
    const bool little = std::endian::native == std::endian::little;
    return f == Format::Ascii ? false : (f == Format::Little) != little;
  }
  void need(size_t n, const Element& e, uint64_t i) const {
    if (remaining() < n) throw std::runtime_error(where(e, i) + ": the file ends early (truncated)");
  }
  std::string_view token(const Element& e, uint64_t i) {
    while (pos_ < b_.size() && (b_[pos_] == ' ' || b_[pos_] == '\t' || b_[pos_] == '\r' || b_[pos_] == '\n')) {
      if (b_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= b_.size()) throw std::runtime_error(where(e, i) + ": the file ends early (truncated)");
    const size_t start = pos_;
    while (pos_ < b_.size() && b_[pos_] != ' ' && b_[pos_] != '\t' && b_[pos_] != '\r' && b_[pos_] != '\n') ++pos_;
    return b_.substr(start, pos_ - start);
  }
};

// The fewest bytes one entry of e can take (a list may be empty; an ASCII value is at least one
// character and one separator): the bound that header counts are checked against.
uint64_t minEntryBytes(const Element& e, bool ascii) {
  uint64_t n = 0;
  for (const Property& p : e.props) n += ascii ? 2 : sizeOf(p.list ? p.countType : p.type);
  return n;
}

void checkCounts(const std::string& file, const Header& h, size_t dataBytes) {
  uint64_t total = 0;
  for (const Element& e : h.elements) {
    const uint64_t per = minEntryBytes(e, h.format == Format::Ascii);
    if (per == 0 && e.count > 0) failLine(file, e.line, "element '" + e.name + "' has entries but no properties");
    if (per > 0 && e.count > (dataBytes - std::min<uint64_t>(total, dataBytes)) / per)
      failLine(file, e.line, "element '" + e.name + "' claims " + std::to_string(e.count) + " entries, more than the " +
                                 std::to_string(dataBytes) + " data bytes of the file can hold");
    total += per * e.count;
    if (e.isVertex() && e.count > uint64_t(UINT32_MAX))
      failLine(file, e.line, "more than 2^32 - 1 vertices");
  }
}

uint32_t bswap(uint32_t v) { return __builtin_bswap32(v); }

// Binary vertices whose used properties are all float and no property is a list: whole rows at a
// time. Positions alone (x y z, 12 bytes a row, as most writers store them) are one block copy
// (and a byte swap per value for the other byte order); other rows copy each used float from its
// offset. The values are the file's floats bit for bit, as the per-value reads gave them.
bool readFloatVertices(Data& d, const Element& e, PlyMesh& m, bool normals, bool uv) {
  size_t stride = 0, offset[kSlots] = {};
  for (const Property& p : e.props) {
    if (p.list || (p.slot != kNone && p.type != Type::F32)) return false;
    if (p.slot != kNone) offset[p.slot] = stride;
    stride += sizeOf(p.type);
  }
  if (stride == 0 || d.remaining() / stride < e.count) return false;  // the general path says where it ends
  const char* base = d.cursor();
  const bool swap = d.swap();
  auto get = [&](const char* row, Slot s) {
    uint32_t u;
    std::memcpy(&u, row + offset[s], 4);
    return std::bit_cast<float>(swap ? bswap(u) : u);
  };
  static_assert(sizeof(V3) == 12);
  if (stride == 12 && offset[kX] == 0 && offset[kY] == 4 && offset[kZ] == 8) {
    if (!swap) {
      std::memcpy(static_cast<void*>(m.positions.data()), base, 12 * e.count);
    } else {
      for (uint64_t i = 0; i < e.count; ++i) m.positions[i] = {get(base + 12 * i, kX), get(base + 12 * i, kY), get(base + 12 * i, kZ)};
    }
  } else {
    for (uint64_t i = 0; i < e.count; ++i) {
      const char* row = base + i * stride;
      m.positions[i] = {get(row, kX), get(row, kY), get(row, kZ)};
      if (normals) m.normals[i] = {get(row, kNx), get(row, kNy), get(row, kNz)};
      if (uv) m.uv[2 * i] = get(row, kU), m.uv[2 * i + 1] = get(row, kV);
    }
  }
  d.advance(stride * e.count);
  return true;
}

void readVertices(Data& d, const Element& e, PlyMesh& m) {
  bool has[kSlots] = {};
  for (const Property& p : e.props)
    if (p.slot != kNone) has[p.slot] = true;
  if (!has[kX] || !has[kY] || !has[kZ]) throw std::runtime_error("element 'vertex' lacks one of the properties x, y, z");
  const bool normals = has[kNx] && has[kNy] && has[kNz], uv = has[kU] && has[kV];
  readers::reserveHuge(m.positions, e.count);
  m.positions.resize(e.count);
  if (normals) readers::reserveHuge(m.normals, e.count), m.normals.resize(e.count);
  if (uv) readers::reserveHuge(m.uv, 2 * e.count), m.uv.resize(2 * e.count);
  if (!d.ascii() && readFloatVertices(d, e, m, normals, uv)) return;
  bool fixed = !d.ascii();
  size_t stride = 0;
  for (const Property& p : e.props) fixed = fixed && !p.list, stride += sizeOf(p.type);
  float v[kSlots] = {};
  for (uint64_t i = 0; i < e.count; ++i) {
    if (fixed) {  // binary, no lists: one bounds check per vertex
      const char* base = d.take(stride, e, i);
      for (const Property& p : e.props) {
        if (p.slot != kNone) v[p.slot] = p.type == Type::F32 ? loadRaw<float>(base, d.swap()) : float(loadNumber(base, p.type, d.swap()));
        base += sizeOf(p.type);
      }
    } else {
      for (const Property& p : e.props) {
        if (p.list) {
          const int64_t n = d.integer(p.countType, e, i);
          if (n < 0) throw std::runtime_error(d.where(e, i) + ": negative list length");
          for (int64_t k = 0; k < n; ++k) d.skip(p.type, e, i);
        } else if (p.slot != kNone) {
          v[p.slot] = float(d.number(p.type, e, i));
        } else {
          d.skip(p.type, e, i);
        }
      }
    }
    m.positions[i] = {v[kX], v[kY], v[kZ]};
    if (normals) m.normals[i] = {v[kNx], v[kNy], v[kNz]};
    if (uv) m.uv[2 * i] = v[kU], m.uv[2 * i + 1] = v[kV];
  }
}

void addFace(const uint32_t* f, int64_t n, PlyMesh& m) {
  if (n == 3) m.indices.insert(m.indices.end(), {f[0], f[1], f[2]});
  else m.quads.insert(m.quads.end(), {f[0], f[1], f[2], f[3]});
}

[[noreturn]] void indexOutOfRange(const Data& d, const Element& e, uint64_t i, int64_t idx, uint64_t nVertices) {
  throw std::runtime_error(d.where(e, i) + ": vertex index " + std::to_string(idx) + " out of range (" +
                           std::to_string(nVertices) + " vertices)");
}

// Binary faces of the usual layout, the one property 'vertex_indices' as a uchar count and 32-bit
// indices: face by face without a per-value type switch (the same checks, the same messages).
// Stops at the first face it does not take (another count than 3 or 4, or one the rest of the
// file does not hold), which the general path then reads; returns the faces taken.
uint64_t readUsualFaces(Data& d, const Element& e, uint64_t nVertices, PlyMesh& m) {
  if (d.ascii() || e.props.size() != 1 || !e.isIndexList(e.props[0]) || e.props[0].countType != Type::U8 ||
      (e.props[0].type != Type::I32 && e.props[0].type != Type::U32))
    return 0;
  const bool isSigned = e.props[0].type == Type::I32, swap = d.swap();
  const char* p = d.cursor();
  const char* const end = p + d.remaining();
  uint64_t i = 0;
  for (; i < e.count; ++i) {
    if (p == end) break;
    const unsigned n = uint8_t(*p);
    if ((n != 3 && n != 4) || size_t(end - p) < 1 + 4 * size_t(n)) break;
    uint32_t f[4];
    std::memcpy(f, p + 1, 4 * size_t(n));
    for (unsigned k = 0; k < n; ++k) {
      const uint32_t u = swap ? bswap(f[k]) : f[k];
      const int64_t idx = isSigned ? int64_t(int32_t(u)) : int64_t(u);
      if (idx < 0 || uint64_t(idx) >= nVertices) indexOutOfRange(d, e, i, idx, nVertices);
      f[k] = u;
    }
    addFace(f, n, m);
    p += 1 + 4 * size_t(n);
  }
  d.advance(size_t(p - d.cursor()));
  return i;
}

void readFaces(Data& d, const Element& e, uint64_t nVertices, PlyMesh& m, size_t& skipped) {
  const bool any = std::any_of(e.props.begin(), e.props.end(), [&](const Property& p) { return e.isIndexList(p); });
  if (!any) throw std::runtime_error("element 'face' has no list property 'vertex_indices'");
  readers::reserveHuge(m.indices, 3 * std::min<uint64_t>(e.count, d.remaining() / 2 + 1));
  const uint64_t first = readUsualFaces(d, e, nVertices, m);
  uint32_t f[4];
  for (uint64_t i = first; i < e.count; ++i) {
    for (const Property& p : e.props) {
      if (!p.list) {
        d.skip(p.type, e, i);
        continue;
      }
      const int64_t n = d.integer(p.countType, e, i);
      if (n < 0) throw std::runtime_error(d.where(e, i) + ": negative list length");
      if (!e.isIndexList(p)) {
        for (int64_t k = 0; k < n; ++k) d.skip(p.type, e, i);
        continue;
      }
      if (n != 3 && n != 4) {  // pbrt-v4 ignores such faces with a warning; so does the caller
        for (int64_t k = 0; k < n; ++k) d.skip(p.type, e, i);
        ++skipped;
        continue;
      }
      if (!d.ascii()) {
        const size_t s = sizeOf(p.type);
        const char* q = d.take(size_t(n) * s, e, i);
        for (int64_t k = 0; k < n; ++k) {
          const int64_t idx = p.type == Type::I32 || p.type == Type::U32
                                  ? int64_t(p.type == Type::I32 ? int64_t(loadRaw<int32_t>(q + 4 * k, d.swap()))
                                                                : int64_t(loadRaw<uint32_t>(q + 4 * k, d.swap())))
                                  : loadInt(q + s * size_t(k), p.type, d.swap());
          if (idx < 0 || uint64_t(idx) >= nVertices)
            throw std::runtime_error(d.where(e, i) + ": vertex index " + std::to_string(idx) + " out of range (" +
                                     std::to_string(nVertices) + " vertices)");
          f[k] = uint32_t(idx);
        }
      } else {
        for (int64_t k = 0; k < n; ++k) {
          const int64_t idx = d.integer(p.type, e, i);
          if (idx < 0 || uint64_t(idx) >= nVertices)
            throw std::runtime_error(d.where(e, i) + ": vertex index " + std::to_string(idx) + " out of range (" +
                                     std::to_string(nVertices) + " vertices)");
          f[k] = uint32_t(idx);
        }
      }
      addFace(f, n, m);
    }
  }
}

void skipElement(Data& d, const Element& e) {
  for (uint64_t i = 0; i < e.count; ++i)
    for (const Property& p : e.props) {
      if (!p.list) {
        d.skip(p.type, e, i);
        continue;
      }
      const int64_t n = d.integer(p.countType, e, i);
      if (n < 0) throw std::runtime_error(d.where(e, i) + ": negative list length");
      for (int64_t k = 0; k < n; ++k) d.skip(p.type, e, i);
    }
}

readers::ByteBuffer readFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // a FIFO must not block the open
  if (fd < 0) fail(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    fail(path, "not a regular file");
  }
  if (uint64_t(st.st_size) > kMaxPlyBytes) {
    ::close(fd);
    fail(path, "larger than the " + std::to_string(kMaxPlyBytes >> 30) + " GiB limit of a PLY file");
  }
  readers::ByteBuffer s = readers::readBytesUpTo(fd, size_t(st.st_size));
  ::close(fd);
  return s;
}

std::string readGzip(const std::string& path) {
  gzFile g = gzopen(path.c_str(), "rb");
  if (!g) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::string s;
  std::array<char, 1 << 16> buf;
  for (;;) {
    const int r = gzread(g, buf.data(), unsigned(buf.size()));
    if (r < 0) {
      int err = 0;
      const std::string msg = gzerror(g, &err);
      gzclose(g);
      fail(path, "gzip error: " + msg);
    }
    if (r == 0) break;
    if (s.size() + size_t(r) > kMaxPlyBytes) {
      gzclose(g);
      fail(path, "decompresses to more than the " + std::to_string(kMaxPlyBytes >> 30) + " GiB limit of a PLY file");
    }
    s.append(buf.data(), size_t(r));
  }
  gzclose(g);
  return s;
}

}  // namespace

PlyMesh parsePly(const std::string& name, std::string_view bytes) {
  const Header h = parseHeader(name, bytes);
  checkCounts(name, h, bytes.size() - h.dataStart);
  const Element* vertex = nullptr;
  for (const Element& e : h.elements)
    if (e.isVertex()) vertex = &e;
  if (!vertex) fail(name, "no 'vertex' element");
  PlyMesh m;
  Data d(name, bytes, h);
  size_t skipped = 0;
  try {
    for (const Element& e : h.elements) {
      if (e.isVertex()) readVertices(d, e, m);
      else if (e.isFace()) readFaces(d, e, vertex->count, m, skipped);
      else skipElement(d, e);
    }
  } catch (const std::runtime_error& ex) {
    const std::string what = ex.what();
    if (what.rfind(name, 0) == 0) throw;
    fail(name, what);
  }
  m.skippedFaces = skipped;
  return m;
}

namespace {

// Each quad v0 v1 v2 v3 as v0 v1 v2 and v0 v2 v3, after the triangles in t.
void appendQuadTriangles(const PlyMesh& m, std::vector<uint32_t>& t) {
  t.reserve(t.size() + m.quads.size() / 4 * 6);
  for (size_t q = 0; q + 3 < m.quads.size(); q += 4) {
    const uint32_t* v = &m.quads[q];
    t.insert(t.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
  }
}

}  // namespace

std::vector<uint32_t> triangles(const PlyMesh& m) {
  std::vector<uint32_t> t = m.indices;
  appendQuadTriangles(m, t);
  return t;
}

std::vector<uint32_t> takeTriangles(PlyMesh& m) {
  std::vector<uint32_t> t = std::move(m.indices);
  m.indices = {};
  appendQuadTriangles(m, t);
  m.quads = {};
  return t;
}

size_t nonPlanarQuads(const PlyMesh& m) {
  size_t n = 0;
  for (size_t q = 0; q + 3 < m.quads.size(); q += 4) {
    const V3 a = m.positions[m.quads[q]], b = m.positions[m.quads[q + 1]], c = m.positions[m.quads[q + 2]],
             d = m.positions[m.quads[q + 3]];
    const V3 nrm = cross(b - a, c - a);
    const float len = length(nrm), size = std::max({length(b - a), length(c - a), length(d - a)});
    if (len > 0 && std::fabs(dot(d - a, nrm)) / len > 1e-5f * size) ++n;
  }
  return n;
}

PlyMesh readPly(const std::string& path) {
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  if (gz) return parsePly(path, readGzip(path));
  const readers::ByteBuffer bytes = readFile(path);
  return parsePly(path, bytes.view());
}

}  // namespace sph::render::ply
