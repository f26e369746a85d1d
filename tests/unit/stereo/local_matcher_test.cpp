#include "stereo/local_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/parallel.hpp"
#include "stereo/sad_kernels.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::error_message;

bool is_five(const std::string& name) { return name == "sad5"; }

MatcherInfo info_of(const std::string& name) { return is_five(name) ? sad5_info() : sad_info(); }

// Options of one local matcher at their defaults, then "key=value" overrides.
OptionSet options_of(const std::string& name, const std::vector<std::string>& sets = {}) {
  OptionSet set;
  info_of(name).declare(set);
  for (const auto& s : sets) set.apply_assignment(name + "." + s, "test");
  return set;
}

std::unique_ptr<Matcher> make(const std::string& name, const std::vector<std::string>& sets = {}) {
  return info_of(name).create(options_of(name, sets));
}

// The matched region (local_matcher.hpp), shrunk by `margin`.
cv::Rect matched_region(const std::string& name, cv::Size size, const DisparityRange& r, int w, int h,
                        int margin) {
  const int rx = (w - 1) / 2, ry = (h - 1) / 2;
  const int sx = is_five(name) ? 2 * rx : rx, sy = is_five(name) ? 2 * ry : ry;
  const int x0 = sx + std::max(0, r.max) + margin, x1 = size.width - 1 - sx - std::max(0, -r.min) - margin;
  const int y0 = sy + margin, y1 = size.height - 1 - sy - margin;
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

struct Score {
  double density = 0, exact = 0, median_error = 0;
};

Score score(const cv::Mat& disp, cv::Rect roi, double truth) {
  size_t total = 0, valid = 0, exact = 0;
  std::vector<double> err;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const float v = disp.at<float>(y, x);
      ++total;
      if (std::isnan(v)) continue;
      ++valid;
      if (v == truth) ++exact;
      err.push_back(std::abs(v - truth));
    }
  Score s;
  s.density = total ? double(valid) / total : 0;
  s.exact = valid ? double(exact) / valid : 0;
  if (!err.empty()) {
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    s.median_error = err[err.size() / 2];
  }
  return s;
}

// Fraction of NaN pixels in a rectangle.
double invalid_fraction(const cv::Mat& disp, cv::Rect roi) {
  size_t bad = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) bad += std::isnan(disp.at<float>(y, x));
  return double(bad) / roi.area();
}

// Smooth random texture and its right view for a fractional disparity:
// right(x) = left(x + d), resampled with cv::remap (bicubic).
test::StereoPair fractional_shift(int rows, int cols, double d) {
  cv::Mat base(rows, cols, CV_32FC1);
  cv::theRNG().state = 2024;
  cv::randu(base, 0, 255);
  cv::GaussianBlur(base, base, cv::Size(0, 0), 1.5);
  cv::normalize(base, base, 10, 245, cv::NORM_MINMAX);
  cv::Mat mx(rows, cols, CV_32FC1), my(rows, cols, CV_32FC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      mx.at<float>(y, x) = static_cast<float>(x + d);
      my.at<float>(y, x) = static_cast<float>(y);
    }
  cv::Mat shifted;
  cv::remap(base, shifted, mx, my, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  test::StereoPair p;
  base.convertTo(p.left, CV_8U);
  shifted.convertTo(p.right, CV_8U);
  return p;
}

class SadMatcher : public ::testing::TestWithParam<std::string> {};

TEST_P(SadMatcher, RecoversAnIntegerShiftExactly) {
  const int d = 7;
  const DisparityRange range{0, 31};
  const auto pair = test::shifted_texture(100, 200, d);
  const cv::Mat disp = make(GetParam(), {"subpixel=none"})->match(pair.left, pair.right, range);
  ASSERT_EQ(disp.type(), CV_32FC1);
  ASSERT_EQ(disp.size(), pair.left.size());
  const Score s = score(disp, matched_region(GetParam(), disp.size(), range, 11, 7, 0), d);
  EXPECT_GT(s.density, 0.80);
  EXPECT_GE(s.exact, 0.95);
}

TEST_P(SadMatcher, DefaultsRecoverAnIntegerShiftWithSubpixelOn) {
  const int d = 12;
  const DisparityRange range{0, 40};
  const auto pair = test::shifted_texture(90, 220, d, 31337);
  const cv::Mat disp = make(GetParam())->match(pair.left, pair.right, range);
  const Score s = score(disp, matched_region(GetParam(), disp.size(), range, 11, 7, 0), d);
  EXPECT_GT(s.density, 0.80);
  EXPECT_LT(s.median_error, 0.05);
}

TEST_P(SadMatcher, BorderWhereTheWindowOrRangeDoesNotFitIsNaN) {
  const DisparityRange range{-3, 20};
  const auto pair = test::shifted_texture(60, 160, 5);
  const cv::Mat disp = make(GetParam())->match(pair.left, pair.right, range);
  const cv::Rect inner = matched_region(GetParam(), disp.size(), range, 11, 7, 0);
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x)
      if (!inner.contains({x, y})) {
        ASSERT_TRUE(std::isnan(disp.at<float>(y, x))) << x << "," << y;
      }
  EXPECT_LT(invalid_fraction(disp, inner), 0.2);
}

