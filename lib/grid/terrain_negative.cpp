#include "grid/terrain_negative.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "grid/terrain_layers.hpp"

namespace noctua::grid {

namespace {

// Visits the cells that the segment origin + t (dx, dy), t in [t0, t1), crosses
// with positive length, in order: fn(row, col, t_enter, t_exit) (cells may lie
// outside the window). Amanatides-Woo in 2D, cell edge res.
template <class Fn>
void walk(const cv::Point2d& o, double dx, double dy, double t0, double t1, double res, Fn&& fn) {
  if (!(t1 > t0)) return;
  const double px = o.x + t0 * dx, py = o.y + t0 * dy;
  int c = int(std::floor(px / res)), r = int(std::floor(py / res));
  const int sc = dx > 0 ? 1 : -1, sr = dy > 0 ? 1 : -1;
  const double inf = 1e300;
  const double dtx = dx != 0 ? res / std::abs(dx) : inf, dty = dy != 0 ? res / std::abs(dy) : inf;
  double tx = dx != 0 ? t0 + ((dx > 0 ? (c + 1) * res - px : px - c * res) / std::abs(dx)) : inf;
  double ty = dy != 0 ? t0 + ((dy > 0 ? (r + 1) * res - py : py - r * res) / std::abs(dy)) : inf;
  double t = t0;
  while (t < t1) {
    const double te = std::min({tx, ty, t1});
    if (te > t) fn(r, c, t, te);
    t = te;
    if (tx <= ty) c += sc, tx += dtx;
    else r += sr, ty += dty;
  }
}

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int i) {
    while (p[size_t(i)] != i) i = p[size_t(i)] = p[size_t(p[size_t(i)])];
    return i;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) p[size_t(std::max(a, b))] = std::min(a, b);  // smallest index as root: order-free
  }
};

}  // namespace

