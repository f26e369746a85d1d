#include "stereo/sgm_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/parallel.hpp"
#include "stereo/sgm_kernels.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::error_message;

// Fraction of interior pixels (margin px from every border, plus the disparity
// border on the left) whose rounded disparity is d, and fraction that are valid.
struct Score {
  double exact = 0, valid = 0;
};
Score score(const cv::Mat& disp, int d, int left_margin, int margin = 8) {
  size_t total = 0, valid = 0, exact = 0;
  for (int y = margin; y < disp.rows - margin; ++y)
    for (int x = left_margin + margin; x < disp.cols - margin; ++x) {
      const float v = disp.at<float>(y, x);
      ++total;
      if (std::isnan(v)) continue;
      ++valid;
      if (std::lround(v) == d) ++exact;
    }
  return {total ? double(exact) / total : 0, total ? double(valid) / total : 0};
}

cv::Mat run(const SgmOptions& o, const test::StereoPair& p, DisparityRange r) {
  return make_sgm_matcher(o)->match(p.left, p.right, r);
}

TEST(SgmMatcher, RecoversAnIntegerShiftWithEitherPathCount) {
  const auto pair = test::shifted_texture(120, 160, 7);
  for (int paths : {4, 8})
    for (const char* cost : {"census", "sad"}) {
      SgmOptions o;
      o.paths = paths;
      o.cost = cost;
      if (o.cost == "sad") o.P1 = 10, o.P2 = 120;
      const cv::Mat disp = run(o, pair, {0, 32});
      ASSERT_EQ(disp.type(), CV_32FC1);
      ASSERT_EQ(disp.size(), pair.left.size());
      const Score s = score(disp, 7, 32);
      EXPECT_GE(s.exact, 0.95) << paths << " paths, " << cost;
      EXPECT_TRUE(std::isnan(disp.at<float>(60, 2))) << "no right pixel for d = 7 at x = 2";
    }
}

TEST(SgmMatcher, NegativeMinimumDisparity) {
  // right(x) = left(x - 5): disparity -5.
  cv::Mat base(120, 170, CV_8UC1);
  cv::theRNG().state = 31;
  cv::randu(base, 0, 256);
  cv::GaussianBlur(base, base, cv::Size(3, 3), 0.8);
  test::StereoPair p{base.colRange(5, 165).clone(), base.colRange(0, 160).clone()};
  const cv::Mat disp = run(SgmOptions{}, p, {-16, 8});
  size_t good = 0, total = 0;
  for (int y = 8; y < 112; ++y)
    for (int x = 8; x < 136; ++x, ++total) good += std::lround(disp.at<float>(y, x)) == -5;
  EXPECT_GE(double(good) / total, 0.95);
  float lo = 1e9f, hi = -1e9f;
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x)
      if (std::isfinite(disp.at<float>(y, x))) lo = std::min(lo, disp.at<float>(y, x)), hi = std::max(hi, disp.at<float>(y, x));
  EXPECT_GE(lo, -16.5f);
  EXPECT_LE(hi, 8.5f);
}

TEST(SgmMatcher, SubpixelShiftOfASmoothTexture) {
  const double shift = 5.3;
  cv::Mat noise(120, 200, CV_32FC1);
  cv::theRNG().state = 2024;
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat mapx(noise.size(), CV_32FC1), mapy(noise.size(), CV_32FC1);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) mapx.at<float>(y, x) = float(x + shift), mapy.at<float>(y, x) = float(y);
  cv::Mat rightf;
  cv::remap(noise, rightf, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  // right(x) = left(x + 5.3): disparity 5.3. 14-bit data keeps the fractional detail.
  test::StereoPair p;
  noise.convertTo(p.left, CV_16U, 64);
  rightf.convertTo(p.right, CV_16U, 64);
  for (const char* cost : {"census", "sad"})
    for (const char* mode : {"parabolic", "equiangular"}) {
      SgmOptions o;
      o.subpixel = mode;
      o.cost = cost;
      if (o.cost == "sad") o.sad_shift = 6, o.P1 = 4, o.P2 = 60;
      const cv::Mat disp = run(o, p, {0, 16});
      std::vector<float> err;
      for (int y = 10; y < 110; ++y)
        for (int x = 26; x < 180; ++x)
          if (std::isfinite(disp.at<float>(y, x))) err.push_back(std::abs(disp.at<float>(y, x) - float(shift)));
      ASSERT_GT(err.size(), 100u * 154 * 8 / 10) << cost << " " << mode;
      std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
      EXPECT_LT(err[err.size() / 2], 0.1) << cost << " " << mode;
    }
}

