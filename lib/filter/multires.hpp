#pragma once
// multires: multi-resolution consistency. Repeated texture and noise make
// correlation pick a wrong peak at one resolution far more often than the same
// wrong peak at two; so the level-L disparity is checked against level L + 1.
// The partner of pixel (x, y) is coarse pixel (x / 2, y / 2) (the 2 x 2 block it
// was averaged into), its disparity scaled by coarse_scale (2 when both maps are
// in their own level's pixels, 1 when both are in L0 pixels).
//  - mode mask:     pixels without a valid partner are removed; the others are
//                   kept when |d - coarse_scale * d_partner| <= max_diff_px.
//  - mode preserve: pixels without a valid partner are kept; the others are
//                   checked as in mask mode.
#include <opencv2/core.hpp>
#include <string>

#include "core/option_binding.hpp"

namespace noctua::filter {

struct MultiresOptions {
  std::string mode = "mask";  // mask | preserve
  // Tolerance in the fine level's pixels [px]. 1.5, not 2: on lwir-road's
  // container wall (repeated texture) 2 px removes 81 % of the phantoms, 1.5 px
  // 96 %, at 86-87 % of the correct wall pixels kept either way (README).
  double max_diff_px = 1.5;

  template <class V>
  void visit(V& v) {
    v("mode", mode, Meta("mask: no valid coarse partner removes a pixel; preserve: keeps it").one_of({"mask", "preserve"}));
    v("max_diff_px", max_diff_px, Meta("Largest |d - scale * d_coarse| kept").in("px").min(0));
  }
};

// coarse: CV_32FC1 of size ((W + 1) / 2, (H + 1) / 2) or (W / 2, H / 2); pixels
// whose partner falls outside it have none. Throws a usage Error for a coarse
// map that is not about half the size.
void check_multires(cv::Mat& disp, const cv::Mat& coarse, double coarse_scale, const MultiresOptions& o);

}  // namespace noctua::filter