size_t negative_obstacles(const cv::Mat& elev, const cv::Mat& bottom, const cv::Mat& cls, const cv::Mat& cell_view,
                          double res, const NegativeView& v, const NegativeObstacleOptions& o, cv::Mat& evidence,
                          NegativeScratch& s) {
  CV_Assert(elev.type() == CV_32FC1 && cls.type() == CV_8UC1 && elev.size() == cls.size());
  CV_Assert(bottom.type() == CV_32FC1 && bottom.size() == elev.size());
  CV_Assert(cell_view.empty() || (cell_view.type() == CV_8UC1 && cell_view.size() == elev.size()));
  evidence.create(elev.size(), CV_32FC1);
  evidence.setTo(cv::Scalar(NAN));
  const double fov = v.az_max - v.az_min;
  if (!(fov > 0) || !(v.max_range_m > 0)) return 0;
  const double r0 = std::min(v.max_range_m, std::max(2.0, 8 * res));
  const int n0 = std::max(2, int(std::ceil(2 * fov * r0 / res)) + 1);
  s.rays.assign(size_t(n0), NegativeScratch::Ray{});
  s.gaps.clear();
  auto inside = [&](int r, int c) { return r >= 0 && c >= 0 && r < elev.rows && c < elev.cols; };
  double lo = 0, hi = r0;
  for (int level = 0;; ++level) {
    const int n = int(s.rays.size());
    const double step_az = fov / (n - 1);
    for (int i = 0; i < n; ++i) {
      const double az = v.az_min + i * step_az, dx = std::cos(az), dy = std::sin(az);
      NegativeScratch::Ray& ray = s.rays[size_t(i)];
      walk(v.origin, dx, dy, lo, std::min(hi, v.max_range_m), res, [&](int r, int c, double te, double tx) {
        const float z = inside(r, c) ? elev.at<float>(r, c) : NAN;
        if (!std::isfinite(z)) {
          if (ray.has_a && ray.gap_start < 0) ray.gap_start = float(te), ray.blind = ray.past = 0;
          if (ray.gap_start >= 0 && !cell_view.empty() && inside(r, c)) {
            const auto seen = CellView(cell_view.at<uint8_t>(r, c));
            ray.blind += seen == CellView::blind, ray.past += seen == CellView::past;
          }
          return;
        }
        // A hole in this frame's image says nothing either way: no evidence.
        const bool hole = ray.blind > o.max_blind_fraction * (ray.blind + ray.past);
        if (ray.has_a && ray.gap_start >= 0 && ray.gap_start - ray.last_positive > o.suppress_m && !hole) {
          const double zs = v.camera_z + (ray.za - v.camera_z) * te / ray.da;
          const float step = float(z - zs);
          const double d_star = ray.za - z > o.level_tol_m && ray.za < v.camera_z
                                    ? ray.da * (v.camera_z - z) / (v.camera_z - ray.za) : double(ray.gap_start);
          const float t0 = float(std::max(double(ray.gap_start), d_star));
          const bool wall = double(z) - bottom.at<float>(r, c) >= 0.5 * step;
          const bool candidate = te - t0 >= o.min_gap_m && step >= o.min_step_m;
          s.gaps.push_back({az, ray.gap_start, t0, float(wall ? tx : te), step, level, ray.ar, ray.ac, candidate, wall});
        }
        ray.gap_start = -1;
        ray.has_a = true;
        ray.ar = r, ray.ac = c;
        ray.za = z, ray.da = float(tx);
        if (cls.at<uint8_t>(r, c) == uint8_t(TerrainClass::positive_obstacle)) ray.last_positive = float(tx);
      });
    }
    if (hi >= v.max_range_m) break;
    // Children: ray i of the next level continues ray i / 2 (even) or its left
    // neighbour's parent (odd: the midpoint between two parents).
    s.next.resize(size_t(2 * (n - 1) + 1));
    for (size_t i = 0; i < s.next.size(); ++i) s.next[i] = s.rays[i / 2];
    s.rays.swap(s.next);
    lo = hi, hi *= 2;
  }
  // Clusters of neighbouring candidates.
  const size_t m = s.gaps.size();
  s.order.resize(m);
  std::iota(s.order.begin(), s.order.end(), 0);
  std::stable_sort(s.order.begin(), s.order.end(), [&](int a, int b) { return s.gaps[size_t(a)].az < s.gaps[size_t(b)].az; });
  auto spacing = [&](int level) { return fov / ((n0 - 1) * std::ldexp(1.0, level)); };
  UnionFind uf(m);
  for (size_t a = 0; a < m; ++a) {
    const auto& ga = s.gaps[size_t(s.order[a])];
    if (!ga.candidate) continue;
    for (size_t b = a + 1; b < m; ++b) {
      const auto& gb = s.gaps[size_t(s.order[b])];
      if (gb.az - ga.az > 1.5 * spacing(0)) break;
      if (!gb.candidate || gb.az - ga.az > 1.5 * spacing(std::min(ga.level, gb.level))) continue;
      if (gb.t0 <= ga.t1 + res && ga.t0 <= gb.t1 + res) uf.unite(s.order[a], s.order[b]);
    }
  }
  std::vector<double> az_lo(m, 1e300), az_hi(m, -1e300);
  for (size_t i = 0; i < m; ++i)
    if (s.gaps[i].candidate) {
      const size_t root = size_t(uf.find(int(i)));
      az_lo[root] = std::min(az_lo[root], s.gaps[i].az), az_hi[root] = std::max(az_hi[root], s.gaps[i].az);
    }
  const double min_span = o.min_span_deg * CV_PI / 180;
  for (size_t i = 0; i < m; ++i) {
    const auto& g = s.gaps[i];
    const size_t root = size_t(uf.find(int(i)));
    const bool accepted = g.candidate && az_hi[root] - az_lo[root] >= min_span;
    walk(v.origin, std::cos(g.az), std::sin(g.az), g.t_gap, g.t1, res, [&](int r, int c, double, double tx) {
      // Gap cells (and B when it is the far wall); the walk's ends may touch A or
      // B by rounding.
      if (!inside(r, c) || (std::isfinite(elev.at<float>(r, c)) && !(accepted && g.wall && tx > g.t1 - 1e-6))) return;
      const float value = accepted && tx > g.t0 ? g.step : 0.f;
      float& e = evidence.at<float>(r, c);
      if (!(e >= value)) e = value;  // NaN compares false
    });
    // A holds the lip when the whole gap can hold the drop (no step down before it).
    if (accepted && g.t0 <= g.t_gap && inside(g.ar, g.ac) &&
        cls.at<uint8_t>(g.ar, g.ac) != uint8_t(TerrainClass::positive_obstacle)) {
      float& e = evidence.at<float>(g.ar, g.ac);
      if (!(e >= g.step)) e = g.step;
    }
  }
  size_t marked = 0;
  for (int r = 0; r < evidence.rows; ++r)
    for (int c = 0; c < evidence.cols; ++c) marked += evidence.at<float>(r, c) > 0;
  return marked;
}

}  // namespace noctua::grid
