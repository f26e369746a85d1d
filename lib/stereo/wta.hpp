#pragma once
// Winner-take-all over a cost row (layout in sad_kernels.hpp: element
// [j * stride + k] = cost of column j at disparity index k < ndisp; padding lanes
// hold the maximum of T) with the post-match checks of a local matcher:
//
//   uniqueness  valid only if second * 100 > best * (100 + uniqueness), where
//               second is the lowest cost at least two indices away from the
//               winner (OpenCV StereoBM's rule, as a strict inequality).
//   max_cost    valid only if best <= max_cost (total cost units: the caller turns a
//               per-pixel mean absolute difference into a window total).
//   subpixel    offset in [-0.5, 0.5] from the costs c-, c0, c+ at the winner and
//               its neighbours; none at the ends of the range (offset 0).
//                 parabolic:   (c- - c+) / (2 (c- - 2 c0 + c+))
//                 equiangular: (c- - c+) / (2 (max(c-, c+) - c0))   (Shimizu & Okutomi;
//                              the V-shaped model that fits SAD costs)
//               A zero denominator gives offset 0.
//   confidence  1 - best / second in [0, 1]; 1 when there is no second candidate,
//               0 when both are 0; NaN where the disparity is rejected.
//
// The right-view disparity of the LR check comes from the same cost row (no
// second matching pass): right pixel q = j - k collects cost[j][k] over k.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace noctua::stereo {

enum class Subpixel { kNone, kParabolic, kEquiangular };

// "none" | "parabolic" | "equiangular"; throws std::invalid_argument otherwise
// (option choices are validated before this is reached).
Subpixel parse_subpixel(const std::string& name);

// Offset of the cost minimum from the integer winner, in [-0.5, 0.5] (formulas above).
float subpixel_offset(Subpixel mode, double c_minus, double c0, double c_plus);

struct WtaParams {
  int uniqueness = 0;        // %, 0 = off
  double max_cost = 0;       // total cost units, 0 = off
  Subpixel subpixel = Subpixel::kEquiangular;
};

// One cost row: for each column j < n, winner[j] = disparity index of the winner
// (-1 when rejected by uniqueness or max_cost), disparity[j] = index + subpixel
// offset (NaN when rejected), confidence[j] (may be null). force_scalar selects
// the reference kernel; both give identical results.
template <class T>
void wta_row(const T* cost, int n, int ndisp, int stride, const WtaParams& params, bool force_scalar,
             int32_t* winner, float* disparity, float* confidence);

// Right-view winners of the same row: right_winner[q + ndisp - 1] for q = j - k in
// [-(ndisp - 1), n - 1] (n + ndisp - 1 entries), ties to the smaller index.
template <class T>
void right_winners_row(const T* cost, int n, int ndisp, int stride, bool force_scalar,
                       int32_t* right_winner);

// Left-right check of one row on integer winners: winner[j] >= 0 stays only if the
// right pixel it points to, q = j - winner[j], chose an index within max_diff of it.
// Rejected entries become -1. max_diff < 0 does nothing.
void lr_check_row(int32_t* winner, const int32_t* right_winner, int n, int ndisp, int max_diff);

// Image-level LR check for any matcher's float maps (CV_32FC1, NaN invalid):
// left pixel x with disparity dl meets right pixel xr = x - round(dl); it stays
// valid only if xr is inside the image, right(xr) is finite and
// |round(dl) - round(right(xr))| <= max_diff. Rejected pixels become NaN.
void lr_check(cv::Mat& left_disparity, const cv::Mat& right_disparity, int max_diff);

}  // namespace noctua::stereo
