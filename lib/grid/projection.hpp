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

// Per column (x, y): the largest occupancy probability of its voxels whose centre
// z lies in [z_min, z_max] (map frame) and that were observed; NaN when none was.
// CV_32FC1, ny rows x nx columns in the orientation above. Throws a usage Error
// when the band holds no voxel centre.
cv::Mat project_max_probability(const GridGeometry& g, const std::vector<float>& log_odds, double z_min,
                                double z_max);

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
