// Semi-global matching against OpenCV StereoSGBM MODE_SGBM_3WAY (blockSize 5,
// P1 = 8 * 25, P2 = 32 * 25, the opencv-sgbm defaults) on the same images with the
// same threads (cv::setNumThreads for OpenCV, noctua::run_with_threads for ours).
// sgm runs at its defaults (census 9x7, LR check, uniqueness, parabolic sub-pixel)
// with 4 or 8 paths.
//
// Each iteration (after an untimed warm-up) runs both matchers back to back, so a shared, noisy machine slows
// both alike; the figures are medians over the iterations: "sgbm_ms", "ours_ms"
// and "sgbm_over_ours" (median of the per-iteration ratios; > 1: ours is faster).
// "peak_MB" is sgm_plan's bound on every buffer of one match, "rss_MB" the
// process's peak resident set so far (getrusage).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "stereo/sgm_matcher.hpp"

namespace {

using noctua::stereo::DisparityRange;
using noctua::stereo::SgmOptions;

const noctua::bench::TableColumns kColumns{"sgbm_ms", "ours_ms", "sgbm_over_ours"};

void BM_SgmVsSgbm3Way(benchmark::State& state) {
  const int paths = state.range(0), cols = state.range(1), rows = state.range(2), ndisp = state.range(3),
            threads = state.range(4);
  const auto p = noctua::bench::textured_pair(cols, rows, ndisp);
  auto sgbm = cv::StereoSGBM::create(0, ndisp, 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 32,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  SgmOptions o;
  o.paths = paths;
  const DisparityRange range{0, ndisp - 1};  // ndisp values, as OpenCV's numDisparities
  const auto matcher = noctua::stereo::make_sgm_matcher(o);
  const auto plan = noctua::stereo::sgm_plan(p.left.size(), range, o);
  noctua::stereo::MatchResult ours;  // reused across frames, as OpenCV reuses its output
  noctua::bench::paired_vs_opencv(state, kColumns, threads, *sgbm, p,
                                  [&] { matcher->compute(p.left, p.right, range, ours, false); });
  state.counters["peak_MB"] = plan.peak_bytes / 1048576.0;
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int paths : {4, 8})
    for (auto s : {std::tuple{640, 512, 64}, {320, 256, 32}, {640, 480, 128}, {1280, 720, 128}})
      for (int t : {1, 2}) b->Args({paths, std::get<0>(s), std::get<1>(s), std::get<2>(s), t});
  // The memory case: 8 paths at 1280 x 720 x 256 (stripes keep it within max_memory_mb).
  b->Args({8, 1280, 720, 256, 2});
  b->ArgNames({"paths", "cols", "rows", "ndisp", "threads"})->UseManualTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_SgmVsSgbm3Way)->Apply(sizes);

}  // namespace

// Targets (issue 3): at 640 x 480 / 128 disparities, 4 paths at least 1.5x faster
// than SGBM 3-way and 8 paths no slower, with the same threads.
int main(int argc, char** argv) {
  return noctua::bench::run_with_table(
      argc, argv, kColumns,
      {{"paths:4/cols:640/rows:480/ndisp:128/", 1.5}, {"paths:8/cols:640/rows:480/ndisp:128/", 1.0}});
}
