#pragma once
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "filter/blob.hpp"

namespace noctua::filter::test {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

inline cv::Mat constant(int rows, int cols, float v) { return cv::Mat(rows, cols, CV_32FC1, cv::Scalar(v)); }

inline int count_valid(const cv::Mat& d) {
  int n = 0;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) n += std::isfinite(d.at<float>(y, x)) ? 1 : 0;
  return n;
}

// The blob filter's reference: flood fill from every unvisited valid pixel; removes
// the 4-connected regions (neighbours within max_diff) smaller than min_area.
inline cv::Mat blobs_by_flood_fill(const cv::Mat& in, const BlobOptions& o) {
  cv::Mat out = in.clone();
  cv::Mat seen = cv::Mat::zeros(in.size(), CV_8UC1);
  for (int y0 = 0; y0 < in.rows; ++y0)
    for (int x0 = 0; x0 < in.cols; ++x0) {
      if (seen.at<uint8_t>(y0, x0) || !std::isfinite(in.at<float>(y0, x0))) continue;
      std::vector<cv::Point> todo{{x0, y0}}, region;
      seen.at<uint8_t>(y0, x0) = 1;
      while (!todo.empty()) {
        const cv::Point p = todo.back();
        todo.pop_back();
        region.push_back(p);
        for (const cv::Point q : {p + cv::Point(1, 0), p - cv::Point(1, 0), p + cv::Point(0, 1), p - cv::Point(0, 1)}) {
          if (q.x < 0 || q.y < 0 || q.x >= in.cols || q.y >= in.rows || seen.at<uint8_t>(q)) continue;
          const float a = in.at<float>(p), b = in.at<float>(q);
          if (std::isfinite(b) && std::abs(a - b) <= float(o.max_diff_px)) seen.at<uint8_t>(q) = 1, todo.push_back(q);
        }
      }
      if (long(region.size()) < o.min_area_px)
        for (const auto& p : region) out.at<float>(p) = kNan;
    }
  return out;
}

}  // namespace noctua::filter::test
