// update_terrain_frame: the concurrent terrain + vegetation steps give exactly
// what the two steps give one after the other, for 1 and 2 threads; missing
// vegetation buffers are a usage error.
#include <gtest/gtest.h>

#include <cstring>

#include "core/parallel.hpp"
#include "expect_error.hpp"
#include "grid/terrain_update.hpp"
#include "grid_scene.hpp"

namespace noctua::grid {
namespace {

struct Result {
  TerrainLayers layers;
  VegetationCounts counts;
  cv::Mat labels;
};

cv::Mat textured_left(cv::Size sz) {
  cv::Mat m(sz, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

const CellWindow kVegWindow{-1, -9, 0.1, 100, 180};

// Three frames of the trail scene; `together` runs update_terrain_frame, else
// the steps one after the other.
Result run_frames(bool together, int threads) {
  const grid_test::Scene s = grid_test::trail_scene(256, 192);
  const cv::Mat left = textured_left(s.disparity.size());
  TerrainMap map{TerrainOptions{}};
  Result r;
  r.counts.reset(kVegWindow);
  cv::Mat texture;
  VegetationStep veg{left, 255, VegetationPixelOptions{}, &texture, &r.labels, &r.counts};
  run_with_threads(threads, [&] {
    for (int k = 0; k < 3; ++k) {
      if (together) {
        TerrainUpdateTimes t;
        update_terrain_frame(map, s.disparity, s.cam, s.world_from_camera, 0, 0.1 * k, veg, &t);
        EXPECT_GT(t.terrain_ms, 0);
        EXPECT_GT(t.vegetation_ms, 0);
      } else {
        map.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, 0.1 * k);
        label_vegetation_pixels(left, 255, s.disparity, s.cam, veg.options, texture, r.labels);
        accumulate_vegetation(r.labels, s.disparity, s.cam, s.world_from_camera, r.counts);
      }
    }
  });
  r.layers = map.layers(map.known_extent());
  return r;
}

void expect_same(const cv::Mat& x, const cv::Mat& y) {
  ASSERT_EQ(x.size(), y.size());
  ASSERT_EQ(x.type(), y.type());
  EXPECT_EQ(0, std::memcmp(x.data, y.data, x.total() * x.elemSize()));
}

TEST(TerrainUpdate, ConcurrentStepsEqualSequentialForOneAndTwoThreads) {
  const Result ref = run_frames(false, 1);
  ASSERT_GT(cv::countNonZero(ref.counts.points), 100);
  ASSERT_GT(cv::countNonZero(ref.counts.discontinuities), 0);
  for (int threads : {1, 2}) {
    const Result r = run_frames(true, threads);
    expect_same(r.layers.elevation, ref.layers.elevation);
    expect_same(r.layers.classes, ref.layers.classes);
    expect_same(r.layers.negative_step, ref.layers.negative_step);
    expect_same(r.labels, ref.labels);
    expect_same(r.counts.points, ref.counts.points);
    expect_same(r.counts.discontinuities, ref.counts.discontinuities);
  }
}

TEST(TerrainUpdate, WithoutLeftImageOnlyTheTerrainStepRuns) {
  const grid_test::Scene s = grid_test::trail_scene(128, 96);
  TerrainMap a{TerrainOptions{}}, b{TerrainOptions{}};
  const TerrainFrameStats sa = update_terrain_frame(a, s.disparity, s.cam, s.world_from_camera, 0, 0, VegetationStep{});
  const TerrainFrameStats sb = b.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, 0);
  EXPECT_GT(sa.points, 0u);
  EXPECT_EQ(sa.points, sb.points);
  EXPECT_EQ(sa.dirty_cells, sb.dirty_cells);
}

TEST(TerrainUpdate, MissingVegetationBuffersAreAUsageError) {
  const grid_test::Scene s = grid_test::trail_scene(64, 48);
  TerrainMap map{TerrainOptions{}};
  VegetationStep veg;
  veg.left = textured_left(s.disparity.size());
  EXPECT_TRUE(test::contains(test::error_message([&] {
    update_terrain_frame(map, s.disparity, s.cam, s.world_from_camera, 0, 0, veg);
  }, ExitCode::kUsage), "texture, labels and counts"));
}

}  // namespace
}  // namespace noctua::grid
