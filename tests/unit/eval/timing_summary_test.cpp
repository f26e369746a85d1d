#include "eval/timing_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace noctua::eval {
namespace {

TEST(TimingSummary, NearestRankMedianAndP95) {
  std::vector<double> v;
  for (int i = 20; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  const TimingSummary s = summarize_timings(v);
  EXPECT_EQ(s.n, 20u);
  EXPECT_DOUBLE_EQ(s.median, 10);  // k = ceil(0.5 * 20) = 10
  EXPECT_DOUBLE_EQ(s.p95, 19);     // k = ceil(0.95 * 20) = 19
  EXPECT_DOUBLE_EQ(s.total, 210);
}

TEST(TimingSummary, OneSampleAndNonFiniteSamples) {
  const TimingSummary s = summarize_timings({std::nan(""), 7.0, INFINITY});
  EXPECT_EQ(s.n, 1u);
  EXPECT_DOUBLE_EQ(s.median, 7);
  EXPECT_DOUBLE_EQ(s.p95, 7);
  const TimingSummary e = summarize_timings({});
  EXPECT_EQ(e.n, 0u);
  EXPECT_TRUE(std::isnan(e.median));
  EXPECT_TRUE(std::isnan(e.p95));
}

TEST(TimingSummary, FramesPerSecondPrefersWallTime) {
  EXPECT_DOUBLE_EQ(frames_per_second(60, 2.0, 100.0), 30.0);            // wall time known
  EXPECT_DOUBLE_EQ(frames_per_second(60, std::nan(""), 25.0), 40.0);    // 1000 / median ms
  EXPECT_DOUBLE_EQ(frames_per_second(60, 0.0, 50.0), 20.0);
  EXPECT_TRUE(std::isnan(frames_per_second(0, std::nan(""), std::nan(""))));
}

}  // namespace
}  // namespace noctua::eval
