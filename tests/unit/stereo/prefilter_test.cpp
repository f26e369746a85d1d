#include "stereo/prefilter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/option_binding.hpp"
#include "core/parallel.hpp"
#include "stereo/rank_transform.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::bit_identical;
using test::error_message;

cv::Mat random_image(int rows, int cols, int type, int lo, int hi, uint64_t seed = 11) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, lo, hi);
  return m;
}

int at(const cv::Mat& m, int y, int x) {
  return m.depth() == CV_8U ? m.at<uint8_t>(y, x) : m.at<uint16_t>(y, x);
}

// Brute-force box sum with clamped (replicated) coordinates.
long long box_sum(const cv::Mat& g, int y, int x, int box) {
  long long s = 0;
  for (int dy = -box / 2; dy <= box / 2; ++dy)
    for (int dx = -box / 2; dx <= box / 2; ++dx)
      s += at(g, std::clamp(y + dy, 0, g.rows - 1), std::clamp(x + dx, 0, g.cols - 1));
  return s;
}

// Reference difference of boxes, mid + round_half_up(gain * (mean_small - mean_large)), saturated.
cv::Mat reference_dob(const cv::Mat& g, int small_box, int large_box, double gain) {
  const int maxv = g.depth() == CV_8U ? 255 : 65535, mid = (maxv + 1) / 2;
  const long long ns = 1LL * small_box * small_box, nl = 1LL * large_box * large_box;
  cv::Mat out(g.size(), g.type());
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      const long long d = box_sum(g, y, x, small_box) * nl - box_sum(g, y, x, large_box) * ns;
      const int v = std::clamp(mid + static_cast<int>(std::floor(gain * double(d) / double(ns * nl) + 0.5)), 0, maxv);
      if (g.depth() == CV_8U) out.at<uint8_t>(y, x) = static_cast<uint8_t>(v);
      else out.at<uint16_t>(y, x) = static_cast<uint16_t>(v);
    }
  return out;
}

TEST(PrefilterBandPass, MatchesBruteForceWithReplicatedBorders) {
  for (int type : {CV_8UC1, CV_16UC1}) {
    const cv::Mat g = random_image(23, 37, type, 0, type == CV_8UC1 ? 256 : 16384);
    EXPECT_TRUE(bit_identical(band_pass(g, 7), reference_dob(g, 1, 7, 1.0)));
    EXPECT_TRUE(bit_identical(band_pass(g, 31), reference_dob(g, 1, 31, 1.0)));  // box larger than the image
  }
}

TEST(PrefilterBandPass, RemovesAConstantOffsetExactly) {
  const cv::Mat g = random_image(48, 64, CV_16UC1, 2000, 14000);
  const cv::Mat shifted = g + 1000;
  // Exact integer box sums: identical everywhere, borders included.
  EXPECT_TRUE(bit_identical(band_pass(g, 31), band_pass(shifted, 31)));
  const cv::Mat g8 = random_image(48, 64, CV_8UC1, 60, 160);
  EXPECT_TRUE(bit_identical(band_pass(g8, 15), band_pass(cv::Mat(g8 + 40), 15)));
  // And a flat image becomes the mid-level.
  EXPECT_EQ(cv::norm(band_pass(cv::Mat(9, 9, CV_16UC1, cv::Scalar(5000)), 31), cv::NORM_INF), 32768);
}

TEST(PrefilterBandPass, SaturatesAroundTheMidLevel) {
  cv::Mat g(15, 15, CV_8UC1, cv::Scalar(0));
  g.at<uint8_t>(7, 7) = 255;
  const cv::Mat out = band_pass(g, 3);
  EXPECT_EQ(out.at<uint8_t>(7, 7), 255);  // 128 + 255 - 28.3 saturates
  EXPECT_EQ(out.at<uint8_t>(7, 8), 100);  // 128 - 255 / 9 = 99.67 -> 100
  EXPECT_EQ(out.at<uint8_t>(0, 0), 128);
}

