#include "filter/streamer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/parallel.hpp"
#include "filter/blob.hpp"

namespace noctua::filter {
namespace {

// The neighbours at distance t of the pixels x in [lo, hi) of a row, on one side
// of one direction (the other pixels have none there): p[x - lo] is pixel x's
// neighbour, lp[x - lo] its large-region flag (nullptr: every neighbour counts).
struct Neighbours {
  const float* p = nullptr;
  const uint8_t* lp = nullptr;
  int lo = 0, hi = 0;
};

constexpr int kMaxDistance = 64 + 64 - 1;  // reach + support_px - 1 at their largest (streamer.hpp)

// sides() of the rule in streamer.hpp for one side of one direction and a whole
// row at once, so that the comparisons vectorise: front[x] |= 1 when a large
// enough neighbour at a distance k <= reach lies in front of pixel x (with the
// support_px - 1 pixels beyond it), behind[x] |= 1 when one lies behind it
// (nullptr: the rule needs no behind flags). nb[t] are the neighbours at distance
// t = 1 .. reach + support_px - 1. Distances run downwards, run[x] counting how
// many consecutive neighbours from distance t outwards lie in front of x, each by
// the margin at its own distance: the one at k is in front with its support when
// run[x] >= support_px at t = k. The float sums and comparisons are those of the
// pixel-by-pixel rule, so the result is identical, for the AVX2 build too (IEEE
// adds and compares, twice the lanes).
__attribute__((target_clones("avx2", "default"))) void scan_side(const float* d, int W, int reach,
                                                                const StreamerOptions& o, const Neighbours* nb,
                                                                int32_t* run, int32_t* front, int32_t* behind) {
  const int s = o.support_px;
  std::fill(run, run + W, 0);
  for (int t = reach + s - 1; t >= 1; --t) {
    const Neighbours& n = nb[t];
    const float m = static_cast<float>(o.min_step_px + o.slope_px * t);
    const int lo = n.lo, len = std::max(0, n.hi - n.lo);
    std::fill(run, run + lo, 0);
    std::fill(run + lo + len, run + W, 0);
    int32_t* r = run + lo;
    const float* dd = d + lo;
    for (int i = 0; i < len; ++i) r[i] = n.p[i] > dd[i] + m ? r[i] + 1 : 0;  // NaN on either side: not in front
    if (t > reach) continue;
    int32_t* fr = front + lo;
    if (n.lp)
      for (int i = 0; i < len; ++i) fr[i] |= (r[i] >= s) & (n.lp[i] != 0);
    else
      for (int i = 0; i < len; ++i) fr[i] |= r[i] >= s;
    if (behind) {
      int32_t* bh = behind + lo;
      for (int i = 0; i < len; ++i) bh[i] |= n.p[i] < dd[i] - m;
    }
  }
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
  const int W = in.cols, H = in.rows;
  const bool far_side = o.rule == "far_side";
  constexpr int kRows = 16;
  parallel_for_each_index((H + kRows - 1) / kRows, [&](size_t blk) {
    // Per worker, one row at a time: the run counts and the flags, front before /
    // after and behind before / after, along the row (0..3) and the column (4..7).
    thread_local std::vector<int32_t> run, flags;
    run.resize(size_t(W));
    Neighbours nb[4][kMaxDistance + 1];
    for (int y = int(blk) * kRows; y < std::min(H, int(blk + 1) * kRows); ++y) {
      const float* row = in.ptr<float>(y);
      const uint8_t* mrow = regions ? large.ptr<uint8_t>(y) : nullptr;
      for (int t = 1; t <= std::max(o.reach_x, o.reach_y) + o.support_px - 1; ++t) {
        const int tx = std::min(t, W);
        nb[0][t] = {row, mrow, tx, W};                                       // row[x - t]
        nb[1][t] = {row + tx, mrow ? mrow + tx : nullptr, 0, W - tx};        // row[x + t]
        for (int side = 0; side < 2; ++side) {
          const int yy = side == 0 ? y - t : y + t;
          nb[2 + side][t] = yy < 0 || yy >= H ? Neighbours{}
                                              : Neighbours{in.ptr<float>(yy), regions ? large.ptr<uint8_t>(yy) : nullptr, 0, W};
        }
      }
      flags.assign(size_t(8) * W, 0);
      int32_t* f[8];
      for (int k = 0; k < 8; ++k) f[k] = flags.data() + size_t(k) * W;
      for (int dir = 0; dir < 2; ++dir)
        for (int side = 0; side < 2; ++side)
          scan_side(row, W, dir == 0 ? o.reach_x : o.reach_y, o, nb[2 * dir + side], run.data(), f[4 * dir + side],
                    far_side ? nullptr : f[4 * dir + 2 + side]);
      float* out = disp.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        if (!std::isfinite(row[x])) continue;
        const unsigned along_row = unsigned(f[0][x] | f[1][x] << 1 | f[2][x] << 2 | f[3][x] << 3);
        const unsigned along_col = unsigned(f[4][x] | f[5][x] << 1 | f[6][x] << 2 | f[7][x] << 3);
        if (removed(along_row, far_side) || removed(along_col, far_side)) out[x] = std::numeric_limits<float>::quiet_NaN();
      }
    }
  });
}

}  // namespace noctua::filter
