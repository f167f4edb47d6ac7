// Bounded text input, messages and the statement splitter shared by the scene readers.
#include "renderer/readers/text_input.h"
#include "common/strings.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <utility>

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

namespace {

// Reads the regular file `path` into s (std::string or ByteBuffer: size(), data(), resize(n)
// keeping the bytes), checked as readText says; returns how many leading bytes are a UTF-8
// byte-order mark (0 or 3), which the caller drops.
template <class Buffer>
size_t readTextInto(const std::string& path, const char* what, const char* article, uint64_t cap, Buffer& s) {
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
  s.resize(size_t(st.st_size));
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
  const std::string_view v(s.data(), s.size());
  if (v.size() > cap) failFile(path, std::string(what) + " is larger than the limit of " + std::to_string(cap) + " bytes");
  if (v.size() >= 2 && ((v[0] == '\xff' && v[1] == '\xfe') || (v[0] == '\xfe' && v[1] == '\xff')))
    failFile(path, std::string(what) + " is UTF-16 or UTF-32 text; save it as UTF-8");
  const size_t bom = v.substr(0, 3) == "\xef\xbb\xbf" ? 3 : 0;
  if (const size_t z = v.find('\0', bom); z != std::string_view::npos)
    failAt(path, 1 + int(std::count(v.begin() + std::ptrdiff_t(bom), v.begin() + std::ptrdiff_t(z), '\n')),
           std::string("NUL byte: not a text file (") + what + " must be UTF-8 text)");
  return bom;
}

}  // namespace

std::string readText(const std::string& path, const char* what, const char* article, uint64_t cap) {
  std::string s;
  if (const size_t bom = readTextInto(path, what, article, cap, s)) s.erase(0, bom);
  return s;
}

ByteBuffer readTextBuffer(const std::string& path, const char* what, const char* article, uint64_t cap) {
  ByteBuffer b;
  b.begin_ = readTextInto(path, what, article, cap, b);
  return b;
}

ByteBuffer::ByteBuffer(ByteBuffer&& o) noexcept
    : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)), mapped_(std::exchange(o.mapped_, 0)),
      begin_(std::exchange(o.begin_, 0)) {}

ByteBuffer& ByteBuffer::operator=(ByteBuffer&& o) noexcept {
  if (this != &o) {
    if (data_) ::munmap(data_, mapped_);
    data_ = std::exchange(o.data_, nullptr), size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, 0), begin_ = std::exchange(o.begin_, 0);
  }
  return *this;
}

ByteBuffer::~ByteBuffer() {
  if (data_) ::munmap(data_, mapped_);
}

void ByteBuffer::resize(size_t n) {
  if (n > mapped_) {
    const size_t page = size_t(::sysconf(_SC_PAGESIZE));
    const size_t want = (n + 65536 + page - 1) / page * page;  // room for the read that sees the end
    void* p = data_ ? ::mremap(data_, mapped_, want, MREMAP_MAYMOVE)
                    : ::mmap(nullptr, want, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<char*>(p), mapped_ = want;
    adviseHugePages(data_, mapped_);
  }
  size_ = n;
}

namespace {

// At most `size` bytes from fd into s (std::string or ByteBuffer).
template <class Buffer>
void readUpToInto(int fd, size_t size, Buffer& s) {
  s.resize(size);
  size_t got = 0;
  while (got < s.size()) {
    const ssize_t r = ::read(fd, s.data() + got, s.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += size_t(r);
  }
  s.resize(got);
}

}  // namespace

ByteBuffer readBytesUpTo(int fd, size_t size) {
  ByteBuffer s;
  readUpToInto(fd, size, s);
  return s;
}

std::string readUpTo(int fd, size_t size) {
  std::string s;
  readUpToInto(fd, size, s);
  return s;
}

void adviseHugePages(const void* p, size_t bytes) {
  // Only buffers that are mappings of their own: advice on heap memory would outlive the buffer
  // and give later small allocations there 2 MiB pages.
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (bytes < 2 * kHuge) return;
  const uintptr_t start = reinterpret_cast<uintptr_t>(p);
  const uintptr_t a = (start + kHuge - 1) & ~(kHuge - 1), b = (start + bytes) & ~(kHuge - 1);
  // The aligned start as an offset into the buffer (pointer arithmetic, not an integer cast).
  auto* first = const_cast<char*>(static_cast<const char*>(p)) + (a - start);
  if (b > a) ::madvise(first, b - a, MADV_HUGEPAGE);  // advice: a refusal changes nothing
}

uint64_t hashBytes(uint64_t h, std::string_view s) {
  // The wide digest: a scene's identity reads every byte of its meshes and images.
  return sph::wideDigest64(s.data(), s.size(), h);
}


std::string hashHex(uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  for (std::string_view w = nextWord(s); !w.empty(); w = nextWord(s)) out.push_back(w);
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
