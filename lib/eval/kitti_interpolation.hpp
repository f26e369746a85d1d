#pragma once
// The KITTI stereo devkit's background interpolation (DisparityImage::
// interpolateBackground in io_disp.h), which fills the holes of an estimate
// before the "all" scores (D1-all, EPE-all) are computed. Reimplemented from the
// devkit's definition so that our D1-all matches the benchmark's.
#include <opencv2/core.hpp>

namespace noctua::eval {

// Returns a filled copy of `disp` (CV_32FC1, invalid = non-finite). The input is
// not modified. The three passes, in the devkit's order:
//
//   1. Rows, interior gaps. For every maximal run of invalid pixels u1..u2 in a
//      row with u1 > 0 and u2 < width-1 (the run touches neither border), every
//      pixel of the run is set to min(disp(u1-1), disp(u2+1)), the smaller of
//      its two valid neighbours, i.e. the farther background.
//   2. Rows, border gaps. In every row that has at least one valid pixel, the
//      pixels left of the first valid one take its value and the pixels right of
//      the last valid one take its value. Such a row is now fully valid.
//   3. Columns. In every column, the pixels above the first valid one take its
//      value and the pixels below the last valid one take its value.
//
// Consequences, as in the devkit:
//   - A row that is entirely invalid and lies between valid rows stays invalid
//     (pass 3 only extrapolates towards the top and bottom borders).
//   - An image without any valid pixel is returned unchanged (all invalid; the
//     non-finite values are copied as they are).
//   - Every finite value counts as valid. The devkit's test is d >= 0, so the
//     results differ only for negative finite disparities, which a KITTI PNG
//     cannot hold.
//
// Throws noctua::Error (kUsage) when `disp` is empty or not CV_32FC1. Works on
// non-continuous views (ROIs).
cv::Mat kitti_interpolate_background(const cv::Mat& disp);

}  // namespace noctua::eval
