#pragma once
// The 2D layers of the LS3-style terrain map: what the voxel-column tiles
// collapse into, what the negative-obstacle, vegetation and path-query steps
// read and write, and what `noctua-grid terrain` writes to disk.
//
// Cell (row r, column c) of a CellWindow covers x in x0 + [c, c+1) res and
// y in y0 + [r, r+1) res in the map frame (the poses' world frame: x forward,
// y left, z up): the same convention as noctua-synth's ground-truth grid
// (map/elevation.exr, map/classes.png), so layers and ground truth over the same
// window compare cell for cell. (PNG previews for people are flipped to look
// down on the map, as the costmap is; the EXR/PNG layers are not.)
//
// On disk (`noctua-grid terrain --out DIR`): `DIR/<layer>.exr` (CV_32F, NaN =
// unknown) for each float layer below by its field name, `DIR/classes.png`
// (8-bit TerrainClass values), each with a sidecar, and `DIR/map.json`, written
// last, whose "window" block is {"x0", "y0", "resolution_m", "cols", "rows"}.
#include <opencv2/core.hpp>

#include <cstdint>

namespace noctua::grid {

// Class codes as noctua-synth writes them (SurfaceClass), so they score directly.
enum class TerrainClass : uint8_t {
  unknown = 0,
  ground = 1,
  positive_obstacle = 2,
  negative_obstacle = 3,
  sparse_vegetation = 4,
};

struct CellWindow {
  double x0 = 0, y0 = 0;    // map position of cell (0, 0)'s lower corner, metres
  double resolution = 0.1;  // cell edge, metres
  int cols = 0, rows = 0;

  cv::Point2d centre(int row, int col) const { return {x0 + (col + 0.5) * resolution, y0 + (row + 0.5) * resolution}; }
  bool contains(int row, int col) const { return row >= 0 && col >= 0 && row < rows && col < cols; }
};

// Every float layer is CV_32F rows x cols, NaN where the cell is unknown.
struct TerrainLayers {
  CellWindow window;
  cv::Mat elevation;      // metres, map z: the filtered surface height of the cell
  cv::Mat variance;       // m^2, of the heights of the cell's points
  cv::Mat slope;          // degrees from horizontal, of the filtered surface
  cv::Mat roughness;      // metres, residual of the heights about the local plane
  cv::Mat step_height;    // metres, largest height difference to a neighbouring cell
  cv::Mat negative_step;  // metres (>= 0), bound on the drop of a negative obstacle
  cv::Mat count;          // observations (points) accumulated in the cell
  cv::Mat age;            // seconds since the cell was last observed
  cv::Mat classes;        // CV_8U, TerrainClass
};

}  // namespace noctua::grid
