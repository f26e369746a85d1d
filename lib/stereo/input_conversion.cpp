#include "stereo/input_conversion.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace noctua::stereo {

std::vector<std::string> InputConversion::violations(const std::string& prefix) const {
  std::vector<std::string> v;
  if (to8bit == "range" && !(high > low))
    v.push_back(prefix + "high = " + std::to_string(high) + ": must exceed " + prefix + "low");
  if (to8bit == "percentile" && !(percentile_high > percentile_low))
    v.push_back(prefix + "percentile_high = " + std::to_string(percentile_high) + ": must exceed " +
                prefix + "percentile_low");
  return v;
}

cv::Mat to_gray(const cv::Mat& image, const std::string& source) {
  if (image.depth() != CV_8U && image.depth() != CV_16U)
    throw_usage("", source, "", "", "stereo input must be 8- or 16-bit, not float");
  cv::Mat gray;
  switch (image.channels()) {
    case 1: return image;
    case 3: cv::cvtColor(image, gray, cv::COLOR_RGB2GRAY); return gray;
    case 4: cv::cvtColor(image, gray, cv::COLOR_RGBA2GRAY); return gray;
  }
  throw_usage("", source, "", "", "unsupported channel count " + std::to_string(image.channels()));
}

namespace {

// Value at a percentile of a 16-bit image through its histogram (exact, O(N)).
double percentile16(const cv::Mat& img, double pct) {
  std::vector<size_t> hist(65536, 0);
  for (int y = 0; y < img.rows; ++y) {
    const uint16_t* p = img.ptr<uint16_t>(y);
    for (int x = 0; x < img.cols; ++x) ++hist[p[x]];
  }
  size_t target = static_cast<size_t>(pct / 100.0 * (img.total() - 1));
  size_t acc = 0;
  for (int v = 0; v < 65536; ++v) {
    acc += hist[v];
    if (acc > target) return v;
  }
  return 65535;
}

cv::Mat linear_map(const cv::Mat& img, double lo, double hi) {
  cv::Mat out;
  double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
  img.convertTo(out, CV_8U, scale, -lo * scale);  // saturating
  return out;
}

}  // namespace

cv::Mat to_8bit(const cv::Mat& gray, const InputConversion& c) {
  CV_Assert(gray.channels() == 1);
  if (gray.depth() == CV_8U) return gray;
  if (c.to8bit == "shift") return linear_map(gray, 0.0, std::pow(2.0, c.bits) * 255.0 / 256.0);
  if (c.to8bit == "range") return linear_map(gray, c.low, c.high);
  if (c.to8bit == "minmax") {
    double lo, hi;
    cv::minMaxLoc(gray, &lo, &hi);
    return linear_map(gray, lo, hi);
  }
  return linear_map(gray, percentile16(gray, c.percentile_low), percentile16(gray, c.percentile_high));
}

}  // namespace noctua::stereo
