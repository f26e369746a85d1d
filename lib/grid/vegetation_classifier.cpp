#include "grid/vegetation_classifier.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace noctua::grid {
namespace {

bool is_obstacle(uint8_t c) {
  return c == uint8_t(TerrainClass::positive_obstacle) || c == uint8_t(TerrainClass::sparse_vegetation);
}

bool same_window(const CellWindow& a, const CellWindow& b) {
  return a.x0 == b.x0 && a.y0 == b.y0 && a.resolution == b.resolution && a.cols == b.cols && a.rows == b.rows;
}

// sat(r, c) = sum of counts over the obstacle cells of [0, r) x [0, c) (counts are
// integers, so the double sums are exact up to 2^53).
void obstacle_sat(const cv::Mat& classes, const cv::Mat& counts, cv::Mat& sat) {
  sat.create(classes.rows + 1, classes.cols + 1, CV_64F);
  sat.row(0).setTo(0);
  for (int r = 0; r < classes.rows; ++r) {
    const uint8_t* k = classes.ptr<uint8_t>(r);
    const int32_t* n = counts.ptr<int32_t>(r);
    const double* above = sat.ptr<double>(r);
    double* out = sat.ptr<double>(r + 1);
    double row = 0;
    out[0] = 0;
    for (int c = 0; c < classes.cols; ++c) {
      if (is_obstacle(k[c])) row += n[c];
      out[c + 1] = above[c + 1] + row;
    }
  }
}

}  // namespace

std::vector<std::string> VegetationClassOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  auto s = [](double x) {
    std::ostringstream o;
    o << x;
    return o.str();
  };
  if (window_cells < 0) v.push_back(p + "window_cells = " + std::to_string(window_cells) + ": must be >= 0");
  if (min_points < 1) v.push_back(p + "min_points = " + std::to_string(min_points) + ": must be >= 1");
  if (!(min_ratio >= 0 && min_ratio <= 1)) v.push_back(p + "min_ratio = " + s(min_ratio) + ": must be in [0, 1]");
  if (!(std::isfinite(max_height_m) && max_height_m >= 0))
    v.push_back(p + "max_height_m = " + s(max_height_m) + ": must be finite and >= 0");
  if (ground_radius_cells < 0)
    v.push_back(p + "ground_radius_cells = " + std::to_string(ground_radius_cells) + ": must be >= 0");
  return v;
}

VegetationSummary classify_vegetation(const VegetationCounts& counts, const VegetationClassOptions& o,
                                      TerrainLayers& layers, VegetationScratch& scratch) {
  const char* stage = "vegetation";
  throw_violations(stage, o.violations());
  const CellWindow& w = layers.window;
  const cv::Size size(w.cols, w.rows);
  if (!same_window(counts.window, w))
    throw_usage(stage, "", "counts.window", std::to_string(counts.window.cols) + "x" + std::to_string(counts.window.rows),
                "differs from the layers' window");
  if (layers.classes.type() != CV_8UC1 || layers.classes.size() != size || layers.elevation.type() != CV_32FC1 ||
      layers.elevation.size() != size || counts.points.size() != size || counts.discontinuities.size() != size ||
      counts.points.type() != CV_32SC1 || counts.discontinuities.type() != CV_32SC1)
    throw_usage(stage, "", "layers", std::to_string(w.cols) + "x" + std::to_string(w.rows),
                "classes (8U), elevation (32F) and counts (32S) must all be the window's size");
  // Decide from the input classes, then write: a relabelled cell must not change
  // what its neighbours see (and so the result does not depend on scan order).
  layers.classes.copyTo(scratch.input_classes);
  const cv::Mat& in = scratch.input_classes;
  obstacle_sat(in, counts.points, scratch.points_sat);
  obstacle_sat(in, counts.discontinuities, scratch.disc_sat);
  const cv::Mat &sp = scratch.points_sat, &sd = scratch.disc_sat;
  auto box = [&](const cv::Mat& s, int r, int c, int k) {
    const int r0 = std::max(0, r - k), c0 = std::max(0, c - k);
    const int r1 = std::min(w.rows, r + k + 1), c1 = std::min(w.cols, c + k + 1);
    return s.at<double>(r1, c1) - s.at<double>(r0, c1) - s.at<double>(r1, c0) + s.at<double>(r0, c0);
  };
  VegetationSummary summary;
  const int g = o.ground_radius_cells;
  for (int r = 0; r < w.rows; ++r)
    for (int c = 0; c < w.cols; ++c) {
      if (!is_obstacle(in.at<uint8_t>(r, c))) continue;
      ++summary.obstacle_cells;
      const double n = box(sp, r, c, o.window_cells), k = box(sd, r, c, o.window_cells);
      bool vegetation = n >= o.min_points && k >= o.min_ratio * n;
      const float e = layers.elevation.at<float>(r, c);
      if (vegetation) {
        float ground = std::numeric_limits<float>::infinity();
        for (int v = std::max(0, r - g); v <= std::min(w.rows - 1, r + g); ++v)
          for (int u = std::max(0, c - g); u <= std::min(w.cols - 1, c + g); ++u) {
            const float x = layers.elevation.at<float>(v, u);
            if (x < ground) ground = x;  // NaN compares false
          }
        vegetation = std::isfinite(e) && double(e) - double(ground) <= o.max_height_m;
      }
      layers.classes.at<uint8_t>(r, c) =
          uint8_t(vegetation ? TerrainClass::sparse_vegetation : TerrainClass::positive_obstacle);
      summary.vegetation_cells += vegetation;
    }
  return summary;
}

}  // namespace noctua::grid
