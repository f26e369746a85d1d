#pragma once
// "Two writers on one output directory": an advisory lock (flock(2)) on each
// output directory for the whole run. The lock file "<dir>/.noctua-lock" records
// its holder (tool, pid, host, start time) so that a refused writer can say who
// holds it. A run without --shard takes it exclusively. The shards of one run
// (--shard K/N, same N) share it: each takes it shared, plus an exclusive lock
// on "<dir>/.noctua-lock.shard-K-of-N", so shards K/N can write one directory
// together while a second K/N, an unsharded run or a run split another way
// (--shard J/M, M != N) is refused. Lock files are dot files that match neither
// an output pattern nor the temporary prefix ".noctua-tmp-"; the last holder
// removes them when it releases.
#include <memory>
#include <string>
#include <vector>

namespace noctua::app {

struct Shard;

class DirLock {
 public:
  // Creates `dir` when needed and locks it; throws a usage Error naming the
  // directory and the holder when another run holds it.
  DirLock(const std::string& tool, const std::string& dir, const Shard& shard);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

  static constexpr const char* kFileName = ".noctua-lock";

 private:
  void release();
  struct Held {
    std::string path;
    int fd = -1;
  };
  std::vector<Held> held_;  // the directory lock, then the shard's own lock
};

}  // namespace noctua::app