TEST(PrefilterDoB, ConstantImageGivesZeroResponse) {
  for (int type : {CV_8UC1, CV_16UC1})
    for (cv::Size size : {cv::Size(1, 1), cv::Size(2, 3), cv::Size(40, 30)}) {
      const cv::Mat c(size, type, cv::Scalar(type == CV_8UC1 ? 201 : 12345));
      const cv::Mat out = dob_log(c, 3, 15, 4.0);
      ASSERT_EQ(out.type(), type);
      EXPECT_EQ(cv::norm(out, cv::NORM_INF), type == CV_8UC1 ? 128 : 32768);
      EXPECT_EQ(cv::norm(out, cv::NORM_INF), cv::norm(out, cv::NORM_L1) / out.total());
    }
}

TEST(PrefilterDoB, MatchesBruteForceAndIgnoresOffsets) {
  const cv::Mat g = random_image(31, 29, CV_16UC1, 0, 16384, 5);
  EXPECT_TRUE(bit_identical(dob_log(g, 3, 15, 2.5), reference_dob(g, 3, 15, 2.5)));
  EXPECT_TRUE(bit_identical(dob_log(g, 3, 15, 2.5), dob_log(cv::Mat(g + 777), 3, 15, 2.5)));
  // A bright spot: positive at its centre, negative just outside the small box.
  cv::Mat spot(21, 21, CV_16UC1, cv::Scalar(1000));
  spot.at<uint16_t>(10, 10) = 10000;
  const cv::Mat r = dob_log(spot, 3, 15, 1.0);
  EXPECT_EQ(r.at<uint16_t>(10, 10), 32768 + 960);  // 9000/9 - 9000/225 = 1000 - 40
  EXPECT_EQ(r.at<uint16_t>(10, 12), 32768 - 40);
}