TEST(SgmMatcher, SimdEqualsScalarBitForBit) {
  if (std::string(sgm::select_kernels(false).name) == "scalar") GTEST_SKIP() << "no AVX2 on this CPU";
  const auto pair = test::shifted_texture(72, 150, 9, 4242);
  cv::Mat l16, r16;
  pair.left.convertTo(l16, CV_16U, 40);
  pair.right.convertTo(r16, CV_16U, 40);
  struct Case { const char* cost; int paths; bool adaptive; DisparityRange range; bool wide; };
  for (const Case& cs : {Case{"census", 8, false, {0, 40}, false}, Case{"census", 4, true, {-7, 33}, false},
                         Case{"sad", 8, true, {3, 20}, false}, Case{"sad", 4, false, {0, 47}, true},
                         Case{"census", 8, true, {-20, 27}, true},
                         // 64, 128 and 256 slots: the AVX-512 path steps
                         Case{"census", 8, true, {0, 63}, false}, Case{"sad", 4, false, {-5, 122}, true},
                         Case{"census", 8, false, {-100, 155}, false}}) {
    SgmOptions o;
    o.cost = cs.cost;
    o.paths = cs.paths;
    o.adaptive_p2 = cs.adaptive;
    if (cs.wide) o.sad_shift = 3;
    const cv::Mat& l = cs.wide ? l16 : pair.left;
    const cv::Mat& r = cs.wide ? r16 : pair.right;
    const auto simd = make_sgm_matcher(o)->match_with_confidence(l, r, cs.range);
    o.force_scalar = true;
    const auto scalar = make_sgm_matcher(o)->match_with_confidence(l, r, cs.range);
    EXPECT_TRUE(test::bit_identical(simd.disparity, scalar.disparity)) << cs.cost << " " << cs.paths;
    EXPECT_TRUE(test::bit_identical(simd.confidence, scalar.confidence)) << cs.cost << " " << cs.paths;
  }
}

// Every census-cost kernel against the portable one on random codes, for ranges
// that start left of, inside and beyond the row, and slots past the range.
TEST(SgmMatcher, CensusCostKernelsAgree) {
  std::vector<sgm::CensusCostFn> kernels;
  if (sgm::avx2_kernels()) kernels.push_back(sgm::avx2_kernels()->census_cost);
  if (sgm::avx512_kernels()) kernels.push_back(sgm::avx512_kernels()->census_cost);
  if (kernels.empty()) GTEST_SKIP() << "no SIMD census kernel on this CPU";
  cv::RNG rng(99);
  for (int width : {1, 7, 40, 133}) {
    std::vector<uint64_t> l(width), r(width);
    for (int i = 0; i < width; ++i) l[i] = (uint64_t(rng.next()) << 32) | rng.next(), r[i] = (uint64_t(rng.next()) << 32) | rng.next();
    for (auto [dmin, ndisp] : {std::pair{0, 16}, {-9, 40}, {5, 33}, {width + 3, 16}, {-width - 20, 16}}) {
      const int dp = (ndisp + 15) / 16 * 16;
      std::vector<uint8_t> want(size_t(width) * dp), got(want.size());
      sgm::scalar_kernels().census_cost(l.data(), r.data(), width, dmin, ndisp, dp, want.data());
      for (auto k : kernels) {
        std::fill(got.begin(), got.end(), uint8_t{7});
        k(l.data(), r.data(), width, dmin, ndisp, dp, got.data());
        EXPECT_EQ(want, got) << "width " << width << " dmin " << dmin << " ndisp " << ndisp;
      }
    }
  }
}

