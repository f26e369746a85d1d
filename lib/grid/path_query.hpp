#pragma once
// Path queries on the terrain map (issue 7 "Queries"): what a gait controller
// asks before a step — the largest step height and the worst class along a
// path, and where they occur.
//
// A path is a polyline of map points (x, y in metres, the map frame) with an
// optional footprint width. The cells it visits are, per segment, every cell
// whose closed square lies within footprint_m / 2 of the segment: with
// footprint 0 this is the segment's supercover (every cell the line touches,
// both cells of an edge and all four of a corner it runs through), so no cell
// the body can touch is missed. Cells are listed in path order (by the
// position of their centre along the segment, ties by row then column), each
// once, at its first visit.
//
// Steps, up and down. step_height (the map's layer) is the largest height
// difference of an observed cell to an observed neighbour; across a ditch it is
// only the lips' (a 0.45 m ditch gives 1.7 cm), because the camera never sees
// the bottom. negative_step (the map's layer) is the bound on the drop of a
// negative obstacle over the cell, from what the camera could not see. The
// query reports both maxima and the larger of the two, max_step: the number to
// compare with what a leg can step up or down.
//
// Severity of classes, worst first: negative_obstacle > positive_obstacle >
// unknown > sparse_vegetation > ground (an unknown cell may hide an obstacle;
// vegetation is passable but worse than bare ground). A cell whose
// negative_step is > 0 counts as a negative obstacle whatever classes.png says
// (the map lets a positive class win; the drop is still there). Footprint cells
// outside the map are unknown with unknown steps.
#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "grid/terrain_layers.hpp"

namespace noctua::grid {

struct Path {
  std::vector<cv::Point2d> points;  // map x, y, metres; at least one
  double footprint_m = 0;           // width of the strip swept along the path, metres (>= 0)
};

// The path file format: {"points": [[x, y], ...], "footprint_m": w} (footprint
// optional, default 0), or just the array of points. Throws a usage Error
// naming `source`, the key and the value for anything else (not an array of
// two numbers, an unknown key, a negative footprint, an empty path).
Path path_from_json(const nlohmann::json& j, const std::string& source);

// 0 ground, 1 sparse_vegetation, 2 unknown, 3 positive_obstacle, 4 negative_obstacle.
int class_severity(TerrainClass c);
const char* class_name(TerrainClass c);

struct PathCell {
  int row = 0, col = 0;    // may lie outside the window (footprint beyond the map edge)
  int segment = 0;         // first segment that visits it (0 for a one-point path)
  double distance_m = 0;   // path length to the projection of its centre on that segment
};

struct PathQueryResult {
  std::vector<PathCell> cells;  // in path order, each once
  double length_m = 0;          // of the polyline
  float max_step_height = std::numeric_limits<float>::quiet_NaN();  // NaN: no visited cell has one
  int max_step_cell = -1;       // index into cells of the first maximum, -1 when NaN
  float max_step_down = std::numeric_limits<float>::quiet_NaN();  // largest negative_step; NaN: no evidence
  int max_step_down_cell = -1;  // index into cells of the first maximum, -1 when NaN
  // max(max_step_height, max_step_down), NaN only when both are.
  float max_step = std::numeric_limits<float>::quiet_NaN();
  TerrainClass worst_class = TerrainClass::ground;
  int worst_cell = -1;          // index into cells of the first cell of the worst class
  std::array<size_t, 5> class_cells{};  // visited cells per TerrainClass code
  size_t outside_cells = 0;     // of which outside the window (counted as unknown)
};

// Walks `path` over the layers step_height and negative_step (CV_32F, NaN
// unknown) and classes (CV_8U TerrainClass), all window.rows x window.cols. Every path point must be
// finite and inside the window (x0 <= x < x0 + cols res, likewise y): otherwise
// a usage Error "<source>: points[i] = [x, y]: ..." names the first bad point.
PathQueryResult query_path(const CellWindow& window, const cv::Mat& step_height, const cv::Mat& negative_step,
                           const cv::Mat& classes, const Path& path, const std::string& source);

}  // namespace noctua::grid
