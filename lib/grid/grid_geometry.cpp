#include "grid/grid_geometry.hpp"

#include <cmath>

namespace noctua::grid {

GridGeometry GridGeometry::from_extent(const cv::Vec3d& lo, const cv::Vec3d& hi, double res) {
  GridGeometry g;
  g.min_corner = lo;
  g.resolution = res;
  // The tolerance keeps 40 m / 0.1 m at 400 voxels instead of 401 from rounding.
  auto count = [&](int a) { return int(std::ceil((hi[a] - lo[a]) / res * (1 - 1e-9))); };
  g.nx = count(0), g.ny = count(1), g.nz = count(2);
  return g;
}

}  // namespace noctua::grid
