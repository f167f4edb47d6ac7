// Bounded text input, messages and the statement splitter shared by the scene readers.
#include "renderer/readers/text_input.h"
#include "common/strings.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "common/hash.h"
#include "samplers/hash.h"

namespace sph::render::readers {

void failAt(const std::string& file, int line, const std::string& msg) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + msg);
}
void failFile(const std::string& file, const std::string& msg) { throw std::runtime_error(file + ": " + msg); }

std::string shown(std::string_view s) { return quotedForMessage(s, 40); }

std::string fmtNum(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Size caps of the text inputs (docs/renderer.md, "Input limits"). Geometry beyond a few hundred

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

std::string readUpTo(int fd, size_t size) {
  std::string s(size, '\0');
  size_t got = 0;
  while (got < s.size()) {
    const ssize_t r = ::read(fd, s.data() + got, s.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += size_t(r);
  }
  s.resize(got);
  return s;
}

uint64_t hashBytes(uint64_t h, const std::string& s) {
  // FNV-1a over the bytes, folded through splitmix so the digest mixes well.
  const uint64_t f = sph::fnv1a64(s);
  return sph::mix64(h ^ f ^ sph::mix64(s.size()));
}


std::string hashHex(uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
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

Warnings::~Warnings() {
  if (dropped_) out_.push_back(file_ + ": " + std::to_string(dropped_) + " more warning(s) not shown");
}

void Warnings::add(int line, const std::string& msg) {
  if (n_++ < kMaxWarningsPerFile) out_.push_back(file_ + ":" + std::to_string(line) + ": " + msg);
  else ++dropped_;
}

}  // namespace sph::render::readers
