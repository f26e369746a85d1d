#include "eval/disparity_metrics.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "float_values.hpp"

namespace noctua::eval {
namespace {

using test::kNaN;
using test::kInf;

cv::Mat row(std::initializer_list<float> values) {
  cv::Mat m(1, static_cast<int>(values.size()), CV_32FC1);
  int i = 0;
  for (float v : values) m.at<float>(0, i++) = v;
  return m;
}

const BadPixelMetrics& bad_at(const FrameMetrics& m, double t) {
  for (const BadPixelMetrics& b : m.bad)
    if (b.threshold == t) return b;
  ADD_FAILURE() << "no threshold " << t;
  return m.bad.front();
}

// 3x3 case counted by hand (see the comments for each pixel's error).
struct HandCase {
  cv::Mat gt = (cv::Mat_<float>(3, 3) << 10, 10, 10,  //
                10, 10, 10,                           //
                10, 10, kNaN);
  cv::Mat est = (cv::Mat_<float>(3, 3) << 10, 10.5f, 11.5f,  // err 0, 0.5, 1.5
                 12.5f, 15, kNaN,                             // err 2.5, 5, invalid
                 kInf, 10, 10);                               // invalid, 0, not evaluated
};

TEST(DisparityMetrics, HandCountedMiddleburyFigures) {
  HandCase c;
  const FrameMetrics m = compute_metrics(c.est, c.gt, cv::Mat(), MetricsOptions());
  EXPECT_EQ(m.n_evaluated, 8);
  EXPECT_EQ(m.n_valid, 6);
  ASSERT_EQ(m.bad.size(), 4u);
  // err > 0.5 is strict: 0.5 itself is good. Bad: 1.5, 2.5, 5.
  EXPECT_EQ(bad_at(m, 0.5).n_bad, 3);
  EXPECT_DOUBLE_EQ(bad_at(m, 0.5).bad, 50.0);
  EXPECT_DOUBLE_EQ(bad_at(m, 0.5).totbad, 62.5);  // (3 + 2 invalid) / 8
  EXPECT_DOUBLE_EQ(bad_at(m, 1.0).bad, 50.0);
  EXPECT_DOUBLE_EQ(bad_at(m, 2.0).bad, 100.0 * 2 / 6);
  EXPECT_DOUBLE_EQ(bad_at(m, 2.0).totbad, 50.0);
  EXPECT_DOUBLE_EQ(bad_at(m, 4.0).bad, 100.0 / 6);
  EXPECT_DOUBLE_EQ(bad_at(m, 4.0).totbad, 37.5);
  EXPECT_DOUBLE_EQ(m.invalid, 25.0);
  EXPECT_DOUBLE_EQ(m.density, 75.0);
  EXPECT_DOUBLE_EQ(m.avgerr, (0 + 0.5 + 1.5 + 2.5 + 5 + 0) / 6.0);
  EXPECT_DOUBLE_EQ(m.epe_est, m.avgerr);
  EXPECT_DOUBLE_EQ(m.rms, std::sqrt((0.25 + 2.25 + 6.25 + 25) / 6.0));
  // Sorted errors 0 0 0.5 1.5 2.5 5: A50 is rank ceil(3) = 3.
  EXPECT_DOUBLE_EQ(m.a50, 0.5);
  EXPECT_DOUBLE_EQ(m.a90, 5.0);
}

TEST(DisparityMetrics, HandCountedKittiFigures) {
  HandCase c;
  const FrameMetrics m = compute_metrics(c.est, c.gt, cv::Mat(), MetricsOptions());
  // Only err 5 (gt 10: 5 > 3 and 50% > 5%) is a D1 outlier among estimates.
  EXPECT_EQ(m.n_d1_est, 1);
  EXPECT_DOUBLE_EQ(m.d1_est, 100.0 / 6);
  // Interpolation: (1,2) takes 15 from its left (right-border gap) -> err 5,
  // outlier; (2,0) takes 10 from its right -> err 0.
  EXPECT_EQ(m.n_d1_all, 2);
  EXPECT_DOUBLE_EQ(m.d1_all, 25.0);
  EXPECT_DOUBLE_EQ(m.epe_all, (9.5 + 5 + 0) / 8.0);
}

TEST(DisparityMetrics, D1NeedsBothAbsoluteAndRelativeError) {
  const cv::Mat gt = row({100, 10, 10, 100, 0});
  // err 4 at gt 100 is 4% (inlier); at gt 10 is 40% (outlier); err 3 is not > 3;
  // err 6 at gt 100 is 6% (outlier); gt 0 needs no division.
  const cv::Mat est = row({104, 14, 13, 106, 3.5f});
  const FrameMetrics m = compute_metrics(est, gt, cv::Mat(), MetricsOptions());
  EXPECT_EQ(m.n_d1_est, 3);
  EXPECT_DOUBLE_EQ(m.d1_est, 60.0);
  EXPECT_DOUBLE_EQ(m.d1_all, 60.0);  // nothing to interpolate

  MetricsOptions strict;
  strict.kitti_rel = 0.03;  // now 4% at gt 100 is an outlier too
  EXPECT_EQ(compute_metrics(est, gt, cv::Mat(), strict).n_d1_est, 4);
}

TEST(DisparityMetrics, NearestRankQuantiles) {
  // Errors 1..20 in scrambled order.
  const int order[20] = {7, 3, 20, 1, 14, 9, 2, 18, 11, 5, 16, 4, 12, 19, 6, 10, 8, 15, 13, 17};
  cv::Mat gt(1, 20, CV_32FC1, cv::Scalar(0));
  cv::Mat est(1, 20, CV_32FC1);
  for (int i = 0; i < 20; ++i) est.at<float>(0, i) = static_cast<float>(order[i]);
  const FrameMetrics m = compute_metrics(est, gt, cv::Mat(), MetricsOptions());
  EXPECT_DOUBLE_EQ(m.a50, 10.0);  // k = 10
  EXPECT_DOUBLE_EQ(m.a90, 18.0);  // k = 18
  EXPECT_DOUBLE_EQ(m.a95, 19.0);  // k = 19
  EXPECT_DOUBLE_EQ(m.a99, 20.0);  // k = ceil(19.8) = 20

  const FrameMetrics one = compute_metrics(row({3}), row({1}), cv::Mat(), MetricsOptions());
  EXPECT_DOUBLE_EQ(one.a50, 2.0);
  EXPECT_DOUBLE_EQ(one.a99, 2.0);
}

TEST(DisparityMetrics, NonFiniteValuesAreInvalid) {
  const cv::Mat gt = row({5, 5, 5, 5, kInf, -kInf, kNaN});
  const cv::Mat est = row({5, kNaN, kInf, -kInf, 5, 5, 5});
  const FrameMetrics m = compute_metrics(est, gt, cv::Mat(), MetricsOptions());
  EXPECT_EQ(m.n_evaluated, 4);  // non-finite gt is not evaluated
  EXPECT_EQ(m.n_valid, 1);
  EXPECT_DOUBLE_EQ(m.invalid, 75.0);
  EXPECT_DOUBLE_EQ(bad_at(m, 2.0).bad, 0.0);
  EXPECT_DOUBLE_EQ(bad_at(m, 2.0).totbad, 75.0);
  EXPECT_TRUE(std::isfinite(m.avgerr));
}

TEST(DisparityMetrics, NegativeAndZeroEstimatesAreValid) {
  const FrameMetrics m =
      compute_metrics(row({0, -1}), row({0, 1}), cv::Mat(), MetricsOptions());
  EXPECT_EQ(m.n_valid, 2);
  EXPECT_DOUBLE_EQ(bad_at(m, 1.0).bad, 50.0);  // err 0 and 2
}

TEST(DisparityMetrics, MaskSelectsPixels) {
  HandCase c;
  // Keep only the first row: errors 0, 0.5, 1.5.
  cv::Mat mask = (cv::Mat_<unsigned char>(3, 3) << 255, 1, 7, 0, 0, 0, 0, 0, 0);
  const FrameMetrics m = compute_metrics(c.est, c.gt, mask, MetricsOptions());
  EXPECT_EQ(m.n_evaluated, 3);
  EXPECT_EQ(m.n_valid, 3);
  EXPECT_DOUBLE_EQ(bad_at(m, 1.0).bad, 100.0 / 3);
  EXPECT_DOUBLE_EQ(m.invalid, 0.0);
}

TEST(DisparityMetrics, NoValidEstimateGivesUndefinedScores) {
  const FrameMetrics m =
      compute_metrics(row({kNaN, kNaN}), row({10, 10}), cv::Mat(), MetricsOptions());
  EXPECT_EQ(m.n_valid, 0);
  EXPECT_TRUE(std::isnan(bad_at(m, 2.0).bad));
  EXPECT_DOUBLE_EQ(bad_at(m, 2.0).totbad, 100.0);
  EXPECT_TRUE(std::isnan(m.avgerr));
  EXPECT_TRUE(std::isnan(m.a50));
  EXPECT_TRUE(std::isnan(m.d1_est));
  EXPECT_DOUBLE_EQ(m.density, 0.0);
  // Nothing to interpolate from: the devkit's -1 stands in, err 11 is an outlier.
  EXPECT_DOUBLE_EQ(m.d1_all, 100.0);
  EXPECT_DOUBLE_EQ(m.epe_all, 11.0);
  const nlohmann::json j = m;
  EXPECT_TRUE(j["bad_2.0"].is_null());
  EXPECT_TRUE(j["avgerr"].is_null());
}

TEST(DisparityMetrics, BadInputThrowsUsageErrors) {
  const cv::Mat a(2, 3, CV_32FC1, cv::Scalar(1));
  const cv::Mat b(3, 2, CV_32FC1, cv::Scalar(1));
  try {
    compute_metrics(a, b, cv::Mat(), MetricsOptions());
    FAIL() << "size mismatch accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("3x2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2x3"), std::string::npos) << msg;
  }
  EXPECT_THROW(compute_metrics(cv::Mat(2, 3, CV_64FC1, cv::Scalar(1)), a, cv::Mat(),
                               MetricsOptions()),
               Error);
  EXPECT_THROW(compute_metrics(a, a, cv::Mat(2, 3, CV_32FC1), MetricsOptions()), Error);
  EXPECT_THROW(compute_metrics(a, a, cv::Mat(3, 3, CV_8UC1), MetricsOptions()), Error);
  EXPECT_THROW(compute_metrics(cv::Mat(), a, cv::Mat(), MetricsOptions()), Error);

  // Empty evaluated set: all gt invalid, or everything masked out.
  try {
    compute_metrics(a, cv::Mat(2, 3, CV_32FC1, cv::Scalar(kNaN)), cv::Mat(), MetricsOptions());
    FAIL() << "empty evaluated set accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("no pixel to evaluate"), std::string::npos);
  }
  EXPECT_THROW(compute_metrics(a, a, cv::Mat(2, 3, CV_8UC1, cv::Scalar(0)), MetricsOptions()),
               Error);
}

TEST(DisparityMetrics, OptionsValidation) {
  MetricsOptions o;
  EXPECT_NO_THROW(o.validate());
  o.bad_thresholds = {1.0, -2.0, 1.0};
  o.kitti_rel = std::nan("");
  try {
    o.validate();
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(msg.find("bad_thresholds[1] = -2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bad_thresholds[2] = 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("kitti_rel"), std::string::npos) << msg;
  }
}

TEST(DisparityMetrics, ThresholdKeys) {
  EXPECT_EQ(threshold_key(2.0), "2.0");
  EXPECT_EQ(threshold_key(10.0), "10.0");
  EXPECT_EQ(threshold_key(0.5), "0.5");
  EXPECT_EQ(threshold_key(0.25), "0.25");
  EXPECT_EQ(threshold_key(0.1), "0.1");
}

TEST(DisparityMetrics, JsonRoundTrip) {
  HandCase c;
  const FrameMetrics m = compute_metrics(c.est, c.gt, cv::Mat(), MetricsOptions());
  const nlohmann::json j = m;
  for (const char* key : {"bad_0.5", "totbad_2.0", "n_bad_4.0", "invalid", "avgerr", "rms",
                          "A50", "A90", "A95", "A99", "d1_est", "d1_all", "epe_est", "epe_all",
                          "density", "n_evaluated", "n_valid", "n_d1_est", "n_d1_all"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(j["totbad_2.0"].get<double>(), 50.0);
  const FrameMetrics back = nlohmann::json::parse(j.dump()).get<FrameMetrics>();
  ASSERT_EQ(back.bad.size(), 4u);
  EXPECT_EQ(back.bad[0].threshold, 0.5);
  EXPECT_EQ(back.bad[3].threshold, 4.0);
  EXPECT_EQ(back.bad[2].n_bad, m.bad[2].n_bad);
  EXPECT_EQ(back.rms, m.rms);
  EXPECT_EQ(back.n_d1_all, m.n_d1_all);

  nlohmann::json broken = j;
  broken.erase("rms");
  try {
    broken.get<FrameMetrics>();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kRuntime);
    EXPECT_NE(std::string(e.what()).find("'rms'"), std::string::npos);
  }
}

TEST(DisparityMetrics, AggregateMeansAndPixelWeightedTotals) {
  // A: 4 evaluated, 3 valid, one err 3 (bad-2). B: 2 evaluated, both exact.
  const FrameMetrics a =
      compute_metrics(row({10, 13, kNaN, 10}), row({10, 10, 10, 10}), cv::Mat(), MetricsOptions());
  const FrameMetrics b = compute_metrics(row({10, 10}), row({10, 10}), cv::Mat(), MetricsOptions());
  const AggregateMetrics g = aggregate({a, b});
  EXPECT_EQ(g.n_frames, 2);
  EXPECT_EQ(g.mean.n_evaluated, 6);
  EXPECT_EQ(g.mean.n_valid, 5);
  EXPECT_DOUBLE_EQ(g.mean.bad[2].bad, (100.0 / 3 + 0) / 2);
  EXPECT_DOUBLE_EQ(g.mean.bad[2].totbad, (50.0 + 0) / 2);
  EXPECT_DOUBLE_EQ(g.mean.invalid, 12.5);
  EXPECT_DOUBLE_EQ(g.mean.avgerr, (1.0 + 0) / 2);
  EXPECT_DOUBLE_EQ(g.weighted.bad[2].bad, 20.0);            // 1 / 5
  EXPECT_DOUBLE_EQ(g.weighted.bad[2].totbad, 100.0 * 2 / 6);  // (1 + 1) / 6
  EXPECT_DOUBLE_EQ(g.weighted.invalid, 100.0 / 6);
  EXPECT_DOUBLE_EQ(g.weighted.density, 500.0 / 6);

  const nlohmann::json j = g;
  EXPECT_EQ(j["n_frames"], 2);
  EXPECT_DOUBLE_EQ(j["bad_2.0"].get<double>(), 50.0 / 3);
  EXPECT_DOUBLE_EQ(j["weighted_bad_2.0"].get<double>(), 20.0);
  EXPECT_TRUE(j.contains("weighted_totbad_2.0"));
  EXPECT_TRUE(j.contains("weighted_d1_all"));

  // A frame without estimates makes the mean of bad-T undefined, not smaller.
  const FrameMetrics none = compute_metrics(row({kNaN}), row({1}), cv::Mat(), MetricsOptions());
  EXPECT_TRUE(std::isnan(aggregate({a, none}).mean.bad[0].bad));
}

TEST(DisparityMetrics, AggregateRejectsBadInput) {
  EXPECT_THROW(aggregate({}), Error);
  MetricsOptions other;
  other.bad_thresholds = {1.0};
  const FrameMetrics a = compute_metrics(row({1}), row({1}), cv::Mat(), MetricsOptions());
  const FrameMetrics b = compute_metrics(row({1}), row({1}), cv::Mat(), other);
  EXPECT_THROW(aggregate({a, b}), Error);
}

TEST(DisparityMetrics, MetricDirections) {
  EXPECT_FALSE(lower_is_better("density"));
  EXPECT_FALSE(lower_is_better("weighted_density"));
  EXPECT_FALSE(lower_is_better("n_valid"));
  EXPECT_TRUE(lower_is_better("bad_2.0"));
  EXPECT_TRUE(lower_is_better("weighted_totbad_2.0"));
  EXPECT_TRUE(lower_is_better("d1_all"));
  EXPECT_TRUE(lower_is_better("A99"));
  EXPECT_TRUE(is_count_metric("n_frames"));
  EXPECT_FALSE(is_count_metric("invalid"));
}

}  // namespace
}  // namespace noctua::eval
