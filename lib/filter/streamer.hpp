#pragma once
// streamer: mixed-pixel removal. A pixel on an object's silhouette sees both the
// object and what lies behind it, and a correlation window near the silhouette
// covers both; in 3-D the resulting false points form "streamers" that trail
// from the edge back towards the background. A matcher errs there in one of two
// ways: it returns a disparity between the two surfaces (intermediate, typical of
// single-window correlation on mixed pixels), or it snaps the pixel to the far
// surface (typical of sad5's five windows, whose off-centre windows escape the
// object). Either way the false point lies behind a nearer neighbour that is
// within the correlation window's footprint.
//
// The rule, applied along rows (within reach_x pixels) and along columns (within
// reach_y pixels) of the input disparity; all decisions read the input, so the
// result does not depend on scan order. A neighbour j at distance k (1 <= k <=
// reach) "lies in front of" a valid pixel p with disparity d when it is valid and
//     d_j > d + min_step_px + slope_px * k,
// and "lies behind" p when d_j < d - min_step_px - slope_px * k. The slope term
// keeps surfaces whose disparity changes by less than slope_px per pixel (the
// ground: about baseline / camera height per row, 0.47 for lwir-road) out of
// reach of the rule however long the reach. With support_px = s > 1, a
// neighbour j at distance k is in front only when it and the s - 1 pixels
// beyond it (away from p, at distances k + 1 ... k + s - 1) all are, each by
// the margin at its own distance: a speckle narrower than s does not count as a
// foreground edge, and neither does a plateau of the staircase that window
// matchers leave on slanted ground (sad5 11x7 at L1 on lwir-road: flat for
// about a window height, then 4-7 px up), whose step the growing margin uses
// up within a few pixels, while an object's silhouette (8-16 px at L1 there)
// stays ahead. support_px 6 is the setting for the lwir-jpl preset's own L1
// maps; at L0, whose near sides are fragmented, it spares too much (keep 1).
// With min_region_px = r > 1, a neighbour is in front only when it also belongs
// to a region of at least r pixels (4-connected, neighbours within
// region_diff_px; blob's regions on the input): the near side of a step must be
// a surface, so that the many small speckles of a raw map do not take their
// surroundings with them.
//  - rule far_side (default): p is removed when some neighbour along its row or
//    column lies in front of it. This is the trio test generalised: the three
//    pixels are the near-side pixel, p, and whatever lies beyond p; only the
//    first two need be valid, since the snapped pixels' far side is often an
//    occlusion or the sky. It removes the far side of every depth edge up to the
//    reach, correct background pixels included: set reach to the window's
//    footprint (sad5 11x7: 5 x 3 around the pixel, the off-centre windows add up
//    to half a window more).
//  - rule between: p is removed when a neighbour on one side lies in front of
//    it and a neighbour on the other side lies behind it (the JPL trio test for
//    intermediate values; reach 1 is the strict trio of adjacent pixels).
#include <opencv2/core.hpp>
#include <string>

#include "core/option_binding.hpp"

namespace noctua::filter {

struct StreamerOptions {
  std::string rule = "far_side";  // far_side | between
  double min_step_px = 2.0;       // disparity step at distance 0 [px]
  double slope_px = 0.5;          // added per pixel of distance [px / px]
  int reach_x = 8;                // pixels searched on each side along rows [px]
  int reach_y = 6;                // pixels searched on each side along columns [px]
  int support_px = 1;             // consecutive pixels that make a neighbour "in front" [px]
  int min_region_px = 1;          // a neighbour in front must lie in a region this large [px]
  double region_diff_px = 1.0;    // neighbour step within such a region (as blob.max_diff_px) [px]

  template <class V>
  void visit(V& v) {
    v("rule", rule, Meta("far_side: a nearer pixel within reach removes a pixel; between: a nearer one on one side "
                         "and a farther one on the other").one_of({"far_side", "between"}));
    v("min_step_px", min_step_px, Meta("Disparity step to a neighbour that marks a depth edge").in("px").min(0));
    v("slope_px", slope_px, Meta("Step added per pixel of distance to the neighbour (spares slanted surfaces)")
                                .in("px/px").min(0));
    v("reach_x", reach_x, Meta("Pixels searched on each side along rows (~ window footprint)").in("px").range(0, 64));
    v("reach_y", reach_y, Meta("Pixels searched on each side along columns").in("px").range(0, 64));
    v("support_px", support_px, Meta("A neighbour is in front only with this many consecutive pixels in front, each "
                                     "by the margin at its distance (spares speckles' surroundings and the ground's "
                                     "staircase; 6 for lwir-jpl's L1)").in("px").range(1, 64));
    v("min_region_px", min_region_px, Meta("A neighbour is in front only when its region (4-connected, steps up to "
                                           "region_diff_px) has this many pixels: speckles are no foreground")
                                          .in("px").range(1, 1 << 30));
    v("region_diff_px", region_diff_px, Meta("Largest step between neighbours of one region, for min_region_px").in("px").min(0));
  }
};

void remove_streamers(cv::Mat& disp, const StreamerOptions& o);

}  // namespace noctua::filter
