// The terrain map on exact stereo frames of small scenes: flat ground within a
// centimetre and classed ground, a box a positive obstacle, spikes rejected by the
// stereo error model (kept without it), a moving object gone after it leaves
// (kept without temporal rejection), voxels the camera sees through rejected at
// once, tiles recycled from the pool, and the same
// layers for 1 and 2 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/parallel.hpp"
#include "grid/grid_geometry.hpp"
#include "grid/terrain_map.hpp"
#include "grid_scene.hpp"

namespace noctua::grid {
namespace {

using grid_test::Box;
constexpr double kGround = 0.013;  // off the voxel lattice

// Camera 1.1 m above the ground at (x, 0), looking along +x, pitched 15 degrees
// down (nir-trail's rig), 256 x 192 px, fx = 200 px, B = 0.5 m.
struct Rig {
  stereo::StereoGeometry cam{200, 200, 127.5, 95.5, 0.5, 0};
  int width = 256, height = 192;
  Rigid pose(double x) const {
    Rigid p = grid_test::road_camera_pose(15);
    p.t = {x, 0, 1.1 + kGround};
    return p;
  }
  cv::Mat render(const Rigid& pose, const std::vector<Box>& boxes) const {
    cv::Mat d(height, width, CV_32FC1);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const cv::Vec3d dw = pose.R * cv::Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
        const cv::Vec3d& o = pose.t;
        double best = dw[2] < 0 ? (kGround - o[2]) / dw[2] : INFINITY;
        for (const Box& b : boxes) {
          double t0 = 0, t1 = best;
          bool hit = true;
          for (int a = 0; a < 3 && hit; ++a) {
            double ta = (b.lo[a] - o[a]) / dw[a], tb = (b.hi[a] - o[a]) / dw[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb), hit = t0 < t1;
          }
          if (hit) best = t0;
        }
        d.at<float>(v, u) = std::isfinite(best) ? float(cam.fx * cam.baseline_m / best) : NAN;
      }
    return d;
  }
};

CellWindow window() {
  CellWindow w;
  w.x0 = 0, w.y0 = -4, w.resolution = 0.1, w.cols = 120, w.rows = 80;
  return w;
}

TerrainLayers run(const TerrainOptions& o, const std::vector<std::vector<Box>>& frames, double speed = 0,
                  int threads = 1) {
  const Rig rig;
  TerrainMap map(o);
  run_with_threads(threads, [&] {
    for (size_t i = 0; i < frames.size(); ++i) {
      const Rigid pose = rig.pose(speed * 0.1 * double(i));
      map.insert_disparity(rig.render(pose, frames[i]), rig.cam, pose, kGround, 0.1 * double(i));
    }
  });
  return map.layers(window());
}

float at(const cv::Mat& m, double x, double y) { return m.at<float>(int((y + 4) / 0.1), int(x / 0.1)); }
int cls_at(const TerrainLayers& L, double x, double y) { return L.classes.at<uint8_t>(int((y + 4) / 0.1), int(x / 0.1)); }

TEST(terrain_map, FlatGroundWithinACentimetreAndABoxIsAnObstacle) {
  const std::vector<Box> box{{{5.03, 0.53, 0}, {5.63, 1.13, 0.5}}};
  const TerrainLayers L = run(TerrainOptions{}, std::vector<std::vector<Box>>(3, box));
  size_t ground = 0, known = 0;
  double worst = 0;
  for (int r = 0; r < L.elevation.rows; ++r)
    for (int c = 0; c < L.elevation.cols; ++c) {
      const cv::Point2d p = L.window.centre(r, c);
      if (std::hypot(p.x - 5.33, p.y - 0.83) < 1.2 || p.x > 7) continue;  // away from the box, within 7 m
      // Nor in the box's shadow (the camera is at the origin): the cells at its
      // edges are seen in part, and the lip of a gap can read as a drop's edge.
      const double az = std::atan2(p.y, p.x) * 180 / CV_PI;
      if (p.x > 5 && az > std::atan2(0.53, 5.63) * 180 / CV_PI - 0.5 && az < std::atan2(1.13, 5.03) * 180 / CV_PI + 0.5)
        continue;
      const float z = L.elevation.at<float>(r, c);
      if (!std::isfinite(z)) continue;
      ++known, worst = std::max(worst, std::abs(z - kGround));
      ground += L.classes.at<uint8_t>(r, c) == uint8_t(TerrainClass::ground);
    }
  EXPECT_GT(known, 1500u);
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(ground, known);
  EXPECT_NEAR(at(L.elevation, 5.25, 0.75), 0.5, 0.03);
  EXPECT_EQ(cls_at(L, 5.25, 0.75), int(TerrainClass::positive_obstacle));
  EXPECT_NEAR(at(L.age, 3, 0), 0.0, 1e-6);
  EXPECT_GT(at(L.count, 3, 0), 3 * 10);  // three frames of several points
}

TEST(terrain_map, SpikesAreRejectedByTheStereoErrorModel) {
  // A 2 x 2 cm "spike" 0.6 m above the ground at 4 m: about one pixel per frame
  // (a mismatch), where the ground plane gives about 6 per cell.
  const std::vector<Box> spike{{{4.03, 0.03, 0.6}, {4.05, 0.05, 0.62}}};
  const std::vector<std::vector<Box>> frames(3, spike);
  const TerrainLayers on = run(TerrainOptions{}, frames);
  EXPECT_NEAR(at(on.elevation, 4.05, 0.05), kGround, 0.01);
  TerrainOptions off;
  off.outlier_rejection = false;
  off.filter.radius = 0;
  const TerrainLayers kept = run(off, frames);
  EXPECT_GT(at(kept.elevation, 4.05, 0.05), 0.5);
}

TEST(terrain_map, MovingObjectDisappearsAfterItLeaves) {
  // A 0.4 m box at 4 m for 5 frames, then gone for 20 (2 s > stale_s).
  std::vector<std::vector<Box>> frames(25);
  for (int i = 0; i < 5; ++i) frames[size_t(i)] = {{{4.03, -0.27, 0}, {4.43, 0.13, 0.4}}};
  const TerrainLayers on = run(TerrainOptions{}, frames);
  EXPECT_NEAR(at(on.elevation, 4.25, -0.05), kGround, 0.01);
  EXPECT_EQ(cls_at(on, 4.25, -0.05), int(TerrainClass::ground));
  TerrainOptions off;
  off.outlier_rejection = false;
  off.filter.radius = 0;
  const TerrainLayers kept = run(off, frames);
  EXPECT_GT(at(kept.elevation, 4.25, -0.05), 0.3);
}

TEST(terrain_map, VoxelsTheCameraSeesThroughAreRejectedAtOnce) {
  // A 0.4 m plate floating 0.3 m above the ground at 4 m for 5 frames (what a
  // matcher's smear over a ditch looks like from afar), then 3 frames (0.3 s,
  // within stale_s) of the ground it covered: the camera now sees past its
  // voxels, which no new point replaces.
  std::vector<std::vector<Box>> frames(8);
  for (int i = 0; i < 5; ++i) frames[size_t(i)] = {{{4.03, -0.27, 0.30}, {4.43, 0.13, 0.32}}};
  const TerrainLayers on = run(TerrainOptions{}, frames);
  EXPECT_NEAR(at(on.elevation, 4.25, -0.05), kGround, 0.01);
  // With the test made impossible the plate stays (the temporal rule waits 1 s).
  TerrainOptions never;
  never.see_through_sigmas = 1e3;
  const TerrainLayers kept = run(never, frames);
  EXPECT_GT(at(kept.elevation, 4.25, -0.05), 0.25);
  // While the plate is there its voxels get points every frame and stay.
  const TerrainLayers seen = run(TerrainOptions{}, std::vector<std::vector<Box>>(frames.begin(), frames.begin() + 5));
  EXPECT_GT(at(seen.elevation, 4.25, -0.05), 0.25);
}

TEST(terrain_map, TilesAreRecycledAndLayersSameForOneAndTwoThreads) {
  TerrainOptions o;
  o.tile_cells = 16, o.pool_tiles = 56;  // 1.6 m tiles: one view needs about 46-50, the run 86
  const Rig rig;
  TerrainMap map(o);
  size_t recycled = 0;
  for (int i = 0; i < 40; ++i) {  // 2 m/s for 4 s: 8 m, out of the first tiles' reach
    const Rigid pose = rig.pose(0.2 * i);
    const TerrainFrameStats st = map.insert_disparity(rig.render(pose, {}), rig.cam, pose, kGround, 0.1 * i);
    recycled += st.tiles_recycled;
    EXPECT_EQ(st.dropped_pool, 0u) << i;
  }
  EXPECT_GT(recycled, 0u);
  const TerrainLayers L = map.layers(window());
  EXPECT_TRUE(std::isnan(at(L.elevation, 2.0, 0)));   // behind the vehicle: recycled
  EXPECT_NEAR(at(L.elevation, 11.0, 0), kGround, 0.01);  // ahead: mapped

  const std::vector<Box> box{{{5.03, 0.53, 0}, {5.63, 1.13, 0.5}}};
  const std::vector<std::vector<Box>> frames(6, box);
  const TerrainLayers a = run(TerrainOptions{}, frames, 1.0, 1), b = run(TerrainOptions{}, frames, 1.0, 2);
  for (auto m : {&TerrainLayers::elevation, &TerrainLayers::variance, &TerrainLayers::slope, &TerrainLayers::roughness,
                 &TerrainLayers::step_height, &TerrainLayers::negative_step, &TerrainLayers::count, &TerrainLayers::age,
                 &TerrainLayers::classes}) {
    const cv::Mat &x = a.*m, &y = b.*m;
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(0, std::memcmp(x.data, y.data, x.total() * x.elemSize()));
  }
}

TEST(terrain_map, BadOptionsAreOneMessage) {
  TerrainOptions o;
  o.voxel_height_m = 0.07;  // 2.5 m band is not a whole number of 7 cm voxels
  o.max_range_m = 0.2;
  try {
    TerrainMap m(o);
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("terrain.voxel_height_m = 0.07"), std::string::npos) << s;
    EXPECT_NE(s.find("terrain.max_range_m = 0.2"), std::string::npos) << s;
  }
}

