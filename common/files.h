// Output files that are complete or absent: every output is written to a temporary file in its
// target's folder (".NAME.tmpPID.EXT") and renamed over the target only when all outputs of the
// run have been written. Temporaries are registered with the signal handlers (signals.h), and a
// later run of the same output removes those of processes that no longer exist.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace sph {

// ".NAME.tmpPID.EXT" beside `path` (the extension kept, so tools that look at it still work).
std::string temporaryPathFor(const std::string& path);
// Removes the temporaries of `path` left by processes that no longer run (PID in the name,
// checked with kill(pid, 0)). Returns how many were removed.
int removeStaleTemporaries(const std::string& path);

// Throws std::runtime_error naming `param` and `path` unless `path` can be written as a file:
// not empty, not a directory, in an existing, writable folder.
void checkOutputPath(const std::string& param, const std::string& path);

// A command-line file parameter: its option name (for messages) and the path given.
struct PathParam {
  std::string param, path;
};
// Throws std::runtime_error naming both parameters if an output resolves (after symlinks and
// "..", or as a hard link of an existing file) to an input or to another output. Empty paths
// (options not given) are skipped.
void checkNoAliasing(const std::vector<PathParam>& inputs, const std::vector<PathParam>& outputs);
// Whether the two paths name the same file (or would, once created), by the rules above.
bool sameFile(const std::string& a, const std::string& b);
// Whether `path` resolves to `folder` or to something below it.
bool insideFolder(const std::string& path, const std::string& folder);

// All-or-nothing outputs. stage() writes one output to its temporary at once (a throwing writer
// leaves nothing); commit() renames all of them; destroying the set before commit() removes every
// temporary, so a failed run leaves all targets as they were.
class OutputSet {
 public:
  using Writer = std::function<void(const std::string& temporaryPath)>;
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();
  void stage(const std::string& path, const Writer& write);
  void stageText(const std::string& path, const std::string& bytes);  // written and fsync'ed
  // Throws std::runtime_error with the system's reason if a rename fails (the remaining
  // temporaries are removed).
  void commit();

 private:
  struct Entry {
    std::string path, tmp;
    int slot = -1;
  };
  void discard();
  std::vector<Entry> staged_;
};

// The whole file as bytes; throws std::runtime_error "cannot read 'PATH'" when it cannot be opened.
std::string readFile(const std::string& path);

// One file, atomically (an OutputSet of one).
void writeFileAtomically(const std::string& path, const std::string& bytes);
// Appends `bytes` with one write(2) loop on an O_APPEND descriptor, then fsync: a crash leaves at
// most a torn last piece, never a reordered one. Throws std::runtime_error with the reason.
void appendDurably(const std::string& path, const std::string& bytes);

}  // namespace sph
