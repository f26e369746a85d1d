#pragma once
// Geometric layers and classes of terrain cells from their (filtered) elevations.
//
// For a known cell (finite elevation) with its known 8-neighbours:
//  - slope: of the least-squares plane z = a + b x + c y through the cell and its
//    known neighbours (at least 3 cells, not on one line), degrees from horizontal;
//  - roughness: the RMS residual of those cells about that plane (m);
//  - step height: the largest |z - z_neighbour| over known neighbours (0 when none);
//  - class: positive obstacle when the cell is more than obstacle_height_m above
//    the lowest known elevation within obstacle_radius_cells (a square window), or
//    its step height exceeds obstacle_height_m, or its slope exceeds
//    max_slope_deg; otherwise ground. The window minimum is what makes the middle
//    of a smooth-topped rock an obstacle (its neighbour steps are small there).
// Unknown cells get NaN and TerrainClass::unknown (the negative-obstacle step
// may later mark some of them).
#include <opencv2/core.hpp>

namespace noctua::grid {

struct TerrainGeometryOptions {
  double resolution_m = 0.1;
  double obstacle_height_m = 0.15;
  int obstacle_radius_cells = 5;
  double max_slope_deg = 35;
};

// elevation: CV_32FC1. Writes slope, roughness, step (CV_32FC1) and classes
// (CV_8UC1) of the same size; `local_min` is a work buffer.
void terrain_geometry(const cv::Mat& elevation, const TerrainGeometryOptions& options, cv::Mat& slope,
                      cv::Mat& roughness, cv::Mat& step, cv::Mat& classes, cv::Mat& local_min);

}  // namespace noctua::grid
