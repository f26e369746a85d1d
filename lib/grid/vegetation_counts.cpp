#include "grid/vegetation_counts.hpp"

#include <cmath>

#include "core/error.hpp"
#include "grid/vegetation_pixels.hpp"

namespace noctua::grid {

void VegetationCounts::reset(const CellWindow& w) {
  window = w;
  points.create(w.rows, w.cols, CV_32S);
  discontinuities.create(w.rows, w.cols, CV_32S);
  points.setTo(0);
  discontinuities.setTo(0);
}

void crop_counts(const VegetationCounts& from, const CellWindow& to, VegetationCounts& out) {
  const CellWindow& f = from.window;
  const double dc = (to.x0 - f.x0) / f.resolution, dr = (to.y0 - f.y0) / f.resolution;
  if (std::abs(to.resolution - f.resolution) > 1e-9 * f.resolution || std::abs(dc - std::round(dc)) > 1e-6 ||
      std::abs(dr - std::round(dr)) > 1e-6)
    throw_usage("vegetation", "", "window", std::to_string(to.x0) + "," + std::to_string(to.y0),
                "the windows' cells do not line up (same resolution and an integer cell offset needed)");
  out.reset(to);
  const int c0 = int(std::lround(dc)), r0 = int(std::lround(dr));
  // The overlap in `to`'s cells.
  const int ca = std::max(0, -c0), cb = std::min(to.cols, f.cols - c0);
  const int ra = std::max(0, -r0), rb = std::min(to.rows, f.rows - r0);
  if (ca >= cb || ra >= rb) return;
  const cv::Rect src(ca + c0, ra + r0, cb - ca, rb - ra), dst(ca, ra, cb - ca, rb - ra);
  from.points(src).copyTo(out.points(dst));
  from.discontinuities(src).copyTo(out.discontinuities(dst));
}

size_t accumulate_vegetation(const cv::Mat& labels, const cv::Mat& disparity, const stereo::StereoGeometry& g,
                             const Rigid& world_from_camera, VegetationCounts& counts) {
  const char* stage = "vegetation";
  throw_violations(stage, g.violations());
  if (labels.type() != CV_8UC1 || disparity.type() != CV_32FC1 || labels.size() != disparity.size())
    throw_usage(stage, "", "labels", "type " + std::to_string(labels.type()),
                "labels must be CV_8UC1 and disparity CV_32FC1 of the same size");
  const CellWindow& w = counts.window;
  if (!(w.resolution > 0) || w.rows <= 0 || w.cols <= 0 || counts.points.size() != cv::Size(w.cols, w.rows) ||
      counts.discontinuities.size() != counts.points.size() || counts.points.type() != CV_32S)
    throw_usage(stage, "", "counts", "not reset", "call VegetationCounts::reset with a valid window first");
  const double fb = g.fx * g.baseline_m, inv_res = 1.0 / w.resolution;
  // A pixel's map point is t + Z ray(u, v) with ray = R ((u - cx) / fx, (v - cy) / fy, 1),
  // linear in u along a row: one division (Z) per pixel, and only map x, y.
  const cv::Matx33d& R = world_from_camera.R;
  const cv::Vec3d& t = world_from_camera.t;
  const double dux = R(0, 0) / g.fx, duy = R(1, 0) / g.fx;
  size_t counted = 0;
  for (int v = 0; v < labels.rows; ++v) {
    const uint8_t* l = labels.ptr<uint8_t>(v);
    const float* d = disparity.ptr<float>(v);
    const double b = (v - g.cy) / g.fy;
    const double rx0 = R(0, 1) * b + R(0, 2) - g.cx * dux, ry0 = R(1, 1) * b + R(1, 2) - g.cx * duy;
    for (int u = 0; u < labels.cols; ++u) {
      if (l[u] == uint8_t(PixelLabel::none)) continue;
      const double z = fb / (double(d[u]) + g.doffs);
      const double cx = std::floor((t[0] + z * (rx0 + u * dux) - w.x0) * inv_res);
      const double cy = std::floor((t[1] + z * (ry0 + u * duy) - w.y0) * inv_res);
      if (!(cx >= 0 && cy >= 0 && cx < w.cols && cy < w.rows)) continue;
      const int i = int(cy), j = int(cx);
      ++counts.points.ptr<int32_t>(i)[j];
      if (l[u] == uint8_t(PixelLabel::discontinuity)) ++counts.discontinuities.ptr<int32_t>(i)[j];
      ++counted;
    }
  }
  return counted;
}

}  // namespace noctua::grid