// Every winner search against the portable one on random sums with many ties,
// for rows whose ranges start left of, inside and beyond the row.
TEST(SgmMatcher, WinnerKernelsAgree) {
  std::vector<const sgm::Kernels*> kernels;
  if (sgm::avx2_kernels()) kernels.push_back(sgm::avx2_kernels());
  if (sgm::avx512_kernels()) kernels.push_back(sgm::avx512_kernels());
  if (kernels.empty()) GTEST_SKIP() << "no SIMD kernels on this CPU";
  cv::RNG rng(7);
  const auto& ref = sgm::scalar_kernels();
  for (int width : {5, 90, 300})
    for (auto [dmin, ndisp] : {std::pair{0, 16}, {-9, 40}, {0, 64}, {-5, 128}, {3, 33}, {width + 2, 16}}) {
      const int dp = (ndisp + 15) / 16 * 16;
      std::vector<uint16_t> sum(size_t(width) * dp + 64);
      for (auto& v : sum) v = uint16_t(rng.uniform(0, 4) == 0 ? rng.uniform(0, 65536) : rng.uniform(100, 140));
      std::vector<int32_t> bk0(width), bk1(width), rk0(width), rk1(width);
      std::vector<uint16_t> b0(width), b1(width), s0(width), s1(width);
      ref.wta(sum.data(), width, 0, width, dp, dmin, ndisp, bk0.data(), b0.data(), s0.data());
      ref.right_wta(sum.data(), width, 0, width, dp, dmin, ndisp, rk0.data());
      for (auto k : kernels) {
        k->wta(sum.data(), width, 0, width, dp, dmin, ndisp, bk1.data(), b1.data(), s1.data());
        k->right_wta(sum.data(), width, 0, width, dp, dmin, ndisp, rk1.data());
        const std::string at = std::string(k->name) + " width " + std::to_string(width) + " dmin " +
                               std::to_string(dmin) + " ndisp " + std::to_string(ndisp);
        EXPECT_EQ(bk0, bk1) << at;
        EXPECT_EQ(b0, b1) << at;
        EXPECT_EQ(s0, s1) << at;
        EXPECT_EQ(rk0, rk1) << at;
        if (!k->wta_both) continue;
        std::fill(bk1.begin(), bk1.end(), 7), std::fill(rk1.begin(), rk1.end(), 7);
        k->wta_both(sum.data(), width, dp, dmin, ndisp, bk1.data(), b1.data(), s1.data(), rk1.data());
        EXPECT_EQ(bk0, bk1) << at << " (wta_both)";
        EXPECT_EQ(b0, b1) << at << " (wta_both)";
        EXPECT_EQ(s0, s1) << at << " (wta_both)";
        EXPECT_EQ(rk0, rk1) << at << " (wta_both)";
      }
    }
}

TEST(SgmMatcher, OneThreadEqualsTwoThreads) {
  const auto pair = test::shifted_texture(120, 240, 9, 4242);
  for (int paths : {4, 8}) {
    SgmOptions o;
    o.paths = paths;
    o.adaptive_p2 = true;
    o.stripe_rows = 50;  // several stripe tasks
    const auto m = make_sgm_matcher(o);
    cv::Mat one, two;
    run_with_threads(1, [&] { one = m->match(pair.left, pair.right, {0, 48}); });
    run_with_threads(2, [&] { two = m->match(pair.left, pair.right, {0, 48}); });
    EXPECT_TRUE(test::bit_identical(one, two)) << paths;
  }
}

TEST(SgmMatcher, SixteenBitEqualsEightBitOnEightBitData) {
  const auto pair = test::shifted_texture(100, 160, 6, 77);
  test::StereoPair wide;
  pair.left.convertTo(wide.left, CV_16U);
  pair.right.convertTo(wide.right, CV_16U);
  for (const char* cost : {"census", "sad"}) {
    SgmOptions o;
    o.cost = cost;
    o.adaptive_p2 = true;
    EXPECT_TRUE(test::bit_identical(run(o, pair, {0, 24}), run(o, wide, {0, 24}))) << cost;
  }
}

TEST(SgmMatcher, StripesStayCloseToTheFullVolume) {
  const auto pair = test::shifted_texture(200, 160, 7, 5);
  SgmOptions o;
  const cv::Mat full = run(o, pair, {0, 31});
  o.max_memory_mb = 2;  // 160 x 32 slots x 3 B = 15 KiB per row -> stripes of ~72 rows
  const SgmPlan plan = sgm_plan(pair.left.size(), {0, 31}, o);
  EXPECT_GT(plan.stripes, 1);
  EXPECT_LE(plan.volume_bytes * plan.concurrent, size_t{2} << 20);
  const cv::Mat striped = run(o, pair, {0, 31});
  EXPECT_GE(score(striped, 7, 32).exact, 0.95);
  EXPECT_GE(score(full, 7, 32).exact, 0.95);
  o.max_memory_mb = 1;
  EXPECT_CONTAINS(error_message([&] { sgm_plan(cv::Size(4000, 100), {0, 255}, o); }, ExitCode::kUsage),
                  "sgm.max_memory_mb");
}

