#include "grid/terrain_cell_view.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/parallel.hpp"
#include "grid/terrain_negative.hpp"

namespace noctua::grid {

void terrain_cell_view(const cv::Mat& elev, const cv::Mat& disp, const stereo::StereoGeometry& cam, const Rigid& wc,
                       const CellViewOptions& o, cv::Mat& view, cv::Mat& lowest) {
  CV_Assert(elev.type() == CV_32FC1 && disp.type() == CV_32FC1);
  view.create(elev.size(), CV_8UC1);
  view.setTo(uint8_t(CellView::unseen));
  // Lowest known elevation around each cell: a min filter with unknown as +inf.
  cv::Mat known = elev.clone();
  cv::patchNaNs(known, std::numeric_limits<float>::infinity());
  const int k = 2 * o.radius_cells + 1;
  cv::erode(known, lowest, cv::getStructuringElement(cv::MORPH_RECT, {k, k}), {-1, -1}, 1, cv::BORDER_CONSTANT,
            cv::Scalar(std::numeric_limits<float>::infinity()));
  const double res = o.resolution_m, fb = cam.fx * cam.baseline_m;
  const double half_diagonal = 0.5 * std::sqrt(2.0) * res, k_sigma = 3 * o.subpixel_sigma_px / fb;
  const cv::Matx33d Rt = wc.R.t();
  parallel_for_each_index(size_t(elev.rows), [&](size_t row) {
    const int r = int(row);
    for (int c = 0; c < elev.cols; ++c) {
      const float z = lowest.at<float>(r, c);
      if (!std::isnan(elev.at<float>(r, c)) || !std::isfinite(z)) continue;
      const cv::Vec3d p(o.corner.x + (c + 0.5) * res, o.corner.y + (r + 0.5) * res, z);
      if (std::hypot(p[0] - wc.t[0], p[1] - wc.t[1]) > o.max_range_m) continue;
      const cv::Vec3d q = Rt * (p - wc.t);
      if (!(q[2] > 0.1)) continue;
      const double u = cam.fx * q[0] / q[2] + cam.cx, v = cam.fy * q[1] / q[2] + cam.cy;
      const double Z = q[2], margin = k_sigma * Z * Z + half_diagonal;
      int inside = 0, valid = 0;
      bool all_farther = true;
      for (int dv = -2; dv <= 2; dv += 2)
        for (int du = -2; du <= 2; du += 2) {
          const int su = int(std::lround(u)) + du, sv = int(std::lround(v)) + dv;
          if (su < 0 || sv < 0 || su >= disp.cols || sv >= disp.rows) continue;
          ++inside;
          const double d = double(disp.at<float>(sv, su)) + cam.doffs;
          if (!(d > 0) || !std::isfinite(d)) continue;
          ++valid;
          all_farther = all_farther && fb / d > Z + margin;
        }
      if (inside < 9) continue;
      if (valid < 5) view.at<uint8_t>(r, c) = uint8_t(CellView::blind);
      else if (all_farther) view.at<uint8_t>(r, c) = uint8_t(CellView::past);
    }
  });
}

}  // namespace noctua::grid
