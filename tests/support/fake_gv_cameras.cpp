#include "fake_gv_cameras.hpp"

#include <arpa/inet.h>
#include <arv.h>
#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace noctua::test {

namespace {

constexpr const char* kFakeCamera = "arv-fake-gv-camera-0.8";

// `name` on PATH or in the sbin directories a non-root PATH often lacks; "" if absent.
std::string find_program(const std::string& name) {
  std::string path = ::getenv("PATH") ? ::getenv("PATH") : "";
  path += ":/usr/sbin:/sbin:/usr/bin:/bin";
  std::stringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::vector<char*> c_args(std::vector<std::string>& args) {
  std::vector<char*> out;
  for (auto& a : args) out.push_back(a.data());
  out.push_back(nullptr);
  return out;
}

// Runs a program to completion with its output discarded; returns its exit status (-1: did not run).
int run(std::vector<std::string> args) {
  auto argv = c_args(args);  // built before fork: the child only execs
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDOUT_FILENO), ::dup2(null, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int thread_count() {
  int n = 0;
  if (DIR* d = ::opendir("/proc/self/task")) {
    while (dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') ++n;
    ::closedir(d);
  }
  return n;
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f.flush());
}

std::string enter_once() {
  const std::string ip = find_program("ip");
  if (ip.empty()) return "fake cameras: `ip` not found (Debian package iproute2)";
  const uid_t uid = ::getuid();
  const gid_t gid = ::getgid();
  if (::geteuid() == 0) {
    // Only this thread moves; threads that libraries started while loading (the
    // sanitizer build loads log4cplus, which starts a pool) stay behind, which is
    // harmless as long as no Aravis call has been made yet: the threads Aravis
    // starts later are this thread's children and inherit its namespace.
    if (::unshare(CLONE_NEWNET) != 0)
      return std::string("fake cameras: unshare(CLONE_NEWNET) failed: ") + std::strerror(errno);
  } else {
    const int threads = thread_count();
    if (threads > 1)
      return "fake cameras: not root and the process already runs " + std::to_string(threads) +
             " threads, so it cannot enter a user namespace; call enter_private_network() first thing";
    if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0)
      return std::string("fake cameras: unshare(CLONE_NEWUSER | CLONE_NEWNET) failed (user namespaces disabled?): ") +
             std::strerror(errno);
    // Root inside the namespace, so that `ip` may configure its loopback.
    if (!write_file("/proc/self/setgroups", "deny") ||
        !write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
        !write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1"))
      return "fake cameras: cannot write the user namespace's uid/gid maps";
  }
  if (run({ip, "link", "set", "lo", "up"}) != 0) return "fake cameras: `ip link set lo up` failed in the new namespace";
  return "";
}

std::mutex& state_mutex() {
  static std::mutex m;
  return m;
}
bool g_entered = false;
std::string g_enter_reason = "fake cameras: enter_private_network() was not called";

// Whether a UDP socket is bound to `address`:3956 (the fake camera's GVCP port).
bool gvcp_port_bound(const std::string& address) {
  in_addr a{};
  if (::inet_pton(AF_INET, address.c_str(), &a) != 1) return false;
  char want[32];
  // /proc/net/udp prints the address as the hex of its in-memory (network order) word.
  std::snprintf(want, sizeof want, "%08X:0F74", a.s_addr);
  std::ifstream f("/proc/net/udp");
  for (std::string line; std::getline(f, line);)
    if (line.find(want) != std::string::npos) return true;
  return false;
}

}  // namespace

std::string fake_camera_genicam() {
  // An in-process fake camera (no network) holds the same XML as the program.
  ArvFakeCamera* camera = arv_fake_camera_new("XML");
  if (!camera) throw std::runtime_error("fake cameras: arv_fake_camera_new failed");
  size_t size = 0;
  const char* xml = arv_fake_camera_get_genicam_xml(camera, &size);
  std::string out = xml ? std::string(xml, size) : "";
  g_object_unref(camera);
  if (out.empty()) throw std::runtime_error("fake cameras: the fake camera has no GenICam XML");
  return out;
}

std::string enter_private_network() {
  std::lock_guard<std::mutex> lock(state_mutex());
  static bool tried = false;
  if (!tried) {
    tried = true;
    g_enter_reason = enter_once();
    g_entered = g_enter_reason.empty();
  }
  return g_enter_reason;
}

FakeGvCameras::FakeGvCameras(std::vector<FakeCamera> cameras, std::chrono::milliseconds timeout)
    : cameras_(std::move(cameras)), pids_(cameras_.size(), 0) {
  {
    std::lock_guard<std::mutex> lock(state_mutex());
    if (!g_entered) {
      skip_reason_ = g_enter_reason;
      return;
    }
  }
  const std::string binary = find_program(kFakeCamera);
  if (binary.empty()) {
    skip_reason_ = std::string("fake cameras: ") + kFakeCamera + " not found (Debian package aravis-tools)";
    return;
  }
  const std::string ip = find_program("ip");
  for (size_t i = 1; i < cameras_.size(); ++i) {
    // "replace" rather than "add": a second rig in the same process finds the address there.
    if (run({ip, "addr", "replace", address(i) + "/8", "dev", "lo"}) != 0)
      throw std::runtime_error("fake cameras: `ip addr replace " + address(i) + "/8 dev lo` failed");
  }
  try {
    for (size_t i = 0; i < cameras_.size(); ++i) start(i, binary);
    wait_until_discovered(timeout);
  } catch (...) {
    for (size_t i = 0; i < cameras_.size(); ++i) kill(i);
    throw;
  }
}

FakeGvCameras::~FakeGvCameras() {
  for (size_t i = 0; i < cameras_.size(); ++i) kill(i);
}

std::string FakeGvCameras::address(size_t i) const {
  if (i >= cameras_.size() || i > 253) throw std::out_of_range("fake cameras: no camera " + std::to_string(i));
  return "127.0.0." + std::to_string(i + 1);
}

void FakeGvCameras::start(size_t i, const std::string& binary) {
  std::vector<std::string> args = {binary, "-i", address(i), "-s", cameras_[i].serial};
  if (cameras_[i].lost_per_thousand > 0) args.insert(args.end(), {"-r", std::to_string(cameras_[i].lost_per_thousand)});
  if (!cameras_[i].genicam.empty()) args.insert(args.end(), {"-g", cameras_[i].genicam});
  auto argv = c_args(args);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fake cameras: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // Dies with the test process, however that ends.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDOUT_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  pids_[i] = pid;
}

void FakeGvCameras::wait_until_discovered(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto check_alive = [&] {
    for (size_t i = 0; i < cameras_.size(); ++i) {
      int status = 0;
      if (::waitpid(pids_[i], &status, WNOHANG) == pids_[i]) {
        pids_[i] = 0;
        throw std::runtime_error("fake cameras: " + id(i) + " on " + address(i) + " exited at start (status " +
                                 std::to_string(status) + ")");
      }
    }
  };
  // The sockets first (cheap to poll), then Aravis discovery (about 1 s a round).
  for (size_t i = 0; i < cameras_.size(); ++i) {
    while (!gvcp_port_bound(address(i))) {
      check_alive();
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("fake cameras: " + id(i) + " did not open " + address(i) + ":3956");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  for (;;) {
    arv_update_device_list();
    std::set<std::string> seen;
    for (unsigned k = 0, n = arv_get_n_devices(); k < n; ++k)
      if (const char* d = arv_get_device_id(k)) seen.insert(d);
    std::string missing;
    for (size_t i = 0; i < cameras_.size(); ++i)
      if (!seen.count(id(i))) missing += (missing.empty() ? "" : ", ") + id(i);
    if (missing.empty()) return;
    check_alive();
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error("fake cameras: discovery did not find " + missing);
  }
}

void FakeGvCameras::kill(size_t i) {
  const pid_t pid = pids_.at(i);
  if (pid <= 0) return;
  ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  pids_[i] = 0;
}

}  // namespace noctua::test
