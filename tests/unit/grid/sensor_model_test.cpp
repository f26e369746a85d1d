// Log-odds, the inverse sensor model and the per-frame update codes.
#include "grid/sensor_model.hpp"

#include <gtest/gtest.h>

namespace {

using noctua::grid::logit;
using noctua::grid::SensorModel;
using noctua::grid::UpdateCodec;

TEST(SensorModel, DepthSigmaIsQuadraticInRange) {
  // Z^2 sigma_d / (f B): 10 m, 0.25 px, 764.7 px, 0.75 m.
  EXPECT_NEAR(noctua::grid::depth_sigma(10, 0.25, 764.7, 0.75), 100 * 0.25 / (764.7 * 0.75), 1e-12);
  EXPECT_NEAR(noctua::grid::depth_sigma(20, 0.25, 764.7, 0.75) / noctua::grid::depth_sigma(10, 0.25, 764.7, 0.75), 4,
              1e-12);
}

TEST(SensorModel, ProfileAlongTheRay) {
  const SensorModel m;  // hit 0.7, miss 0.4, 2 sigmas
  const double lh = logit(0.7), lm = logit(0.4), r = 10, s = 0.1;
  EXPECT_DOUBLE_EQ(m.update(9.95, 10.05, r, s), lh);        // holds the measurement
  EXPECT_DOUBLE_EQ(m.update(9.0, 9.1, r, s), lm);           // well in front: free
  EXPECT_DOUBLE_EQ(m.update(10.3, 10.4, r, s), 0.0);        // beyond the hit region: nothing
  const double front1 = m.update(9.8, 9.9, r, s), front2 = m.update(9.7, 9.8, r, s);
  EXPECT_GT(front1, front2);  // rises toward the measurement
  EXPECT_GT(front2, lm);
  EXPECT_NEAR(front1, lm + (lh - lm) * std::exp(-0.5), 1e-12);  // 1 sigma in front
  const double behind = m.update(10.1, 10.2, r, s);
  EXPECT_NEAR(behind, lh * std::exp(-0.5), 1e-12);               // 1 sigma behind: decays, never free
  EXPECT_GT(behind, 0);
  // s = 0 is the point model: free up to the voxel with the point, nothing after.
  EXPECT_DOUBLE_EQ(m.update(9.8, 9.9, r, 0), lm);
  EXPECT_DOUBLE_EQ(m.update(9.9, 10.0, r, 0), lh);
  EXPECT_DOUBLE_EQ(m.update(10.0, 10.1, r, 0), lh);  // r on the face: both voxels hold it
}

TEST(SensorModel, CodecEndsAreExact) {
  const SensorModel m;
  const UpdateCodec c(m);
  EXPECT_EQ(c.encode(logit(0.4)), 1);
  EXPECT_EQ(c.encode(logit(0.7)), 255);
  EXPECT_EQ(c.decode(1), float(logit(0.4)));
  EXPECT_EQ(c.decode(255), float(logit(0.7)));
  EXPECT_EQ(c.decode(0), 0.f);
  // Larger updates get larger codes (the per-frame maximum relies on it).
  EXPECT_LT(c.encode(-0.1), c.encode(0.1));
  EXPECT_NEAR(c.decode(c.encode(0.3)), 0.3, (logit(0.7) - logit(0.4)) / 254);
  EXPECT_FLOAT_EQ(c.clamp_lo(), float(logit(0.12)));
  EXPECT_FLOAT_EQ(c.clamp_hi(), float(logit(0.97)));
}

TEST(SensorModel, ViolationsNameKeyAndValue) {
  SensorModel m;
  m.prob_hit = 0.4;
  m.clamp_min = 0.5;
  const auto v = m.violations("occupancy.");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], "occupancy.prob_hit = 0.4: must be in (0.5, 1)");
  EXPECT_EQ(v[1], "occupancy.clamp_min = 0.5: must be in (0, prob_miss)");
  EXPECT_TRUE(SensorModel().violations("x.").empty());
}

}  // namespace
