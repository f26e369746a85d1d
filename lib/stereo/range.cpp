#include "stereo/range.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.hpp"

namespace noctua::stereo {
namespace {

constexpr const char* kRangeStage = "range";

// "0", "0.12", "nan", "inf": what the user typed, not "0.000000".
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

void check_geometry(const StereoGeometry& g) { throw_violations(kRangeStage, g.violations()); }

void check_float_map(const cv::Mat& m, const char* what) {
  if (m.type() != CV_32FC1)
    throw_usage(kRangeStage, "", "", "", std::string(what) + " must be one-channel 32-bit float (CV_32FC1)");
}

}  // namespace

std::vector<std::string> StereoGeometry::violations() const {
  std::vector<std::string> v;
  auto positive = [&v](const char* key, double x) {
    if (!std::isfinite(x)) v.push_back(std::string(key) + " = " + num(x) + ": must be finite");
    else if (!(x > 0)) v.push_back(std::string(key) + " = " + num(x) + ": must be > 0");
  };
  auto finite = [&v](const char* key, double x) {
    if (!std::isfinite(x)) v.push_back(std::string(key) + " = " + num(x) + ": must be finite");
  };
  positive("fx", fx);
  positive("fy", fy);
  finite("cx", cx);
  finite("cy", cy);
  positive("baseline_m", baseline_m);
  finite("doffs", doffs);
  return v;
}

std::vector<std::string> RangeOptions::violations(const std::string& prefix) const {
  std::vector<std::string> v;
  auto bad = [&](const char* key, double x, const std::string& why) {
    v.push_back(prefix + key + " = " + num(x) + ": " + why);
  };
  if (!std::isfinite(min_range_m)) bad("min_range_m", min_range_m, "must be finite");
  else if (min_range_m < 0) bad("min_range_m", min_range_m, "must be >= 0");
  if (!std::isfinite(max_range_m))
    bad("max_range_m", max_range_m, "must be finite (use a large value for no practical limit)");
  else if (std::isfinite(min_range_m) && !(max_range_m > min_range_m))
    bad("max_range_m", max_range_m, "must be > " + prefix + "min_range_m (" + num(min_range_m) + ")");
  if (!std::isfinite(sigma_d_px)) bad("sigma_d_px", sigma_d_px, "must be finite");
  else if (sigma_d_px < 0) bad("sigma_d_px", sigma_d_px, "must be >= 0");
  return v;
}

cv::Mat depth_from_disparity(const cv::Mat& disparity, const StereoGeometry& geometry,
                             const RangeOptions& options) {
  std::vector<std::string> v = geometry.violations();
  for (auto& s : options.violations()) v.push_back(std::move(s));
  throw_violations(kRangeStage, v);
  check_float_map(disparity, "disparity");

  const double fb = geometry.fx * geometry.baseline_m;
  const double lo = options.min_range_m, hi = options.max_range_m;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat depth(disparity.size(), CV_32FC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const double denom = static_cast<double>(d[x]) + geometry.doffs;
      // Catches NaN (every comparison is false), +-inf and d + doffs <= 0.
      if (!(denom > 0) || !std::isfinite(denom)) {
        z[x] = nan;
        continue;
      }
      // Gate on the float that is stored, so a value equal to a bound after
      // rounding is treated the same way wherever it is read back.
      const float zf = static_cast<float>(fb / denom);
      z[x] = (std::isfinite(zf) && zf >= lo && zf <= hi) ? zf : nan;
    }
  }
  return depth;
}

cv::Mat depth_sigma(const cv::Mat& depth, const StereoGeometry& geometry, double sigma_d) {
  std::vector<std::string> v = geometry.violations();
  if (!std::isfinite(sigma_d) || sigma_d < 0)
    v.push_back("sigma_d = " + num(sigma_d) + ": must be finite and >= 0");
  throw_violations(kRangeStage, v);
  check_float_map(depth, "depth");

  const double k = sigma_d / (geometry.fx * geometry.baseline_m);
  cv::Mat sigma(depth.size(), CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* s = sigma.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const double zd = z[x];
      s[x] = static_cast<float>(zd * zd * k);  // NaN stays NaN
    }
  }
  return sigma;
}

PointCloud points_from_depth(const cv::Mat& depth, const cv::Mat& intensity,
                             const StereoGeometry& geometry) {
  check_geometry(geometry);
  check_float_map(depth, "depth");
  const bool with_intensity = !intensity.empty();
  if (with_intensity) {
    if (intensity.size() != depth.size())
      throw_usage(kRangeStage, "", "", "",
                  "intensity image is " + std::to_string(intensity.cols) + "x" + std::to_string(intensity.rows) +
                      ", depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows));
    const int t = intensity.type();
    if (t != CV_8UC1 && t != CV_16UC1 && t != CV_32FC1)
      throw_usage(kRangeStage, "", "", "", "intensity must be one channel, 8-bit, 16-bit or 32-bit float");
  }
  auto intensity_at = [&intensity](int y, int x) -> float {
    switch (intensity.depth()) {
      case CV_8U: return intensity.at<uint8_t>(y, x);
      case CV_16U: return intensity.at<uint16_t>(y, x);
      default: return intensity.at<float>(y, x);
    }
  };

  PointCloud cloud;
  const size_t n = static_cast<size_t>(cv::countNonZero(depth > 0));  // NaN compares false
  cloud.xyz.reserve(n);
  if (with_intensity) cloud.intensity.reserve(n);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    const double dy = y - geometry.cy;
    for (int x = 0; x < depth.cols; ++x) {
      const double zd = z[x];
      if (!(zd > 0) || !std::isfinite(zd)) continue;
      cloud.xyz.emplace_back(static_cast<float>((x - geometry.cx) * zd / geometry.fx),
                             static_cast<float>(dy * zd / geometry.fy), z[x]);
      if (with_intensity) cloud.intensity.push_back(intensity_at(y, x));
    }
  }
  return cloud;
}

}  // namespace noctua::stereo
