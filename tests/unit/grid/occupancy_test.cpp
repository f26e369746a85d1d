// The occupancy map on exact synthetic data: clamping, once-per-frame updates,
// the known scene's obstacles and road, thread independence and bad input.
#include "grid/occupancy.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "grid/projection.hpp"
#include "grid_scene.hpp"

namespace {

using namespace noctua;
using grid::logit;

grid::OccupancyOptions small_box() {
  grid::OccupancyOptions o;
  o.x_min = -1, o.x_max = 3, o.y_min = -1, o.y_max = 1, o.z_min = -1, o.z_max = 1;
  o.min_clear_m = 0;
  return o;
}

float at(const grid::OccupancyMap& m, cv::Vec3d p) {
  const auto& g = m.geometry();
  const cv::Vec3d q = (p - g.min_corner) / g.resolution;
  return m.log_odds()[g.index(int(std::floor(q[0])), int(std::floor(q[1])), int(std::floor(q[2])))];
}

TEST(Occupancy, LogOddsClampAfterRepeatedFrames) {
  grid::OccupancyMap m(small_box());
  const std::vector<cv::Point3f> pts{{2.05f, 0.05f, 0.05f}};
  m.insert_points(pts, {0.05, 0.05, 0.05});
  EXPECT_FLOAT_EQ(at(m, {2.05, 0.05, 0.05}), float(logit(0.7)));
  EXPECT_FLOAT_EQ(at(m, {1.05, 0.05, 0.05}), float(logit(0.4)));
  EXPECT_TRUE(std::isnan(at(m, {2.45, 0.05, 0.05})));  // behind the point: unknown
  for (int k = 0; k < 30; ++k) m.insert_points(pts, {0.05, 0.05, 0.05});
  EXPECT_FLOAT_EQ(at(m, {2.05, 0.05, 0.05}), float(logit(0.97)));
  EXPECT_FLOAT_EQ(at(m, {1.05, 0.05, 0.05}), float(logit(0.12)));
}

TEST(Occupancy, OneUpdatePerVoxelPerFrameAndHitBeatsFree) {
  grid::OccupancyMap m(small_box());
  // 50 copies of one point: one hit, not 50; a second ray passing through the
  // first point's voxel to a farther point does not turn it free.
  std::vector<cv::Point3f> pts(50, cv::Point3f(1.05f, 0.05f, 0.05f));
  pts.emplace_back(2.55f, 0.05f, 0.05f);
  const auto st = m.insert_points(pts, {0.05, 0.05, 0.05});
  EXPECT_EQ(st.rays, 51u);
  EXPECT_FLOAT_EQ(at(m, {1.05, 0.05, 0.05}), float(logit(0.7)));
  EXPECT_FLOAT_EQ(at(m, {0.55, 0.05, 0.05}), float(logit(0.4)));
  EXPECT_FLOAT_EQ(at(m, {2.55, 0.05, 0.05}), float(logit(0.7)));
}

TEST(Occupancy, MinClearAndMaxRange) {
  auto o = small_box();
  o.min_clear_m = 0.5;
  o.max_range_m = 1.0;
  grid::OccupancyMap m(o);
  m.insert_points({{2.55f, 0.05f, 0.05f}}, {0.05, 0.05, 0.05});
  EXPECT_TRUE(std::isnan(at(m, {0.25, 0.05, 0.05})));  // within min_clear_m
  EXPECT_FLOAT_EQ(at(m, {0.75, 0.05, 0.05}), float(logit(0.4)));
  EXPECT_TRUE(std::isnan(at(m, {1.35, 0.05, 0.05})));  // beyond max_range_m
  EXPECT_TRUE(std::isnan(at(m, {2.55, 0.05, 0.05})));  // the point is too far: no hit
}

TEST(Occupancy, RoadSceneObstaclesOccupiedRoadFree) {
  const auto s = grid_test::road_scene(320, 256);
  grid::OccupancyOptions o;
  grid::OccupancyMap m(o);
  const auto st = m.insert_disparity(s.disparity, s.cam, s.world_from_camera);
  EXPECT_EQ(st.rays, s.points.size());
  const cv::Mat p = grid::project_max_probability(m.geometry(), m.log_odds(), 0.2, 2.0);
  auto cell = [&](double x, double y) {
    return p.at<float>(int(std::floor((o.y_max - y) / 0.1)), int(std::floor((x - o.x_min) / 0.1)));
  };
  // Front faces of the three boxes (x = 9.73, 12.73, 15.73) and the wall
  // (y = -5.53): the hit spread reaches the voxels on both sides; take the larger.
  auto near = [&](double x, double y) {
    float best = 0;
    for (double dx : {-0.05, 0.05})
      for (double dy : {-0.05, 0.05})
        if (cell(x + dx, y + dy) > best) best = cell(x + dx, y + dy);
    return best;
  };
  EXPECT_GT(near(9.75, 1.45), 0.65);
  EXPECT_GT(near(12.75, -1.95), 0.65);
  EXPECT_GT(near(15.75, 0.35), 0.65);
  EXPECT_GT(near(17.05, -5.55), 0.65);  // the wall enters the view at x = 13.2 m
  // The road between camera and boxes, in view: free. Low behind the first box
  // (rays over its top clear the band above): unknown in 3D.
  for (double x : {5.0, 6.0, 8.0, 11.0}) EXPECT_LT(cell(x, -0.55), 0.45) << x;
  EXPECT_TRUE(std::isnan(at(m, {11.55, 1.45, 0.35})));
  EXPECT_TRUE(std::isnan(cell(-5, 0)));  // behind the camera
}

TEST(Occupancy, SameMapForOneAndTwoThreads) {
  const auto s = grid_test::road_scene(160, 128);
  grid::OccupancyOptions o;
  o.clear_range_m = 15;  // sky rays too
  auto build = [&](int threads) {
    grid::OccupancyMap m(o);
    noctua::run_with_threads(threads, [&] {
      m.insert_disparity(s.disparity, s.cam, s.world_from_camera);
      m.insert_points(s.points, s.world_from_camera.t);
    });
    return m.log_odds();
  };
  const auto a = build(1), b = build(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

// Each thread marks its own array (sized at the first frame it joins), so a map
// whose frames run with different thread counts must still match one thread.
TEST(Occupancy, SameMapWhenTheThreadCountChangesBetweenFrames) {
  const auto s = grid_test::road_scene(160, 128);
  Rigid moved = s.world_from_camera;
  moved.t[0] += 1.37;
  grid::OccupancyMap one{grid::OccupancyOptions{}}, mixed{grid::OccupancyOptions{}};
  int k = 0;
  for (const Rigid* pose : {&s.world_from_camera, static_cast<const Rigid*>(&moved), &s.world_from_camera}) {
    noctua::run_with_threads(1, [&] { one.insert_disparity(s.disparity, s.cam, *pose); });
    noctua::run_with_threads(k++ == 1 ? 1 : 2, [&] { mixed.insert_disparity(s.disparity, s.cam, *pose); });
  }
  const auto& a = one.log_odds();
  const auto& b = mixed.log_odds();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(Occupancy, NoDisparityClearsOnlyWithClearRange) {
  auto o = small_box();
  cv::Mat d(3, 3, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const stereo::StereoGeometry cam{100, 100, 1, 1, 0.5, 0};
  Rigid pose = grid_test::road_camera_pose(0);
  pose.t = {0.05, 0.05, 0.05};
  grid::OccupancyMap none(o);
  EXPECT_EQ(none.insert_disparity(d, cam, pose).updated_voxels, 0u);
  o.clear_range_m = 1.0;
  grid::OccupancyMap some(o);
  EXPECT_GT(some.insert_disparity(d, cam, pose).cleared_invalid, 0u);
  EXPECT_FLOAT_EQ(at(some, {0.95, 0.05, 0.05}), float(logit(0.4)));
  EXPECT_TRUE(std::isnan(at(some, {1.15, 0.05, 0.05})));
}

TEST(Occupancy, BadInputIsAUsageError) {
  auto o = grid::OccupancyOptions();
  o.x_max = -30;
  o.model.prob_miss = 0.6;
  try {
    grid::OccupancyMap m(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("occupancy.x_max = -30"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("occupancy.prob_miss = 0.6"), std::string::npos) << e.what();
  }
  grid::OccupancyMap m(small_box());
  const stereo::StereoGeometry cam{100, 100, 1, 1, 0.5, 0};
  EXPECT_THROW(m.insert_disparity(cv::Mat(3, 3, CV_8UC1, cv::Scalar(1)), cam, Rigid()), Error);
  stereo::StereoGeometry bad = cam;
  bad.baseline_m = 0;
  try {
    m.insert_disparity(cv::Mat(3, 3, CV_32FC1, cv::Scalar(1)), bad, Rigid());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("baseline_m"), std::string::npos) << e.what();
  }
}

TEST(Projection, CostmapConventionAndOrientation) {
  grid::GridGeometry g = grid::GridGeometry::from_extent({-1, -1, 0}, {1, 1, 1}, 0.5);
  ASSERT_EQ(g.nx, 4);
  std::vector<float> L(g.size(), std::numeric_limits<float>::quiet_NaN());
  L[g.index(0, 3, 1)] = 2.f;   // x = -0.75, y = 0.75 (top-left pixel), occupied
  L[g.index(3, 0, 1)] = -2.f;  // bottom-right, free
  L[g.index(3, 0, 0)] = 3.f;   // below the band: ignored
  const cv::Mat p = grid::project_max_probability(g, L, 0.5, 1.0);
  EXPECT_NEAR(p.at<float>(0, 0), grid::probability(2), 1e-6);
  EXPECT_NEAR(p.at<float>(3, 3), grid::probability(-2), 1e-6);
  EXPECT_TRUE(std::isnan(p.at<float>(1, 1)));
  const cv::Mat c = grid::costmap_image(p, 0.65, 0.196);
  EXPECT_EQ(c.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(c.at<uint8_t>(3, 3), 254);
  EXPECT_EQ(c.at<uint8_t>(1, 1), 205);
  const std::string y = grid::costmap_yaml("costmap.png", g);
  EXPECT_NE(y.find("origin: [-1, -1, 0.0]"), std::string::npos) << y;
  EXPECT_NE(y.find("negate: 0"), std::string::npos);
  EXPECT_THROW(grid::project_max_probability(g, L, 2, 3), Error);
}

// A box of exactly 2^31 voxels passes the voxel count but not the budget in
// bytes; the message names the key, its value and the bytes needed.
TEST(Occupancy, MemoryBudgetInBytes) {
  auto o = grid::OccupancyOptions();
  o.resolution_m = 1, o.x_min = 0, o.x_max = 2048, o.y_min = 0, o.y_max = 1024, o.z_min = 0, o.z_max = 1024;
  const double need = 2147483648.0 * (4 + 1 + 1.0 / 64) + 2048.0 * 1024 * 5;
  EXPECT_DOUBLE_EQ(grid::occupancy_bytes(o, 1), need);
  EXPECT_GT(grid::occupancy_bytes(o, 2), need);
  std::string all;
  for (const auto& v : o.violations()) all += v + "\n";
  EXPECT_NE(all.find("occupancy.max_memory_mb = 4096: the voxel box needs " + grid::bytes_text(need)),
            std::string::npos) << all;
  o.max_memory_mb = 11000;  // the budget can be raised
  EXPECT_TRUE(o.violations().empty());
  // The default box fits the default budget easily.
  EXPECT_LT(grid::occupancy_bytes(grid::OccupancyOptions(), 8), 4096.0 * (1 << 20) / 8);
}

// Whatever thresholds are accepted, map_server never reads an unknown cell
// (NaN) as free: the YAML's thresholds belong to the PNG's codes.
TEST(Projection, UnknownNeverReadsFreeForAnyAcceptedThresholds) {
  cv::Mat p(1, 5, CV_32F);
  p.at<float>(0, 0) = NAN, p.at<float>(0, 1) = 0.01f, p.at<float>(0, 2) = 0.3f, p.at<float>(0, 3) = 0.5f,
  p.at<float>(0, 4) = 0.99f;
  for (auto [occ, fr] : {std::pair{0.65, 0.196}, {0.65, 0.25}, {0.9, 0.45}, {0.5, 0.0}, {1.0, 0.499}, {0.01, 0.001}}) {
    auto o = grid::OccupancyOptions();
    o.occupied_thresh = occ, o.free_thresh = fr;
    ASSERT_TRUE(o.violations().empty()) << occ << " " << fr;
    const cv::Mat c = grid::costmap_image(p, occ, fr);
    const std::string y = grid::costmap_yaml("costmap.png", grid::GridGeometry::from_extent({0, 0, 0}, {1, 1, 1}, 0.1));
    auto num = [&](const std::string& key) { return std::stod(y.substr(y.find(key + ": ") + key.size() + 2)); };
    const double yo = num("occupied_thresh"), yf = num("free_thresh");
    EXPECT_EQ(grid::map_server_reads(c.at<uint8_t>(0, 0), yo, yf), grid::MapServerCell::unknown) << occ << " " << fr;
    // And what map_server reads as free is what Noctua called free (p < free_thresh < 0.5).
    for (int i = 1; i < 5; ++i) {
      if (grid::map_server_reads(c.at<uint8_t>(0, i), yo, yf) == grid::MapServerCell::free) {
        EXPECT_LT(p.at<float>(0, i), fr);
      }
    }
  }
  auto o = grid::OccupancyOptions();
  o.occupied_thresh = 0.9, o.free_thresh = 0.5;  // a voxel at the prior would be free
  ASSERT_EQ(o.violations().size(), 1u);
  EXPECT_NE(o.violations()[0].find("occupancy.free_thresh = 0.5"), std::string::npos) << o.violations()[0];
}

// A band above a sloped ground plane: the same voxel height counts where the
// ground is low and is ground (below the band) where it is high.
TEST(Projection, BandFollowsTheGroundPlane) {
  grid::GridGeometry g = grid::GridGeometry::from_extent({0, 0, 0}, {4, 1, 2}, 0.1);
  std::vector<float> L(g.size(), std::numeric_limits<float>::quiet_NaN());
  for (int ix = 0; ix < g.nx; ++ix) L[g.index(ix, 0, 3)] = 2.f;  // z = 0.35 everywhere
  const grid::GroundPlane plane{0.0, 0.1, 0.0};                 // z = 0.1 x: 0 at x = 0, 0.4 at x = 4
  const cv::Mat flat = grid::project_max_probability(g, L, 0.2, 2.0);
  const cv::Mat sloped = grid::project_max_probability(g, L, 0.2, 2.0, plane);
  const int row = g.ny - 1;  // iy = 0
  EXPECT_NEAR(flat.at<float>(row, 5), grid::probability(2), 1e-6);   // x = 0.55
  EXPECT_NEAR(flat.at<float>(row, 35), grid::probability(2), 1e-6);  // x = 3.55
  EXPECT_NEAR(sloped.at<float>(row, 5), grid::probability(2), 1e-6);  // 0.35 - 0.055 above ground
  EXPECT_TRUE(std::isnan(sloped.at<float>(row, 35)));                // 0.35 - 0.355: at the ground
  // The band is clipped per column: above a high enough plane nothing is in the box.
  EXPECT_THROW(grid::project_max_probability(g, L, 0.2, 2.0, {5.0, 0, 0}), Error);
}

}  // namespace

namespace {

TEST(Occupancy, BundlingOnlyDropsSomeFreeVoxels) {
  // Bundled free-space rays lie on real pixel rays before their own free end, so
  // every voxel the bundled map knows the exact map knows with at least that
  // update, hits are the same, and few free voxels are lost.
  const auto s = noctua::grid_test::road_scene(320, 256);
  noctua::grid::OccupancyOptions o;
  noctua::grid::OccupancyMap bundled(o);
  o.ray_spacing_voxels = 0;
  noctua::grid::OccupancyMap exact(o);
  bundled.insert_disparity(s.disparity, s.cam, s.world_from_camera);
  exact.insert_disparity(s.disparity, s.cam, s.world_from_camera);
  size_t known_b = 0, known_e = 0, occ_b = 0, occ_e = 0;
  for (size_t i = 0; i < exact.log_odds().size(); ++i) {
    const float b = bundled.log_odds()[i], e = exact.log_odds()[i];
    known_e += !std::isnan(e), occ_e += e >= 0;
    if (std::isnan(b)) continue;
    ++known_b, occ_b += b >= 0;
    ASSERT_FALSE(std::isnan(e)) << "bundled map knows voxel " << i << " the exact one does not";
    ASSERT_LE(b, e + 1e-6f) << i;
  }
  EXPECT_EQ(occ_b, occ_e);
  EXPECT_GE(double(known_b), 0.97 * double(known_e));
}

}  // namespace
