#include "app/dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/log.hpp"
#include "app/tool.hpp"
#include "core/error.hpp"

namespace noctua::app {
namespace {
namespace fs = std::filesystem;

bool same_file(int fd, const std::string& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

// flock(op | LOCK_NB) on `path` (created when missing): the descriptor, or -1 when
// another process holds a conflicting lock. A releasing holder removes its lock
// file, so a lock taken on a file that was removed meanwhile is retried on the new one.
int lock_file(const std::string& path, int op) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw_runtime("", path, std::string("cannot create lock file: ") + std::strerror(errno));
    if (::flock(fd, op | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) return -1;
      throw_runtime("", path, std::string("cannot lock: ") + std::strerror(err));
    }
    if (same_file(fd, path)) return fd;
    ::close(fd);
  }
  throw_runtime("", path, "cannot lock: the lock file keeps being replaced");
}

// Does another process hold a lock on `path` that excludes a shared one?
bool held_exclusively(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

void write_holder(int fd, const std::string& tool, const Shard& shard) {
  const std::string text =
      nlohmann::json{{"tool", tool}, {"pid", ::getpid()}, {"host", host_name()},
                     {"shard", std::to_string(shard.index) + "/" + std::to_string(shard.count)},
                     {"started", utc_now_iso8601()}}
          .dump() +
      "\n";
  const bool noted = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, text.data(), text.size(), 0) == ssize_t(text.size());
  (void)noted;  // best effort: the lock holds without the note; only a refused writer's message is vaguer
}

// "noctua-disparity (pid 12 on host n1, shard 0/2, since 2026-...)" from a lock file.
std::string holder_of(const std::string& path) {
  char buf[1024] = {};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  const ssize_t n = fd < 0 ? -1 : ::read(fd, buf, sizeof buf - 1);
  if (fd >= 0) ::close(fd);
  const auto j = nlohmann::json::parse(std::string(buf, n > 0 ? size_t(n) : 0), nullptr, false);
  if (!j.is_object() || !j.contains("tool")) return "another run";
  auto s = [&](const char* k) { return j.contains(k) ? (j[k].is_string() ? j[k].get<std::string>() : j[k].dump()) : "?"; };
  std::string shard = s("shard") == "0/1" ? "" : ", shard " + s("shard");
  return s("tool") + " (pid " + s("pid") + " on host " + s("host") + shard + ", since " + s("started") + ")";
}

// Lock files of shards of `dir`: (path, N of K/N).
std::vector<std::pair<std::string, int>> shard_locks(const std::string& dir) {
  std::vector<std::pair<std::string, int>> out;
  std::error_code ec;
  const std::string prefix = std::string(DirLock::kFileName) + ".shard-";
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    int k = 0, n = 0;
    char extra = 0;
    if (name.rfind(prefix, 0) == 0 && std::sscanf(name.c_str() + prefix.size(), "%d-of-%d%c", &k, &n, &extra) == 2)
      out.emplace_back(e.path().string(), n);
  }
  return out;
}

[[noreturn]] void busy(const std::string& tool, const std::string& dir, const std::string& holder) {
  throw Error(ExitCode::kUsage, tool + ": " + dir + ": output directory is in use by " + holder +
                                    "; wait for it to finish or choose another output directory");
}

}  // namespace

DirLock::DirLock(const std::string& tool, const std::string& dir, const Shard& shard) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw_runtime(tool, dir, "cannot create directory: " + ec.message());
  const std::string main = (fs::path(dir) / kFileName).string();
  try {
    if (shard.count == 1) {
      const int fd = lock_file(main, LOCK_EX);
      if (fd < 0) {
        for (const auto& [path, n] : shard_locks(dir))
          if (held_exclusively(path)) busy(tool, dir, holder_of(path));
        busy(tool, dir, holder_of(main));
      }
      held_.push_back({main, fd});
      write_holder(fd, tool, shard);
      return;
    }
    const int fd = lock_file(main, LOCK_SH);
    if (fd < 0) busy(tool, dir, holder_of(main));
    held_.push_back({main, fd});
    const std::string own =
        main + ".shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
    const int own_fd = lock_file(own, LOCK_EX);
    if (own_fd < 0) busy(tool, dir, holder_of(own));
    held_.push_back({own, own_fd});
    write_holder(own_fd, tool, shard);
    // Shards of a run split another way select other frames: they would write the same ones.
    for (const auto& [path, n] : shard_locks(dir))
      if (n != shard.count && held_exclusively(path)) busy(tool, dir, holder_of(path));
  } catch (...) {
    release();
    throw;
  }
}

DirLock::~DirLock() { release(); }

void DirLock::release() {
  // The last holder removes the file: only while it holds the lock exclusively, and
  // only the file it locked (a writer that opened it meanwhile retries on a new one).
  for (auto it = held_.rbegin(); it != held_.rend(); ++it) {
    if (::flock(it->fd, LOCK_EX | LOCK_NB) == 0 && same_file(it->fd, it->path)) ::unlink(it->path.c_str());
    ::close(it->fd);
  }
  held_.clear();
}

}  // namespace noctua::app
