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
  const double fb = g.fx * g.baseline_m;
  size_t counted = 0;
  for (int v = 0; v < labels.rows; ++v) {
    const uint8_t* l = labels.ptr<uint8_t>(v);
    const float* d = disparity.ptr<float>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (l[u] == uint8_t(PixelLabel::none)) continue;
      const double z = fb / (double(d[u]) + g.doffs);
      const cv::Vec3d p = world_from_camera * cv::Vec3d((u - g.cx) * z / g.fx, (v - g.cy) * z / g.fy, z);
      const double cx = std::floor((p[0] - w.x0) / w.resolution), cy = std::floor((p[1] - w.y0) / w.resolution);
      if (!(cx >= 0 && cy >= 0 && cx < w.cols && cy < w.rows)) continue;
      ++counts.points.at<int32_t>(int(cy), int(cx));
      if (l[u] == uint8_t(PixelLabel::discontinuity)) ++counts.discontinuities.at<int32_t>(int(cy), int(cx));
      ++counted;
    }
  }
  return counted;
}

}  // namespace noctua::grid