TEST(PrefilterGamma, EndpointsFixedAndMonotonic) {
  cv::Mat ramp16(256, 256, CV_16UC1);
  for (int i = 0; i < 65536; ++i) ramp16.at<uint16_t>(i / 256, i % 256) = static_cast<uint16_t>(i);
  cv::Mat ramp8(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp8.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  for (double gamma : {0.3, 0.5, 1.0, 2.2}) {
    for (const cv::Mat& ramp : {ramp8, ramp16}) {
      const cv::Mat out = gamma_correct(ramp, gamma);
      ASSERT_EQ(out.type(), ramp.type());
      const int maxv = ramp.depth() == CV_8U ? 255 : 65535;
      const cv::Mat flat = out.reshape(1, 1);
      EXPECT_EQ(at(flat, 0, 0), 0) << gamma;
      EXPECT_EQ(at(flat, 0, maxv), maxv) << gamma;
      bool monotonic = true;
      for (int i = 1; i <= maxv; ++i) monotonic &= at(flat, 0, i) >= at(flat, 0, i - 1);
      EXPECT_TRUE(monotonic) << gamma;
    }
  }
  EXPECT_TRUE(bit_identical(gamma_correct(ramp16, 1.0), ramp16));
  EXPECT_EQ(gamma_correct(ramp8, 0.5).at<uint8_t>(0, 64), 128);  // 255 * sqrt(64/255) = 127.75
}

TEST(PrefilterStretch, FourteenBitRampSpansTheFullRange) {
  cv::Mat ramp(128, 128, CV_16UC1);  // 0 .. 16383, each value once
  for (int i = 0; i < 16384; ++i) ramp.at<uint16_t>(i / 128, i % 128) = static_cast<uint16_t>(i);
  const cv::Mat out = percentile_stretch(ramp, 1, 99);
  ASSERT_EQ(out.type(), CV_16UC1);
  double lo, hi;
  cv::minMaxLoc(out, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 65535);
  // Percentiles at ranks floor(0.01 * 16383) = 163 and floor(0.99 * 16383) = 16219.
  const cv::Mat flat = out.reshape(1, 1);
  EXPECT_EQ(at(flat, 0, 163), 0);
  EXPECT_GT(at(flat, 0, 164), 0);
  EXPECT_EQ(at(flat, 0, 16219), 65535);
  EXPECT_LT(at(flat, 0, 16218), 65535);
  EXPECT_EQ(at(flat, 0, 8191), 32768);  // (8191 - 163) * 65535 / 16056 = 32767.5 -> half up
  // Full 0..100 on 8-bit is min -> 0, max -> 255.
  const cv::Mat g8 = (cv::Mat_<uint8_t>(1, 3) << 50, 100, 150);
  const cv::Mat s8 = percentile_stretch(g8, 0, 100);
  EXPECT_EQ(s8.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(s8.at<uint8_t>(0, 1), 128);  // 127.5 -> 128
  EXPECT_EQ(s8.at<uint8_t>(0, 2), 255);
}

TEST(PrefilterStretch, FlatFrameBecomesMidLevel) {
  cv::Mat g(10, 10, CV_16UC1, cv::Scalar(7000));
  g.at<uint16_t>(0, 0) = 10;
  g.at<uint16_t>(9, 9) = 9000;
  const cv::Mat out = percentile_stretch(g, 5, 95);
  EXPECT_EQ(out.at<uint16_t>(5, 5), 32768);
  EXPECT_EQ(out.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(out.at<uint16_t>(9, 9), 65535);
}

TEST(PrefilterChain, FixedOrderAndIdentityByDefault) {
  const cv::Mat g = random_image(40, 50, CV_16UC1, 0, 16384);
  PrefilterOptions o;
  EXPECT_TRUE(enabled_steps(o).empty());
  EXPECT_EQ(apply_prefilters(g, o).data, g.data);

  std::vector<std::string> names;
  for (const auto& s : prefilter_steps()) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"stretch", "bandpass", "dob", "gamma"}));

  o.gamma_enable = o.bandpass_enable = o.stretch_enable = o.dob_enable = true;
  EXPECT_EQ(enabled_steps(o), names);
  const cv::Mat manual = gamma_correct(dob_log(band_pass(percentile_stretch(g, 1, 99), 31), 3, 15, 1.0), 0.5);
  EXPECT_TRUE(bit_identical(apply_prefilters(g, o), manual));

  o.stretch_enable = o.dob_enable = false;
  EXPECT_EQ(enabled_steps(o), (std::vector<std::string>{"bandpass", "gamma"}));
  EXPECT_TRUE(bit_identical(apply_prefilters(g, o), gamma_correct(band_pass(g, 31), 0.5)));

  const cv::Mat g8 = random_image(40, 50, CV_8UC1, 0, 256);
  EXPECT_EQ(apply_prefilters(g8, o).type(), CV_8UC1);
}

TEST(PrefilterChain, SameOutputForAnyThreadCount) {
  const cv::Mat g = random_image(64, 80, CV_16UC1, 0, 16384);
  PrefilterOptions o;
  o.gamma_enable = o.bandpass_enable = o.stretch_enable = o.dob_enable = true;
  cv::Mat one, many;
  run_with_threads(1, [&] { one = apply_prefilters(g, o); });
  run_with_threads(8, [&] { many = apply_prefilters(g, o); });
  EXPECT_TRUE(bit_identical(one, many));
}

TEST(PrefilterChain, TinyImagesEveryStep) {
  PrefilterOptions o;
  o.gamma_enable = o.bandpass_enable = o.stretch_enable = o.dob_enable = true;
  for (int type : {CV_8UC1, CV_16UC1})
    for (cv::Size size : {cv::Size(1, 1), cv::Size(2, 3), cv::Size(3, 2)}) {
      const cv::Mat g = random_image(size.height, size.width, type, 0, 256, 3);
      const cv::Mat out = apply_prefilters(g, o);
      EXPECT_EQ(out.size(), size);
      EXPECT_EQ(out.type(), type);
      EXPECT_TRUE(bit_identical(band_pass(g, 31), reference_dob(g, 1, 31, 1.0)));
      EXPECT_TRUE(bit_identical(dob_log(g, 3, 15, 1.0), reference_dob(g, 3, 15, 1.0)));
    }
  const cv::Mat one(1, 1, CV_16UC1, cv::Scalar(4000));
  EXPECT_EQ(band_pass(one, 31).at<uint16_t>(0, 0), 32768);
  EXPECT_EQ(percentile_stretch(one, 1, 99).at<uint16_t>(0, 0), 32768);
}

