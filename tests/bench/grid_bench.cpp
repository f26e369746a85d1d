// Occupancy insertion of one 640x512 stereo frame (the road scene of the grid
// tests with its backdrop: every pixel a point, 327,680, as the issue's "about
// 330k"; 0.1 m voxels, 20 m range; the points beyond it clear up to it), Noctua against OctoMap's
// insertPointCloud on the same points, resolution and range, same process; each
// iteration times both back to back (medians). Targets (issue 7): Noctua at least
// 50x faster, and under 25 ms per frame on 2 threads. Also prints the agreement of
// their free/occupied decisions after one frame.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cstdlib>

#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "grid/occupancy.hpp"
#include "grid_scene.hpp"
#include "octomap_compare.hpp"

namespace {

const noctua::bench::TableColumns kColumns{"octomap_ms", "noctua_ms", "octomap_over_noctua"};
constexpr double kAbsoluteTargetMs = 25;
double g_two_thread_ms = -1;

const noctua::grid_test::Scene& scene() {
  static const noctua::grid_test::Scene s = noctua::grid_test::road_scene(640, 512, /*backdrop=*/true);
  return s;
}

noctua::grid::OccupancyOptions octomap_like() {
  noctua::grid::OccupancyOptions o;
  o.min_clear_m = 0;  // OctoMap clears from the sensor
  return o;
}

void BM_InsertFrame(benchmark::State& state) {
  const int threads = int(state.range(2));
  const auto& s = scene();
  const octomap::Pointcloud pc = noctua::grid_test::to_octomap(s.points);
  const auto& t = s.world_from_camera.t;
  const octomap::point3d origin{float(t[0]), float(t[1]), float(t[2])};
  octomap::OcTree tree(0.1);
  noctua::grid::OccupancyMap map(octomap_like());
  noctua::bench::paired_medians(
      state, kColumns, [&] { tree.insertPointCloud(pc, origin, 20.0); },
      [&] { noctua::run_with_threads(threads, [&] { map.insert_disparity(s.disparity, s.cam, s.world_from_camera); }); });
  state.counters["points"] = double(s.points.size());
  if (threads == 2) g_two_thread_ms = state.counters["noctua_ms"];
}

BENCHMARK(BM_InsertFrame)
    ->Args({640, 512, 1})
    ->Args({640, 512, 2})
    ->ArgNames({"cols", "rows", "threads"})
    ->Iterations(5)  // OctoMap takes about a second per frame
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void print_agreement() {
  const auto& s = scene();
  const auto& t = s.world_from_camera.t;
  octomap::OcTree tree(0.1);
  tree.insertPointCloud(noctua::grid_test::to_octomap(s.points), octomap::point3d(float(t[0]), float(t[1]), float(t[2])),
                        20.0);
  noctua::grid::OccupancyMap points(octomap_like()), stereo(octomap_like());
  points.insert_points(s.points, t);
  stereo.insert_disparity(s.disparity, s.cam, s.world_from_camera);
  for (auto [name, m] : {std::pair{"point model", &points}, std::pair{"stereo model", &stereo}}) {
    const auto a = noctua::grid_test::compare_with_octomap(*m, tree);
    std::printf("agreement with OctoMap (%s, one 640x512 frame): %.2f%% of %zu voxels known in either\n", name,
                a.percent(), a.known_either);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int code = noctua::bench::run_with_table(argc, argv, kColumns, {{"cols:640/rows:512/threads:", 50.0}});
  if (g_two_thread_ms >= 0) {
    const bool met = g_two_thread_ms < kAbsoluteTargetMs;
    std::printf("absolute: Noctua 640x512 frame on 2 threads %.2f ms (target < %.0f ms): %s\n", g_two_thread_ms,
                kAbsoluteTargetMs, met ? "yes" : "NO");
    const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
    if (!met && !(no_fail && std::string(no_fail) == "1")) code = 1;
  }
  print_agreement();
  return code;
}
