#include "filter/fattening.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace noctua::filter {

namespace {

// Intensity of one pixel of a one-channel image of any depth (read only at
// disparity steps, which are few: no converted copy of the image is made).
float intensity(const cv::Mat& im, int y, int x) {
  switch (im.depth()) {
    case CV_8U: return im.at<uint8_t>(y, x);
    case CV_8S: return im.at<int8_t>(y, x);
    case CV_16U: return im.at<uint16_t>(y, x);
    case CV_16S: return im.at<int16_t>(y, x);
    case CV_32S: return static_cast<float>(im.at<int32_t>(y, x));
    case CV_32F: return im.at<float>(y, x);
    default: return static_cast<float>(im.at<double>(y, x));
  }
}

}  // namespace

void trim_fattening(cv::Mat& disp, const cv::Mat& image, const FatteningOptions& o) {
  const bool guided = o.guide == "image";
  if (guided && (image.empty() || image.channels() != 1 || image.size() != disp.size()))
    throw_usage("fattening", "", "image", std::to_string(image.cols) + "x" + std::to_string(image.rows),
                "guide image must be one channel of the disparity's size");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int W = disp.cols;
  // Rows are independent: fixed blocks of rows in parallel.
  constexpr int kRows = 16;
  parallel_for_each_index((disp.rows + kRows - 1) / kRows, [&](size_t blk) {
    // Decisions read the input row (a copy in cache); removals go to disp.
    thread_local std::vector<float> in;
    in.resize(W);
    for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
      float* d = disp.ptr<float>(y);
      std::copy(d, d + W, in.begin());
      // |I(x) - I(x - 1)|: the intensity step just left of column x.
      auto step_at = [&](int x) {
        return x > 0 && x < W ? std::abs(intensity(image, y, x) - intensity(image, y, x - 1)) : -1.f;
      };
      auto drop = [&](int from, int to) {  // valid input pixels in [from, to)
        for (int x = std::max(from, 0); x < std::min(to, W); ++x)
          if (in[x] == in[x]) d[x] = nan;
      };
      int a = -1;  // the last valid pixel
      for (int b = 0; b < W; ++b) {
        if (!std::isfinite(in[b])) continue;
        if (a >= 0 && b - a - 1 <= o.max_gap_px && std::abs(in[a] - in[b]) > o.min_step_px) {
          if (in[a] > in[b]) {  // foreground on the left, ending at a
            // The silhouette is the step left of column e in (a - width, a + 1]
            // (e = a + 1: at the disparity step); columns e..a are removed.
            // Ties keep the silhouette nearer the disparity step (fewer removals).
            int e = guided ? a + 1 : a - o.width_px + 1;
            if (guided)
              for (int x = a; x > a - o.width_px; --x) e = step_at(x) > step_at(e) ? x : e;
            drop(e, a + 1);
          } else {  // foreground on the right, starting at b
            // The silhouette is the step left of column e in [b, b + width]; columns b..e-1 go.
            int e = guided ? b : b + o.width_px;
            if (guided)
              for (int x = b + 1; x <= b + o.width_px; ++x) e = step_at(x) > step_at(e) ? x : e;
            drop(b, e);
          }
        }
        a = b;
      }
    }
  });
}

}  // namespace noctua::filter
