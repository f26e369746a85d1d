#include "eval/gt_level.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace noctua::eval {
namespace {

cv::Mat reduce_once(const cv::Mat& gt, bool strict) {
  cv::Mat out(gt.rows / 2, gt.cols / 2, CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < out.rows; ++y) {
    const float* a = gt.ptr<float>(2 * y);
    const float* b = gt.ptr<float>(2 * y + 1);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) {
      const float v[4] = {a[2 * x], a[2 * x + 1], b[2 * x], b[2 * x + 1]};
      double sum = 0;
      int n = 0;
      for (const float d : v)
        if (std::isfinite(d) && d > 0) sum += d, ++n;
      // Halved: a disparity in level-0 pixels is twice that of the next level.
      o[x] = (strict ? n == 4 : n > 0) ? static_cast<float>(sum / n / 2) : nan;
    }
  }
  return out;
}

}  // namespace

cv::Mat reduce_ground_truth(const cv::Mat& gt, int levels, const std::string& rule) {
  if (rule != "strict" && rule != "mean")
    throw_usage("evaluate", "", "gt_reduce", rule, "must be strict or mean");
  if (levels < 0) throw_usage("evaluate", "", "level", std::to_string(levels), "the estimate's level is below the ground truth's");
  if (gt.type() != CV_32FC1) throw_usage("evaluate", "", "gt", "", "ground truth must be one-channel float");
  cv::Mat out = gt.clone();
  for (int k = 0; k < levels; ++k) out = reduce_once(out, rule == "strict");
  return out;
}

cv::Mat reduce_mask(const cv::Mat& mask, int levels) {
  cv::Mat m = mask.clone();
  for (int k = 0; k < levels; ++k) {
    cv::Mat out(m.rows / 2, m.cols / 2, CV_8UC1);
    for (int y = 0; y < out.rows; ++y) {
      const uint8_t* a = m.ptr<uint8_t>(2 * y);
      const uint8_t* b = m.ptr<uint8_t>(2 * y + 1);
      uint8_t* o = out.ptr<uint8_t>(y);
      for (int x = 0; x < out.cols; ++x)
        o[x] = a[2 * x] && a[2 * x + 1] && b[2 * x] && b[2 * x + 1] ? 255 : 0;
    }
    m = out;
  }
  return m;
}

}  // namespace noctua::eval
