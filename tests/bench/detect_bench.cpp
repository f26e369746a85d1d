// The VISTA segmentation chain on one 640x480 frame (foveation + affinity +
// recursive min-cut + region obstacles, segment_obstacles with a scratch reused
// across frames, as noctua-detect runs it), paired in each iteration with
// OpenCV StereoBM (64 disparities, 9x9 blocks) on a pair of the same size: the
// stage it follows, as the same-process reference (ratio > 1: the chain costs
// less than that matcher). The frame is segment_scene's two boxes (4 m and 8 m)
// on a far textured background, the unit tests' frame. Target (issue 8): the
// chain plus tracking at >= 30 frames/s on 2 cores. BM_SegmentTrackSequence
// runs both, in frame order, on a uav-pole-like approach (a sign-like box
// ahead and a pole to the side, coming nearer at 3 m/s, 10 frames/s, over a
// ground-like background whose disparity grows towards the bottom rows; the
// poses of a camera flying forward, so the tracker works in the world frame
// with its corridor); it is held to under 33 ms per frame on 2 threads. The
// steps are timed on their own in process CPU time (1 thread) so that a loaded
// machine cannot hide their cost.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <optional>

#include <opencv2/calib3d.hpp>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "detect/obstacle_tracker.hpp"
#include "detect/segment_obstacles.hpp"
#include "segment_scene.hpp"

