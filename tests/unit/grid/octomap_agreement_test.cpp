// Free/occupied decisions of Noctua against OctoMap's insertPointCloud on the
// road scene (same points, resolution 0.1 m, range 20 m, OctoMap's defaults).
// Thresholds (docs/noctua-grid.md):
//   point model (insert_points, s = 0): >= 99% of the voxels known in either map
//     agree (measured 99.3%); the rest are the voxels holding the 20 m end of
//     far rays, which OctoMap leaves out of a cut ray and Noctua clears;
//   stereo model (insert_disparity, subpixel_sigma_px 0.25): >= 92% (measured 93.4%
//     at 320x256, where sigma_z at 20 m is 0.35 m); the hit
//     spread turns some voxels just in front of far surfaces occupied that OctoMap
//     calls free, and leaves a band just behind them observed.
#include <gtest/gtest.h>

#include "grid/occupancy.hpp"
#include "grid_scene.hpp"

#ifdef NOCTUA_HAVE_OCTOMAP
#include "octomap_compare.hpp"
#endif

namespace {

#ifdef NOCTUA_HAVE_OCTOMAP
noctua::grid::OccupancyOptions octomap_like() {
  noctua::grid::OccupancyOptions o;
  o.min_clear_m = 0;  // OctoMap clears from the sensor
  return o;
}

octomap::OcTree octomap_tree(const noctua::grid_test::Scene& s) {
  octomap::OcTree tree(0.1);  // defaults: hit 0.7, miss 0.4, clamp 0.12 / 0.97
  const auto& t = s.world_from_camera.t;
  tree.insertPointCloud(noctua::grid_test::to_octomap(s.points), octomap::point3d(float(t[0]), float(t[1]), float(t[2])),
                        20.0);
  return tree;
}

void report(const char* what, const noctua::grid_test::Agreement& a) {
  std::printf("%s: agreement %.2f%% of %zu voxels; OctoMap occupied %zu (%.1f%% also ours), free %zu (%.1f%% also ours)\n",
              what, a.percent(), a.known_either, a.occupied_theirs, 100.0 * a.occupied_both / a.occupied_theirs,
              a.free_theirs, 100.0 * a.free_both / a.free_theirs);
}
#endif

TEST(OctomapAgreement, PointModel) {
#ifndef NOCTUA_HAVE_OCTOMAP
  GTEST_SKIP() << "SKIPPED: OctoMap (liboctomap-dev) was not found when configuring; no reference to compare";
#else
  const auto s = noctua::grid_test::road_scene(320, 256);
  const octomap::OcTree tree = octomap_tree(s);
  noctua::grid::OccupancyMap m(octomap_like());
  m.insert_points(s.points, s.world_from_camera.t);
  const auto a = noctua::grid_test::compare_with_octomap(m, tree);
  report("point model", a);
  EXPECT_GT(a.known_either, 100000u);
  EXPECT_GE(a.percent(), 99.0);
#endif
}

TEST(OctomapAgreement, StereoModel) {
#ifndef NOCTUA_HAVE_OCTOMAP
  GTEST_SKIP() << "SKIPPED: OctoMap (liboctomap-dev) was not found when configuring; no reference to compare";
#else
  const auto s = noctua::grid_test::road_scene(320, 256);
  const octomap::OcTree tree = octomap_tree(s);
  noctua::grid::OccupancyMap m(octomap_like());
  m.insert_disparity(s.disparity, s.cam, s.world_from_camera);
  const auto a = noctua::grid_test::compare_with_octomap(m, tree);
  report("stereo model", a);
  EXPECT_GE(a.percent(), 92.0);
#endif
}

}  // namespace
