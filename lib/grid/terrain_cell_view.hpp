#pragma once
// What one frame's disparity image shows at the unknown cells of a terrain
// window (CellView, terrain_negative.hpp): the evidence that tells a matcher's
// hole from terrain the camera could not see.
//
// For each unknown cell (NaN elevation) within max_range_m of the camera: the
// ground hypothesis is the cell centre at the lowest known elevation within
// `radius_cells` (none: unseen). It is projected into the image and 3 x 3
// pixels 2 px apart around it are read. Fewer than 5 with a disparity: blind
// (the matcher failed where the cell would show). All of those farther than the
// point by more than 3 sigma_z (sigma_z = Z^2 subpixel_sigma_px / (f B)) plus
// half the cell's diagonal: past (the camera saw beyond it: the terrain there is
// hidden or lower). Anything else, or samples outside the image: unseen.
#include <opencv2/core.hpp>

#include "core/rigid.hpp"
#include "stereo/range.hpp"

namespace noctua::grid {

struct CellViewOptions {
  double resolution_m = 0.1;
  cv::Point2d corner;       // map x, y (metres) of the window's (row 0, column 0) corner
  int radius_cells = 8;     // where the ground hypothesis's height comes from
  double max_range_m = 10;  // horizontal distance from the camera
  double subpixel_sigma_px = 0.25;
};

// elevation: CV_32FC1 window (NaN unknown); disparity: CV_32FC1 (NaN invalid) of
// the camera `cam` at `world_from_camera`. Writes `view` (CV_8UC1, CellView) and
// uses `lowest` as a work buffer.
void terrain_cell_view(const cv::Mat& elevation, const cv::Mat& disparity, const stereo::StereoGeometry& cam,
                       const Rigid& world_from_camera, const CellViewOptions& options, cv::Mat& view, cv::Mat& lowest);

}  // namespace noctua::grid