namespace {

using namespace noctua;

const bench::TableColumns kColumns{"stereobm_ms", "chain_ms", "stereobm_over_chain"};
constexpr double kAbsoluteTargetMs = 1000.0 / 30;
double g_two_thread_ms = -1;  // segmentation + tracking per frame, 2 threads
double g_cpu_ms[4] = {-1, -1, -1, -1};  // foveation, affinity, segmentation, regions

const detect_test::Frame& frame() {
  static const detect_test::Frame f =
      detect_test::box_frame({{0.3, 0.1, 4, 1, 1, 190}, {-2.2, -0.6, 8, 1.6, 1.2, 60}});
  return f;
}

void BM_SegmentChain(benchmark::State& state) {
  const int threads = int(state.range(0));
  const detect_test::Frame& f = frame();
  const bench::Pair pair = bench::textured_pair(640, 480, 64);
  auto bm = cv::StereoBM::create(64, 9);
  cv::Mat bm_out;
  detect::SegmentScratch scratch;
  const detect::SegmentObstaclesOptions o;
  size_t obstacles = 0;
  bench::paired_medians(
      state, kColumns,
      [&] {
        cv::setNumThreads(threads);
        bm->compute(pair.left, pair.right, bm_out);
        cv::setNumThreads(-1);
      },
      [&] { run_with_threads(threads, [&] { obstacles = detect::segment_obstacles(f.image, f.disparity, f.cam, o, scratch).size(); }); });
  state.counters["obstacles"] = double(obstacles);
}

BENCHMARK(BM_SegmentChain)->Arg(1)->Arg(2)->ArgName("threads")->Iterations(40)->UseManualTime()->Unit(benchmark::kMillisecond);

// The approach: frame k has the camera 0.3 k m further along world +x (3 m/s
// at 10 frames/s), the sign-like box (1.5 x 1.2 m, 0.5 m above the path, from
// 16 m to 4.3 m) and a pole (0.4 x 6 m, 3 m to the side, 4 m behind it) that
// much nearer: near enough for this rig (f B = 80 px m) that the segmentation
// finds both and the tracker carries tracks and hypotheses (counters) through
// the sequence. Camera: x right, y down, z forward = world (-y, -z, +x), 5 m up.
constexpr int kSequenceFrames = 40;
const std::vector<detect_test::Frame>& sequence() {
  static const std::vector<detect_test::Frame> frames = [] {
    std::vector<detect_test::Frame> v;
    for (int k = 0; k < kSequenceFrames; ++k) {
      const double ahead = 16 - 0.3 * k;
      v.push_back(detect_test::box_frame({{0.2, -0.5, ahead, 1.5, 1.2, 200}, {-3, 0, ahead + 4, 0.4, 6, 70}}, 60, 0.25,
                                         640, 480, 7 + uint64_t(k), 0.02));
    }
    return v;
  }();
  return frames;
}

Rigid world_from_camera(int k) {
  Rigid p;
  p.R = cv::Matx33d(0, 0, 1, -1, 0, 0, 0, -1, 0);
  p.t = cv::Vec3d(0.3 * k, 0, 5);
  return p;
}

void BM_SegmentTrackSequence(benchmark::State& state) {
  const int threads = int(state.range(0));
  const auto& frames = sequence();
  const bench::Pair pair = bench::textured_pair(640, 480, 64);
  auto bm = cv::StereoBM::create(64, 9);
  cv::Mat bm_out;
  detect::SegmentScratch scratch;
  const detect::SegmentObstaclesOptions o;
  const detect::TrackerOptions track;
  const detect::CorridorOptions corridor;
  std::optional<detect::ObstacleTracker> tracker;
  int k = 0;
  size_t tracks = 0, hypotheses = 0;
  bench::paired_medians(
      state, kColumns,  // chain_ms: segmentation + tracking here
      [&] {
        cv::setNumThreads(threads);
        bm->compute(pair.left, pair.right, bm_out);
        cv::setNumThreads(-1);
      },
      [&] {
        // A new tracker at the start of each pass over the sequence (the frames
        // jump back), built outside the frame's work as noctua-detect does.
        if (k == 0) tracker.emplace(track, corridor);
        run_with_threads(threads, [&] {
          const detect::TrackerFrame out =
              tracker->update(detect::segment_obstacles(frames[size_t(k)].image, frames[size_t(k)].disparity,
                                                        frames[size_t(k)].cam, o, scratch),
                              0.1 * k, world_from_camera(k));
          tracks += out.tracks.size();
          hypotheses += size_t(std::count_if(out.tracks.begin(), out.tracks.end(),
                                            [](const detect::Track& t) { return t.is_hypothesis; }));
        });
        k = (k + 1) % kSequenceFrames;
      });
  // Per frame, averaged over every call (the untimed first one included).
  state.counters["tracks"] = double(tracks) / double(state.iterations() + 1);
  state.counters["hypotheses"] = double(hypotheses) / double(state.iterations() + 1);
  if (threads == 2) g_two_thread_ms = state.counters["chain_ms"];
}

BENCHMARK(BM_SegmentTrackSequence)->Arg(1)->Arg(2)->ArgName("threads")->Iterations(kSequenceFrames)->UseManualTime()->Unit(benchmark::kMillisecond);

// Each step on its own, one thread, process CPU time: what a frame costs on an idle core.
void BM_SegmentStepsCpu(benchmark::State& state) {
  const detect_test::Frame& f = frame();
  const detect::SegmentObstaclesOptions o;
  detect::SegmentScratch s;
  detect::segment_obstacles(f.image, f.disparity, f.cam, o, s);  // builds the geometry, touches the buffers
  double t[4] = {0, 0, 0, 0};
  for (auto _ : state) {
    run_with_threads(1, [&] {
      const double c0 = noctua::bench::cpu_seconds();
      s.foveation->foveate(f.image, f.disparity, s.nodes);
      const double c1 = noctua::bench::cpu_seconds();
      detect::edge_weights(s.nodes, s.foveation->edges(), o.affinity, s.weights);
      const double c2 = noctua::bench::cpu_seconds();
      detect::segment_nodes(*s.foveation, s.nodes, s.weights, o.affinity, o.segment, s.segmentation_scratch, s.segmentation);
      const double c3 = noctua::bench::cpu_seconds();
      detect::region_obstacles(*s.foveation, s.nodes, s.segmentation, f.disparity, f.cam, o.region,
                               s.region_scratch, &s.summaries);
      const double c4 = noctua::bench::cpu_seconds();
      t[0] += c1 - c0, t[1] += c2 - c1, t[2] += c3 - c2, t[3] += c4 - c3;
      state.SetIterationTime(c4 - c0);
    });
  }
  const double n = double(state.iterations());
  for (int k = 0; k < 4; ++k) g_cpu_ms[k] = 1000 * t[k] / n;
  state.counters["chain_ms"] = g_cpu_ms[0] + g_cpu_ms[1] + g_cpu_ms[2] + g_cpu_ms[3];
}

BENCHMARK(BM_SegmentStepsCpu)->Iterations(40)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  int code = bench::run_with_table(argc, argv, kColumns, {});
  if (g_cpu_ms[0] >= 0)
    std::printf("cpu per frame, 1 thread: foveation %.2f ms + affinity %.2f ms + min-cut %.2f ms + regions %.2f ms\n",
                g_cpu_ms[0], g_cpu_ms[1], g_cpu_ms[2], g_cpu_ms[3]);
  if (g_two_thread_ms >= 0) {
    const bool met = g_two_thread_ms < kAbsoluteTargetMs;
    std::printf("absolute: segmentation + tracking of a 640x480 frame on 2 threads %.2f ms = %.0f frames/s "
                "(target < %.1f ms, 30 frames/s): %s\n",
                g_two_thread_ms, 1000 / g_two_thread_ms, kAbsoluteTargetMs, met ? "yes" : "NO");
    const char* no_fail = std::getenv("NOCTUA_BENCH_NO_FAIL");
    if (!met && !(no_fail && std::string(no_fail) == "1")) code = 1;
  }
  return code;
}
