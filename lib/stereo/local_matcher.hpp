#pragma once
// Local correlation matchers of the night-time LWIR pipeline (JPL style):
//
//   "sad"   sum of absolute differences over a w x h window (odd, default 11 x 7:
//           wider than high, for ground planes that recede towards the horizon).
//   "sad5"  Hirschmüller's five-window correlation (Hirschmüller, Innocent and
//           Garibaldi, "Real-time correlation-based stereo vision with reduced
//           border errors", IJCV 2002): cost = SAD of the centre w x h window at
//           (x, y) + the two smallest SADs of the four w x h windows centred at
//           (x - rx, y - ry), (x + rx, y - ry), (x - rx, y + ry), (x + rx, y + ry),
//           rx = (w - 1) / 2, ry = (h - 1) / 2 — each neighbour has the pixel at one
//           of its corners and overlaps the centre window by (rx+1) x (ry+1) pixels.
//
// Costs: absolute differences of the raw pixel values, 8- or 16-bit (16-bit data is
// matched natively, never truncated). Box sums are incremental — running column sums
// updated row by row, then horizontal running sums — so the work per pixel and
// disparity does not depend on the window size. Cost type: uint16 when every sum
// fits (8-bit input and 255 x window pixels x windows <= 65534, e.g. sad5 up to 85
// pixels per window, sad up to 257), uint32 otherwise; sums are exact, never
// saturated (windows are capped at 101 x 101 so that uint32 cannot overflow).
//
// Geometry. Left pixel x matches right pixel x - d for d in [range.min, range.max]
// (inclusive, any sign). A pixel is matched only where its whole support
// (sx = rx, sy = ry for sad; sx = 2 rx, sy = 2 ry for sad5) fits in both images
// for every disparity of the range:
//   sy <= y <= H-1-sy,   sx + max(0, max) <= x <= W-1-sx - max(0, -min);
// everything else is NaN. With partial_border, the left border columns
// sx + max(0, min) <= x < sx + max the range leaves out are matched too, over the
// disparities whose centre window fits in the right image (d <= x - rx): the box
// sums of the others are set to the largest a window can have (so a sad5 pixel
// may still take its two right-hand neighbours, which fit), and a winner at the
// column's largest fitting disparity is rejected (its true minimum may lie
// beyond, and its subpixel step would be biased). Where the true disparity does
// not fit (the point is outside the right image), the left-right check removes
// the wrong winner: the right pixel it lands on prefers its own match.
//
// Checks (all optional, see LocalMatcherOptions): uniqueness, cost threshold and
// subpixel as in wta.hpp; texture threshold on the centre window; left-right
// consistency against the right-view winners of the same cost volume (a right pixel
// near the image edge takes the best of the disparities that reach it).
//
// Output: CV_32FC1 disparity in pixels, NaN invalid; confidence 1 - best/second
// (wta.hpp). Rows are processed in fixed stripes of 32 output rows; a worker that
// goes on to the next stripe of the same frame keeps its running sums, any other
// starts with the window halo. The sums are exact, so results are bit-identical for
// any thread count; the AVX-512, AVX2 and scalar kernels are bit-identical too
// (force_scalar selects the scalar ones).
//
// Per row of a stripe (sad_kernels.hpp): the column sums take the row entering the
// window and lose the one leaving it, in the same pass as the box sums of the row;
// then, block by block of columns while in L1, the five-window costs, both argmins
// and the subpixel steps; then the left-right check and the checks of wta.hpp. Only
// box rows and the column sums (a row each) are kept between rows.
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "stereo/matcher.hpp"

namespace noctua::stereo {

struct LocalMatcherOptions {
  int window_width = 11;              // px, odd
  int window_height = 7;              // px, odd
  int lr_max_diff = 1;                // px; negative = no left-right check
  int uniqueness = 0;                 // %, 0 = off
  double texture_threshold = 0;       // sum of |horizontal gradient| over the window, DN; 0 = off
  double max_cost = 0;                // mean absolute difference per pixel, DN; 0 = off
  std::string subpixel = "equiangular";
  bool partial_border = false;        // match the left border over the disparities that fit there
  bool force_scalar = false;          // portable kernels instead of AVX-512/AVX2 (same output)

  template <class V>
  void visit(V& v) {
    v("window_width", window_width, Meta("Correlation window width (odd)").in("px").range(3, 101));
    v("window_height", window_height, Meta("Correlation window height (odd)").in("px").range(3, 101));
    v("lr_max_diff", lr_max_diff,
      Meta("Left-right check tolerance against the right-view winner of the same costs (negative = off)").in("px").min(-1));
    v("uniqueness", uniqueness,
      Meta("Second-best cost (2+ levels from the winner) must exceed the best by more than this (0 = off)").in("%").range(0, 100));
    v("texture_threshold", texture_threshold,
      Meta("Minimum sum of |I(x+1) - I(x-1)| over the centre window (0 = off)").in("DN").min(0));
    v("max_cost", max_cost,
      Meta("Maximum mean absolute difference per window pixel of the winner (0 = off)").in("DN").min(0));
    v("subpixel", subpixel, Meta("Subpixel interpolation of the cost minimum").one_of({"equiangular", "parabolic", "none"}));
    v("partial_border", partial_border,
      Meta("Match the left border columns the disparity range leaves out, over the disparities that fit there "
           "(d <= x - rx)"));
    v("force_scalar", force_scalar, Meta("Use the portable kernels instead of AVX-512/AVX2 (identical output)").no_hash());
  }
  // Constraints beyond the ranges, each "<prefix>key = value: what".
  std::vector<std::string> violations(const std::string& prefix) const;
};

// Runs "sad" (five_window = false) or "sad5" on one pair. Throws a usage Error
// (stage "sad"/"sad5", naming the key) on bad options, input or range.
MatchResult local_match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range,
                        const LocalMatcherOptions& options, bool five_window, bool with_confidence = true);
// The same into `out`, reusing its maps when they have the size (Matcher::compute).
void local_match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range,
                 const LocalMatcherOptions& options, bool five_window, MatchResult& out, bool with_confidence);

// Upper bound of the memory one local_match call allocates, in bytes: the output
// maps and the scratch of `threads` workers (each kept by its thread for later calls).
// Throws as local_match on bad options, type or range.
size_t local_match_peak_bytes(cv::Size size, int type, const DisparityRange& range, const LocalMatcherOptions& options,
                              bool five_window, bool with_confidence, int threads);

MatcherInfo sad_info();
MatcherInfo sad5_info();

}  // namespace noctua::stereo
