// The per-frame map update of one 512x384 frame: the terrain insertion
// (elevation + classes, negative obstacles included) plus the sparse-vegetation
// step noctua-grid terrain runs with it (label_vegetation_pixels on the left
// image, accumulate_vegetation into the counts; update_terrain_frame runs the
// two concurrently, as the tool does), paired in each iteration with
// the 3D occupancy insertion of the same frame (OccupancyMap, 0.1 m, 20 m: the
// other map noctua-grid builds) as the same-process reference. The frame is
// grid_scene's trail_scene (a walking rig's view of flat ground with boxes and a
// wall, every pixel a point); the left image is bench_support's random texture
// (every pixel textured: the labelling's full cost). Two such frames, the rig
// 0.1 m apart, are inserted in turn into the same map: the steady per-frame
// cost of a walking rig (about half the voxels in view get no points in a given
// frame, so the seen-through test projects them). Target (issue 7): under
// 10 ms per frame on 2 cores (LS3 reported 19 ms).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "grid/occupancy.hpp"
#include "grid/terrain_map.hpp"
#include "grid/terrain_update.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"
#include "grid_scene.hpp"

namespace {

const noctua::bench::TableColumns kColumns{"occupancy_ms", "update_ms", "occupancy_over_update"};
constexpr double kAbsoluteTargetMs = 10;
double g_two_thread_ms = -1, g_cpu_terrain_ms = -1, g_cpu_vegetation_ms = -1;

// One frame's update state: the terrain map, the vegetation counts over the
// camera's reach (max range 8 m ahead, at the map's resolution) and the reused
// label buffers, as noctua-grid terrain holds them.
struct Update {
  const std::vector<noctua::grid_test::Scene>& frames;
  const cv::Mat& left;
  noctua::grid::TerrainMap terrain{noctua::grid::TerrainOptions{}};
  noctua::grid::VegetationPixelOptions vo;
  noctua::grid::VegetationCounts counts;
  cv::Mat texture, labels;
  double t = 0;
  size_t k = 0;  // frames inserted; the next one is frames[k % 2]
  Update(const std::vector<noctua::grid_test::Scene>& f, const cv::Mat& l) : frames(f), left(l) {
    counts.reset(noctua::grid::CellWindow{-1, -9, 0.1, 100, 180});
  }
  const noctua::grid_test::Scene& next() const { return frames[k % frames.size()]; }
  // Both steps as noctua-grid terrain runs them (concurrently, update_terrain_frame).
  void update() {
    const auto& s = next();
    const noctua::grid::VegetationStep veg{left, 255, vo, &texture, &labels, &counts};
    noctua::grid::update_terrain_frame(terrain, s.disparity, s.cam, s.world_from_camera, 0, t, veg);
    t += 0.1, ++k;
  }
  // The two steps on their own (terrain first: the vegetation step moves on to the next frame).
  void terrain_step() {
    const auto& s = next();
    terrain.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, t), t += 0.1;
  }
  void vegetation_step() {
    const auto& s = next();
    noctua::grid::label_vegetation_pixels(left, 255, s.disparity, s.cam, vo, texture, labels);
    noctua::grid::accumulate_vegetation(labels, s.disparity, s.cam, s.world_from_camera, counts);
    ++k;
  }
};

const std::vector<noctua::grid_test::Scene>& scene() {
  static const std::vector<noctua::grid_test::Scene> s{noctua::grid_test::trail_scene(512, 384, 0),
                                                       noctua::grid_test::trail_scene(512, 384, 0.1)};
  return s;
}
const cv::Mat& left_image() {
  static const cv::Mat l = noctua::bench::textured_pair(512, 384, 128).left;
  return l;
}

void BM_TerrainUpdate(benchmark::State& state) {
  const int threads = int(state.range(2));
  noctua::grid::OccupancyMap occ(noctua::grid::OccupancyOptions{});
  Update up(scene(), left_image());
  noctua::bench::paired_medians(
      state, kColumns,
      [&] {
        const auto& s = up.next();
        noctua::run_with_threads(threads, [&] { occ.insert_disparity(s.disparity, s.cam, s.world_from_camera); });
      },
      [&] { noctua::run_with_threads(threads, [&] { up.update(); }); });
  if (threads == 2) g_two_thread_ms = state.counters["update_ms"];
}

BENCHMARK(BM_TerrainUpdate)
    ->Args({512, 384, 1})
    ->Args({512, 384, 2})
    ->ArgNames({"cols", "rows", "threads"})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Process CPU time per frame, one thread, each step on its own.
void BM_TerrainUpdateCpu(benchmark::State& state) {
  Update up(scene(), left_image());
  noctua::run_with_threads(1, [&] { up.terrain_step(), up.vegetation_step(); });
  double terrain = 0, vegetation = 0;
  for (auto _ : state) {
    const double c0 = noctua::bench::cpu_seconds();
    noctua::run_with_threads(1, [&] { up.terrain_step(); });
    const double c1 = noctua::bench::cpu_seconds();
    noctua::run_with_threads(1, [&] { up.vegetation_step(); });
    const double c2 = noctua::bench::cpu_seconds();
    terrain += c1 - c0, vegetation += c2 - c1;
    state.SetIterationTime(c2 - c0);
  }
  // The table's update_ms column: mean CPU ms per frame (no reference in this row).
  const double n = double(state.iterations());
  g_cpu_terrain_ms = 1000 * terrain / n, g_cpu_vegetation_ms = 1000 * vegetation / n;
  state.counters["update_ms"] = g_cpu_terrain_ms + g_cpu_vegetation_ms;
}

BENCHMARK(BM_TerrainUpdateCpu)->Iterations(40)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  int code = noctua::bench::run_with_table(argc, argv, kColumns, {});
  if (g_cpu_terrain_ms >= 0)
    std::printf("cpu per frame, 1 thread: terrain %.2f ms + vegetation %.2f ms\n", g_cpu_terrain_ms,
                g_cpu_vegetation_ms);
  if (g_two_thread_ms >= 0) {
    const bool met = g_two_thread_ms < kAbsoluteTargetMs;
    std::printf("absolute: map update (terrain + vegetation) of a 512x384 frame on 2 threads %.2f ms (target < %.0f ms): %s\n",
                g_two_thread_ms, kAbsoluteTargetMs, met ? "yes" : "NO");
    const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
    if (!met && !(no_fail && std::string(no_fail) == "1")) code = 1;
  }
  return code;
}
