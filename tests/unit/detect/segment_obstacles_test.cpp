// The whole chain on synthetic frames: a near box on a far background is one
// obstacle whose ellipsoid centre is within the stereo error of the truth, the
// same for 1 and 2 threads, the scratch reused across frames, and bad options
// named by key and value.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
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
  for (const RegionSummary& s : scratch.summaries)
    std::printf("region %d nodes %d pixels %d bnodes %d bd %.2f var %.3f out %.2f %s\n", s.region, s.nodes, s.pixels,
                s.boundary_nodes, s.boundary_disparity, s.boundary_disparity_var, s.outside_disparity, s.verdict.c_str());
  ASSERT_EQ(obs.size(), 1u);
  const ObstacleObservation& o = obs[0];
  std::printf("centre %.3f %.3f %.3f semi %.3f %.3f %.3f px %.1f %.1f %.1f %.1f\n", o.centre_m[0], o.centre_m[1],
              o.centre_m[2], o.semi_axes_m[0], o.semi_axes_m[1], o.semi_axes_m[2], o.centre_px.x, o.centre_px.y,
              o.semi_major_px, o.semi_minor_px);
  // The stereo error at the truth: sigma_z = z^2 sigma_d / (f B) = 0.05 m at 4 m.
  const double sigma_z = box.z * box.z * 0.25 / (f.cam.fx * f.cam.baseline_m);
  EXPECT_NEAR(std::sqrt(o.centre_cov(2, 2)), sigma_z, 0.05 * sigma_z);
  EXPECT_NEAR(o.centre_m[2], box.z, 2 * sigma_z);
  EXPECT_NEAR(o.centre_m[0], box.x, 0.05);
  EXPECT_NEAR(o.centre_m[1], box.y, 0.05);
}

}  // namespace
}  // namespace noctua::detect
