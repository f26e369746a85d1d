// The CLI tests' process runner itself: its timeout scales with
// NOCTUA_TEST_TIMEOUT_SCALE, and a timeout says whether the child hung, looped
// or starved on a loaded machine.
#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdlib>

#include "cli_helpers.hpp"

namespace noctua::cli_test {
namespace {

std::string self() {
  char buf[PATH_MAX];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, n) : "";
}

// The failures run() reported while running `argv` with `timeout_s`.
std::string failures_of(const std::vector<std::string>& argv, int timeout_s) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    run(argv, "/dev/null", timeout_s);
  }
  std::string text;
  for (int i = 0; i < results.size(); ++i) text += results.GetTestPartResult(i).message() + std::string("\n");
  return text;
}

TEST(CliHelpers, ATimeoutReportsTheChildsCpuTimeAndTheLoad) {
  auto t0 = std::chrono::steady_clock::now();
  std::string f = failures_of({"/bin/sleep", "60"}, 1);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(contains(f, "did not finish within")) << f;
  EXPECT_TRUE(contains(f, "s of CPU in")) << f;
  EXPECT_TRUE(contains(f, "load average")) << f;
  // A sleeping child computes nothing: a hang, even when a loaded machine gave it more time first.
  EXPECT_TRUE(contains(f, "a hang")) << f;
  EXPECT_LT(s, 10 * timeout_scale());
}

// Runs in a child process of the test below (the scale is read once per process).
TEST(CliHelpers, ScaledChild) {
  if (!std::getenv("NOCTUA_CLI_HELPERS_CHILD")) GTEST_SKIP() << "run by TimeoutsScaleWithTheEnvironment";
  run({"/bin/sleep", "60"}, "/dev/null", 4);
}

TEST(CliHelpers, TimeoutsScaleWithTheEnvironment) {
  const std::string child = "NOCTUA_CLI_HELPERS_CHILD=1 " + self() + " --gtest_filter=CliHelpers.ScaledChild";
  RunResult quarter = run_shell("NOCTUA_TEST_TIMEOUT_SCALE=0.25 " + child);
  EXPECT_EQ(quarter.exit_code, 1) << quarter.describe();
  EXPECT_TRUE(contains(quarter.out, "(4 s x NOCTUA_TEST_TIMEOUT_SCALE 0.25")) << quarter.describe();
  RunResult bad = run_shell("NOCTUA_TEST_TIMEOUT_SCALE=fast " + child);
  EXPECT_EQ(bad.exit_code, 1) << bad.describe();
  EXPECT_TRUE(contains(bad.out, "NOCTUA_TEST_TIMEOUT_SCALE = fast")) << bad.describe();
}

}  // namespace
}  // namespace noctua::cli_test