TEST_P(SadMatcher, PartialBorderMatchesWhereTheDisparityFits) {
  // Top half at disparity 4 (far ground), bottom half at 30 (near ground): left of
  // x = 30 the bottom half is outside the right image.
  const int cols = 200, half = 60, far = 4, near = 30;
  const auto top = test::shifted_texture(half, cols, far, 5), bottom = test::shifted_texture(half, cols, near, 6);
  cv::Mat left, right;
  cv::vconcat(top.left, bottom.left, left);
  cv::vconcat(top.right, bottom.right, right);
  const DisparityRange range{0, 40};
  const int rx = 5, sx = is_five(GetParam()) ? 2 * rx : rx, sy = is_five(GetParam()) ? 6 : 3;
  const int x_full = sx + range.max;
  const cv::Mat off = make(GetParam(), {"subpixel=none"})->match(left, right, range);
  const cv::Mat on = make(GetParam(), {"subpixel=none", "partial_border=true"})->match(left, right, range);
  EXPECT_EQ(invalid_fraction(off, cv::Rect(0, 0, x_full, left.rows)), 1.0);
  // Columns left of the first where the window fits are still NaN.
  EXPECT_EQ(invalid_fraction(on, cv::Rect(0, 0, sx, left.rows)), 1.0);
  // Where the disparity fits (with a window's margin), the border is matched.
  const Score far_border = score(on, cv::Rect(rx + far + 2, sy, x_full - (rx + far + 2), half - 2 * sy), far);
  EXPECT_GT(far_border.density, 0.8);
  EXPECT_GE(far_border.exact, 0.95);
  const Score near_border = score(on, cv::Rect(near + rx + 2, half + sy, x_full - (near + rx + 2), half - 2 * sy), near);
  EXPECT_GT(near_border.density, 0.8);
  EXPECT_GE(near_border.exact, 0.95);
  // Where it does not, the left-right check (and the range limit) leave NaN, not a wrong match.
  size_t wrong = 0, total = 0;
  for (int y = half + sy; y < 2 * half - sy; ++y)
    for (int x = sx; x < near; ++x, ++total) {
      const float v = on.at<float>(y, x);
      wrong += !std::isnan(v) && std::abs(v - near) > 1;
    }
  EXPECT_LT(double(wrong) / double(total), 0.03) << wrong << " of " << total;
  // The full-range columns keep their winners; only the left-right check may
  // judge differently, as the border's pixels now compete for the right pixels.
  size_t changed = 0, rechecked = 0;
  for (int y = 0; y < left.rows; ++y)
    for (int x = x_full; x < cols; ++x) {
      const float a = on.at<float>(y, x), b = off.at<float>(y, x);
      if (std::isnan(a) != std::isnan(b)) ++rechecked;
      else if (!std::isnan(a) && a != b) ++changed;
    }
  EXPECT_EQ(changed, 0u);
  EXPECT_LT(rechecked, 20u);
  // An image narrower than the search range: without partial_border no column
  // fits; with it, those where the true disparity does.
  const auto narrow = test::shifted_texture(40, 48, far, 7);
  EXPECT_THROW(make(GetParam())->match(narrow.left, narrow.right, range), Error);
  const cv::Mat some = make(GetParam(), {"subpixel=none", "partial_border=true"})->match(narrow.left, narrow.right, range);
  EXPECT_GT(score(some, cv::Rect(rx + far + 2, sy, 48 - sx - (rx + far + 2), 40 - 2 * sy), far).density, 0.5);
}

