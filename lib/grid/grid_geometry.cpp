#include "grid/grid_geometry.hpp"

#include <cmath>
#include <sstream>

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

std::string bytes_text(double bytes) {
  std::ostringstream s;
  s.precision(bytes < 1e15 ? 17 : 3);  // whole bytes, or 1.6e+15 rather than a 17-digit mantissa
  s << std::ceil(bytes) << " bytes (" << std::ceil(bytes / (1 << 20)) << " MiB)";
  return s.str();
}

}  // namespace noctua::grid
