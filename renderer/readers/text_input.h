// What every scene reader shares: errors that name file:line, tokens quoted safely for messages,
// bounded reading of text inputs, the statement splitter of the line-based formats (OBJ, MTL) and
// a per-file warning cap. Format and input limits documented in docs/renderer.md.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace sph::render::readers {

// Size caps of the text inputs (docs/renderer.md, "Input limits"). Geometry beyond a few hundred
// triangles belongs in OBJ files, so the JSON cap is lower.
inline constexpr uint64_t kMaxJsonBytes = uint64_t(64) << 20;
inline constexpr uint64_t kMaxObjBytes = uint64_t(1) << 30;
inline constexpr uint64_t kMaxMtlBytes = uint64_t(16) << 20;
inline constexpr size_t kMaxWarningsPerFile = 20;

[[noreturn]] void failAt(const std::string& file, int line, const std::string& msg);
[[noreturn]] void failFile(const std::string& file, const std::string& msg);

// A token of the input, quoted for a message: at most 40 bytes, bytes outside printable ASCII as
// \xNN, so no message carries control characters or a megabyte-long name.
std::string shown(std::string_view s);
// A number as messages print it (%g).
std::string fmtNum(double v);

// Reads a whole text input. Only regular files are read (a directory, FIFO, device or socket is
// refused by what it is, before any byte is read: /dev/zero or a FIFO would never end), at most
// `cap` bytes. A UTF-8 byte-order mark is dropped; UTF-16/32 text and NUL bytes are refused (both
// parsers would read them differently and neither as the user meant). `what` names the kind of
// file in messages ("OBJ file"), `article` its article ("an").
std::string readText(const std::string& path, const char* what, const char* article, uint64_t cap);
// File bytes in anonymous memory of their own (a mapping of their own, huge pages advised, not
// zeroed by hand; the memory returns to the system when the buffer goes): what the OBJ and PLY
// readers read a big file into.
class ByteBuffer {
 public:
  ByteBuffer() = default;
  ByteBuffer(ByteBuffer&& o) noexcept;
  ByteBuffer& operator=(ByteBuffer&& o) noexcept;
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;
  ~ByteBuffer();
  std::string_view view() const { return {data_ + begin_, size_ - begin_}; }
  // All the bytes read (with a text's byte-order mark, if any).
  char* data() { return data_; }
  const char* data() const { return data_; }
  size_t size() const { return size_; }
  void resize(size_t n);  // keeps the bytes

 private:
  friend ByteBuffer readTextBuffer(const std::string&, const char*, const char*, uint64_t);
  friend ByteBuffer readBytesUpTo(int fd, size_t size);
  char* data_ = nullptr;
  size_t size_ = 0, mapped_ = 0, begin_ = 0;  // begin_: after the byte-order mark
};
// readText into a ByteBuffer (no copy of a 1 GiB OBJ through the heap).
ByteBuffer readTextBuffer(const std::string& path, const char* what, const char* article, uint64_t cap);
// readUpTo into a ByteBuffer.
ByteBuffer readBytesUpTo(int fd, size_t size);
// At most `size` bytes from the open file descriptor (a read interrupted by a signal is retried;
// an error or the end of the file ends it early): what the binary and pbrt-v4 readers load.
std::string readUpTo(int fd, size_t size);

