#include "detect/region_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "detect/disparity_validity.hpp"

namespace noctua::detect {

namespace {

double lower_median(std::vector<float>& v) {
  auto mid = v.begin() + (v.size() - 1) / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

cv::Vec3d back_project(double u, double v, double d, const stereo::StereoGeometry& g) {
  const double z = g.fx * g.baseline_m / (d + g.doffs);
  return {(u - g.cx) * z / g.fx, (v - g.cy) * z / g.fy, z};
}

}  // namespace

std::vector<std::string> RegionOptions::violations(const std::string& p) const {
  return range_violations(*this, p);
}

std::vector<ObstacleObservation> region_obstacles(const Foveation& fov, const FoveatedNodes& nodes,
                                                  const Segmentation& seg, const cv::Mat& disparity, const stereo::StereoGeometry& g,
                                                  const RegionOptions& o, RegionScratch& s,
                                                  std::vector<RegionSummary>* summaries) {
  std::vector<std::string> bad = o.violations();
  for (const std::string& v : g.violations()) bad.push_back("geometry." + v);
  throw_violations("region", bad);
  const cv::Size size = fov.image_size();
  if (disparity.size() != size || disparity.type() != CV_32FC1 || int(seg.label.size()) != fov.nodes())
    throw_usage("region", "", "inputs", "", "disparity (CV_32FC1) and segmentation must match the foveation");

  const int R = seg.regions, W = size.width, H = size.height;
  if (int(nodes.intensity_sum.size()) != fov.nodes())
    throw_usage("region", "", "nodes", std::to_string(nodes.intensity_sum.size()), "must come from this foveation");
  s.intensity_sum.assign(size_t(R), 0.0);
  s.pixels.assign(size_t(R), 0);
  for (int n = 0; n < fov.nodes(); ++n) {
    const int r = seg.label[size_t(n)];
    if (r < 0) continue;
    s.intensity_sum[size_t(r)] += nodes.intensity_sum[size_t(n)];
    s.pixels[size_t(r)] += fov.pixel_count(n);
  }
  s.pixel_label.resize(size_t(size.area()));
  for (int v = 0; v < H; ++v) {
    const int* node = fov.node_map().ptr<int>(v);
    int* lab = s.pixel_label.data() + size_t(v) * size_t(W);
    for (int u = 0; u < W; ++u) lab[u] = seg.label[size_t(node[u])];
  }
  s.boundary.resize(size_t(std::max(R, int(s.boundary.size()))));
  for (int r = 0; r < R; ++r) s.boundary[size_t(r)].clear();
  // Pixels with a 4-neighbour of another region (every pixel's node is active,
  // so labels are >= 0; the image border has no neighbour beyond it).
  for (int v = 0; v < H; ++v) {
    const int* lab = s.pixel_label.data() + size_t(v) * size_t(W);
    const int* up = v > 0 ? lab - W : nullptr;
    const int* down = v + 1 < H ? lab + W : nullptr;
    for (int u = 0; u < W; ++u) {
      const int r = lab[u];
      const bool edge = (u > 0 && lab[u - 1] != r) || (u + 1 < W && lab[u + 1] != r) || (up && up[u] != r) ||
                        (down && down[u] != r);
      if (edge) s.boundary[size_t(r)].emplace_back(u, v);
    }
  }

  std::vector<ObstacleObservation> out;
  if (summaries) summaries->clear();
  const auto& edges = fov.edges();
  const double total_pixels = double(size.area());
  std::vector<char> is_boundary(size_t(fov.nodes())), is_outside(size_t(fov.nodes()));
  for (int r = 0; r < R; ++r) {
    RegionSummary sum;
    sum.region = r;
    sum.pixels = s.pixels[size_t(r)];
    for (int lab : seg.label) sum.nodes += lab == r;
    std::fill(is_boundary.begin(), is_boundary.end(), 0);
    std::fill(is_outside.begin(), is_outside.end(), 0);
    for (const auto& [i, j] : edges) {
      const int li = seg.label[size_t(i)], lj = seg.label[size_t(j)];
      if (li == lj || li < 0 || lj < 0 || (li != r && lj != r)) continue;
      is_boundary[size_t(li == r ? i : j)] = 1;
      is_outside[size_t(li == r ? j : i)] = 1;
    }
    s.values.clear();
    double mean = 0;
    for (int n = 0; n < fov.nodes(); ++n) {
      if (!is_boundary[size_t(n)]) continue;
      ++sum.boundary_nodes;
      if (std::isfinite(nodes.disparity[size_t(n)])) s.values.push_back(nodes.disparity[size_t(n)]), mean += s.values.back();
    }
    const int with_disparity = int(s.values.size());
    if (with_disparity > 0) {
      mean /= with_disparity;
      double var = 0;
      for (float d : s.values) var += (d - mean) * (d - mean);
      sum.boundary_disparity_var = var / with_disparity;
      sum.boundary_disparity = lower_median(s.values);
    }
    s.values.clear();
    for (int n = 0; n < fov.nodes(); ++n)
      if (is_outside[size_t(n)] && std::isfinite(nodes.disparity[size_t(n)]))
        s.values.push_back(nodes.disparity[size_t(n)]);
      else if (is_outside[size_t(n)] && o.missing_outside_far)
        s.values.push_back(float(-g.doffs));  // infinitely far (region_obstacles.hpp: why)
    if (!s.values.empty()) sum.outside_disparity = lower_median(s.values);
    const std::vector<cv::Point>& bpx = s.boundary[size_t(r)];
    sum.boundary_pixels = int(bpx.size());

    if (with_disparity < o.min_boundary_nodes || !(sum.boundary_disparity + g.doffs > 0))
      sum.verdict = "no_boundary_disparity";
    else if (sum.pixels > o.max_region_fraction * total_pixels)
      sum.verdict = "background";
    else if (!(sum.boundary_disparity - sum.outside_disparity >= o.min_contrast_px))
      sum.verdict = "not_nearer";
    else if (sum.boundary_disparity_var > o.max_boundary_var_px2)
      sum.verdict = "inconsistent_edge";
    else
      sum.verdict = "obstacle";

    if (sum.verdict == "obstacle") {
      ObstacleObservation ob;
      ob.region = r;
      ob.mean_intensity = s.intensity_sum[size_t(r)] / std::max(1, sum.pixels);
      ob.boundary_disparity = sum.boundary_disparity;
      ob.boundary_disparity_var = sum.boundary_disparity_var;
      // Image ellipse: moments of the boundary pixels.
      double mu = 0, mv = 0;
      for (const cv::Point& p : bpx) mu += p.x, mv += p.y;
      mu /= double(bpx.size()), mv /= double(bpx.size());
      cv::Matx22d c2 = cv::Matx22d::zeros();
      for (const cv::Point& p : bpx) {
        const cv::Vec2d e(p.x - mu, p.y - mv);
        c2 += e * e.t();
      }
      c2 *= 1.0 / double(bpx.size());
      cv::Vec2d ev2;
      cv::Matx22d evec2;
      cv::eigen(c2, ev2, evec2);  // rows, descending
      ob.centre_px = {mu, mv};
      ob.semi_major_px = std::sqrt(2 * std::max(ev2[0], 0.0));
      ob.semi_minor_px = std::sqrt(2 * std::max(ev2[1], 0.0));
      double angle = std::atan2(evec2(0, 1), evec2(0, 0));
      if (angle > M_PI / 2) angle -= M_PI;
      if (angle <= -M_PI / 2) angle += M_PI;
      ob.angle_rad = angle;

      // 3D: boundary pixels at their nodes' disparities.
      s.points.clear();
      for (const cv::Point& p : bpx) {
        const float d = nodes.disparity[size_t(fov.node_map().at<int>(p.y, p.x))];
        if (valid_disparity(disparity.at<float>(p.y, p.x), disparity.cols)) ++ob.boundary_points;
        if (std::isfinite(d) && d + g.doffs > 0) s.points.push_back(back_project(p.x, p.y, d, g));
      }
      const double dc = sum.boundary_disparity;
      ob.centre_m = back_project(mu, mv, dc, g);
      const cv::Vec3d J = -ob.centre_m / (dc + g.doffs);
      ob.centre_cov = (o.sigma_d_px * o.sigma_d_px) * (J * J.t());
      cv::Vec3d mean3(0, 0, 0);
      for (const cv::Vec3d& p : s.points) mean3 += p;
      mean3 *= 1.0 / double(std::max<size_t>(1, s.points.size()));
      cv::Matx33d c3 = cv::Matx33d::zeros();
      for (const cv::Vec3d& p : s.points) {
        const cv::Vec3d e = p - mean3;
        c3 += e * e.t();
      }
      cv::Vec3d ev3;
      cv::Matx33d evec3;
      cv::eigen(c3, ev3, evec3);  // rows = eigenvectors, descending
      ob.axes = evec3.t();
      if (cv::determinant(ob.axes) < 0)
        for (int k = 0; k < 3; ++k) ob.axes(k, 2) = -ob.axes(k, 2);
      for (const cv::Vec3d& p : s.points)
        for (int a = 0; a < 3; ++a) {
          const cv::Vec3d e = p - ob.centre_m;
          const double off = std::abs(e[0] * ob.axes(0, a) + e[1] * ob.axes(1, a) + e[2] * ob.axes(2, a));
          ob.semi_axes_m[a] = std::max(ob.semi_axes_m[a], off);
        }
      out.push_back(ob);
    }
    if (summaries) summaries->push_back(std::move(sum));
  }
  return out;
}

}  // namespace noctua::detect
