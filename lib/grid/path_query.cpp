#include "grid/path_query.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_set>

#include "core/error.hpp"

namespace noctua::grid {
namespace {

const char* kPathQueryStage = "path query";

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

cv::Point2d parse_point(const nlohmann::json& p, const std::string& source, const std::string& key) {
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
    throw_usage(kPathQueryStage, source, key, p.dump(), "must be [x, y] (two numbers, metres)");
  return {p[0].get<double>(), p[1].get<double>()};
}

// Squared distance from point p to segment [a, b] (a == b allowed).
double point_segment_d2(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a, ap = p - a;
  const double l2 = ab.dot(ab);
  const double t = l2 > 0 ? std::clamp(ap.dot(ab) / l2, 0.0, 1.0) : 0.0;
  const cv::Point2d d = ap - t * ab;
  return d.dot(d);
}

// Squared distance from point p to the closed box [x0, x1] x [y0, y1].
double point_box_d2(cv::Point2d p, double x0, double y0, double x1, double y1) {
  const double dx = std::max({x0 - p.x, 0.0, p.x - x1}), dy = std::max({y0 - p.y, 0.0, p.y - y1});
  return dx * dx + dy * dy;
}

// Whether segment [a, b] meets the closed box (Liang-Barsky clipping).
bool segment_meets_box(cv::Point2d a, cv::Point2d b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double d[2] = {b.x - a.x, b.y - a.y}, lo[2] = {x0 - a.x, y0 - a.y}, hi[2] = {x1 - a.x, y1 - a.y};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (lo[k] > 0 || hi[k] < 0) return false;
      continue;
    }
    double ta = lo[k] / d[k], tb = hi[k] / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Squared distance between segment [a, b] and the closed box (0 when they meet):
// otherwise the closest pair has an end point of the segment or a corner of the box.
double segment_box_d2(cv::Point2d a, cv::Point2d b, double x0, double y0, double x1, double y1) {
  if (segment_meets_box(a, b, x0, y0, x1, y1)) return 0;
  double d2 = std::min(point_box_d2(a, x0, y0, x1, y1), point_box_d2(b, x0, y0, x1, y1));
  for (const cv::Point2d c : {cv::Point2d(x0, y0), cv::Point2d(x1, y0), cv::Point2d(x0, y1), cv::Point2d(x1, y1)})
    d2 = std::min(d2, point_segment_d2(c, a, b));
  return d2;
}

}  // namespace

Path path_from_json(const nlohmann::json& j, const std::string& source) {
  Path path;
  const nlohmann::json* pts = &j;
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "points" && it.key() != "footprint_m")
        throw_usage(kPathQueryStage, source, it.key(), it.value().dump(), "unknown key (a path has points, footprint_m)");
    if (!j.contains("points")) throw_usage(kPathQueryStage, source, "points", "missing", "a path needs its points");
    pts = &j["points"];
    if (j.contains("footprint_m")) {
      const auto& f = j["footprint_m"];
      if (!f.is_number() || !std::isfinite(f.get<double>()) || f.get<double>() < 0)
        throw_usage(kPathQueryStage, source, "footprint_m", f.dump(), "must be a number >= 0 (metres)");
      path.footprint_m = f.get<double>();
    }
  }
  if (!pts->is_array())
    throw_usage(kPathQueryStage, source, "points", pts->dump(), "must be an array of [x, y] map points");
  if (pts->empty()) throw_usage(kPathQueryStage, source, "points", "[]", "empty path");
  for (size_t i = 0; i < pts->size(); ++i)
    path.points.push_back(parse_point((*pts)[i], source, "points[" + std::to_string(i) + "]"));
  return path;
}

int class_severity(TerrainClass c) {
  switch (c) {
    case TerrainClass::ground: return 0;
    case TerrainClass::sparse_vegetation: return 1;
    case TerrainClass::unknown: return 2;
    case TerrainClass::positive_obstacle: return 3;
    case TerrainClass::negative_obstacle: return 4;
  }
  return 2;  // not a class code: as bad as unknown (query_path rejects such maps)
}

const char* class_name(TerrainClass c) {
  switch (c) {
    case TerrainClass::ground: return "ground";
    case TerrainClass::sparse_vegetation: return "sparse_vegetation";
    case TerrainClass::unknown: return "unknown";
    case TerrainClass::positive_obstacle: return "positive_obstacle";
    case TerrainClass::negative_obstacle: return "negative_obstacle";
  }
  return "invalid";
}