TEST_P(SadMatcher, RecoversASubpixelShift) {
  const double d = 5.3;
  const DisparityRange range{0, 16};
  const auto pair = fractional_shift(80, 200, d);
  for (const char* mode : {"parabolic", "equiangular"}) {
    const cv::Mat disp =
        make(GetParam(), {std::string("subpixel=") + mode})->match(pair.left, pair.right, range);
    const Score s = score(disp, matched_region(GetParam(), disp.size(), range, 11, 7, 4), d);
    EXPECT_GT(s.density, 0.80) << mode;
    EXPECT_LT(s.median_error, 0.1) << mode;
  }
}

TEST_P(SadMatcher, NegativeMinimumDisparity) {
  // left(x) = base(x + 6), right(x) = base(x): left x meets right x + 6, d = -6.
  const int d = -6;
  const auto src = test::shifted_texture(80, 200, 6, 555);  // src.right(x) = src.left(x + 6)
  const DisparityRange range{-12, 4};
  const cv::Mat disp = make(GetParam(), {"subpixel=none"})->match(src.right, src.left, range);
  const Score s = score(disp, matched_region(GetParam(), disp.size(), range, 11, 7, 0), d);
  EXPECT_GT(s.density, 0.80);
  EXPECT_GE(s.exact, 0.95);
}

TEST_P(SadMatcher, ConfidenceIsInUnitRangeAndNaNWhereInvalid) {
  const auto pair = test::shifted_texture(70, 160, 4);
  const MatchResult r = make(GetParam())->match_with_confidence(pair.left, pair.right, {0, 20});
  ASSERT_EQ(r.confidence.type(), CV_32FC1);
  ASSERT_EQ(r.confidence.size(), r.disparity.size());
  int valid = 0;
  for (int y = 0; y < r.disparity.rows; ++y)
    for (int x = 0; x < r.disparity.cols; ++x) {
      const float d = r.disparity.at<float>(y, x), c = r.confidence.at<float>(y, x);
      ASSERT_EQ(std::isnan(d), std::isnan(c)) << x << "," << y;
      if (std::isnan(c)) continue;
      ++valid;
      ASSERT_GE(c, 0.0f);
      ASSERT_LE(c, 1.0f);
    }
  EXPECT_GT(valid, 1000);
  // match() and match_with_confidence() give the same disparity.
  EXPECT_TRUE(test::bit_identical(r.disparity, make(GetParam())->match(pair.left, pair.right, {0, 20})));
}

// Every check on, an odd range size (padding lanes) and both cost types.
std::vector<std::string> all_checks() {
  return {"uniqueness=5", "texture_threshold=30", "max_cost=40", "lr_max_diff=1", "subpixel=parabolic"};
}

void expect_simd_equals_scalar(const std::string& name, const cv::Mat& left, const cv::Mat& right,
                               const DisparityRange& range, std::vector<std::string> sets) {
  const MatchResult simd = make(name, sets)->match_with_confidence(left, right, range);
  sets.push_back("force_scalar=true");
  const MatchResult scalar = make(name, sets)->match_with_confidence(left, right, range);
  EXPECT_TRUE(test::bit_identical(simd.disparity, scalar.disparity));
  EXPECT_TRUE(test::bit_identical(simd.confidence, scalar.confidence));
  EXPECT_GT(cv::countNonZero(simd.disparity == simd.disparity), 500);  // not all NaN
}

