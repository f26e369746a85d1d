#pragma once
// Real GigE Vision on loopback for tests: Aravis's arv-fake-gv-camera-0.8
// (Debian aravis-tools) run as child processes, one per loopback address
// (127.0.0.1, 127.0.0.2, ...), each with its own serial, inside a private network
// namespace of the test process. The namespace keeps parallel test processes
// from fighting over GVCP port 3956 and keeps the fake cameras' discovery
// answers away from the host's network.
//
//   // first thing in the test process, before any thread and any Aravis call:
//   const std::string why = noctua::test::enter_private_network();
//   if (!why.empty()) GTEST_SKIP() << why;
//   noctua::test::FakeGvCameras cams({{"CAML"}, {"CAMR", 50}});  // CAMR loses 5% of its packets
//   if (!cams.skip_reason().empty()) GTEST_SKIP() << cams.skip_reason();
//   ... open cams.id(0) ("Aravis-Fake-CAML") ...; cams.kill(1);
//
// Children get SIGKILL when the test process dies (PR_SET_PDEATHSIG) and when the
// FakeGvCameras goes out of scope, so none outlives its test.
#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace noctua::test {

// Moves the process into a private network namespace with `lo` up: as root
// unshare(CLONE_NEWNET), otherwise CLONE_NEWUSER | CLONE_NEWNET with the caller
// mapped to root inside. Call it first thing, before any Aravis call and while
// the process is still single-threaded: the kernel refuses a user namespace to a
// threaded process, and threads started before stay in the old network (as root
// that is tolerated: threads libraries start while loading do no networking).
// Returns "" on success (and on every later call), else why it could not (a
// reason to skip with).
std::string enter_private_network();

struct FakeCamera {
  std::string serial;         // the device id becomes "Aravis-Fake-<serial>"
  int lost_per_thousand = 0;  // arv-fake-gv-camera -r: GVSP packets dropped per 1000
  // arv-fake-gv-camera -g: a GenICam file in place of the built-in one; it may add
  // register-less features (a constant DeviceTemperature) to the built-in XML
  // (fake_camera_genicam()), but must keep every register the fake camera has.
  std::string genicam;
};

// The fake camera's built-in GenICam XML (as arv-fake-gv-camera serves it).
std::string fake_camera_genicam();

class FakeGvCameras {
 public:
  // Starts cameras[i] on 127.0.0.(i + 1) and waits until Aravis discovery sees all
  // of them. Missing prerequisites (no namespace, no binary, no `ip`) leave
  // skip_reason() set and start nothing; a camera that dies or is not discovered
  // within `timeout` throws std::runtime_error (a real failure, not a skip).
  explicit FakeGvCameras(std::vector<FakeCamera> cameras,
                         std::chrono::milliseconds timeout = std::chrono::seconds(20));
  ~FakeGvCameras();
  FakeGvCameras(const FakeGvCameras&) = delete;
  FakeGvCameras& operator=(const FakeGvCameras&) = delete;

  const std::string& skip_reason() const { return skip_reason_; }
  size_t size() const { return cameras_.size(); }
  std::string id(size_t i) const { return "Aravis-Fake-" + cameras_.at(i).serial; }
  const std::string& serial(size_t i) const { return cameras_.at(i).serial; }
  std::string address(size_t i) const;
  // SIGKILL, as when a camera loses power; the process is reaped before this returns.
  void kill(size_t i);
  bool running(size_t i) const { return pids_.at(i) > 0; }

 private:
  void start(size_t i, const std::string& binary);
  void wait_until_discovered(std::chrono::milliseconds timeout);

  std::vector<FakeCamera> cameras_;
  std::vector<pid_t> pids_;
  std::string skip_reason_;
};

}  // namespace noctua::test
