#pragma once
// Helpers for the CLI tests: run the real noctua-* executables as subprocesses,
// give each test its own scratch directory, and synthesize stereo pairs with a
// known disparity so that no dataset is needed.
#include <gtest/gtest.h>
#include <sys/types.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace noctua::cli_test {

struct RunResult {
  int exit_code = -1;  // the process's exit status; 128 + signal when it was killed
  int signal = 0;      // the signal that ended it, 0 when it exited
  std::string out, err;
  // stdout parsed as JSON (fails the current test when it is not JSON).
  nlohmann::json json() const;
  // Non-empty lines of stderr.
  std::vector<std::string> err_lines() const;
  // "exit=..\nstdout:..\nstderr:.." for assertion messages.
  std::string describe() const;
};

// Absolute path of a tool built in this tree ("noctua-disparity").
std::string tool_path(const std::string& name);

// Test timeouts scale with the environment variable NOCTUA_TEST_TIMEOUT_SCALE
// (default 1; e.g. 3 on a machine shared by other jobs): run()'s and
// run_shell()'s timeout_s, the GUARDED unit tests' per-test watchdog, and every
// ctest TIMEOUT (read when ctest runs, cmake/NoctuaTestTimeout.cmake). A value
// that is not a number in (0, 1000] is an error, never silently 1.
double timeout_scale();

// Runs argv[0] (a path) with argv, stdin from `stdin_path` (default /dev/null),
// stdout and stderr captured. The process runs in its own process group; the group
// is killed with SIGKILL (and the test fails) when it is still running after
// `timeout_s` x timeout_scale() or holds more than 512 MiB resident, so that a hang
// or a runaway allocation fails one test instead of the suite or the machine.
// A loaded machine is not a failure: while the load average exceeds the CPUs
// and the child has used less than half its wall time in CPU (it waited for a
// CPU), the limit extends, up to three times. A timeout's message gives the
// child's CPU time and the load average, and says which it looks like: a hang
// (no CPU used), starvation on an overloaded machine, or a loop (CPU all along).
// `max_resident_mib` > 0 replaces that cap for third-party programs (headless
// chromium's processes together hold more than our tools ever should).
RunResult run(const std::vector<std::string>& argv, const std::string& stdin_path = "/dev/null", int timeout_s = 120,
              long max_resident_mib = 0);
// `/bin/sh -c command` (pipes, redirections).
RunResult run_shell(const std::string& command, int timeout_s = 120);
// run() with tool_path(tool) prepended.
RunResult run_tool(const std::string& tool, const std::vector<std::string>& args);

// Starts argv in the background with stdout/stderr sent to the given files.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out_file, const std::string& err_file);
// Waits for pid; returns its exit code (128 + signal when killed).
int wait_exit(pid_t pid);

// A fresh directory under $TMPDIR (or /tmp), removed with everything in it on
// destruction unless NOCTUA_KEEP_TEST_DIRS is set in the environment.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Random texture (fixed seed, so it is the same on every run), lightly blurred so
// that block matchers find an unambiguous minimum; 8-bit grey.
cv::Mat texture(int width, int height, uint64_t seed);

struct StereoPair {
  std::string left, right;
};
// Writes <dir>/<left_name> and <dir>/<right_name> (PNG), where right(x - d) = left(x)
// for the whole image: a fronto-parallel plane at disparity d.
StereoPair write_pair(const std::string& dir, const std::string& left_name, const std::string& right_name, int width,
                      int height, int disparity, uint64_t seed);
// n pairs <dir>/left/<id>.png and <dir>/right/<id>.png with ids 000, 001, ...
// (seed and disparity vary per frame). Returns the ids.
std::vector<std::string> write_sequence(const std::string& dir, int n, int width, int height, uint64_t seed = 1);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& bytes);
bool exists(const std::string& path);
// Regular files directly in dir (names only), sorted.
std::vector<std::string> list_dir(const std::string& dir);
nlohmann::json read_json(const std::string& path);

// A copy of j without the keys that differ between identical runs
// (app::kTimingKeys: "started", "seconds", "timings", the grid's *_ms), at any depth.
nlohmann::json without_timing(const nlohmann::json& j);

// Dotted keys of the leaves of a nested JSON object ("sgbm.P1", "threads").
std::vector<std::string> dotted_keys(const nlohmann::json& j, const std::string& prefix = "");

bool contains(const std::string& haystack, const std::string& needle);

// stderr lines that are not noctua-evaluate's metrics table.
std::vector<std::string> error_lines(const RunResult& r);

// Byte-identical files; the failure says where they differ and whether the
// decoded pixels are equal (so a header timestamp is told from a real change).
::testing::AssertionResult same_bytes(const std::string& a, const std::string& b);

// Exactly one non-empty stderr line, containing every needle, and no sign of an
// uncaught exception (a user mistake never ends in a crash).
void expect_one_line_naming(const RunResult& r, const std::vector<std::string>& needles);

// The entry of flag --key in --help output, from the flag to the next flag or
// group ("" when the flag is not listed).
std::string help_entry(const std::string& help, const std::string& key);

}  // namespace noctua::cli_test
