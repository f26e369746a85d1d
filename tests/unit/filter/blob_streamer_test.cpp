#include <gtest/gtest.h>

#include <cstring>

#include "core/parallel.hpp"
#include "filter/blob.hpp"
#include "filter_test_util.hpp"
#include "filter/streamer.hpp"

namespace noctua::filter {
namespace {

using test::constant;
using test::count_valid;
using test::kNan;

TEST(Blob, RemovesSmallRegionsKeepsLargeOnes) {
  cv::Mat d = constant(40, 60, 10.f);
  d(cv::Rect(5, 5, 3, 3)).setTo(30.f);      // 9 px speckle inside the plane
  d(cv::Rect(56, 36, 4, 4)).setTo(50.f);    // 16 px speckle in the corner (touches two borders)
  BlobOptions o;
  o.min_area_px = 20;
  remove_blobs(d, o);
  EXPECT_TRUE(std::isnan(d.at<float>(6, 6)));
  EXPECT_TRUE(std::isnan(d.at<float>(39, 59)));
  EXPECT_EQ(count_valid(d), 40 * 60 - 9 - 16);
}

TEST(Blob, ChainsOfSmallStepsFormOneRegion) {
  cv::Mat d(1, 50, CV_32FC1);
  for (int x = 0; x < 50; ++x) d.at<float>(0, x) = 0.5f * x;  // a ramp: steps of 0.5 px
  BlobOptions o;
  o.min_area_px = 50;
  remove_blobs(d, o);
  EXPECT_EQ(count_valid(d), 50);
  o.max_diff_px = 0.4;  // now every pixel is its own region
  remove_blobs(d, o);
  EXPECT_EQ(count_valid(d), 0);
}

TEST(Blob, SameRegionsAsAFloodFill) {
  cv::RNG rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat d(37, 53, CV_32FC1);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        d.at<float>(y, x) = rng.uniform(0, 6) == 0 ? kNan : float(rng.uniform(0, 4)) + 0.3f * float(x / 9);
    BlobOptions o;
    o.min_area_px = 1 + trial * 3;
    o.max_diff_px = trial % 2 ? 1.0 : 0.5;
    const cv::Mat want = test::blobs_by_flood_fill(d, o);
    remove_blobs(d, o);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        ASSERT_EQ(std::isnan(d.at<float>(y, x)), std::isnan(want.at<float>(y, x))) << trial << " " << x << "," << y;
  }
}

TEST(Blob, EmptyAndAllInvalidImages) {
  cv::Mat empty(0, 0, CV_32FC1), nan = constant(3, 3, kNan);
  remove_blobs(empty, {});
  remove_blobs(nan, {});
  EXPECT_EQ(count_valid(nan), 0);
}

TEST(Streamer, RemovesPixelsBetweenForegroundAndBackground) {
  // Row: foreground 40, two mixed pixels 30 and 20, background 10.
  cv::Mat d = constant(9, 20, 10.f);
  d(cv::Rect(0, 0, 8, 9)).setTo(40.f);
  d.col(8).setTo(30.f);
  d.col(9).setTo(20.f);
  StreamerOptions o;
  o.rule = "between";
  o.reach_x = o.reach_y = 2;
  remove_streamers(d, o);
  for (int y = 0; y < 9; ++y) {
    EXPECT_TRUE(std::isnan(d.at<float>(y, 8)));
    EXPECT_TRUE(std::isnan(d.at<float>(y, 9)));
    EXPECT_FLOAT_EQ(d.at<float>(y, 7), 40.f);  // the edge itself stays
    EXPECT_FLOAT_EQ(d.at<float>(y, 10), 10.f);
  }
}

TEST(Streamer, KeepsPlanesAndGentleSlopes) {
  cv::Mat d(30, 30, CV_32FC1);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) d.at<float>(y, x) = 5.f + 0.4f * y;  // a ground plane, 0.4 px per row
  remove_streamers(d, {});
  EXPECT_EQ(count_valid(d), int(d.total()));  // cv::norm would skip the NaNs of removed pixels
}

TEST(Streamer, DecisionsDoNotDependOnScanOrder) {
  // Both mixed pixels are judged on the input: removing the first does not save the second.
  cv::Mat d = (cv::Mat_<float>(1, 4) << 40.f, 30.f, 20.f, 10.f);
  StreamerOptions o;
  o.rule = "between";
  o.reach_x = o.reach_y = 1;
  o.slope_px = 0;
  remove_streamers(d, o);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)) && std::isnan(d.at<float>(0, 2)));
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 40.f);
}