TEST(SgmMatcher, LeftRightCheckInvalidatesTheOccludedBand) {
  // Background at disparity 4, a foreground band x in [80, 120) at disparity 16:
  // left pixels [68, 80) see background that the band hides in the right view.
  const int rows = 100, cols = 180, fx0 = 80, fx1 = 120;
  cv::Mat tb(rows, cols + 32, CV_8UC1), tf(rows, cols + 32, CV_8UC1);
  cv::theRNG().state = 8;
  cv::randu(tb, 0, 256);
  cv::randu(tf, 0, 256);
  cv::Mat left(rows, cols, CV_8UC1), right(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      left.at<uint8_t>(y, x) = (x >= fx0 && x < fx1) ? tf.at<uint8_t>(y, x) : tb.at<uint8_t>(y, x);
      right.at<uint8_t>(y, x) = (x >= fx0 - 16 && x < fx1 - 16) ? tf.at<uint8_t>(y, x + 16) : tb.at<uint8_t>(y, x + 4);
    }
  auto invalid_fraction = [&](const cv::Mat& d, int x0, int x1) {
    size_t n = 0, bad = 0;
    for (int y = 8; y < rows - 8; ++y)
      for (int x = x0; x < x1; ++x, ++n) bad += std::isnan(d.at<float>(y, x));
    return double(bad) / n;
  };
  SgmOptions o;
  const cv::Mat checked = make_sgm_matcher(o)->match(left, right, {0, 24});
  o.lr_max_diff = -1;
  o.uniqueness = 0;
  const cv::Mat unchecked = make_sgm_matcher(o)->match(left, right, {0, 24});
  EXPECT_GT(invalid_fraction(checked, fx0 - 10, fx0 - 2), 0.8);
  EXPECT_LT(invalid_fraction(unchecked, fx0 - 10, fx0 - 2), 0.05);
  EXPECT_LT(invalid_fraction(checked, 30, 60), 0.05);       // visible background
  EXPECT_LT(invalid_fraction(checked, fx0 + 4, fx1 - 4), 0.05);  // foreground
  EXPECT_GE(score(checked.colRange(fx0 + 4, fx1 - 4), 16, 0, 0).exact, 0.9);
}

TEST(SgmMatcher, ConfidenceIsInUnitRangeAndNanWhereInvalid) {
  const auto pair = test::shifted_texture(80, 140, 5, 3);
  const auto r = make_sgm_matcher(SgmOptions{})->match_with_confidence(pair.left, pair.right, {0, 20});
  ASSERT_EQ(r.confidence.type(), CV_32FC1);
  ASSERT_EQ(r.confidence.size(), r.disparity.size());
  for (int y = 0; y < r.disparity.rows; ++y)
    for (int x = 0; x < r.disparity.cols; ++x) {
      const float d = r.disparity.at<float>(y, x), c = r.confidence.at<float>(y, x);
      EXPECT_EQ(std::isnan(d), std::isnan(c));
      if (!std::isnan(c)) {
        EXPECT_TRUE(c >= 0.f && c <= 1.f);
      }
    }
}

TEST(SgmMatcher, BadOptionsNameTheirKeys) {
  OptionSet set;
  sgm_info().declare(set);
  set.apply_assignment("sgm.P1=50", "test");
  set.apply_assignment("sgm.P2=40", "test");
  set.apply_assignment("sgm.census_width=8", "test");
  set.apply_assignment("sgm.paths=6", "test");
  const std::string msg = error_message([&] { sgm_info().create(set); }, ExitCode::kUsage);
  EXPECT_CONTAINS(msg, "sgm.P2 = 40");
  EXPECT_CONTAINS(msg, "sgm.census_width = 8");
  EXPECT_CONTAINS(msg, "sgm.paths = 6");
  EXPECT_EQ(sgm_info().violations(set).size(), 3u);
  SgmOptions o;
  o.census_height = 9;
  EXPECT_CONTAINS(error_message([&] { make_sgm_matcher(o); }, ExitCode::kUsage), "sgm.census_height = 9");
  const auto m = make_sgm_matcher(SgmOptions{});
  cv::Mat a(10, 20, CV_8UC1, cv::Scalar(0)), b(10, 21, CV_8UC1, cv::Scalar(0));
  error_message([&] { m->match(a, b, {0, 4}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(error_message([&] { m->match(a, a, {5, 4}); }, ExitCode::kUsage), "max_disparity");
}

}  // namespace
}  // namespace noctua::stereo
