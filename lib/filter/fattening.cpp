#include "filter/fattening.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>
#include <utility>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "filter/run_check.hpp"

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
  // The largest float t with t <= min_step_px: for a float difference s,
  // s <= t exactly when s <= min_step_px (the comparison the rule makes in double).
  float calm = static_cast<float>(o.min_step_px);
  if (double(calm) > o.min_step_px) calm = std::nextafter(calm, -std::numeric_limits<float>::infinity());
  // Rows are independent: fixed blocks of rows in parallel.
  constexpr int kRows = 16;
  parallel_for_each_index((disp.rows + kRows - 1) / kRows, [&](size_t blk) {
    // Removals of a row, [from, to), applied after its scan: decisions read the
    // input row, which stays untouched until then (no copy of it is needed).
    thread_local std::vector<std::pair<int, int>> drops;  // a worker's own, used only inside this task
    for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
      float* d = disp.ptr<float>(y);
      const float* in = d;
      drops.clear();
      // |I(x) - I(x - 1)|: the intensity step just left of column x.
      auto step_at = [&](int x) {
        return x > 0 && x < W ? std::abs(intensity(image, y, x) - intensity(image, y, x - 1)) : -1.f;
      };
      auto drop = [&](int from, int to) { drops.emplace_back(std::max(from, 0), std::min(to, W)); };
      int a = -1;  // the last valid pixel
      constexpr int kChunk = kRunChunk;
      for (int b = 0; b < W; ++b) {
        // A chunk of valid pixels whose adjacent steps are all <= min_step_px
        // holds no edge: the last valid pixel moves to its end. (Vectorised;
        // NaN or inf anywhere makes the chunk go pixel by pixel.)
        if (b > 0 && a == b - 1 && b + kChunk <= W) {
          if (steps_within(in + b, calm)) {
            a = b + kChunk - 1;
            b = a;
            continue;
          }
        }
        if (!std::isfinite(in[b])) {
          // A chunk of invalid pixels changes nothing either (vectorised on the bits).
          if (b + kChunk <= W && all_invalid(in + b)) b += kChunk - 1;
          continue;
        }
        if (a >= 0 && b - a - 1 <= o.max_gap_px && std::abs(in[a] - in[b]) > o.min_step_px) {
          if (in[a] > in[b]) {  // foreground on the left, ending at a
            // The silhouette is the step left of column e in (a - width, a + 1]
            // (e = a + 1: at the disparity step); columns e..a are removed.
            // Ties keep the silhouette nearer the disparity step (fewer removals).
            int e = guided ? a + 1 : a - o.width_px + 1;
            if (guided) {
              float best = step_at(e);  // the strongest step so far (a tie keeps it)
              for (int x = a; x > a - o.width_px; --x)
                if (const float v = step_at(x); v > best) e = x, best = v;
            }
            drop(e, a + 1);
          } else {  // foreground on the right, starting at b
            // The silhouette is the step left of column e in [b, b + width]; columns b..e-1 go.
            int e = guided ? b : b + o.width_px;
            if (guided) {
              float best = step_at(e);
              for (int x = b + 1; x <= b + o.width_px; ++x)
                if (const float v = step_at(x); v > best) e = x, best = v;
            }
            drop(b, e);
          }
        }
        a = b;
      }
      // Valid input pixels of each range go (an earlier range's NaN is no valid pixel).
      for (const auto& [from, to] : drops)
        for (int x = from; x < to; ++x)
          if (d[x] == d[x]) d[x] = nan;
    }
  });
}

}  // namespace noctua::filter
