// Edge weights against the formula (dead band, fall-off, the missing-disparity
// rule) and terminal links relative to the region's disparity distribution,
// against a constant and against the region's robust disparity plane.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "detect/affinity.hpp"

namespace noctua::detect {
namespace {

FoveatedNodes nodes_of(std::vector<float> intensity, std::vector<float> disparity) {
  FoveatedNodes n;
  n.intensity = std::move(intensity);
  n.disparity = std::move(disparity);
  n.valid.assign(n.intensity.size(), 1);
  return n;
}

TEST(Affinity, EdgeWeightsFollowTheFormula) {
  AffinityOptions o;
  o.intensity_alpha = 1, o.intensity_mu = 5, o.intensity_sigma = 10;
  o.disparity_alpha = 2, o.disparity_mu = 0.5, o.disparity_sigma = 1;
  // 0-1: both within the dead bands; 0-2: intensity 25 apart, disparity 3.5
  // apart; 0-3: node 3 has no disparity.
  const auto n = nodes_of({100, 104, 125, 125}, {10, 9.6f, 13.5f, NAN});
  std::vector<double> w;
  edge_weights(n, {{0, 1}, {0, 2}, {0, 3}}, o, w);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_DOUBLE_EQ(w[0], 3.0);
  const double wi = std::exp(-(20.0 * 20.0) / (2 * 100.0)), wd = 2 * std::exp(-(3.0 * 3.0) / 2.0);
  EXPECT_NEAR(w[1], wi + wd, 1e-12);
  // Disparity term dropped, intensity term renormalised to alpha_I + alpha_D.
  EXPECT_NEAR(w[2], 3.0 * wi, 1e-12);
  o.intensity_alpha = 0;
  edge_weights(n, {{0, 3}}, o, w);
  EXPECT_EQ(w[0], 0.0);
}

TEST(Affinity, TerminalLinksLeanNearToSourceAndFarToSink) {
  AffinityOptions o;
  o.terminal_weight = 2, o.contrast_full = 3, o.min_spread_px = 0.5, o.reference_quantile = 0.5;
  o.plane_reference = false;
  // Reference the median (5.0). A far background (d ~ 5, spread 1.4826 * 0.1 <
  // min_spread: 0.5), one node
  // half-way to full contrast, one near node, one without disparity.
  std::vector<float> d = {5.0f, 5.1f, 4.9f, 5.0f, 5.1f, 4.9f, 5.0f, 5.375f, 12.0f, NAN, 3.0f};
  const auto n = nodes_of(std::vector<float>(d.size(), 100), d);
  std::vector<int> members;
  for (int k = 0; k < int(d.size()); ++k) members.push_back(k);
  std::vector<double> src, snk;
  TerminalScratch scratch;
  const std::vector<cv::Point2f> centres(d.size(), cv::Point2f(0, 0));
  terminal_links(n, centres, members, o, src, snk, scratch);
  const double cap = 2 * (o.intensity_alpha + o.disparity_alpha);
  EXPECT_DOUBLE_EQ(snk[0], cap);  // at the median: full background
  EXPECT_DOUBLE_EQ(src[0], 0);
  EXPECT_DOUBLE_EQ(snk[10], cap);  // farther than the median
  EXPECT_NEAR(snk[7], cap * 0.5, 1e-6);  // 0.75 spreads nearer: half-way from full background to neutral
  EXPECT_EQ(src[7], 0);
  EXPECT_DOUBLE_EQ(src[8], cap);  // 14 spreads nearer: full foreground
  EXPECT_DOUBLE_EQ(snk[8], 0);
  EXPECT_EQ(src[9], 0);  // no disparity: no terminal link
  EXPECT_EQ(snk[9], 0);
  // The lower quartile as the reference: 4.9 (the 3rd of 10 values), so the
  // node at 5.0 is 0.1 px = 0.2 spreads nearer.
  o.reference_quantile = 0.25;
  terminal_links(n, centres, members, o, src, snk, scratch);
  EXPECT_NEAR(snk[0], cap * (1 - 2 * 0.2 / 3), 1e-5);
  EXPECT_DOUBLE_EQ(snk[2], cap);
  // Only the region's own nodes set the reference: the near node alone is at
  // its own median, so it leans to the background.
  terminal_links(n, centres, {8}, o, src, snk, scratch);
  EXPECT_DOUBLE_EQ(snk[0], cap);
}

TEST(Affinity, PlaneReferenceFollowsATiltedBackground) {
  // 10 x 10 nodes on the plane d = 2 + 0.02 u + 0.05 v (u, v up to 450 px: 2..33
  // px), three of them 4 px nearer than the plane at their pixels.
  std::vector<float> d;
  std::vector<cv::Point2f> centres;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) {
      centres.emplace_back(50.f * i, 50.f * j);
      d.push_back(float(2 + 0.02 * 50 * i + 0.05 * 50 * j));
    }
  for (int k : {33, 34, 77}) d[size_t(k)] += 4;
  const auto n = nodes_of(std::vector<float>(d.size(), 100), d);
  std::vector<int> members(d.size());
  for (int k = 0; k < int(d.size()); ++k) members[size_t(k)] = k;
  AffinityOptions o;
  std::vector<double> src, snk;
  TerminalScratch scratch;
  terminal_links(n, centres, members, o, src, snk, scratch);
  const double cap = o.terminal_weight * (o.intensity_alpha + o.disparity_alpha);
  for (int k = 0; k < int(d.size()); ++k) {
    const bool near = k == 33 || k == 34 || k == 77;
    EXPECT_NEAR(src[size_t(k)], near ? cap : 0.0, 1e-6) << k;
    EXPECT_NEAR(snk[size_t(k)], near ? 0.0 : cap, 1e-6) << k;
  }
  // Without the plane the bottom rows (nearest ground) lean foreground instead.
  o.plane_reference = false;
  terminal_links(n, centres, members, o, src, snk, scratch);
  EXPECT_GT(src[95], 0);
  EXPECT_EQ(src[33], 0);
}

TEST(Affinity, BadOptionsNameKeyAndValue) {
  AffinityOptions o;
  o.intensity_alpha = 0, o.disparity_alpha = 0, o.disparity_sigma = 0;
  const auto v = o.violations();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].rfind("affinity.disparity_sigma = 0: ", 0), 0u) << v[0];
  EXPECT_EQ(v[1].rfind("affinity.disparity_alpha = 0: ", 0), 0u) << v[1];
  EXPECT_TRUE(AffinityOptions{}.violations().empty());
}

}  // namespace
}  // namespace noctua::detect