TEST(PrefilterChain, WrongInputTypeIsAUsageError) {
  PrefilterOptions o;
  EXPECT_CONTAINS(error_message([&] { apply_prefilters(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), o); }, ExitCode::kUsage),
                  "CV_8UC1 or CV_16UC1");
  error_message([&] { apply_prefilters(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), o); }, ExitCode::kUsage);
  error_message([&] { band_pass(cv::Mat(), 31); }, ExitCode::kUsage);
  EXPECT_CONTAINS(error_message([&] { band_pass(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), 30); }, ExitCode::kUsage),
                  "prefilter.bandpass.box = 30");
}

TEST(PrefilterOptions, ViolationsNameTheirKeys) {
  EXPECT_TRUE(PrefilterOptions{}.violations().empty());
  PrefilterOptions o;
  o.bandpass_box = 30;
  o.dob_small = 15;
  o.gamma_value = 0;
  o.stretch_low = 99;
  o.stretch_high = 1;
  const auto v = o.violations("prefilter.");
  std::string all;
  for (const auto& s : v) all += s + "\n";
  EXPECT_CONTAINS(all, "prefilter.bandpass.box = 30: must be odd");
  EXPECT_CONTAINS(all, "prefilter.dob.small = 15: must be smaller than prefilter.dob.large (15)");
  EXPECT_CONTAINS(all, "prefilter.gamma.value = 0: must be > 0");
  EXPECT_CONTAINS(all, "prefilter.stretch.high = 1: must exceed prefilter.stretch.low (99)");
  EXPECT_EQ(v.size(), 4u) << all;

  o = PrefilterOptions{};
  o.dob_large = 14;
  o.dob_small = 4;
  const auto v2 = o.violations("pre.");
  ASSERT_EQ(v2.size(), 2u);
  EXPECT_CONTAINS(v2[0], "pre.dob.small = 4");
  EXPECT_CONTAINS(v2[1], "pre.dob.large = 14");
  // The chain refuses to run with them, naming every one.
  const std::string msg =
      error_message([&] { apply_prefilters(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), o); }, ExitCode::kUsage);
  EXPECT_CONTAINS(msg, "prefilter: prefilter.dob.small = 4");
  EXPECT_CONTAINS(msg, "prefilter.dob.large = 14");
}

TEST(PrefilterOptions, DeclaredOnceUnderPrefilterPrefix) {
  OptionSet set;
  declare_options(set, kPrefilterPrefix, PrefilterOptions{}, "prefilter");
  ASSERT_NE(set.find("prefilter.bandpass.box"), nullptr);
  EXPECT_EQ(set.get_int("prefilter.bandpass.box"), 31);
  EXPECT_EQ(set.get_int("prefilter.dob.small"), 3);
  EXPECT_EQ(set.get_int("prefilter.dob.large"), 15);
  EXPECT_FALSE(set.get_bool("prefilter.gamma.enable"));
  EXPECT_TRUE(set.violations().empty());
  set.apply_json(nlohmann::json::parse(R"({"prefilter": {"bandpass": {"enable": true, "box": 15}}})"), "cfg.json");
  set.apply_assignment("prefilter.gamma.value=0.7", "--set");
  const auto o = load_options<PrefilterOptions>(set, kPrefilterPrefix);
  EXPECT_TRUE(o.bandpass_enable);
  EXPECT_EQ(o.bandpass_box, 15);
  EXPECT_DOUBLE_EQ(o.gamma_value, 0.7);
  EXPECT_EQ(enabled_steps(o), std::vector<std::string>{"bandpass"});
}

