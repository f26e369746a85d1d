#pragma once
// 2D layers of a voxel map and the ROS map_server costmap convention.
//
// Images are in map_server's orientation: column i is x = x_min + (i + 0.5) res,
// row j is y = y_max - (j + 0.5) res (row 0 at the top is the largest y, so the
// image looks down on the map with x to the right and y up); the YAML "origin" is
// the map position of the lower-left pixel's outer corner, [x_min, y_min, 0].
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "grid/grid_geometry.hpp"

namespace noctua::grid {

// The ground a height band is measured from: the plane z = z0 + slope_x x +
// slope_y y (map frame). The default is flat ground at z = 0, i.e. a band in map z.
// A fixed band in map z turns a road's grade into obstacles (1 % over 40 m is
// 0.4 m); a plane follows it (and the poses of a vehicle give it).
struct GroundPlane {
  double z0 = 0, slope_x = 0, slope_y = 0;
  double at(double x, double y) const { return z0 + slope_x * x + slope_y * y; }
};

// Per column (x, y): the largest occupancy probability of its voxels whose centre
// z lies in [ground(x, y) + z_min, ground(x, y) + z_max] (ground at the column's
// centre) and that were observed; NaN when none was. CV_32FC1, ny rows x nx
// columns in the orientation above. Throws a usage Error when the band holds no
// voxel centre of any column.
cv::Mat project_max_probability(const GridGeometry& g, const std::vector<float>& log_odds, double z_min,
                                double z_max, const GroundPlane& ground = {});

// map_server's trinary image (map_saver's values): 0 (black) where p >
// occupied_thresh, 254 (white) where p < free_thresh, 205 (grey) otherwise and
// where p is NaN. CV_8UC1.
cv::Mat costmap_image(const cv::Mat& probability, double occupied_thresh, double free_thresh);

// The map_server YAML beside the PNG: image, resolution, origin, negate: 0,
// occupied_thresh, free_thresh (mode trinary).
std::string costmap_yaml(const std::string& image_file, const GridGeometry& g, double occupied_thresh,
                         double free_thresh);

// Centres of the voxels with p > thresh, in index order, and their p.
void occupied_voxels(const GridGeometry& g, const std::vector<float>& log_odds, double thresh,
                     std::vector<cv::Point3f>& centres, std::vector<float>& probability);

struct VoxelCounts {
  size_t known = 0, occupied = 0, free = 0;  // occupied: p > occupied_thresh; free: p < free_thresh
};
VoxelCounts count_voxels(const std::vector<float>& log_odds, double occupied_thresh, double free_thresh);

}  // namespace noctua::grid
