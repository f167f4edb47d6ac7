#include "common/files.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "common/signals.h"

namespace sph {
namespace fs = std::filesystem;

namespace {

std::string sysError(int err) { return std::strerror(err); }

fs::path folderOf(const fs::path& p) { return p.parent_path().empty() ? fs::path(".") : p.parent_path(); }

fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) return fs::path(p).lexically_normal();
  // A symlink at the end is followed even when its target does not exist yet: a writer that opens
  // the path (a checkpoint, an appended log) creates the file at the target.
  for (int hop = 0; hop < 40 && fs::is_symlink(a, ec); ++hop) {
    const fs::path t = fs::read_symlink(a, ec);
    if (ec) break;
    a = t.is_absolute() ? t : a.parent_path() / t;
  }
  fs::path c = fs::weakly_canonical(a, ec);
  return ec ? a.lexically_normal() : c;
}

void writeAll(int fd, const std::string& bytes, const std::string& what) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      throw std::runtime_error(what + ": write failed: " + sysError(err));
    }
    done += size_t(n);
  }
}

}  // namespace

std::string temporaryPathFor(const std::string& path) {
  const fs::path p(path);
  std::string name = ".";
  name.append(p.stem().string()).append(".tmp").append(std::to_string(::getpid())).append(p.extension().string());
  return (p.parent_path() / name).string();
}

int removeStaleTemporaries(const std::string& path) {
  const fs::path p(path);
  std::string head = ".";
  head.append(p.stem().string()).append(".tmp");
  const std::string tail = p.extension().string();
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folderOf(p), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() <= head.size() + tail.size() || n.compare(0, head.size(), head) != 0 ||
        n.compare(n.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const char* b = n.data() + head.size();
    const char* e = n.data() + n.size() - tail.size();
    long pid = 0;
    const auto [q, perr] = std::from_chars(b, e, pid);
    if (perr != std::errc() || q != e || pid <= 0 || pid == long(::getpid())) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    std::error_code rm;
    if (fs::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

void checkOutputPath(const std::string& param, const std::string& path) {
  if (path.empty()) throw std::runtime_error(param + ": empty output path");
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw std::runtime_error(param + " " + path + ": is a directory; give a file name");
  const fs::path dir = folderOf(path);
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error(param + " " + path + ": output folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0) {
    const int err = errno;
    throw std::runtime_error(param + " " + path + ": output folder '" + dir.string() + "' is not writable (" +
                             sysError(err) + ")");
  }
}

bool sameFile(const std::string& a, const std::string& b) {
  if (resolved(a) == resolved(b)) return true;
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

bool insideFolder(const std::string& path, const std::string& folder) {
  const fs::path p = resolved(path), f = resolved(folder);
  auto pi = p.begin();
  for (auto fi = f.begin(); fi != f.end(); ++fi, ++pi) {
    if (fi->empty()) continue;  // a trailing separator
    if (pi == p.end() || *pi != *fi) return false;
  }
  return true;
}

void checkNoAliasing(const std::vector<PathParam>& inputs, const std::vector<PathParam>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const PathParam& o = outputs[i];
    if (o.path.empty()) continue;
    for (const PathParam& in : inputs)
      if (!in.path.empty() && sameFile(o.path, in.path))
        throw std::runtime_error(o.param + " " + o.path + " is the same file as the input " + in.param + " " +
                                 in.path + " (" + resolved(in.path).string() + "): an output never overwrites an input");
    for (size_t j = 0; j < i; ++j)
      if (!outputs[j].path.empty() && sameFile(o.path, outputs[j].path))
        throw std::runtime_error(o.param + " " + o.path + " is the same file as the output " + outputs[j].param + " " +
                                 outputs[j].path + " (" + resolved(o.path).string() + "): give each output its own file");
  }
}

OutputSet::~OutputSet() { discard(); }

void OutputSet::discard() {
  for (const Entry& e : staged_) {
    ::unlink(e.tmp.c_str());
    unregisterTemporary(e.slot);
  }
  staged_.clear();
}

void OutputSet::stage(const std::string& path, const Writer& write) {
  checkOutputPath("output", path);
  for (const Entry& e : staged_)
    if (sameFile(e.path, path)) throw std::runtime_error(path + ": written twice in one run (same file as " + e.path + ")");
  removeStaleTemporaries(path);
  Entry e{path, temporaryPathFor(path), -1};
  e.slot = registerTemporary(e.tmp);
  try {
    write(e.tmp);
  } catch (const std::exception& ex) {
    ::unlink(e.tmp.c_str());
    unregisterTemporary(e.slot);
    throw std::runtime_error(path + ": cannot write: " + ex.what());
  } catch (...) {
    ::unlink(e.tmp.c_str());
    unregisterTemporary(e.slot);
    throw;
  }
  staged_.push_back(std::move(e));
}

void OutputSet::stageText(const std::string& path, const std::string& bytes) {
  stage(path, [&](const std::string& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      throw std::runtime_error(path + ": cannot create temporary file " + tmp + ": " + sysError(err));
    }
    try {
      writeAll(fd, bytes, path);
      if (::fsync(fd) != 0) {
        const int err = errno;
        throw std::runtime_error(path + ": fsync failed: " + sysError(err));
      }
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) {
      const int err = errno;
      throw std::runtime_error(path + ": close failed: " + sysError(err));
    }
  });
}

void OutputSet::commit() {
  while (!staged_.empty()) {
    Entry& e = staged_.front();
    if (::rename(e.tmp.c_str(), e.path.c_str()) != 0) {
      const int err = errno;  // before unlink() and friends overwrite it
      const std::string msg = e.path + ": cannot rename the temporary file " + e.tmp + " over it: " + sysError(err);
      discard();
      throw std::runtime_error(msg);
    }
    unregisterTemporary(e.slot);
    staged_.erase(staged_.begin());
  }
}

void appendDurably(const std::string& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw std::runtime_error("cannot open '" + path + "' for appending: " + sysError(err));
  }
  try {
    writeAll(fd, bytes, path);
    if (::fsync(fd) != 0) {
      const int err = errno;
      throw std::runtime_error("cannot fsync '" + path + "': " + sysError(err));
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  OutputSet out;
  out.stageText(path, bytes);
  out.commit();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace sph
