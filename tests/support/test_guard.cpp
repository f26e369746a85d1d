// Guards for a test process, so that a library bug that corrupts memory fails the
// test quickly instead of hanging ctest for its 600 s timeout or exhausting the
// machine's memory (and the other jobs running on it):
//  - the address space is capped (runaway allocation -> std::bad_alloc);
//  - every test runs under a watchdog alarm (an endless loop -> exit code 1).
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

namespace {

// Sanitizers reserve terabytes of shadow address space and run several times slower.
#if defined(NOCTUA_SANITIZED)  // the test code itself is not instrumented
constexpr bool kSanitized = true;
constexpr unsigned kWatchdogSeconds = 30;
#else
constexpr bool kSanitized = false;
constexpr unsigned kWatchdogSeconds = 5;
#endif

void on_alarm(int) {
  static const char msg[] = "\n*** test watchdog: the test ran too long, aborting\n";
  ssize_t ignored = ::write(STDERR_FILENO, msg, sizeof msg - 1);
  (void)ignored;
  ::_exit(1);
}

// kWatchdogSeconds x NOCTUA_TEST_TIMEOUT_SCALE (tests/cli/cli_helpers.hpp).
unsigned watchdog_seconds() {
  static const unsigned seconds = [] {
    const char* v = std::getenv("NOCTUA_TEST_TIMEOUT_SCALE");
    if (!v || !*v) return kWatchdogSeconds;
    char* end = nullptr;
    const double scale = std::strtod(v, &end);
    if (*end != '\0' || !(scale > 0) || scale > 1000) {
      std::fprintf(stderr, "NOCTUA_TEST_TIMEOUT_SCALE = %s: give a number in (0, 1000]\n", v);
      std::exit(2);
    }
    return static_cast<unsigned>(std::ceil(kWatchdogSeconds * scale));
  }();
  return seconds;
}

class Watchdog : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override { ::alarm(watchdog_seconds()); }
  void OnTestEnd(const ::testing::TestInfo&) override { ::alarm(0); }
};

const bool kGuarded = [] {
  constexpr rlim_t kLimit = rlim_t{3} << 30;  // 3 GiB of address space
  rlimit r{};
  if (!kSanitized && getrlimit(RLIMIT_AS, &r) == 0 && (r.rlim_cur == RLIM_INFINITY || r.rlim_cur > kLimit)) {
    r.rlim_cur = kLimit;
    setrlimit(RLIMIT_AS, &r);
  }
  ::signal(SIGALRM, on_alarm);
  ::testing::UnitTest::GetInstance()->listeners().Append(new Watchdog);
  return true;
}();

}  // namespace
