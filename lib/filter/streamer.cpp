#include "filter/streamer.hpp"

#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "filter/blob.hpp"

namespace noctua::filter {
namespace {

// Which sides of pixel i of a line (n pixels, `stride` apart) hold a neighbour
// in front of it (bits 0/1: before/after) and behind it (bits 2/3).
// large (stride mstride): nonzero where a pixel's region is large enough to be a
// foreground; nullptr: every pixel is.
unsigned sides(const float* line, const uint8_t* large, int n, size_t stride, size_t mstride, int i,
               const StreamerOptions& o, int reach) {
  const float d = line[size_t(i) * stride];
  // The step a pixel at distance k must exceed to lie in front of / behind p.
  auto margin = [&](int k) { return static_cast<float>(o.min_step_px + o.slope_px * k); };
  unsigned s = 0;
  for (int k = 1; k <= reach; ++k) {
    for (int side = 0; side < 2; ++side) {
      const int j = side == 0 ? i - k : i + k;
      if (j < 0 || j >= n) continue;
      const float e = line[size_t(j) * stride];  // NaN: neither comparison holds
      // In front: j and the support_px - 1 pixels beyond it (away from p), each
      // by the margin at its own distance. With one fixed margin a plateau of
      // the matcher's staircase on slanted ground (flat for about a window
      // height, then a step of a few px) would pass as a foreground; the
      // growing margin uses a small step up within a few pixels, while an
      // object's larger step stays ahead of it.
      bool front = e > d + margin(k) && (!large || large[size_t(j) * mstride]);
      for (int m = 1; front && m < o.support_px; ++m) {
        const int jj = side == 0 ? j - m : j + m;
        front = jj >= 0 && jj < n && line[size_t(jj) * stride] > d + margin(k + m);
      }
      s |= (front ? 1u : 0u) << side;
      s |= (e < d - margin(k) ? 4u : 0u) << side;
    }
  }
  return s;
}

bool removed(unsigned s, bool far_side) {
  if (far_side) return s & 3u;
  return ((s & 1u) && (s & 8u)) || ((s & 2u) && (s & 4u));
}

}  // namespace

void remove_streamers(cv::Mat& disp, const StreamerOptions& o) {
  thread_local cv::Mat copy, large_regions;  // reused between frames (fresh pages are expensive)
  disp.copyTo(copy);
  const bool regions = o.min_region_px > 1;
  if (regions) mark_large_regions(copy, o.region_diff_px, o.min_region_px, large_regions);
  // The workers must read this thread's buffers, not their own thread_locals.
  const cv::Mat& in = copy;
  const cv::Mat& large = large_regions;
  const size_t mask_stride = regions ? large.step1() : 0;
  const int W = in.cols, H = in.rows;
  const size_t row_stride = in.step1();
  const bool far_side = o.rule == "far_side";
  constexpr int kRows = 16;
  parallel_for_each_index((H + kRows - 1) / kRows, [&](size_t blk) {
    for (int y = int(blk) * kRows; y < std::min(H, int(blk + 1) * kRows); ++y) {
      float* out = disp.ptr<float>(y);
      const float* row = in.ptr<float>(y);
      const uint8_t* mrow = regions ? large.ptr<uint8_t>(y) : nullptr;
      const uint8_t* mcol = regions ? large.ptr<uint8_t>(0) : nullptr;
      for (int x = 0; x < W; ++x) {
        if (!std::isfinite(row[x])) continue;
        if (removed(sides(row, mrow, W, 1, 1, x, o, o.reach_x), far_side) ||
            removed(sides(in.ptr<float>(0) + x, mcol ? mcol + x : nullptr, H, row_stride, mask_stride, y, o, o.reach_y),
                    far_side))
          out[x] = std::numeric_limits<float>::quiet_NaN();
      }
    }
  });
}

}  // namespace noctua::filter
