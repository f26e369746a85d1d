// The run-length labelling of blob against a plain per-pixel reference (a
// flood fill), on random maps of many shapes: one row, one column, borders,
// NaN and inf, long horizontal steps (overlapping runs joined at one pixel pair
// only), and 1 vs 2 threads.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/parallel.hpp"
#include "filter/blob.hpp"
#include "filter_test_util.hpp"

namespace noctua::filter {
namespace {

using test::kNan;

cv::Mat random_map(cv::RNG& rng, int rows, int cols) {
  cv::Mat d(rows, cols, CV_32FC1);
  const int kind = rng.uniform(0, 3);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      float v;
      if (kind == 0) v = float(rng.uniform(0, 4));                          // speckles everywhere
      else if (kind == 1) v = (y / 5) % 2 ? 20.f : 10.f + 0.2f * float(x);   // horizontal steps
      else v = 5.f + 0.3f * float(x / 7) + 0.5f * float(rng.uniform(0, 3));  // blocks with noise
      const int u = rng.uniform(0, 40);
      d.at<float>(y, x) = u < 4 ? kNan : u == 4 ? std::numeric_limits<float>::infinity() : v;
    }
  if (kind == 1 && rows > 6)  // one bridge per step: a single pixel pair joins the bands
    for (int y = 4; y + 1 < rows; y += 5) d.at<float>(y + 1, rng.uniform(0, cols)) = d.at<float>(y, 0);
  return d;
}

void expect_same(const cv::Mat& got, const cv::Mat& want, int trial) {
  for (int y = 0; y < got.rows; ++y)
    for (int x = 0; x < got.cols; ++x) {
      const float a = got.at<float>(y, x), b = want.at<float>(y, x);
      ASSERT_TRUE(std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)))
          << "trial " << trial << " at " << x << "," << y << ": " << a << " vs " << b;
    }
}

TEST(BlobRuns, SameRegionsAsAFloodFillOnRandomMaps) {
  cv::RNG rng(11);
  const std::vector<cv::Size> sizes = {{1, 1}, {1, 90}, {90, 1}, {2, 2}, {33, 7}, {7, 70}, {64, 65}, {130, 97}};
  int trial = 0;
  for (int rep = 0; rep < 6; ++rep)
    for (const cv::Size size : sizes) {
      const cv::Mat d = random_map(rng, size.height, size.width);
      BlobOptions o;
      o.min_area_px = 1 + rng.uniform(0, 40);
      o.max_diff_px = rng.uniform(0, 3) * 0.5;
      const cv::Mat want = test::blobs_by_flood_fill(d, o);
      cv::Mat one = d.clone(), two = d.clone();
      run_with_threads(1, [&] { remove_blobs(one, o); });
      run_with_threads(2, [&] { remove_blobs(two, o); });
      expect_same(one, want, trial);
      expect_same(two, want, trial);
      ++trial;
    }
}

TEST(BlobRuns, EmptyRowsColumnsAndRoiViews) {
  cv::Mat none(0, 5, CV_32FC1), none2(5, 0, CV_32FC1);
  remove_blobs(none, {}), remove_blobs(none2, {});
  // A view into a larger image (non-continuous rows): only the view changes.
  cv::Mat big(40, 40, CV_32FC1, cv::Scalar(7.f));
  cv::Mat view = big(cv::Rect(10, 10, 20, 20));
  view(cv::Rect(0, 0, 3, 3)).setTo(30.f);  // a 9 px speckle at the view's corner
  BlobOptions o;
  o.min_area_px = 10;
  const cv::Mat want = test::blobs_by_flood_fill(view, o);
  remove_blobs(view, o);
  expect_same(view, want, 0);
  EXPECT_TRUE(std::isnan(big.at<float>(10, 10)));
  EXPECT_FLOAT_EQ(big.at<float>(9, 9), 7.f);
  EXPECT_EQ(test::count_valid(big), 40 * 40 - 9);
}

}  // namespace
}  // namespace noctua::filter