TEST(terrain_map, PoolBeyondTheMemoryBudgetNamesTheBytes) {
  TerrainOptions o;
  EXPECT_DOUBLE_EQ(terrain_pool_bytes(o), 64.0 * 32 * 32 * (50 * 24 + 64));  // 2.5 m of 5 cm voxels
  o.pool_tiles = 100000;  // 129 GB
  const auto v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("terrain.max_memory_mb = 4096: the tile pool (pool_tiles = 100000) needs " +
                      bytes_text(terrain_pool_bytes(o))),
            std::string::npos)
      << v[0];
  o.max_memory_mb = 1 << 20;
  EXPECT_TRUE(o.violations().empty());
}

TEST(terrain_map, ColumnsWithoutPointsAreNoEvidenceOfADrop) {
  // A walk over flat ground past a low box, every frame's left 40 % of columns
  // without disparity (left of a matcher's search range). With the rays across
  // the whole image, cells at the band's edge read as a 0.22 m drop; the rays
  // now span only the pixels with points. (One cell straddling the band's edge
  // at 9.5 m, short of the support test, still gets a shallow bound: 0.09 m.)
  const Rig rig;
  const std::vector<Box> box{{{4.5, -1.4, 0}, {4.9, -0.8, 0.3}}};
  TerrainMap map{TerrainOptions{}};
  for (int i = 0; i < 20; ++i) {
    const Rigid pose = rig.pose(0.1 * i);
    cv::Mat d = rig.render(pose, box);
    d.colRange(0, rig.width * 2 / 5).setTo(NAN);
    map.insert_disparity(d, rig.cam, pose, kGround, 0.1 * i);
  }
  const TerrainLayers L = map.layers(window());
  cv::Mat deep = (L.classes == uint8_t(TerrainClass::negative_obstacle)) & (L.negative_step > 0.15);
  EXPECT_EQ(cv::countNonZero(deep), 0);
  EXPECT_EQ(cls_at(L, 4.75, -1.05), int(TerrainClass::positive_obstacle));
}

}  // namespace
}  // namespace noctua::grid