// Brute-force rank with clamped coordinates.
cv::Mat reference_rank(const cv::Mat& g, int w, int h) {
  cv::Mat out(g.size(), CV_8UC1);
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      int n = 0;
      for (int dy = -h / 2; dy <= h / 2; ++dy)
        for (int dx = -w / 2; dx <= w / 2; ++dx)
          n += at(g, std::clamp(y + dy, 0, g.rows - 1), std::clamp(x + dx, 0, g.cols - 1)) < at(g, y, x);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(n);
    }
  return out;
}

TEST(PrefilterRankTransform, HandCase) {
  const cv::Mat g = (cv::Mat_<uint8_t>(3, 3) << 1, 2, 3, 4, 5, 6, 7, 8, 9);
  const cv::Mat r = rank_transform(g, 3, 3);
  ASSERT_EQ(r.type(), CV_8UC1);
  EXPECT_EQ(r.at<uint8_t>(1, 1), 4);  // 1, 2, 3, 4 < 5
  EXPECT_EQ(r.at<uint8_t>(0, 0), 0);  // nothing is darker than the minimum
  // (2, 2) = 9, window with replication: 5 6 6 / 8 9 9 / 8 9 9 -> five darker.
  EXPECT_EQ(r.at<uint8_t>(2, 2), 5);
  // (0, 1) = 2: 1 2 3 / 1 2 3 / 4 5 6 -> two darker.
  EXPECT_EQ(r.at<uint8_t>(0, 1), 2);
  // Horizontal-only window.
  EXPECT_EQ(rank_transform(g, 3, 1).at<uint8_t>(1, 1), 1);
}

TEST(PrefilterRankTransform, MatchesBruteForce16BitUpTo9x7) {
  const cv::Mat g = random_image(20, 25, CV_16UC1, 0, 50, 9);  // many ties: strictly less only
  for (auto [w, h] : {std::pair{9, 7}, std::pair{5, 5}, std::pair{1, 7}, std::pair{9, 1}, std::pair{1, 1}})
    EXPECT_TRUE(bit_identical(rank_transform(g, w, h), reference_rank(g, w, h))) << w << "x" << h;
  double hi;
  cv::minMaxLoc(rank_transform(random_image(30, 30, CV_16UC1, 0, 65536), 9, 7), nullptr, &hi);
  EXPECT_LE(hi, 62);
  EXPECT_TRUE(bit_identical(rank_transform(g, 9, 7), rank_transform(cv::Mat(g + 1000), 9, 7)));
}

TEST(PrefilterRankTransform, TinyImagesAndErrors) {
  EXPECT_EQ(rank_transform(cv::Mat(1, 1, CV_8UC1, cv::Scalar(7)), 9, 7).at<uint8_t>(0, 0), 0);
  const cv::Mat g23 = (cv::Mat_<uint16_t>(3, 2) << 300, 1, 2, 900, 5, 4);
  EXPECT_TRUE(bit_identical(rank_transform(g23, 9, 7), reference_rank(g23, 9, 7)));
  const cv::Mat g32 = g23.t();
  EXPECT_TRUE(bit_identical(rank_transform(g32, 9, 7), reference_rank(g32, 9, 7)));
  const cv::Mat g(8, 8, CV_8UC1, cv::Scalar(0));
  EXPECT_CONTAINS(error_message([&] { rank_transform(g, 4, 3); }, ExitCode::kUsage), "width = 4");
  EXPECT_CONTAINS(error_message([&] { rank_transform(g, 11, 3); }, ExitCode::kUsage), "width = 11");
  EXPECT_CONTAINS(error_message([&] { rank_transform(g, 9, 9); }, ExitCode::kUsage), "height = 9");
  error_message([&] { rank_transform(cv::Mat(8, 8, CV_32FC1, cv::Scalar(0)), 3, 3); }, ExitCode::kUsage);
}

}  // namespace
}  // namespace noctua::stereo