TEST(Streamer, FarSideRemovesPixelsSnappedToTheBackgroundNextToAnEdge) {
  // Foreground 40 in columns 0-7; columns 8-9 snapped to the background 10 (the
  // sad5 error on mixed pixels), then background to column 19.
  cv::Mat d = constant(9, 20, 10.f);
  d(cv::Rect(0, 0, 8, 9)).setTo(40.f);
  StreamerOptions o;
  o.reach_x = 2, o.reach_y = 0;
  remove_streamers(d, o);
  for (int y = 0; y < 9; ++y) {
    EXPECT_TRUE(std::isnan(d.at<float>(y, 8)) && std::isnan(d.at<float>(y, 9)));
    EXPECT_FLOAT_EQ(d.at<float>(y, 7), 40.f);   // the near side stays
    EXPECT_FLOAT_EQ(d.at<float>(y, 10), 10.f);  // beyond the reach
  }
  // The same edge along columns, and an invalid far side (sky) changes nothing.
  cv::Mat c = constant(20, 3, kNan);
  c(cv::Rect(0, 6, 3, 14)).setTo(30.f);
  c.row(4).setTo(12.f), c.row(5).setTo(12.f);
  o.reach_x = 0, o.reach_y = 3;
  remove_streamers(c, o);
  EXPECT_TRUE(std::isnan(c.at<float>(4, 1)) && std::isnan(c.at<float>(5, 1)));
  EXPECT_FLOAT_EQ(c.at<float>(6, 1), 30.f);
}

TEST(Streamer, SlopeAllowanceSparesTheGroundAtAnyReach) {
  cv::Mat d(40, 10, CV_32FC1);
  for (int y = 0; y < 40; ++y) d.row(y).setTo(2.f + 0.49f * y);  // just under slope_px per row
  StreamerOptions o;
  o.min_step_px = 0, o.reach_y = 30;
  remove_streamers(d, o);
  EXPECT_EQ(count_valid(d), int(d.total()));
  o.slope_px = 0.4;  // a steeper surface than the allowance is cut
  remove_streamers(d, o);
  EXPECT_GT(cv::norm(d != d), 0.0);
}

TEST(Streamer, SupportAtGrowingMarginsSparesTheGroundsStaircaseNotAnObject) {
  // A window matcher's ground along a column: plateaus of 8 rows, each 4 px
  // nearer than the one above (0.5 px per row on average).
  cv::Mat stairs(48, 5, CV_32FC1);
  for (int y = 0; y < 48; ++y) stairs.row(y).setTo(5.f + 4.f * float(y / 8));
  StreamerOptions o;  // reach 8 x 6
  cv::Mat plain = stairs.clone();
  remove_streamers(plain, o);
  EXPECT_TRUE(std::isnan(plain.at<float>(7, 2)));  // one pixel in front at 4 > 2 + 0.5: the plateau's bottom goes
  o.support_px = 6;
  cv::Mat supported = stairs.clone();
  remove_streamers(supported, o);
  // The run below row 7 (rows 8-13 at distances 1-6) would need 2 + 0.5 x 6 = 5 px at its end.
  EXPECT_EQ(count_valid(supported), int(stairs.total()));
  // An object's top: 30 from row 6 down, two rows above it snapped to the background 12.
  cv::Mat c = constant(24, 3, kNan);
  c(cv::Rect(0, 6, 3, 18)).setTo(30.f);
  c.row(4).setTo(12.f), c.row(5).setTo(12.f);
  o.reach_x = 0, o.reach_y = 3;
  remove_streamers(c, o);
  EXPECT_TRUE(std::isnan(c.at<float>(4, 1)) && std::isnan(c.at<float>(5, 1)));
  EXPECT_FLOAT_EQ(c.at<float>(6, 1), 30.f);
}

TEST(Streamer, SpecklesInFrontRemoveNothingWithARegionMinimum) {
  // Background 10 with a 2x2 speckle at 40 and a 10x10 foreground block at 40.
  cv::Mat d = constant(30, 40, 10.f);
  d(cv::Rect(5, 5, 2, 2)).setTo(40.f);
  d(cv::Rect(20, 10, 10, 10)).setTo(40.f);
  StreamerOptions o;
  o.reach_x = 2, o.reach_y = 2;
  cv::Mat plain = d.clone();
  remove_streamers(plain, o);
  EXPECT_TRUE(std::isnan(plain.at<float>(5, 7)));  // without the minimum, the speckle takes its surroundings
  o.min_region_px = 20;
  remove_streamers(d, o);
  for (int y = 3; y < 9; ++y)
    for (int x = 3; x < 9; ++x) EXPECT_FALSE(std::isnan(d.at<float>(y, x))) << x << "," << y;
  EXPECT_TRUE(std::isnan(d.at<float>(15, 30)) && std::isnan(d.at<float>(15, 31)));  // right of the block
  EXPECT_TRUE(std::isnan(d.at<float>(9, 25)) && std::isnan(d.at<float>(20, 25)));   // above and below it
  EXPECT_FLOAT_EQ(d.at<float>(15, 32), 10.f);                                        // beyond the reach
  EXPECT_FLOAT_EQ(d.at<float>(15, 25), 40.f);                                        // the block stays
  // 1 and 2 threads agree.
  cv::Mat one = plain.clone(), two = plain.clone();
  run_with_threads(1, [&] { remove_streamers(one, o); });
  run_with_threads(2, [&] { remove_streamers(two, o); });
  EXPECT_EQ(std::memcmp(one.data, two.data, one.total() * one.elemSize()), 0);  // bitwise (NaN included)
}

