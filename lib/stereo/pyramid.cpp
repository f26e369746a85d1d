#include "stereo/pyramid.hpp"

#include <cstdint>
#include <string>

#include "core/error.hpp"

namespace noctua::stereo {

namespace {

void check_level(int level) {
  if (level < 0 || level > kMaxPyramidLevel)
    throw_usage("pyramid", "", "level", std::to_string(level),
                "must be in 0.." + std::to_string(kMaxPyramidLevel));
}

// One 2x2 step for integer depths: rounded half up, exact (the sum of four 16-bit
// values fits in 18 bits).
template <class T>
void halve_int(const cv::Mat& src, cv::Mat& dst) {
  const int cn = src.channels();
  const int n = dst.cols * cn;
  for (int y = 0; y < dst.rows; ++y) {
    const T* a = src.ptr<T>(2 * y);
    const T* b = src.ptr<T>(2 * y + 1);
    T* o = dst.ptr<T>(y);
    for (int i = 0; i < n; ++i) {
      const int x = i + (i / cn) * cn;  // element i's channel in the left pixel of its pair
      const uint32_t s = uint32_t(a[x]) + a[x + cn] + b[x] + b[x + cn];
      o[i] = static_cast<T>((s + 2) >> 2);
    }
  }
}

void halve_float(const cv::Mat& src, cv::Mat& dst) {
  const int cn = src.channels();
  const int n = dst.cols * cn;
  for (int y = 0; y < dst.rows; ++y) {
    const float* a = src.ptr<float>(2 * y);
    const float* b = src.ptr<float>(2 * y + 1);
    float* o = dst.ptr<float>(y);
    for (int i = 0; i < n; ++i) {
      const int x = i + (i / cn) * cn;
      o[i] = ((a[x] + a[x + cn]) + (b[x] + b[x + cn])) * 0.25f;
    }
  }
}

cv::Mat halve(const cv::Mat& src) {
  cv::Mat dst(src.rows / 2, src.cols / 2, src.type());
  switch (src.depth()) {
    case CV_8U: halve_int<uint8_t>(src, dst); break;
    case CV_16U: halve_int<uint16_t>(src, dst); break;
    default: halve_float(src, dst); break;
  }
  return dst;
}

}  // namespace

cv::Mat pyramid_level(const cv::Mat& img, int level) {
  check_level(level);
  const int d = img.depth();
  if (d != CV_8U && d != CV_16U && d != CV_32F)
    throw_usage("pyramid", "", "", "", "image must be 8-bit, 16-bit or 32-bit float");
  const int s = level_scale(level);
  if (img.rows < s || img.cols < s)
    throw_usage("pyramid", "", "level", std::to_string(level),
                "image of " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                    " px is smaller than " + std::to_string(s) + "x" + std::to_string(s) +
                    " and has no pixels at this level");
  cv::Mat out = img;
  for (int l = 0; l < level; ++l) out = halve(out);
  return out;
}

int level_scale(int level) {
  check_level(level);
  return 1 << level;
}

double level_coordinate(double x0, int level) {
  return (x0 + 0.5) / level_scale(level) - 0.5;
}

double l0_coordinate(double x_level, int level) {
  return (x_level + 0.5) * level_scale(level) - 0.5;
}

}  // namespace noctua::stereo
