#pragma once
// Free/occupied agreement between a Noctua occupancy map and an OctoMap tree of
// the same resolution whose voxel lattice matches (grid corner a multiple of the
// resolution). Decisions follow OctoMap's isNodeOccupied: occupied when the
// log-odds is >= 0 (p >= 0.5), free below, unknown when never observed.
#include <octomap/OcTree.h>

#include <cmath>
#include <vector>

#include "grid/occupancy.hpp"

namespace noctua::grid_test {

struct Agreement {
  size_t known_either = 0, same = 0;          // voxels known in either map; same decision
  size_t occupied_theirs = 0, occupied_both = 0;
  size_t free_theirs = 0, free_both = 0;
  double percent() const { return known_either ? 100.0 * same / known_either : 0; }
};

// Decision per voxel of g: 0 unknown, 1 free, 2 occupied.
inline std::vector<uint8_t> octomap_decisions(const octomap::OcTree& tree, const grid::GridGeometry& g) {
  std::vector<uint8_t> out(g.size(), 0);
  const double res = g.resolution;
  const long off[3] = {std::lround(g.min_corner[0] / res), std::lround(g.min_corner[1] / res),
                       std::lround(g.min_corner[2] / res)};
  const int n[3] = {g.nx, g.ny, g.nz};
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getIndexKey();  // the leaf's lowest-corner voxel
    const long side = 1L << (max_depth - it.getDepth());
    const uint8_t d = tree.isNodeOccupied(*it) ? 2 : 1;
    long lo[3], hi[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0L, long(k[a]) - 32768 - off[a]);
      hi[a] = std::min(long(n[a]), long(k[a]) - 32768 - off[a] + side);
      inside = inside && lo[a] < hi[a];
    }
    if (!inside) continue;
    for (long z = lo[2]; z < hi[2]; ++z)
      for (long y = lo[1]; y < hi[1]; ++y)
        for (long x = lo[0]; x < hi[0]; ++x) out[g.index(int(x), int(y), int(z))] = d;
  }
  return out;
}

inline Agreement compare_with_octomap(const grid::OccupancyMap& ours, const octomap::OcTree& tree) {
  const auto& g = ours.geometry();
  const std::vector<uint8_t> theirs = octomap_decisions(tree, g);
  Agreement a;
  for (size_t i = 0; i < g.size(); ++i) {
    const float l = ours.log_odds()[i];
    const uint8_t mine = std::isnan(l) ? 0 : (l >= 0 ? 2 : 1);
    if (!mine && !theirs[i]) continue;
    ++a.known_either;
    a.same += mine == theirs[i];
    a.occupied_theirs += theirs[i] == 2, a.occupied_both += theirs[i] == 2 && mine == 2;
    a.free_theirs += theirs[i] == 1, a.free_both += theirs[i] == 1 && mine == 1;
  }
  return a;
}

inline octomap::Pointcloud to_octomap(const std::vector<cv::Point3f>& pts) {
  octomap::Pointcloud pc;
  pc.reserve(pts.size());
  for (const auto& p : pts) pc.push_back(p.x, p.y, p.z);
  return pc;
}

}  // namespace noctua::grid_test
