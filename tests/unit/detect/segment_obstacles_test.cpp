// The whole chain on synthetic frames: a near box on a far background is one
// obstacle whose ellipsoid centre is within the stereo error of the truth (also
// with the fovea on it), the same for 1 and 2 threads and with a reused
// scratch, the options declared under their dotted keys, and bad options and
// geometry named by key and value in one message.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/option_binding.hpp"
#include "core/option_set.hpp"
#include "core/parallel.hpp"
#include "detect/segment_obstacles.hpp"
#include "segment_scene.hpp"

namespace noctua::detect {
namespace {

using detect_test::Box;

TEST(SegmentObstacles, NearBoxIsOneObstacleAtItsTrueCentre) {
  const Box box{0.3, 0.1, 4.0, 1.0, 1.0, 190};
  const auto f = detect_test::box_frame({box});
  SegmentScratch scratch;
  const auto obs = segment_obstacles(f.image, f.disparity, f.cam, SegmentObstaclesOptions{}, scratch);
  ASSERT_EQ(obs.size(), 1u);
  const ObstacleObservation& o = obs[0];
  // The stereo error at the truth: sigma_z = z^2 sigma_d / (f B) = 0.05 m at 4 m.
  const double sigma_z = box.z * box.z * 0.25 / (f.cam.fx * f.cam.baseline_m);
  EXPECT_NEAR(std::sqrt(o.centre_cov(2, 2)), sigma_z, 0.05 * sigma_z);
  EXPECT_NEAR(o.centre_m[2], box.z, 2 * sigma_z);
  // Across the view the outline is that of the nodes (about 15 px here, 0.15 m):
  // its centre within a third of that.
  EXPECT_NEAR(o.centre_m[0], box.x, 0.05);
  EXPECT_NEAR(o.centre_m[1], box.y, 0.05);
  EXPECT_NEAR(o.boundary_disparity, 20.0, 0.1);
}

void expect_same(const std::vector<ObstacleObservation>& a, const std::vector<ObstacleObservation>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].region, b[k].region);
    EXPECT_EQ(a[k].centre_px, b[k].centre_px);
    EXPECT_EQ(a[k].semi_major_px, b[k].semi_major_px);
    EXPECT_EQ(a[k].angle_rad, b[k].angle_rad);
    EXPECT_EQ(a[k].centre_m, b[k].centre_m);
    EXPECT_EQ(a[k].semi_axes_m, b[k].semi_axes_m);
    EXPECT_EQ(a[k].axes, b[k].axes);
    EXPECT_EQ(a[k].centre_cov, b[k].centre_cov);
    EXPECT_EQ(a[k].mean_intensity, b[k].mean_intensity);
    EXPECT_EQ(a[k].boundary_disparity_var, b[k].boundary_disparity_var);
    EXPECT_EQ(a[k].boundary_points, b[k].boundary_points);
  }
}

TEST(SegmentObstacles, SameResultForOneAndTwoThreadsAndReusedScratch) {
  const auto f = detect_test::box_frame({{0.3, 0.1, 4, 1, 1, 190}, {-2.2, -0.6, 8, 1.6, 1.2, 60}});
  const auto other = detect_test::box_frame({{-0.5, 0.4, 3, 0.6, 1.5, 220}}, 15, 0.3, 640, 480, 11);
  const SegmentObstaclesOptions o;
  SegmentScratch s1, s2;
  std::vector<ObstacleObservation> a, b, c;
  run_with_threads(1, [&] { a = segment_obstacles(f.image, f.disparity, f.cam, o, s1); });
  run_with_threads(2, [&] { b = segment_obstacles(f.image, f.disparity, f.cam, o, s2); });
  EXPECT_EQ(a.size(), 2u);
  expect_same(a, b);
  EXPECT_EQ(s1.segmentation.label, s2.segmentation.label);
  // Another frame through the same scratch, then the first again.
  const auto a_other = segment_obstacles(other.image, other.disparity, other.cam, o, s1);
  EXPECT_EQ(a_other.size(), 1u);
  run_with_threads(2, [&] { c = segment_obstacles(f.image, f.disparity, f.cam, o, s1); });
  expect_same(a, c);
}

