#pragma once
// The voxel box of a map: an axis-aligned block of nx * ny * nz cubic voxels of
// edge `resolution` (metres) whose lowest corner is `min_corner`, in the map
// frame (the poses' world frame: x forward, y left, z up). Voxel (ix, iy, iz)
// covers [min + i * res, min + (i + 1) * res) on each axis; linear index x
// fastest, then y, then z, so a 2D projection reads whole xy layers.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace noctua::grid {

struct GridGeometry {
  cv::Vec3d min_corner{0, 0, 0};
  double resolution = 0.1;  // metres
  int nx = 0, ny = 0, nz = 0;

  // The smallest grid of voxels of `res` from `lo` that covers `hi` (a box side
  // that is a whole number of voxels, up to 1e-9 relative, gets exactly that many).
  static GridGeometry from_extent(const cv::Vec3d& lo, const cv::Vec3d& hi, double res);

  size_t size() const { return size_t(nx) * size_t(ny) * size_t(nz); }
  size_t index(int ix, int iy, int iz) const { return (size_t(iz) * size_t(ny) + size_t(iy)) * size_t(nx) + size_t(ix); }
  cv::Vec3d max_corner() const { return min_corner + resolution * cv::Vec3d(nx, ny, nz); }
  cv::Vec3d centre(int ix, int iy, int iz) const {
    return min_corner + resolution * cv::Vec3d(ix + 0.5, iy + 0.5, iz + 0.5);
  }
  bool contains(int ix, int iy, int iz) const {
    return ix >= 0 && iy >= 0 && iz >= 0 && ix < nx && iy < ny && iz < nz;
  }
};

// "<n> bytes (<m> MiB)" for the memory-budget errors of the maps
// (occupancy.max_memory_mb, terrain.max_memory_mb); n is rounded up.
std::string bytes_text(double bytes);

}  // namespace noctua::grid