TEST_P(SadMatcher, SimdEqualsScalarBitForBit) {
  if (!kernels::avx2_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  const auto pair = test::shifted_texture(70, 180, 9, 99);
  const DisparityRange range{-5, 30};  // 36 disparities
  expect_simd_equals_scalar(GetParam(), pair.left, pair.right, range, all_checks());  // uint16 costs
  auto big = all_checks();  // 21 x 15 windows: uint32 costs for 8-bit input
  big.push_back("window_width=21");
  big.push_back("window_height=15");
  expect_simd_equals_scalar(GetParam(), pair.left, pair.right, range, big);
  cv::Mat l16, r16;  // 16-bit input with values above 255
  pair.left.convertTo(l16, CV_16U, 200, 1000);
  pair.right.convertTo(r16, CV_16U, 200, 1000);
  auto sixteen = all_checks();
  sixteen[1] = "texture_threshold=6000";
  sixteen[2] = "max_cost=8000";
  expect_simd_equals_scalar(GetParam(), l16, r16, {0, 20}, sixteen);
  auto partial = all_checks();
  partial.push_back("partial_border=true");
  expect_simd_equals_scalar(GetParam(), pair.left, pair.right, {2, 30}, partial);
  sixteen.push_back("partial_border=true");
  expect_simd_equals_scalar(GetParam(), l16, r16, {0, 20}, sixteen);
}

TEST_P(SadMatcher, OneAndTwoThreadsBitIdentical) {
  const auto pair = test::shifted_texture(150, 200, 6, 4242);  // several 32-row stripes
  const auto m = make(GetParam(), all_checks());
  MatchResult one, two;
  run_with_threads(1, [&] { one = m->match_with_confidence(pair.left, pair.right, {0, 24}); });
  run_with_threads(2, [&] { two = m->match_with_confidence(pair.left, pair.right, {0, 24}); });
  EXPECT_TRUE(test::bit_identical(one.disparity, two.disparity));
  EXPECT_TRUE(test::bit_identical(one.confidence, two.confidence));
  auto partial = all_checks();
  partial.push_back("partial_border=true");
  const auto p = make(GetParam(), partial);
  run_with_threads(1, [&] { one = p->match_with_confidence(pair.left, pair.right, {0, 24}); });
  run_with_threads(2, [&] { two = p->match_with_confidence(pair.left, pair.right, {0, 24}); });
  EXPECT_TRUE(test::bit_identical(one.disparity, two.disparity));
}

TEST_P(SadMatcher, SixteenBitEqualsEightBitOnEightBitData) {
  const auto pair = test::shifted_texture(70, 160, 5, 7);
  cv::Mat l16, r16;
  pair.left.convertTo(l16, CV_16U);
  pair.right.convertTo(r16, CV_16U);
  const auto m = make(GetParam(), all_checks());
  const DisparityRange range{0, 20};
  const MatchResult a = m->match_with_confidence(pair.left, pair.right, range);
  const MatchResult b = m->match_with_confidence(l16, r16, range);
  EXPECT_TRUE(test::bit_identical(a.disparity, b.disparity));
  EXPECT_TRUE(test::bit_identical(a.confidence, b.confidence));
  // Scaling by 256 scales every cost: same disparities (ratios are exact in binary).
  cv::Mat ls, rs;
  pair.left.convertTo(ls, CV_16U, 256);
  pair.right.convertTo(rs, CV_16U, 256);
  const auto m2 = make(GetParam(), {"uniqueness=5", "lr_max_diff=1", "subpixel=parabolic"});
  EXPECT_TRUE(test::bit_identical(m2->match(pair.left, pair.right, range), m2->match(ls, rs, range)));
}

TEST_P(SadMatcher, SixteenBitDataIsMatchedNatively) {
  // 14-bit-like data whose texture lives in the low bits: 8-bit truncation would
  // flatten it, native matching recovers the shift.
  const auto pair = test::shifted_texture(70, 160, 6, 8);
  cv::Mat l16, r16;
  pair.left.convertTo(l16, CV_16U, 1.0 / 16, 9000);
  pair.right.convertTo(r16, CV_16U, 1.0 / 16, 9000);
  const DisparityRange range{0, 20};
  const cv::Mat disp = make(GetParam(), {"subpixel=none"})->match(l16, r16, range);
  const Score s = score(disp, matched_region(GetParam(), disp.size(), range, 11, 7, 0), 6);
  EXPECT_GT(s.density, 0.80);
  EXPECT_GE(s.exact, 0.95);
}

TEST_P(SadMatcher, LeftRightCheckInvalidatesTheOccludedBand) {
  // Background at disparity 4, a foreground square at 24: left of the square, a
  // 20 px band of background is hidden from the right camera.
  const int rows = 120, cols = 240, bg = 4, fg = 24, x0 = 120, y0 = 30, size = 60;
  const auto back = test::shifted_texture(rows, cols, bg, 1);
  const auto front = test::shifted_texture(size, size + fg, 0, 2);
  cv::Mat left = back.left.clone(), right = back.right.clone();
  front.left.colRange(0, size).copyTo(left(cv::Rect(x0, y0, size, size)));
  front.left.colRange(0, size).copyTo(right(cv::Rect(x0 - fg, y0, size, size)));
  const DisparityRange range{0, 32};
  const cv::Rect band(x0 - (fg - bg) + 4, y0 + 8, fg - bg - 8, size - 16);
  const cv::Mat with = make(GetParam(), {"lr_max_diff=1"})->match(left, right, range);
  const cv::Mat without = make(GetParam(), {"lr_max_diff=-1"})->match(left, right, range);
  EXPECT_GT(invalid_fraction(with, band), 0.8);
  EXPECT_LT(invalid_fraction(without, band), 0.2);
  // Away from the square the check keeps the background.
  const cv::Rect clear(50, 10, 30, 100);
  EXPECT_LT(invalid_fraction(with, clear), 0.05);
  const Score s = score(with, cv::Rect(x0 + 10, y0 + 10, size - 20, size - 20), fg);
  EXPECT_GT(s.density, 0.9);
}

TEST_P(SadMatcher, UniquenessRejectsARepeatingPattern) {
  // Top half: random texture. Bottom half: a pattern that repeats every 8 px, so
  // several disparities match equally well.
  const int rows = 100, cols = 200, d = 5;
  auto pair = test::shifted_texture(rows, cols, d, 3);
  cv::Mat tile(rows / 2, 8, CV_8UC1);
  cv::randu(tile, 0, 256);
  cv::Mat periodic;
  cv::repeat(tile, 1, (cols + 8 + d) / 8 + 1, periodic);
  periodic.colRange(0, cols).copyTo(pair.left(cv::Rect(0, rows / 2, cols, rows / 2)));
  periodic.colRange(d, cols + d).copyTo(pair.right(cv::Rect(0, rows / 2, cols, rows / 2)));
  const DisparityRange range{0, 24};
  const cv::Rect roi = matched_region(GetParam(), pair.left.size(), range, 11, 7, 0);
  const cv::Rect top(roi.x, roi.y, roi.width, rows / 2 - 8 - roi.y);
  const cv::Rect bottom(roi.x, rows / 2 + 8, roi.width, roi.y + roi.height - rows / 2 - 8);
  const cv::Mat on = make(GetParam(), {"uniqueness=10", "lr_max_diff=-1"})->match(pair.left, pair.right, range);
  const cv::Mat off = make(GetParam(), {"uniqueness=0", "lr_max_diff=-1"})->match(pair.left, pair.right, range);
  EXPECT_GT(invalid_fraction(on, bottom), 0.95);
  EXPECT_LT(invalid_fraction(off, bottom), 0.05);
  EXPECT_LT(invalid_fraction(on, top), 0.05);
}

TEST_P(SadMatcher, TextureThresholdRejectsAFlatRegion) {
  const int rows = 80, cols = 200, d = 5;
  auto pair = test::shifted_texture(rows, cols, d, 4);
  pair.left.colRange(100, cols).setTo(90);
  pair.right.colRange(100 - d, cols).setTo(90);
  const DisparityRange range{0, 16};
  const auto m = make(GetParam(), {"texture_threshold=100", "lr_max_diff=-1"});
  const cv::Mat disp = m->match(pair.left, pair.right, range);
  const cv::Rect roi = matched_region(GetParam(), disp.size(), range, 11, 7, 0);
  const cv::Rect flat(110, roi.y, roi.x + roi.width - 110, roi.height);
  const cv::Rect textured(roi.x, roi.y, 90 - roi.x, roi.height);
  EXPECT_EQ(invalid_fraction(disp, flat), 1.0);
  EXPECT_LT(invalid_fraction(disp, textured), 0.05);
  const cv::Mat off = make(GetParam(), {"lr_max_diff=-1"})->match(pair.left, pair.right, range);
  EXPECT_LT(invalid_fraction(off, flat), 0.05);  // flat ties resolve to some disparity
}

TEST_P(SadMatcher, CostThresholdRejectsUnmatchableRows) {
  // The right image's bottom half is unrelated noise: no disparity fits there.
  const int rows = 100, cols = 200;
  auto pair = test::shifted_texture(rows, cols, 6, 5);
  cv::Mat noise(rows / 2, cols, CV_8UC1);
  cv::randu(noise, 0, 256);
  noise.copyTo(pair.right.rowRange(rows / 2, rows));
  const DisparityRange range{0, 20};
  const cv::Mat disp = make(GetParam(), {"max_cost=15", "lr_max_diff=-1"})->match(pair.left, pair.right, range);
  const cv::Rect roi = matched_region(GetParam(), disp.size(), range, 11, 7, 0);
  const cv::Rect top(roi.x, roi.y, roi.width, rows / 2 - 8 - roi.y);
  const cv::Rect bottom(roi.x, rows / 2 + 8, roi.width, roi.y + roi.height - rows / 2 - 8);
  EXPECT_EQ(invalid_fraction(disp, bottom), 1.0);
  EXPECT_LT(invalid_fraction(disp, top), 0.05);
}

TEST_P(SadMatcher, RejectsBadOptionsNamingTheKey) {
  const std::string p = GetParam() + ".";
  std::string m = error_message([&] { make(GetParam(), {"window_width=10"}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, p + "window_width = 10");
  m = error_message([&] { make(GetParam(), {"window_height=4"}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, p + "window_height = 4");
  EXPECT_FALSE(info_of(GetParam()).violations(options_of(GetParam(), {"window_width=8"})).empty());
  EXPECT_TRUE(info_of(GetParam()).violations(options_of(GetParam())).empty());

  const auto pair = test::shifted_texture(20, 120, 3);
  m = error_message([&] { make(GetParam(), {"window_height=31"})->match(pair.left, pair.right, {0, 8}); },
                    ExitCode::kUsage);
  EXPECT_CONTAINS(m, p + "window_height = 31");
  const auto narrow = test::shifted_texture(20, 90, 3);
  m = error_message([&] { make(GetParam(), {"window_width=101"})->match(narrow.left, narrow.right, {0, 8}); },
                    ExitCode::kUsage);
  EXPECT_CONTAINS(m, p + "window_width = 101");
  m = error_message([&] { make(GetParam())->match(pair.left, pair.right, {0, 200}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "max_disparity");
  m = error_message([&] { make(GetParam())->match(pair.left, pair.right, {5, 4}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "max_disparity");
  m = error_message([&] { make(GetParam())->match(pair.left, pair.right.colRange(0, 100), {0, 8}); },
                    ExitCode::kUsage);
  EXPECT_CONTAINS(m, GetParam());
  cv::Mat f;
  pair.left.convertTo(f, CV_32F);
  error_message([&] { make(GetParam())->match(f, f, {0, 8}); }, ExitCode::kUsage);
}

INSTANTIATE_TEST_SUITE_P(Sad, SadMatcher, ::testing::Values("sad", "sad5"),
                         [](const auto& info) { return info.param; });

// The column and box sums of every build against the scalar one: rows added to the
// column sums (the first ones only added), then a window sliding down, the box sums
// from each pass; for each pixel and cost type and strides of one to several vectors
// of either width.
template <class P, class T>
void check_update_builds(int stride, uint32_t seed) {
  const int ncol = 70, w = 11, W = 200;
  std::mt19937 rng(seed);
  std::vector<std::vector<P>> left(12, std::vector<P>(W)), rev(12, std::vector<P>(W + stride));
  for (auto& row : left)
    for (auto& v : row) v = static_cast<P>(rng() % (sizeof(P) == 1 ? 256 : 65536));
  for (auto& row : rev)
    for (auto& v : row) v = static_cast<P>(rng() % (sizeof(P) == 1 ? 256 : 65536));
  std::vector<const kernels::SadKernels<P, T>*> builds{&kernels::sad_kernels_scalar<P, T>()};
  if (kernels::avx2_available()) builds.push_back(&kernels::sad_kernels_avx2<P, T>());
  if (kernels::avx512_available() && kernels::sad_kernels_avx512<P, T>())
    builds.push_back(kernels::sad_kernels_avx512<P, T>());
  auto run = [&](const kernels::SadKernels<P, T>& k) {
    std::vector<T> col(static_cast<size_t>(ncol) * stride + 64);
    auto aligned = [](std::vector<T>& v) {  // 64-byte aligned start
      return reinterpret_cast<T*>((reinterpret_cast<uintptr_t>(v.data()) + 63) / 64 * 64);
    };
    T* c = aligned(col);
    std::fill(c, c + static_cast<size_t>(ncol) * stride, T(0));
    const size_t brow = static_cast<size_t>(ncol - w + 1) * stride;
    std::vector<T> boxes;
    for (int r = 0; r < 4; ++r)
      k.update_box(c, nullptr, ncol, w, stride, left[r].data() + 40, rev[r].data() + 90, nullptr, nullptr);
    for (int r = 4; r < 12; ++r) {
      std::vector<T> b(brow + 64);
      k.update_box(c, aligned(b), ncol, w, stride, left[r].data() + 40, rev[r].data() + 90, left[r - 4].data() + 40,
                   rev[r - 4].data() + 90);
      boxes.insert(boxes.end(), aligned(b), aligned(b) + brow);
    }
    boxes.insert(boxes.end(), c, c + static_cast<size_t>(ncol) * stride);
    return boxes;
  };
  const auto expect = run(*builds[0]);
  for (size_t i = 1; i < builds.size(); ++i)
    EXPECT_TRUE(run(*builds[i]) == expect) << "build " << i << " stride " << stride;
}

TEST(SadKernels, ColumnAndBoxSumsOfEveryBuildAgree) {
  for (int stride : {16, 32, 48, 64, 96, 128, 256}) check_update_builds<uint8_t, uint16_t>(stride, stride);
  for (int stride : {8, 16, 24, 64}) {
    check_update_builds<uint8_t, uint32_t>(stride, stride + 1);
    check_update_builds<uint16_t, uint32_t>(stride, stride + 2);
  }
}

TEST(SadMatcherInfo, DeclaresItsOptionsUnderItsPrefix) {
  OptionSet set;
  sad_info().declare(set);
  sad5_info().declare(set);
  for (const char* key : {"window_width", "window_height", "lr_max_diff", "uniqueness", "texture_threshold",
                          "max_cost", "subpixel", "force_scalar"}) {
    EXPECT_NE(set.find(std::string("sad.") + key), nullptr) << key;
    EXPECT_NE(set.find(std::string("sad5.") + key), nullptr) << key;
  }
  EXPECT_EQ(set.get_int("sad5.window_width"), 11);
  EXPECT_EQ(set.get_int("sad5.window_height"), 7);
  EXPECT_TRUE(sad_info().accepts_16bit);
  EXPECT_EQ(sad5_info().prefix, "sad5.");
  EXPECT_FALSE(set.find("sad5.force_scalar")->affects_output);
}

}  // namespace
}  // namespace noctua::stereo