PathQueryResult query_path(const CellWindow& w, const cv::Mat& step, const cv::Mat& neg, const cv::Mat& classes,
                           const Path& path, const std::string& source) {
  const cv::Size size(w.cols, w.rows);
  if (!(w.resolution > 0) || w.cols <= 0 || w.rows <= 0 || step.type() != CV_32FC1 || step.size() != size ||
      neg.type() != CV_32FC1 || neg.size() != size || classes.type() != CV_8UC1 || classes.size() != size)
    throw_usage(kPathQueryStage, source, "map", std::to_string(w.cols) + "x" + std::to_string(w.rows),
                "step_height, negative_step (32F) and classes (8U) must be the window's size");
  if (path.points.empty()) throw_usage(kPathQueryStage, source, "points", "[]", "empty path");
  if (!(std::isfinite(path.footprint_m) && path.footprint_m >= 0))
    throw_usage(kPathQueryStage, source, "footprint_m", num(path.footprint_m), "must be finite and >= 0");
  // Cell units: u = (x - x0) / res, so cell (r, c) is the square [c, c+1] x [r, r+1].
  std::vector<cv::Point2d> p;
  for (size_t i = 0; i < path.points.size(); ++i) {
    const cv::Point2d q = path.points[i];
    const std::string key = "points[" + std::to_string(i) + "]", val = "[" + num(q.x) + ", " + num(q.y) + "]";
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) throw_usage(kPathQueryStage, source, key, val, "not a finite point");
    const cv::Point2d u((q.x - w.x0) / w.resolution, (q.y - w.y0) / w.resolution);
    if (!(u.x >= 0 && u.y >= 0 && u.x < w.cols && u.y < w.rows))
      throw_usage(kPathQueryStage, source, key, val,
                  "outside the map (x in [" + num(w.x0) + ", " + num(w.x0 + w.cols * w.resolution) + "), y in [" +
                      num(w.y0) + ", " + num(w.y0 + w.rows * w.resolution) + "))");
    p.push_back(u);
  }
  const double r = path.footprint_m / 2 / w.resolution, r2 = r * r;
  PathQueryResult out;
  std::unordered_set<int64_t> seen;
  double along = 0;  // path length before the current segment, cell units
  const size_t segments = p.size() == 1 ? 1 : p.size() - 1;
  for (size_t s = 0; s < segments; ++s) {
    const cv::Point2d a = p[s], b = p.size() == 1 ? p[0] : p[s + 1];
    const cv::Point2d ab = b - a;
    const double len = std::sqrt(ab.dot(ab));
    // Candidates: the cells whose closed squares meet the bounding box grown by r.
    const int c0 = int(std::ceil(std::min(a.x, b.x) - r)) - 1, c1 = int(std::floor(std::max(a.x, b.x) + r));
    const int r0 = int(std::ceil(std::min(a.y, b.y) - r)) - 1, r1 = int(std::floor(std::max(a.y, b.y) + r));
    std::vector<PathCell> hits;
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col) {
        if (segment_box_d2(a, b, col, row, col + 1, row + 1) > r2) continue;
        const cv::Point2d m(col + 0.5, row + 0.5);
        const double t = len > 0 ? std::clamp((m - a).dot(ab) / len, 0.0, len) : 0.0;
        hits.push_back({row, col, int(s), (along + t) * w.resolution});
      }
    std::stable_sort(hits.begin(), hits.end(),
                     [](const PathCell& x, const PathCell& y) { return x.distance_m < y.distance_m; });
    for (const PathCell& h : hits)
      if (seen.insert(int64_t(uint64_t(uint32_t(h.row)) << 32 | uint32_t(h.col))).second) out.cells.push_back(h);
    along += len;
  }
  out.length_m = along * w.resolution;
  int worst = -1;
  for (size_t i = 0; i < out.cells.size(); ++i) {
    const PathCell& c = out.cells[i];
    TerrainClass k = TerrainClass::unknown;
    float h = std::numeric_limits<float>::quiet_NaN(), down = h;
    if (w.contains(c.row, c.col)) {
      const uint8_t code = classes.at<uint8_t>(c.row, c.col);
      if (code > uint8_t(TerrainClass::sparse_vegetation))
        throw_usage(kPathQueryStage, source, "classes", std::to_string(code),
                    "not a TerrainClass code (0-4) at row " + std::to_string(c.row) + ", col " + std::to_string(c.col));
      k = TerrainClass(code);
      h = step.at<float>(c.row, c.col);
      down = neg.at<float>(c.row, c.col);
      if (down > 0) k = TerrainClass::negative_obstacle;  // a drop beats the map's positive class
    } else {
      ++out.outside_cells;
    }
    ++out.class_cells[size_t(k)];
    if (class_severity(k) > worst) worst = class_severity(k), out.worst_class = k, out.worst_cell = int(i);
    if (h > out.max_step_height || (std::isnan(out.max_step_height) && std::isfinite(h)))
      out.max_step_height = h, out.max_step_cell = int(i);
    if (down > out.max_step_down || (std::isnan(out.max_step_down) && std::isfinite(down)))
      out.max_step_down = down, out.max_step_down_cell = int(i);
  }
  // fmax: NaN only when both are NaN.
  out.max_step = std::fmax(out.max_step_height, out.max_step_down);
  return out;
}

}  // namespace noctua::grid
