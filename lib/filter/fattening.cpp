#include "filter/fattening.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace noctua::filter {

void trim_fattening(cv::Mat& disp, const cv::Mat& image, const FatteningOptions& o) {
  const bool guided = o.guide == "image";
  thread_local cv::Mat gray_buffer;  // reused between frames
  // The workers below must read this thread's buffer: inside the lambda the name
  // gray_buffer would denote each worker's own (empty) thread_local.
  cv::Mat& gray = gray_buffer;
  if (guided) {
    if (image.empty() || image.channels() != 1 || image.size() != disp.size())
      throw_usage("fattening", "", "image", std::to_string(image.cols) + "x" + std::to_string(image.rows),
                  "guide image must be one channel of the disparity's size");
    image.convertTo(gray, CV_32F);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Rows are independent: fixed blocks of rows in parallel.
  constexpr int kRows = 16;
  parallel_for_each_index((disp.rows + kRows - 1) / kRows, [&](size_t blk) {
  std::vector<int> valid;
  std::vector<uint8_t> drop;
  for (int y = int(blk) * kRows; y < std::min(disp.rows, int(blk + 1) * kRows); ++y) {
    float* d = disp.ptr<float>(y);
    valid.clear();
    for (int x = 0; x < disp.cols; ++x)
      if (std::isfinite(d[x])) valid.push_back(x);
    drop.assign(valid.size(), 0);
    const float* g = guided ? gray.ptr<float>(y) : nullptr;
    // |I(x) - I(x - 1)|: the intensity step just left of column x.
    auto step_at = [&](int x) { return x > 0 && x < disp.cols ? std::abs(g[x] - g[x - 1]) : -1.f; };
    // Decisions read the input row only; removals are applied afterwards.
    for (size_t k = 0; k + 1 < valid.size(); ++k) {
      const int a = valid[k], b = valid[k + 1];
      if (b - a - 1 > o.max_gap_px) continue;
      const float da = d[a], db = d[b];
      if (std::abs(da - db) <= o.min_step_px) continue;
      if (da > db) {  // foreground on the left, ending at a
        // The silhouette is the step left of column e in (a - width, a + 1]
        // (e = a + 1: at the disparity step); columns >= e are removed.
        // Ties keep the silhouette nearer the disparity step (fewer removals).
        int e = guided ? a + 1 : a - o.width_px + 1;
        if (guided)
          for (int x = a; x > a - o.width_px; --x) e = step_at(x) > step_at(e) ? x : e;
        for (size_t j = k + 1; j-- > 0 && valid[j] >= e;) drop[j] = 1;
      } else {  // foreground on the right, starting at b
        // The silhouette is the step left of column e in [b, b + width]; columns < e go.
        int e = guided ? b : b + o.width_px;
        if (guided)
          for (int x = b + 1; x <= b + o.width_px; ++x) e = step_at(x) > step_at(e) ? x : e;
        for (size_t j = k + 1; j < valid.size() && valid[j] < e; ++j) drop[j] = 1;
      }
    }
    for (size_t k = 0; k < valid.size(); ++k)
      if (drop[k]) d[valid[k]] = nan;
  }
  });
}

}  // namespace noctua::filter
