// Region statistics and verdicts on a fixed segmentation of a near box: the
// edge-consistency check rejects a box whose boundary disparities scatter,
// ignores its interior, and the other verdicts (background, not nearer, no
// boundary disparity) each have their case, with outside nodes without
// disparity left out or (missing_outside_far) counted as far; the image ellipse and the 3D
// ellipsoid of a box of known size.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "detect/segment_obstacles.hpp"
#include "segment_scene.hpp"

namespace noctua::detect {
namespace {

using detect_test::Box;

const Box kBox{0.3, 0.1, 4.0, 1.0, 1.0, 190};

// The box frame, its segmentation by the whole chain, and which nodes of the
// box's region lie on its boundary (the definition of region_obstacles.hpp).
struct Fixture {
  detect_test::Frame frame = detect_test::box_frame({kBox});
  SegmentScratch chain;
  int box_region = -1;
  std::vector<char> boundary;
  Fixture() {
    segment_obstacles(frame.image, frame.disparity, frame.cam, SegmentObstaclesOptions{}, chain);
    for (const RegionSummary& s : chain.summaries)
      if (s.verdict == "obstacle") box_region = s.region;
    const auto& lab = chain.segmentation.label;
    boundary.assign(lab.size(), 0);
    for (const auto& [i, j] : chain.foveation->edges())
      if (lab[size_t(i)] != lab[size_t(j)]) {
        if (lab[size_t(i)] == box_region) boundary[size_t(i)] = 1;
        if (lab[size_t(j)] == box_region) boundary[size_t(j)] = 1;
      }
  }
  // The disparity with `offset(node)` added to every pixel of the box region's
  // nodes for which `pick(node)` holds.
  template <class Pick, class Offset>
  cv::Mat perturbed(Pick pick, Offset offset) const {
    cv::Mat d = frame.disparity.clone();
    const Foveation& f = *chain.foveation;
    for (int n = 0; n < f.nodes(); ++n) {
      if (chain.segmentation.label[size_t(n)] != box_region || !pick(n)) continue;
      const float off = float(offset(n));
      for (int k = 0; k < f.pixel_count(n); ++k) d.at<float>(f.pixels(n)[k] / d.cols, f.pixels(n)[k] % d.cols) += off;
    }
    return d;
  }
  std::vector<ObstacleObservation> obstacles(const cv::Mat& disparity, const RegionOptions& o,
                                             std::vector<RegionSummary>& sums) const {
    FoveatedNodes nodes;
    chain.foveation->foveate(frame.image, disparity, nodes);
    RegionScratch rs;
    return region_obstacles(*chain.foveation, nodes, chain.segmentation, disparity, frame.cam, o, rs, &sums);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

TEST(RegionObstacles, NoisyBoundaryFailsTheEdgeConsistencyCheck) {
  const Fixture& fx = fixture();
  ASSERT_GE(fx.box_region, 0);
  std::vector<RegionSummary> sums;
  ASSERT_EQ(fx.obstacles(fx.frame.disparity, RegionOptions{}, sums).size(), 1u);
  const RegionSummary clean = sums[size_t(fx.box_region)];
  EXPECT_LT(clean.boundary_disparity_var, 0.05);

  // Matching errors along the outline: each boundary node off by up to 4 px.
  cv::RNG rng(3);
  std::vector<double> off(fx.boundary.size());
  for (double& o : off) o = rng.uniform(-4.0, 4.0);
  const cv::Mat noisy = fx.perturbed([&](int n) { return fx.boundary[size_t(n)] != 0; }, [&](int n) { return off[size_t(n)]; });
  EXPECT_TRUE(fx.obstacles(noisy, RegionOptions{}, sums).empty());
  const RegionSummary& bad = sums[size_t(fx.box_region)];
  EXPECT_EQ(bad.verdict, "inconsistent_edge");
  EXPECT_GT(bad.boundary_disparity_var, RegionOptions{}.max_boundary_var_px2);
  // The threshold is what rejects it.
  RegionOptions lax;
  lax.max_boundary_var_px2 = bad.boundary_disparity_var * 1.01;
  EXPECT_EQ(fx.obstacles(noisy, lax, sums).size(), 1u);
}

TEST(RegionObstacles, InteriorDisparityIsIgnored) {
  const Fixture& fx = fixture();
  std::vector<RegionSummary> sums;
  const auto clean = fx.obstacles(fx.frame.disparity, RegionOptions{}, sums);
  ASSERT_EQ(clean.size(), 1u);
  int interior = 0;
  for (size_t n = 0; n < fx.boundary.size(); ++n)
    interior += fx.chain.segmentation.label[n] == fx.box_region && !fx.boundary[n];
  ASSERT_GT(interior, 4);
  const cv::Mat wild = fx.perturbed([&](int n) { return !fx.boundary[size_t(n)]; }, [](int n) { return n % 2 ? 9.0 : -7.0; });
  const auto obs = fx.obstacles(wild, RegionOptions{}, sums);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_EQ(obs[0].boundary_disparity, clean[0].boundary_disparity);
  EXPECT_EQ(obs[0].boundary_disparity_var, clean[0].boundary_disparity_var);
  EXPECT_EQ(obs[0].centre_m, clean[0].centre_m);
}

TEST(RegionObstacles, BackgroundNotNearerAndMissingDisparityVerdicts) {
  const Fixture& fx = fixture();
  std::vector<RegionSummary> sums;
  fx.obstacles(fx.frame.disparity, RegionOptions{}, sums);
  ASSERT_EQ(sums.size(), 2u);
  EXPECT_EQ(sums[size_t(1 - fx.box_region)].verdict, "background");
  // The box pushed behind the background (4 -> 3 px): not in front of it.
  const cv::Mat behind = fx.perturbed([](int) { return true; }, [](int) { return 3.0 - 20.0; });
  EXPECT_TRUE(fx.obstacles(behind, RegionOptions{}, sums).empty());
  EXPECT_EQ(sums[size_t(fx.box_region)].verdict, "not_nearer");
  // ... and a contrast demanded just above the box's.
  fx.obstacles(fx.frame.disparity, RegionOptions{}, sums);
  const double contrast = sums[size_t(fx.box_region)].boundary_disparity - sums[size_t(fx.box_region)].outside_disparity;
  EXPECT_GT(contrast, 15);
  RegionOptions o;
  o.min_contrast_px = contrast - 0.01;
  EXPECT_EQ(fx.obstacles(fx.frame.disparity, o, sums).size(), 1u);
  o.min_contrast_px = contrast + 0.01;
  EXPECT_TRUE(fx.obstacles(fx.frame.disparity, o, sums).empty());
  EXPECT_EQ(sums[size_t(fx.box_region)].verdict, "not_nearer");
  // No disparity on the box at all.
  const cv::Mat none = fx.perturbed([](int) { return true; }, [](int) { return NAN; });
  EXPECT_TRUE(fx.obstacles(none, RegionOptions{}, sums).empty());
  EXPECT_EQ(sums[size_t(fx.box_region)].verdict, "no_boundary_disparity");
}

// A near box against a blank sky (no disparity around it) except for a third
// of its outside neighbours, which carry the box's own disparity (as nodes
// straddling its outline do): by default those few decide and the box is not
// nearer; with missing_outside_far the blank neighbours count as infinitely far.
TEST(RegionObstacles, MissingOutsideDisparityCountsAsFarWhenAsked) {
  const Fixture& fx = fixture();
  const Foveation& f = *fx.chain.foveation;
  const auto& lab = fx.chain.segmentation.label;
  std::vector<char> outside(lab.size(), 0);
  for (const auto& [i, j] : f.edges())
    if ((lab[size_t(i)] == fx.box_region) != (lab[size_t(j)] == fx.box_region))
      outside[size_t(lab[size_t(i)] == fx.box_region ? j : i)] = 1;
  cv::Mat d = fx.frame.disparity.clone();
  const float box_d = float(fx.frame.cam.fx * fx.frame.cam.baseline_m / kBox.z);
  int k = 0, kept = 0;
  for (int n = 0; n < f.nodes(); ++n) {
    if (lab[size_t(n)] == fx.box_region) continue;
    const bool keep = outside[size_t(n)] && k++ % 3 == 0;
    kept += keep;
    for (int p = 0; p < f.pixel_count(n); ++p)
      d.at<float>(f.pixels(n)[p] / d.cols, f.pixels(n)[p] % d.cols) = keep ? box_d : NAN;
  }
  ASSERT_GE(kept, 2);
  std::vector<RegionSummary> sums;
  EXPECT_TRUE(fx.obstacles(d, RegionOptions{}, sums).empty());
  EXPECT_EQ(sums[size_t(fx.box_region)].verdict, "not_nearer");
  EXPECT_NEAR(sums[size_t(fx.box_region)].outside_disparity, box_d, 0.01);
  RegionOptions far;
  far.missing_outside_far = true;
  EXPECT_EQ(fx.obstacles(d, far, sums).size(), 1u);
  EXPECT_EQ(sums[size_t(fx.box_region)].verdict, "obstacle");
  EXPECT_EQ(sums[size_t(fx.box_region)].outside_disparity, -fx.frame.cam.doffs);
  // With every neighbour measured the option changes nothing.
  std::vector<RegionSummary> plain;
  fx.obstacles(fx.frame.disparity, RegionOptions{}, plain);
  fx.obstacles(fx.frame.disparity, far, sums);
  EXPECT_EQ(sums[size_t(fx.box_region)].outside_disparity, plain[size_t(fx.box_region)].outside_disparity);
}

TEST(RegionObstacles, EllipseAndEllipsoidOfABox) {
  const Fixture& fx = fixture();
  std::vector<RegionSummary> sums;
  const auto obs = fx.obstacles(fx.frame.disparity, RegionOptions{}, sums);
  ASSERT_EQ(obs.size(), 1u);
  const ObstacleObservation& o = obs[0];
  // The box spans 100 x 100 px around (349.5, 249.5). Moments of a square's
  // outline of half-side a: variance 2 a^2 / 3, so semi-axes sqrt(4/3) a.
  const double a = 50, fit = std::sqrt(4.0 / 3.0) * a;
  EXPECT_NEAR(o.centre_px.x, 349.5, 5);
  EXPECT_NEAR(o.centre_px.y, 249.5, 5);
  EXPECT_NEAR(o.semi_major_px, fit, 0.1 * fit);
  EXPECT_NEAR(o.semi_minor_px, fit, 0.1 * fit);
  EXPECT_GE(o.semi_major_px, o.semi_minor_px);
  // The ellipsoid: flat along depth (the outline is at one depth), about the
  // box's half-diagonal at most across.
  EXPECT_LT(o.semi_axes_m[2], 0.1);
  EXPECT_GT(o.semi_axes_m[1], 0.45);
  EXPECT_LT(o.semi_axes_m[0], 0.75);
  EXPECT_NEAR(std::abs(o.axes(2, 2)), 1.0, 0.01);  // the thinnest axis is the viewing direction
  const cv::Matx33d I = o.axes.t() * o.axes;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(I(r, c), r == c ? 1.0 : 0.0, 1e-9);
  EXPECT_NEAR(cv::determinant(o.axes), 1.0, 1e-9);
  EXPECT_EQ(o.boundary_points, size_t(sums[size_t(fx.box_region)].boundary_pixels));  // every pixel has a disparity
  // The region follows the box at node resolution: a few percent of its pixels
  // are background (grey 110).
  EXPECT_NEAR(o.mean_intensity, 190, 6);
}

TEST(RegionObstacles, BadOptionsNameKeyAndValue) {
  const Fixture& fx = fixture();
  RegionOptions o;
  o.max_region_fraction = 2, o.sigma_d_px = -1;
  std::vector<RegionSummary> sums;
  try {
    fx.obstacles(fx.frame.disparity, o, sums);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("region.max_region_fraction = 2"), std::string::npos) << s;
    EXPECT_NE(s.find("region.sigma_d_px = -1"), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace noctua::detect
