#include "grid/projection.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "grid/sensor_model.hpp"

namespace noctua::grid {

cv::Mat project_max_probability(const GridGeometry& g, const std::vector<float>& log_odds, double z_min,
                                double z_max, const GroundPlane& ground) {
  // Per column the layers whose centre lies in its band (empty when k1 < k0).
  std::vector<int> k0(size_t(g.nx) * g.ny), k1(k0.size());
  int lo = g.nz, hi = -1;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const cv::Vec3d c = g.centre(ix, iy, 0);
      const double base = ground.at(c[0], c[1]) - g.min_corner[2];
      const size_t i = size_t(iy) * g.nx + ix;
      k0[i] = std::max(0, int(std::ceil((base + z_min) / g.resolution - 0.5)));
      k1[i] = std::min(g.nz - 1, int(std::floor((base + z_max) / g.resolution - 0.5)));
      if (k0[i] <= k1[i]) lo = std::min(lo, k0[i]), hi = std::max(hi, k1[i]);
    }
  if (hi < lo) {
    std::ostringstream v;
    v << z_min << ".." << z_max;
    throw_usage("projection", "", "projection.z_min", v.str(), "the band holds no voxel centre of the map box");
  }
  cv::Mat out(g.ny, g.nx, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  // Layer by layer (whole xy layers are contiguous), each column inside its band.
  for (int iz = lo; iz <= hi; ++iz)
    for (int iy = 0; iy < g.ny; ++iy) {
      float* row = out.ptr<float>(g.ny - 1 - iy);
      const float* L = log_odds.data() + g.index(0, iy, iz);
      const int* a = k0.data() + size_t(iy) * g.nx;
      const int* b = k1.data() + size_t(iy) * g.nx;
      for (int ix = 0; ix < g.nx; ++ix) {
        if (iz < a[ix] || iz > b[ix] || std::isnan(L[ix])) continue;
        // max over log-odds = max over probabilities (monotone); NaN compares false.
        if (!(row[ix] >= L[ix])) row[ix] = L[ix];
      }
    }
  for (int j = 0; j < out.rows; ++j) {
    float* row = out.ptr<float>(j);
    for (int i = 0; i < out.cols; ++i)
      if (!std::isnan(row[i])) row[i] = float(probability(row[i]));
  }
  return out;
}

cv::Mat costmap_image(const cv::Mat& p, double occupied_thresh, double free_thresh) {
  cv::Mat out(p.size(), CV_8UC1);
  for (int j = 0; j < p.rows; ++j) {
    const float* in = p.ptr<float>(j);
    uint8_t* o = out.ptr<uint8_t>(j);
    for (int i = 0; i < p.cols; ++i)
      o[i] = in[i] > occupied_thresh ? kCostmapOccupied : in[i] < free_thresh ? kCostmapFree : kCostmapUnknown;
  }
  return out;
}

std::string costmap_yaml(const std::string& image_file, const GridGeometry& g) {
  std::ostringstream y;
  y << std::setprecision(9);
  y << "image: " << image_file << "\n"
    << "mode: trinary\n"
    << "resolution: " << g.resolution << "\n"
    << "origin: [" << g.min_corner[0] << ", " << g.min_corner[1] << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: " << kYamlOccupiedThresh << "\n"
    << "free_thresh: " << kYamlFreeThresh << "\n";
  return y.str();
}

void occupied_voxels(const GridGeometry& g, const std::vector<float>& log_odds, double thresh,
                     std::vector<cv::Point3f>& centres, std::vector<float>& prob) {
  centres.clear(), prob.clear();
  const float l_thresh = float(logit(thresh));
  for (int iz = 0; iz < g.nz; ++iz)
    for (int iy = 0; iy < g.ny; ++iy) {
      const float* L = log_odds.data() + g.index(0, iy, iz);
      for (int ix = 0; ix < g.nx; ++ix)
        if (L[ix] > l_thresh) {
          const cv::Vec3d c = g.centre(ix, iy, iz);
          centres.emplace_back(float(c[0]), float(c[1]), float(c[2]));
          prob.push_back(float(probability(L[ix])));
        }
    }
}

VoxelCounts count_voxels(const std::vector<float>& log_odds, double occupied_thresh, double free_thresh) {
  VoxelCounts c;
  const float lo = float(logit(occupied_thresh)), lf = float(logit(free_thresh));
  for (float l : log_odds) {
    if (std::isnan(l)) continue;
    ++c.known;
    c.occupied += l > lo;
    c.free += l < lf;
  }
  return c;
}

}  // namespace noctua::grid
