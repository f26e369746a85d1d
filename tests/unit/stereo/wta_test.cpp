#include "stereo/wta.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "stereo/sad_kernels.hpp"

namespace noctua::stereo {
namespace {

// A cost row in the kernels' layout: n columns of `stride` lanes, padding = max.
template <class T>
struct CostRow {
  CostRow(int n_, int ndisp_) : n(n_), ndisp(ndisp_) {
    const int lanes = kernels::cost_lanes<T>();
    stride = (ndisp + lanes - 1) / lanes * lanes;
    mem.reset(static_cast<T*>(std::aligned_alloc(32, sizeof(T) * n * stride + 32)));
    for (int i = 0; i < n * stride; ++i) mem.get()[i] = std::numeric_limits<T>::max();
  }
  T& at(int j, int k) { return mem.get()[j * stride + k]; }
  const T* data() const { return mem.get(); }
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  int n, ndisp, stride;
  std::unique_ptr<T, Free> mem;
};

template <class T>
CostRow<T> random_row(int n, int ndisp, int levels, uint32_t seed) {
  CostRow<T> row(n, ndisp);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, levels);  // few levels: many ties
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < ndisp; ++k) row.at(j, k) = static_cast<T>(u(rng));
  return row;
}

TEST(SadWta, SubpixelFormulasAreExactForTheirModels) {
  // Parabola (d - 0.3)^2 and V |d - 0.3| sampled at -1, 0, 1.
  EXPECT_NEAR(subpixel_offset(Subpixel::kParabolic, 1.69, 0.09, 0.49), 0.3f, 1e-6);
  EXPECT_NEAR(subpixel_offset(Subpixel::kEquiangular, 1.3, 0.3, 0.7), 0.3f, 1e-6);
  EXPECT_NEAR(subpixel_offset(Subpixel::kEquiangular, 0.6, 0.4, 1.4), -0.4f, 1e-6);
  EXPECT_EQ(subpixel_offset(Subpixel::kParabolic, 5, 5, 5), 0.0f);  // flat: no offset
  EXPECT_EQ(subpixel_offset(Subpixel::kEquiangular, 5, 5, 5), 0.0f);
  EXPECT_EQ(subpixel_offset(Subpixel::kNone, 1.3, 0.3, 0.7), 0.0f);
  EXPECT_EQ(parse_subpixel("parabolic"), Subpixel::kParabolic);
  EXPECT_THROW(parse_subpixel("cubic"), std::invalid_argument);
}

template <class T>
void check_hand_made_row(bool force_scalar) {
  CostRow<T> row(4, 6);
  const T c[4][6] = {{9, 4, 4, 9, 9, 9},     // tie: smaller index wins; second = 9
                     {10, 11, 50, 50, 10, 50},  // best 0, neighbour 1 ignored, second 10 -> not unique
                     {100, 90, 80, 70, 60, 50}, // best at the end of the range: no subpixel
                     {0, 0, 0, 0, 0, 0}};       // all equal: confidence 0
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < 6; ++k) row.at(j, k) = c[j][k];
  WtaParams p;
  p.subpixel = Subpixel::kEquiangular;
  int32_t win[4];
  float disp[4], conf[4];
  wta_row<T>(row.data(), 4, 6, row.stride, p, force_scalar, win, disp, conf);
  EXPECT_EQ(win[0], 1);
  EXPECT_FLOAT_EQ(disp[0], 1.0f + subpixel_offset(Subpixel::kEquiangular, 9, 4, 4));
  EXPECT_FLOAT_EQ(conf[0], 1.0f - 4.0f / 9.0f);
  EXPECT_EQ(win[1], 0);
  EXPECT_EQ(disp[1], 0.0f);  // no left neighbour
  EXPECT_EQ(conf[1], 0.0f);
  EXPECT_EQ(win[2], 5);
  EXPECT_EQ(disp[2], 5.0f);
  EXPECT_EQ(conf[3], 0.0f);

  p.uniqueness = 10;  // row 1: second (10) is not > best (10) by 10 %
  p.max_cost = 60;    // row 2 (best 50) passes, row 0 (4) passes
  wta_row<T>(row.data(), 4, 6, row.stride, p, force_scalar, win, disp, conf);
  EXPECT_EQ(win[0], 1);
  EXPECT_EQ(win[1], -1);
  EXPECT_TRUE(std::isnan(disp[1]));
  EXPECT_TRUE(std::isnan(conf[1]));
  EXPECT_EQ(win[2], 5);  // second best 70 > 50 * 1.1 = 55
  EXPECT_EQ(win[3], -1);
  p.uniqueness = 0;
  p.max_cost = 45;
  wta_row<T>(row.data(), 4, 6, row.stride, p, force_scalar, win, disp, conf);
  EXPECT_EQ(win[2], -1);
  EXPECT_EQ(win[0], 1);
}

TEST(SadWta, HandMadeRowScalarUint16) { check_hand_made_row<uint16_t>(true); }
TEST(SadWta, HandMadeRowScalarUint32) { check_hand_made_row<uint32_t>(true); }
TEST(SadWta, HandMadeRowSimdUint16) {
  if (!kernels::avx2_available()) GTEST_SKIP() << "no AVX2";
  check_hand_made_row<uint16_t>(false);
}
TEST(SadWta, HandMadeRowSimdUint32) {
  if (!kernels::avx2_available()) GTEST_SKIP() << "no AVX2";
  check_hand_made_row<uint32_t>(false);
}

