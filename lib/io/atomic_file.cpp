#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "io/input_file.hpp"

namespace noctua::io {
namespace fs = std::filesystem;

namespace {

std::string first_line_of(const char* path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// NOCTUA_FAULT_AFTER_WRITES as a positive count, else 0 (no fault).
long fault_after_writes() {
  static const long n = [] {
    const char* v = std::getenv("NOCTUA_FAULT_AFTER_WRITES");
    if (v == nullptr || *v == '\0') return 0L;
    char* end = nullptr;
    errno = 0;
    long x = std::strtol(v, &end, 10);
    return (*end == '\0' && errno == 0 && x > 0) ? x : 0L;
  }();
  return n;
}

void maybe_inject_fault(const std::string& path) {
  static std::atomic<long> commits{0};
  const long limit = fault_after_writes();
  if (limit == 0 || ++commits != limit) return;
  const std::string line =
      "fault injection: killed after atomic write " + std::to_string(limit) + ": " + path + "\n";
  (void)!::write(STDERR_FILENO, line.data(), line.size());
  ::raise(SIGKILL);
}

}  // namespace

bool is_temp_name(const std::string& filename) { return filename.rfind(kTempPrefix, 0) == 0; }

const std::string& temp_writer_id() {
  // A pid names a process only within one PID namespace of one boot of one host.
  static const std::string id = [] {
    char host[HOST_NAME_MAX + 1] = {};
    ::gethostname(host, sizeof host - 1);
    char ns[64] = {};
    (void)!::readlink("/proc/self/ns/pid", ns, sizeof ns - 1);
    return sha256_hex(std::string(host) + "\n" + first_line_of("/proc/sys/kernel/random/boot_id") + "\n" + ns)
        .substr(0, 12);
  }();
  return id;
}

std::string temp_sibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  std::string head = kTempPrefix + temp_writer_id() + "-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + "-";
  std::string name = p.filename().string();
  if (head.size() + name.size() > NAME_MAX) {
    // Only the extension matters to the writers (it picks the format); a long one is no format.
    std::string ext = p.extension().string();
    name = sha256_hex(name).substr(0, 16) + (ext.size() <= 32 ? ext : "");
  }
  return (p.parent_path() / (head + name)).string();
}

namespace {
std::mutex protected_mutex;
std::set<std::pair<dev_t, ino_t>> protected_inputs;

bool is_protected(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  std::lock_guard<std::mutex> lock(protected_mutex);
  return protected_inputs.count({st.st_dev, st.st_ino}) > 0;
}
}  // namespace

void protect_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return;
  std::lock_guard<std::mutex> lock(protected_mutex);
  protected_inputs.insert({st.st_dev, st.st_ino});
}

void commit_temp(const std::string& tmp, const std::string& path) {
  if (is_protected(path)) {
    std::remove(tmp.c_str());
    throw_usage("", path, "", "", "is an input of this run: refusing to replace it");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw_runtime("", path, "cannot move output into place: " + why);
  }
  maybe_inject_fault(path);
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

namespace {

// True only for a temp_sibling name of this host, boot and PID namespace whose pid
// no longer runs.
bool provably_dead(const std::string& name) {
  const std::string mine = kTempPrefix + temp_writer_id() + "-";
  if (name.compare(0, mine.size(), mine) != 0) return false;
  const char* digits = name.c_str() + mine.size();
  char* end = nullptr;
  errno = 0;
  const long pid = std::strtol(digits, &end, 10);
  if (end == digits || *end != '-' || errno != 0 || pid <= 0 || pid > INT_MAX) return false;
  if (pid == ::getpid()) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;  // EPERM: alive, another user's
}

}  // namespace

int remove_stale_temps(const std::string& dir) {
  std::error_code ec;
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!is_temp_name(name) || !e.is_regular_file(ec) || e.is_symlink(ec) || !provably_dead(name)) continue;
    if (fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace noctua::io