TEST(SegmentObstacles, HeadingPointOffCentre) {
  // The fovea on the box (heading point at its image centre): same obstacle.
  const Box box{0.3, 0.1, 4.0, 1.0, 1.0, 190};
  const auto f = detect_test::box_frame({box});
  SegmentObstaclesOptions o;
  o.fovea.centre_x = 349.5, o.fovea.centre_y = 249.5;
  SegmentScratch s;
  const auto obs = segment_obstacles(f.image, f.disparity, f.cam, o, s);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_NEAR(obs[0].centre_m[2], box.z, 0.1);
  EXPECT_NEAR(obs[0].centre_m[0], box.x, 0.05);
  EXPECT_NEAR(obs[0].centre_m[1], box.y, 0.05);
}

TEST(SegmentObstacles, BoxOnATiltedBackgroundAgainstItsPlane) {
  // The background's disparity grows from 4 px at the top row to 28 px at the
  // bottom (a plane); the box (32 px) stands out of it. Against the plane the
  // box is the one obstacle; against a constant reference the near part of the
  // background leans foreground as well and is what the first cut takes.
  const Box box{0.2, 0.1, 2.5, 0.5, 0.5, 190};
  const auto f = detect_test::box_frame({box}, 5, 0.25, 640, 480, 7, 0.05);
  SegmentScratch s;
  const auto obs = segment_obstacles(f.image, f.disparity, f.cam, SegmentObstaclesOptions{}, s);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_NEAR(obs[0].centre_m[2], box.z, 0.1);
  EXPECT_NEAR(obs[0].centre_m[0], box.x, 0.05);
  SegmentObstaclesOptions flat;
  flat.affinity.plane_reference = false;
  flat.segment.max_regions = 2;
  const auto flat_obs = segment_obstacles(f.image, f.disparity, f.cam, flat, s);
  EXPECT_TRUE(flat_obs.empty() || std::abs(flat_obs[0].centre_m[0] - box.x) > 0.2);
}

TEST(SegmentObstacles, OptionsDeclareDottedKeys) {
  OptionSet set;
  declare_options(set, "", SegmentObstaclesOptions{});
  for (const char* key : {"fovea.rings", "fovea.centre_x", "affinity.disparity_sigma", "affinity.reference_quantile",
                          "segment.max_regions", "region.max_boundary_var_px2", "region.sigma_d_px"})
    EXPECT_NE(set.find(key), nullptr) << key;
  set.apply_assignment("segment.max_regions=3", "test");
  set.apply_assignment("fovea.rings=12", "test");
  const auto o = load_options<SegmentObstaclesOptions>(set, "");
  EXPECT_EQ(o.segment.max_regions, 3);
  EXPECT_EQ(o.fovea.rings, 12);
  EXPECT_TRUE(o.violations().empty());
}

TEST(SegmentObstacles, BadOptionsGiveOneMessageNamingKeysAndValues) {
  const auto f = detect_test::box_frame({}, 20, 0.25, 64, 48);
  SegmentObstaclesOptions o;
  o.fovea.sectors = 2, o.segment.min_region_nodes = 0, o.region.max_boundary_var_px2 = -3;
  stereo::StereoGeometry cam = f.cam;
  cam.baseline_m = 0;
  SegmentScratch s;
  try {
    segment_obstacles(f.image, f.disparity, cam, o, s);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    for (const char* part : {"fovea.sectors = 2", "segment.min_region_nodes = 0", "region.max_boundary_var_px2 = -3",
                             "geometry.baseline_m = 0"})
      EXPECT_NE(m.find(part), std::string::npos) << part << " in " << m;
  }
}

}  // namespace
}  // namespace noctua::detect
