// Terrain map update (elevation + classes, negative obstacles included) of one
// 512x384 frame (grid_scene's trail_scene: a walking rig's view of flat ground
// with boxes and a wall, every pixel a point), paired in each iteration with the
// 3D occupancy insertion of the same frame (OccupancyMap, 0.1 m, 20 m: the other
// map noctua-grid builds) as the same-process reference. The frame is inserted
// again each iteration into the same map: the steady per-frame cost. Target
// (issue 7): under 10 ms per frame on 2 cores (LS3 reported 19 ms).
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cstdlib>

#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "grid/occupancy.hpp"
#include "grid/terrain_map.hpp"
#include "grid_scene.hpp"

namespace {

const noctua::bench::TableColumns kColumns{"occupancy_ms", "terrain_ms", "occupancy_over_terrain"};
constexpr double kAbsoluteTargetMs = 10;
double g_two_thread_ms = -1;

void BM_TerrainUpdate(benchmark::State& state) {
  const int threads = int(state.range(2));
  static const noctua::grid_test::Scene s = noctua::grid_test::trail_scene(512, 384);
  noctua::grid::OccupancyMap occ(noctua::grid::OccupancyOptions{});
  noctua::grid::TerrainMap terrain(noctua::grid::TerrainOptions{});
  double t = 0;
  noctua::bench::paired_medians(
      state, kColumns,
      [&] { noctua::run_with_threads(threads, [&] { occ.insert_disparity(s.disparity, s.cam, s.world_from_camera); }); },
      [&] {
        noctua::run_with_threads(threads, [&] { terrain.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, t); });
        t += 0.1;
      });
  if (threads == 2) g_two_thread_ms = state.counters["terrain_ms"];
}

BENCHMARK(BM_TerrainUpdate)
    ->Args({512, 384, 1})
    ->Args({512, 384, 2})
    ->ArgNames({"cols", "rows", "threads"})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Process CPU time (user + system) per frame, one thread: what a frame costs on
// an idle core, which the wall-clock medians above cannot show on a loaded machine.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void BM_TerrainUpdateCpu(benchmark::State& state) {
  static const noctua::grid_test::Scene s = noctua::grid_test::trail_scene(512, 384);
  noctua::grid::TerrainMap terrain(noctua::grid::TerrainOptions{});
  double t = 0;
  noctua::run_with_threads(1, [&] { terrain.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, t); });
  double total = 0;
  for (auto _ : state) {
    t += 0.1;
    const double c0 = cpu_seconds();
    noctua::run_with_threads(1, [&] { terrain.insert_disparity(s.disparity, s.cam, s.world_from_camera, 0, t); });
    const double c = cpu_seconds() - c0;
    total += c;
    state.SetIterationTime(c);
  }
  // The table's terrain_ms column: mean CPU ms per frame (no reference in this row).
  state.counters["terrain_ms"] = 1000 * total / double(state.iterations());
}

BENCHMARK(BM_TerrainUpdateCpu)->Iterations(40)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  int code = noctua::bench::run_with_table(argc, argv, kColumns, {});
  if (g_two_thread_ms >= 0) {
    const bool met = g_two_thread_ms < kAbsoluteTargetMs;
    std::printf("absolute: terrain update of a 512x384 frame on 2 threads %.2f ms (target < %.0f ms): %s\n",
                g_two_thread_ms, kAbsoluteTargetMs, met ? "yes" : "NO");
    const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
    if (!met && !(no_fail && std::string(no_fail) == "1")) code = 1;
  }
  return code;
}
