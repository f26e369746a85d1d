#pragma once
// Sparse vegetation, accumulated in the map: per cell, how many labelled pixels
// (vegetation_pixels) of all frames so far landed in it, and how many of them
// were discontinuity pixels. Counts are integers, so the sums do not depend on
// the order of pixels or frames, and the result is the same for any thread
// count.
#include <opencv2/core.hpp>

#include "core/rigid.hpp"
#include "grid/terrain_layers.hpp"
#include "stereo/range.hpp"

namespace noctua::grid {

struct VegetationCounts {
  CellWindow window;
  cv::Mat points;           // CV_32S rows x cols: labelled pixels (any label but none)
  cv::Mat discontinuities;  // CV_32S: of which PixelLabel::discontinuity

  // Zero counts over `w`, reusing the buffers when the size is unchanged.
  void reset(const CellWindow& w);
};

// The counts over window `to` (cells outside `from` count zero): what a tool
// needs when it accumulates over a window fixed before the first frame (the
// poses' reach) and classifies over the map's window found after the last.
// Both windows must have the same resolution and cell boundaries (an integer
// cell offset); throws a usage Error otherwise.
void crop_counts(const VegetationCounts& from, const CellWindow& to, VegetationCounts& out);

// Adds one frame: every pixel whose label is not `none` is back-projected from
// its disparity (Z = fx B / (d + doffs), X = (u - cx) Z / fx, Y = (v - cy) Z / fy,
// camera frame), moved into the map with world_from_camera, and counted in the
// cell holding its (x, y) (CellWindow's convention); pixels outside the window
// are skipped. `labels` (CV_8U PixelLabel) and `disparity` (CV_32F) are the
// same size. Returns the number of pixels counted. Throws a usage Error for
// mismatched inputs or counts not reset for a valid window.
size_t accumulate_vegetation(const cv::Mat& labels, const cv::Mat& disparity, const stereo::StereoGeometry& geometry,
                             const Rigid& world_from_camera, VegetationCounts& counts);

}  // namespace noctua::grid
