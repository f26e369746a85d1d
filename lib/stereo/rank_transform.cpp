#include "stereo/rank_transform.hpp"

#include <cstdint>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace noctua::stereo {

namespace {

void check_side(const char* key, int v, int max_v) {
  if (v < 1 || v > max_v || v % 2 == 0)
    throw_usage("rank", "", key, std::to_string(v), "must be odd, in [1, " + std::to_string(max_v) + "]");
}

// `padded` is the input with rh rows and rw columns replicated on every side.
template <class T>
void rank_rows(const cv::Mat& padded, cv::Mat& out, int rw, int rh) {
  for (int y = 0; y < out.rows; ++y) {
    uint8_t* o = out.ptr<uint8_t>(y);
    const T* c = padded.ptr<T>(y + rh) + rw;
    for (int x = 0; x < out.cols; ++x) {
      const T centre = c[x];
      int count = 0;
      for (int dy = -rh; dy <= rh; ++dy) {
        const T* row = padded.ptr<T>(y + rh + dy) + rw + x;
        for (int dx = -rw; dx <= rw; ++dx) count += row[dx] < centre;
      }
      o[x] = static_cast<uint8_t>(count);  // the centre itself never counts
    }
  }
}

}  // namespace

cv::Mat rank_transform(const cv::Mat& img, int width, int height) {
  check_side("width", width, kMaxRankWidth);
  check_side("height", height, kMaxRankHeight);
  if (img.empty()) throw_usage("rank", "", "", "", "empty image");
  if (img.type() != CV_8UC1 && img.type() != CV_16UC1)
    throw_usage("rank", "", "", "", "input must be CV_8UC1 or CV_16UC1, not " + cv::typeToString(img.type()));
  const int rw = width / 2, rh = height / 2;
  cv::Mat padded;
  cv::copyMakeBorder(img, padded, rh, rh, rw, rw, cv::BORDER_REPLICATE);
  cv::Mat out(img.size(), CV_8UC1);
  if (img.depth() == CV_8U) rank_rows<uint8_t>(padded, out, rw, rh);
  else rank_rows<uint16_t>(padded, out, rw, rh);
  return out;
}

}  // namespace noctua::stereo