// The rule of streamer.hpp pixel by pixel, as written there: the reference for
// remove_streamers, which evaluates it a row at a time.
cv::Mat reference_streamers(const cv::Mat& in, const cv::Mat& large, const StreamerOptions& o) {
  cv::Mat out = in.clone();
  auto at = [&](int y, int x) { return in.at<float>(y, x); };
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) {
      const float d = at(y, x);
      if (!std::isfinite(d)) continue;
      bool removed = false;
      for (int dir = 0; dir < 2; ++dir) {  // along the row, along the column
        const int reach = dir == 0 ? o.reach_x : o.reach_y, n = dir == 0 ? in.cols : in.rows, i = dir == 0 ? x : y;
        auto value = [&](int j) { return dir == 0 ? at(y, j) : at(j, x); };
        auto big = [&](int j) { return large.empty() || (dir == 0 ? large.at<uint8_t>(y, j) : large.at<uint8_t>(j, x)); };
        bool front[2] = {false, false}, behind[2] = {false, false};
        for (int k = 1; k <= reach; ++k)
          for (int side = 0; side < 2; ++side) {
            const int step = side == 0 ? -1 : 1, j = i + step * k;
            if (j < 0 || j >= n) continue;
            auto margin = [&](int dist) { return static_cast<float>(o.min_step_px + o.slope_px * dist); };
            bool f = value(j) > d + margin(k) && big(j);
            for (int m = 1; f && m < o.support_px; ++m) {
              const int jj = j + step * m;
              f = jj >= 0 && jj < n && value(jj) > d + margin(k + m);
            }
            front[side] = front[side] || f;
            behind[side] = behind[side] || value(j) < d - margin(k);
          }
        removed = removed || (o.rule == "far_side" ? front[0] || front[1]
                                                   : (front[0] && behind[1]) || (front[1] && behind[0]));
      }
      if (removed) out.at<float>(y, x) = kNan;
    }
  return out;
}

TEST(Streamer, SameAsThePixelByPixelRule) {
  cv::RNG rng(17);
  for (int it = 0; it < 120; ++it) {
    const int w = 1 + rng.uniform(0, 90), h = 1 + rng.uniform(0, 60);
    cv::Mat d(h, w, CV_32FC1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // Speckles, steps and slanted runs: values near their left neighbour, jumps, NaN holes.
        float v = float(rng.uniform(0.0, 40.0));
        if (x > 0 && rng.uniform(0, 3) > 0) v = d.at<float>(y, x - 1) + float(rng.uniform(-1.0, 1.0));
        d.at<float>(y, x) = rng.uniform(0, 6) == 0 ? kNan : v;
      }
    StreamerOptions o;
    o.rule = rng.uniform(0, 2) ? "far_side" : "between";
    o.min_step_px = rng.uniform(0.0, 4.0), o.slope_px = rng.uniform(0.0, 1.0);
    o.reach_x = rng.uniform(0, 20), o.reach_y = rng.uniform(0, 20), o.support_px = rng.uniform(1, 8);
    if (it == 0) o.reach_x = o.reach_y = o.support_px = 64;  // the largest distances
    o.min_region_px = rng.uniform(0, 2) ? 1 : rng.uniform(2, 30);
    cv::Mat large;
    if (o.min_region_px > 1) mark_large_regions(d, o.region_diff_px, o.min_region_px, large);
    const cv::Mat want = reference_streamers(d, large, o);
    cv::Mat got = d.clone();
    run_with_threads(1 + it % 2, [&] { remove_streamers(got, o); });
    ASSERT_EQ(std::memcmp(got.data, want.data, got.total() * got.elemSize()), 0)
        << "case " << it << ": " << w << "x" << h << " rule " << o.rule << " reach " << o.reach_x << "x" << o.reach_y
        << " support " << o.support_px << " min_region " << o.min_region_px;
  }
}

}  // namespace
}  // namespace noctua::filter
