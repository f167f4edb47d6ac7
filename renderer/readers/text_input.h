// What every scene reader shares: errors that name file:line, tokens quoted safely for messages,
// bounded reading of text inputs, the statement splitter of the line-based formats (OBJ, MTL) and
// a per-file warning cap. Format and input limits documented in docs/renderer.md.
#pragma once
#include <cstdint>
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
// At most `size` bytes from the open file descriptor (a read interrupted by a signal is retried;
// an error or the end of the file ends it early): what the binary and pbrt-v4 readers load.
std::string readUpTo(int fd, size_t size);

// The scene digest: folds the bytes of one more input file into h.
uint64_t hashBytes(uint64_t h, const std::string& s);
// The digest as the scene stores it (16 hex digits).
std::string hashHex(uint64_t h);

// One statement of a line-based format (OBJ, MTL).
struct Statement {
  int line;
  std::string_view text;  // the line without leading blanks; starts with the keyword
  std::string_view key;
  std::string_view rest;  // after the keyword and one separator (what tinyobjloader parses)
};

// Calls fn(statement) for every non-blank, non-comment line of an OBJ or MTL text. Lines end at
// "\n", "\r\n" or a lone "\r", as tinyobjloader splits them (a validator that kept "#...\rf 1 2 3"
// as one comment line let tinyobjloader parse a face it had never checked); words are separated
// by spaces and tabs only, as in tinyobjloader. The validators and tinyobjloader see the same
// bytes through this one splitter, so they cannot disagree on what a line is.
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