TEST(SadWta, SingleDisparityHasNoSecondCandidate) {
  CostRow<uint16_t> row(2, 1);
  row.at(0, 0) = 7;
  row.at(1, 0) = 0;
  WtaParams p;
  p.uniqueness = 50;
  int32_t win[2];
  float disp[2], conf[2];
  wta_row<uint16_t>(row.data(), 2, 1, row.stride, p, true, win, disp, conf);
  EXPECT_EQ(win[0], 0);
  EXPECT_EQ(conf[0], 1.0f);
  EXPECT_EQ(conf[1], 1.0f);
}

// Right-view winners against a brute force over (j, k) with j - k = q.
template <class T>
void check_right_winners(int n, int ndisp, uint32_t seed) {
  const auto row = random_row<T>(n, ndisp, 6, seed);
  std::vector<int32_t> expect(n + ndisp - 1, -1);
  for (int q = -(ndisp - 1); q < n; ++q) {
    T best = std::numeric_limits<T>::max();
    for (int k = 0; k < ndisp; ++k) {
      const int j = q + k;
      if (j < 0 || j >= n) continue;
      const T c = row.data()[j * row.stride + k];
      if (c < best) {
        best = c;
        expect[q + ndisp - 1] = k;
      }
    }
  }
  std::vector<int32_t> scalar(n + ndisp - 1, -7), simd(n + ndisp - 1, -7);
  right_winners_row<T>(row.data(), n, ndisp, row.stride, true, scalar.data());
  EXPECT_EQ(scalar, expect) << "n " << n << " ndisp " << ndisp;
  if (kernels::avx2_available()) {
    right_winners_row<T>(row.data(), n, ndisp, row.stride, false, simd.data());
    EXPECT_EQ(simd, expect) << "n " << n << " ndisp " << ndisp;
  }
}

TEST(SadWta, RightWinnersMatchBruteForce) {
  for (int ndisp : {1, 2, 5, 8, 15, 16, 17, 33, 64, 70, 90}) {
    check_right_winners<uint16_t>(50, ndisp, 11 + ndisp);
    check_right_winners<uint32_t>(50, ndisp, 13 + ndisp);
  }
  check_right_winners<uint16_t>(3, 40, 5);  // fewer columns than disparities
}

TEST(SadWta, ScalarAndSimdArgminAgreeOnRandomRows) {
  if (!kernels::avx2_available()) GTEST_SKIP() << "no AVX2";
  for (int ndisp : {1, 3, 16, 17, 45, 64, 100}) {
    const auto r16 = random_row<uint16_t>(40, ndisp, 9, ndisp);
    const auto r32 = random_row<uint32_t>(40, ndisp, 9, ndisp + 1);
    WtaParams p;
    p.uniqueness = 5;
    p.subpixel = Subpixel::kParabolic;
    std::vector<int32_t> wa(40), wb(40);
    std::vector<float> da(40), db(40), ca(40), cb(40);
    wta_row<uint16_t>(r16.data(), 40, ndisp, r16.stride, p, true, wa.data(), da.data(), ca.data());
    wta_row<uint16_t>(r16.data(), 40, ndisp, r16.stride, p, false, wb.data(), db.data(), cb.data());
    EXPECT_EQ(wa, wb);
    EXPECT_EQ(0, std::memcmp(da.data(), db.data(), 40 * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(ca.data(), cb.data(), 40 * sizeof(float)));
    wta_row<uint32_t>(r32.data(), 40, ndisp, r32.stride, p, true, wa.data(), da.data(), ca.data());
    wta_row<uint32_t>(r32.data(), 40, ndisp, r32.stride, p, false, wb.data(), db.data(), cb.data());
    EXPECT_EQ(wa, wb);
    EXPECT_EQ(0, std::memcmp(da.data(), db.data(), 40 * sizeof(float)));
  }
}

TEST(SadWta, LrCheckRowKeepsConsistentWinners) {
  // 3 columns, 4 disparities; right_winner index = q + 3 with q = j - k.
  int32_t win[3] = {0, 2, 1};
  int32_t right[6] = {0, 0, 0, 0, 0, 0};
  right[0 - 0 + 3] = 0;  // column 0, k 0: q 0 agrees
  right[1 - 2 + 3] = 0;  // column 1, k 2: q -1 chose 0 -> differs by 2
  right[2 - 1 + 3] = 2;  // column 2, k 1: q 1 chose 2 -> differs by 1
  int32_t a[3] = {win[0], win[1], win[2]};
  lr_check_row(a, right, 3, 4, 1);
  EXPECT_EQ(a[0], 0);
  EXPECT_EQ(a[1], -1);
  EXPECT_EQ(a[2], 1);
  int32_t b[3] = {win[0], win[1], win[2]};
  lr_check_row(b, right, 3, 4, 0);
  EXPECT_EQ(b[2], -1);
  int32_t c[3] = {win[0], win[1], win[2]};
  lr_check_row(c, right, 3, 4, -1);  // off
  EXPECT_EQ(c[1], 2);
}

TEST(SadWta, ImageLevelLrCheck) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat left(1, 6, CV_32FC1, cv::Scalar(2.2f)), right(1, 6, CV_32FC1, cv::Scalar(2.0f));
  left.at<float>(0, 0) = 1.0f;   // xr = -1: outside
  right.at<float>(0, 1) = 5.0f;  // left x = 3 points here: inconsistent
  right.at<float>(0, 2) = nan;   // left x = 4 points here: no right disparity
  lr_check(left, right, 1);
  EXPECT_TRUE(std::isnan(left.at<float>(0, 0)));
  EXPECT_FALSE(std::isnan(left.at<float>(0, 2)));
  EXPECT_TRUE(std::isnan(left.at<float>(0, 3)));
  EXPECT_TRUE(std::isnan(left.at<float>(0, 4)));
  EXPECT_FLOAT_EQ(left.at<float>(0, 5), 2.2f);
}

}  // namespace
}  // namespace noctua::stereo
