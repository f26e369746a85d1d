#include "grid/terrain_geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "grid/terrain_layers.hpp"

namespace noctua::grid {

void terrain_geometry(const cv::Mat& elev, const TerrainGeometryOptions& o, cv::Mat& slope, cv::Mat& rough,
                      cv::Mat& step, cv::Mat& cls, cv::Mat& local_min) {
  CV_Assert(elev.type() == CV_32FC1);
  const int rows = elev.rows, cols = elev.cols;
  slope.create(elev.size(), CV_32FC1), rough.create(elev.size(), CV_32FC1), step.create(elev.size(), CV_32FC1);
  cls.create(elev.size(), CV_8UC1);
  // Window minimum of the known elevations (unknown = +inf), separable (erode).
  local_min.create(elev.size(), CV_32FC1);
  const float inf = std::numeric_limits<float>::infinity();
  for (int r = 0; r < rows; ++r) {
    const float* e = elev.ptr<float>(r);
    float* m = local_min.ptr<float>(r);
    for (int c = 0; c < cols; ++c) m[c] = std::isfinite(e[c]) ? e[c] : inf;
  }
  const int k = o.obstacle_radius_cells;
  cv::erode(local_min, local_min, cv::getStructuringElement(cv::MORPH_RECT, {2 * k + 1, 2 * k + 1}), {-1, -1}, 1,
            cv::BORDER_CONSTANT, cv::Scalar(inf));
  const double res = o.resolution_m, tan_max = std::tan(o.max_slope_deg * CV_PI / 180);
  constexpr int kRowsPerChunk = 32;
  parallel_for_each_index(size_t((rows + kRowsPerChunk - 1) / kRowsPerChunk), [&](size_t q) {
    for (int r = int(q) * kRowsPerChunk; r < std::min(rows, int(q + 1) * kRowsPerChunk); ++r) {
      const float* e = elev.ptr<float>(r);
      for (int c = 0; c < cols; ++c) {
        const float z = e[c];
        if (!std::isfinite(z)) {
          slope.at<float>(r, c) = rough.at<float>(r, c) = step.at<float>(r, c) = NAN;
          cls.at<uint8_t>(r, c) = uint8_t(TerrainClass::unknown);
          continue;
        }
        // Plane fit in coordinates relative to the cell (metres, heights relative to z).
        double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sz = 0, sxz = 0, syz = 0, szz = 0, st = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
            const float zn = elev.at<float>(rr, cc);
            if (!std::isfinite(zn)) continue;
            const double x = dc * res, y = dr * res, h = double(zn) - z;
            n += 1, sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
            sz += h, sxz += x * h, syz += y * h, szz += h * h;
            st = std::max(st, std::abs(h));
          }
        step.at<float>(r, c) = float(st);
        // Normal equations of [a b c]; solved by Cramer's rule on the 3x3 system.
        const cv::Matx33d A(n, sx, sy, sx, sxx, sxy, sy, sxy, syy);
        const cv::Vec3d rhs(sz, sxz, syz);
        const double det = cv::determinant(A);
        double tan_slope = NAN, rms = NAN;
        if (n >= 3 && std::abs(det) > 1e-12 * std::pow(res, 4) * n * n * n) {
          const cv::Vec3d p = A.inv() * rhs;
          tan_slope = std::hypot(p[1], p[2]);
          // Residual sum of squares: sum (h - a - b x - c y)^2 expanded in the sums.
          const double rss = szz - 2 * (p[0] * sz + p[1] * sxz + p[2] * syz) +
                             (p[0] * p[0] * n + p[1] * p[1] * sxx + p[2] * p[2] * syy +
                              2 * (p[0] * p[1] * sx + p[0] * p[2] * sy + p[1] * p[2] * sxy));
          rms = std::sqrt(std::max(0.0, rss) / n);
        }
        slope.at<float>(r, c) = std::isfinite(tan_slope) ? float(std::atan(tan_slope) * 180 / CV_PI) : NAN;
        rough.at<float>(r, c) = float(rms);
        const bool positive = double(z) - local_min.at<float>(r, c) > o.obstacle_height_m || st > o.obstacle_height_m ||
                              (std::isfinite(tan_slope) && tan_slope > tan_max);
        cls.at<uint8_t>(r, c) = uint8_t(positive ? TerrainClass::positive_obstacle : TerrainClass::ground);
      }
    }
  });
}

}  // namespace noctua::grid
