// The recursive min-cut bipartition on synthetic frames: near boxes split off
// one region each, nothing split off a plain background, and each stopping rule
// (max regions, min region size, max cut cost) limits the splits.
#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"
#include "detect/mincut_segmentation.hpp"
#include "segment_scene.hpp"

namespace noctua::detect {
namespace {

using detect_test::Box;

struct Segmented {
  Segmentation seg;
  std::unique_ptr<Foveation> fov;
  FoveatedNodes nodes;
};

Segmented segment(const detect_test::Frame& fr, const SegmentationOptions& so) {
  Segmented r;
  r.fov = std::make_unique<Foveation>(fr.image.size(), FoveationOptions{});
  r.fov->foveate(fr.image, fr.disparity, r.nodes);
  std::vector<double> w;
  const AffinityOptions ao;
  edge_weights(r.nodes, r.fov->edges(), ao, w);
  SegmentationScratch scratch;
  segment_nodes(*r.fov, r.nodes, w, ao, so, scratch, r.seg);
  return r;
}

// Regions of the nodes whose disparity is near `d`.
std::set<int> regions_at(const Segmented& r, double d) {
  std::set<int> out;
  for (int n = 0; n < r.fov->nodes(); ++n)
    if (std::abs(r.nodes.disparity[size_t(n)] - d) < 0.5) out.insert(r.seg.label[size_t(n)]);
  return out;
}

// Two boxes: 80/4 = 20 px and 80/8 = 10 px of disparity on a 4 px background.
const detect_test::Frame& two_boxes() {
  static const auto f = detect_test::box_frame({{0.3, 0.1, 4, 1, 1, 190}, {-2.2, -0.6, 8, 1.6, 1.2, 60}});
  return f;
}

TEST(MincutSegmentation, EachNearBoxIsItsOwnRegion) {
  const Segmented r = segment(two_boxes(), SegmentationOptions{});
  EXPECT_EQ(r.seg.regions, 3);
  const auto bg = regions_at(r, 4), near = regions_at(r, 20), mid = regions_at(r, 10);
  ASSERT_EQ(bg.size(), 1u);
  ASSERT_EQ(near.size(), 1u);
  ASSERT_EQ(mid.size(), 1u);
  EXPECT_EQ(std::set<int>({*bg.begin(), *near.begin(), *mid.begin()}).size(), 3u);
  // One cut takes both (apart in the image: two parts, two regions).
  ASSERT_EQ(r.seg.split_costs.size(), 1u);
  EXPECT_LE(r.seg.split_costs[0], SegmentationOptions{}.max_cut_cost);
  for (int n = 0; n < r.fov->nodes(); ++n) EXPECT_EQ(r.seg.label[size_t(n)] < 0, r.fov->pixel_count(n) == 0);
}

TEST(MincutSegmentation, BoxInFrontOfABoxSplitsRecursively) {
  // A 0.8 m box at 4 m (20 px) in front of a 3 x 2.4 m one at 8 m (10 px): the
  // first cut takes both (one part), the second the near box out of it.
  const auto f = detect_test::box_frame({{0.2, 0.1, 4, 0.8, 0.8, 200}, {0, 0, 8, 3, 2.4, 70}});
  const Segmented r = segment(f, SegmentationOptions{});
  EXPECT_EQ(r.seg.regions, 3);
  EXPECT_EQ(r.seg.split_costs.size(), 2u);
  const auto bg = regions_at(r, 4), near = regions_at(r, 20), mid = regions_at(r, 10);
  ASSERT_EQ(near.size(), 1u);
  ASSERT_EQ(mid.size(), 1u);
  EXPECT_NE(*near.begin(), *mid.begin());
  EXPECT_EQ(bg.count(*near.begin()) + bg.count(*mid.begin()), 0u);
}

TEST(MincutSegmentation, PlainBackgroundStaysWhole) {
  const Segmented r = segment(detect_test::box_frame({}), SegmentationOptions{});
  EXPECT_EQ(r.seg.regions, 1);
}

TEST(MincutSegmentation, MaxRegionsStopsTheSplits) {
  SegmentationOptions o;
  o.max_regions = 2;
  const Segmented two = segment(two_boxes(), o);
  EXPECT_EQ(two.seg.regions, 2);
  o.max_regions = 1;
  const Segmented one = segment(two_boxes(), o);
  EXPECT_EQ(one.seg.regions, 1);
  EXPECT_TRUE(one.seg.split_costs.empty());
}

TEST(MincutSegmentation, MinRegionSizeRefusesSmallSides) {
  const Segmented r = segment(two_boxes(), SegmentationOptions{});
  int smallest = 1 << 30;
  for (int k = 0; k < r.seg.regions; ++k) {
    int n = 0;
    for (int lab : r.seg.label) n += lab == k;
    smallest = std::min(smallest, n);
  }
  SegmentationOptions o;
  o.min_region_nodes = smallest;
  EXPECT_EQ(segment(two_boxes(), o).seg.regions, 3);
  o.min_region_nodes = smallest + 1;
  EXPECT_LT(segment(two_boxes(), o).seg.regions, 3);
  o.min_region_nodes = r.fov->nodes();
  EXPECT_EQ(segment(two_boxes(), o).seg.regions, 1);
}

TEST(MincutSegmentation, MaxCutCostRefusesExpensiveSplits) {
  const Segmented r = segment(two_boxes(), SegmentationOptions{});
  ASSERT_EQ(r.seg.split_costs.size(), 1u);
  SegmentationOptions o;
  o.max_cut_cost = r.seg.split_costs[0];
  EXPECT_EQ(segment(two_boxes(), o).seg.regions, 3);
  o.max_cut_cost = r.seg.split_costs[0] * 0.999;
  EXPECT_EQ(segment(two_boxes(), o).seg.regions, 1);
}

TEST(MincutSegmentation, BadOptionsNameKeyAndValue) {
  SegmentationOptions o;
  o.max_regions = 0, o.max_cut_cost = 2;
  try {
    segment(two_boxes(), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("segment.max_regions = 0"), std::string::npos) << s;
    EXPECT_NE(s.find("segment.max_cut_cost = 2"), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace noctua::detect