// Asks the kernel for transparent huge pages (2 MiB) in the whole pages of [p, p + bytes) where it
// offers them on request (Linux's "madvise" mode): the first touch of a 4 KiB page costs about as
// much as parsing its bytes on a virtual machine, and a big mesh's text and arrays are touched
// once each. [p, p + bytes) must be a mapping of its own (a ByteBuffer, or a heap block of at least
// kOwnMappingBytes). Below 4 MiB, and where the kernel declines, nothing changes.
void adviseHugePages(const void* p, size_t bytes);
// glibc's malloc serves a block of at least this size by a mapping of its own (its largest
// dynamic mmap threshold, DEFAULT_MMAP_THRESHOLD_MAX on 64-bit systems).
inline constexpr size_t kOwnMappingBytes = size_t(32) << 20;
// v.reserve(n), with huge pages advised for the new buffer (before any of it is touched) when it
// is a mapping of its own.
template <class T>
void reserveHuge(std::vector<T>& v, size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  if (v.capacity() * sizeof(T) >= kOwnMappingBytes) adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

// The scene digest: folds the bytes of one more input file into h.
uint64_t hashBytes(uint64_t h, std::string_view s);
// The digest as the scene stores it (16 hex digits).
std::string hashHex(uint64_t h);

// One statement of a line-based format (OBJ, MTL).
struct Statement {
  int line;
  std::string_view text;  // the line without leading blanks; starts with the keyword
  std::string_view key;
  std::string_view rest;  // after the keyword and one separator
};

// Calls fn(statement) for every non-blank, non-comment line of an OBJ or MTL text. Lines end at
// "\n", "\r\n" or a lone "\r", as tinyobjloader splits them (a validator that kept "#...\rf 1 2 3"
// as one comment line let tinyobjloader parse a face it had never checked); words are separated
// by spaces and tabs only, as in tinyobjloader. The OBJ reader and the MTL validator both read
// through this one splitter, and tinyobjloader's MTL reader gets the very bytes validated, so they
// cannot disagree on what a line is. Each line end is found by memchr from a remembered position,
// so every byte is scanned about once whatever the line ends.
template <class Fn>
void forEachStatement(std::string_view text, Fn fn) {
  const char* const base = text.data();
  const size_t size = text.size();
  size_t nextLf = 0, nextCr = 0;  // the next '\n' and '\r' at or after where they were last searched
  bool lfKnown = false, crKnown = false;
  auto find = [&](size_t from, char c, size_t& at, bool& known) {
    if (known && at >= from) return;
    const void* q = std::memchr(base + from, c, size - from);
    at = q ? size_t(static_cast<const char*>(q) - base) : size;
    known = true;
  };
  int ln = 0;
  for (size_t pos = 0; pos < size;) {
    find(pos, '\n', nextLf, lfKnown);
    find(pos, '\r', nextCr, crKnown);
    const size_t end = std::min(nextLf, nextCr);
    std::string_view line(base + pos, end - pos);
    pos = end == size ? end : end + ((base[end] == '\r' && end + 1 < size && base[end + 1] == '\n') ? 2 : 1);
    ++ln;
    size_t a = 0;
    while (a < line.size() && (line[a] == ' ' || line[a] == '\t')) ++a;
    if (a == line.size() || line[a] == '#') continue;
    line.remove_prefix(a);
    size_t k = 0;
    while (k < line.size() && line[k] != ' ' && line[k] != '\t') ++k;
    fn(Statement{ln, line, line.substr(0, k), line.substr(std::min(k + 1, line.size()))});
  }
}

// The next blank-separated word of s (spaces and tabs), removed from s with the blanks before
// it; empty at the end.
inline std::string_view nextWord(std::string_view& s) {
  size_t a = 0;
  while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
  size_t b = a;
  while (b < s.size() && s[b] != ' ' && s[b] != '\t') ++b;
  const std::string_view w = s.substr(a, b - a);
  s.remove_prefix(b);
  return w;
}

// The blank-separated words of s (spaces and tabs).
std::vector<std::string_view> words(std::string_view s);

// Collects warnings of one file, at most kMaxWarningsPerFile (then one line saying how many more).
class Warnings {
 public:
  Warnings(std::vector<std::string>& out, std::string file) : out_(out), file_(std::move(file)) {}
  ~Warnings();
  Warnings(const Warnings&) = delete;
  Warnings& operator=(const Warnings&) = delete;
  void add(int line, const std::string& msg);

 private:
  std::vector<std::string>& out_;
  std::string file_;
  size_t n_ = 0, dropped_ = 0;
};

}  // namespace sph::render::readers
