#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/input_file.hpp"

namespace noctua::io {
namespace fs = std::filesystem;

std::string temp_sibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  std::string name = ".noctua-tmp-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + "-" + p.filename().string();
  return (p.parent_path() / name).string();
}

void commit_temp(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw_runtime("", path, "cannot move output into place: " + why);
  }
}

void make_parent_dirs(const std::string& path) {
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw_runtime("", parent.string(), "cannot create directory: " + ec.message());
}

void throw_errno(const std::string& path, const std::string& what, int err) {
  if (err == ENOSPC || err == EDQUOT)
    throw DiskFull(format_message("", path, "", "", what + ": disk full (" + std::strerror(err) + ")"));
  throw_runtime("", path, what + ": " + std::strerror(err));
}

void write_bytes_atomic(const std::string& path, const void* data, size_t size) {
  make_parent_dirs(path);
  const std::string tmp = temp_sibling(path);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno(path, "cannot write", errno);
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  int err = 0;
  while (left > 0 && err == 0) {
    ssize_t n = ::write(fd, p, left);
    if (n > 0) {
      p += n;
      left -= static_cast<size_t>(n);
    } else if (n < 0 && errno != EINTR) {
      err = errno;
    } else if (n == 0) {
      err = EIO;  // write(2) returning 0 for a non-zero count: nothing more will go
    }
  }
  // Some file systems (NFS, quotas) report a full disk only at close.
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw_errno(path, "cannot write", err);
  }
  commit_temp(tmp, path);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  write_bytes_atomic(path, text.data(), text.size());
}

std::string read_text_file(const std::string& path) {
  check_input_file(path);  // a FIFO or device would block or never end
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_runtime("", path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

}  // namespace noctua::io

namespace noctua::io {

int remove_stale_temps(const std::string& dir) {
  static const std::string prefix = ".noctua-tmp-";
  std::error_code ec;
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec)) {
    std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) {
      if (fs::remove(e.path(), ec)) ++removed;
    }
  }
  return removed;
}

}  // namespace noctua::io
