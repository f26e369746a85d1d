// Local correlation matchers against OpenCV StereoBM (9x9 SAD, xsobel prefilter,
// LR check off as in OpenCV's default) on the same images with the same threads:
// sad5 (11x7 five-window SAD with its 1 px LR check) and plain sad 11x7, at each
// size x disparities x threads. Both run back to back per iteration; the figures
// are medians: "bm_ms", "ours_ms", "bm_over_ours" (> 1: ours is faster).
// "peak_MB" is local_match_peak_bytes (the output map and every worker's
// scratch, an upper bound), "rss_MB" the process's peak resident set so far.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include "bench_support.hpp"
#include "bench_table.hpp"
#include "core/parallel.hpp"
#include "stereo/local_matcher.hpp"

namespace {

using noctua::stereo::DisparityRange;
using noctua::stereo::LocalMatcherOptions;

const noctua::bench::TableColumns kColumns{"bm_ms", "ours_ms", "bm_over_ours"};

void run_local(benchmark::State& state, bool five) {
  const int cols = state.range(0), rows = state.range(1), ndisp = state.range(2), threads = state.range(3);
  const auto p = noctua::bench::textured_pair(cols, rows, ndisp);
  auto bm = cv::StereoBM::create(ndisp, 9);
  LocalMatcherOptions o;  // 11 x 7, LR check 1 px, equiangular subpixel
  const DisparityRange range{0, ndisp - 1};
  noctua::stereo::MatchResult ours;  // reused across frames, as OpenCV reuses its output
  noctua::bench::paired_vs_opencv(state, kColumns, threads, *bm, p, [&] {
    noctua::stereo::local_match(p.left, p.right, range, o, five, ours, false);
  });
  state.counters["peak_MB"] =
      noctua::stereo::local_match_peak_bytes(p.left.size(), p.left.type(), range, o, five, false, threads) / 1048576.0;
}

void BM_Sad5VsBM(benchmark::State& state) { run_local(state, true); }
void BM_SadVsBM(benchmark::State& state) { run_local(state, false); }

void sweep(benchmark::internal::Benchmark* b) {
  b->ArgNames({"cols", "rows", "ndisp", "threads"});
  for (auto [c, r, d] : {std::tuple{640, 512, 64}, {320, 256, 32}, {640, 480, 128}, {1280, 720, 128}})
    for (int t : {1, 2}) b->Args({c, r, d, t});
  b->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(0.3);
}

BENCHMARK(BM_Sad5VsBM)->Apply(sweep);
BENCHMARK(BM_SadVsBM)->Apply(sweep);

}  // namespace

// Target (issue 3): sad5 11x7 with LR check at 640 x 512 / 64 disparities at
// least 3x faster than StereoBM 9x9, with the same threads.
int main(int argc, char** argv) {
  return noctua::bench::run_with_table(argc, argv, kColumns, {{"Sad5VsBM/cols:640/rows:512/ndisp:64/", 3.0}});
}
