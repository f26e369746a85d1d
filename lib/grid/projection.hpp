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
// where p is NaN. CV_8UC1. Noctua's thresholds (occupancy.*) decide the code of
// a cell here, and only here.
inline constexpr int kCostmapOccupied = 0, kCostmapUnknown = 205, kCostmapFree = 254;
cv::Mat costmap_image(const cv::Mat& probability, double occupied_thresh, double free_thresh);

// How map_server (nav_msgs, mode trinary, negate 0) reads a pixel value v with
// the YAML's thresholds: p = (255 - v) / 255; occupied when p > occupied_thresh,
// free when p < free_thresh, else unknown.
enum class MapServerCell { free, unknown, occupied };
constexpr MapServerCell map_server_reads(int v, double occupied_thresh, double free_thresh) {
  const double p = (255.0 - v) / 255.0;
  return p > occupied_thresh ? MapServerCell::occupied : p < free_thresh ? MapServerCell::free : MapServerCell::unknown;
}

// The YAML's thresholds are fixed to the PNG's three codes (map_server's
// defaults), never Noctua's probability options: copying those (free_thresh
// 0.25) made map_server read 205 (p = 0.196) as free, i.e. unknown as free.
inline constexpr double kYamlOccupiedThresh = 0.65, kYamlFreeThresh = 0.196;
static_assert(map_server_reads(kCostmapOccupied, kYamlOccupiedThresh, kYamlFreeThresh) == MapServerCell::occupied);
static_assert(map_server_reads(kCostmapUnknown, kYamlOccupiedThresh, kYamlFreeThresh) == MapServerCell::unknown);
static_assert(map_server_reads(kCostmapFree, kYamlOccupiedThresh, kYamlFreeThresh) == MapServerCell::free);

// The map_server YAML beside the PNG: image, mode trinary, resolution, origin,
// negate: 0, occupied_thresh and free_thresh (kYaml*, above).
std::string costmap_yaml(const std::string& image_file, const GridGeometry& g);

// Centres of the voxels with p > thresh, in index order, and their p.
void occupied_voxels(const GridGeometry& g, const std::vector<float>& log_odds, double thresh,
                     std::vector<cv::Point3f>& centres, std::vector<float>& probability);

struct VoxelCounts {
  size_t known = 0, occupied = 0, free = 0;  // occupied: p > occupied_thresh; free: p < free_thresh
};
VoxelCounts count_voxels(const std::vector<float>& log_odds, double occupied_thresh, double free_thresh);

}  // namespace noctua::grid
