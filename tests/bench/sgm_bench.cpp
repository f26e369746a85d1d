// Semi-global matching against OpenCV StereoSGBM MODE_SGBM_3WAY (blockSize 5,
// P1 = 8 * 25, P2 = 32 * 25, the opencv-sgbm defaults), same images, same threads
// (cv::setNumThreads for OpenCV, noctua::run_with_threads for ours). BM_Sgm4 and
// BM_Sgm8 are sgm with 4 and 8 paths at their defaults (census 9x7, LR check,
// uniqueness, parabolic sub-pixel). Counters: "ms" per frame, "sgbm_over_ours"
// (> 1: ours is faster; needs the BM_OpenCvSgbm3Way case of the same size, which
// runs first), "peak_MB" (sgm_plan: every buffer of one match, an upper bound) and
// "rss_MB" (the process's peak resident set so far, getrusage).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "bench_support.hpp"
#include "core/parallel.hpp"
#include "stereo/sgm_matcher.hpp"

namespace {

using noctua::stereo::DisparityRange;
using noctua::stereo::SgmOptions;

using noctua::bench::Key;
using noctua::bench::Pair;
using noctua::bench::textured_pair;
std::map<Key, double>& sgbm_ms() {
  static std::map<Key, double> m;
  return m;
}

double rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: KiB
}

template <class F>
double time_frames(benchmark::State& state, F&& f) {
  double total = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    total += s;
  }
  return total * 1000.0 / static_cast<double>(state.iterations());
}

void BM_OpenCvSgbm3Way(benchmark::State& state) {
  const int cols = state.range(0), rows = state.range(1), ndisp = state.range(2), threads = state.range(3);
  const Pair p = textured_pair(cols, rows, ndisp);
  auto sgbm = cv::StereoSGBM::create(0, ndisp, 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 32,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat out;
  cv::setNumThreads(threads);
  const double ms = time_frames(state, [&] { sgbm->compute(p.left, p.right, out); });
  cv::setNumThreads(-1);
  sgbm_ms()[{cols, rows, ndisp, threads}] = ms;
  state.counters["ms"] = ms;
  state.counters["rss_MB"] = rss_mb();
}

void run_sgm(benchmark::State& state, int paths) {
  const int cols = state.range(0), rows = state.range(1), ndisp = state.range(2), threads = state.range(3);
  const Pair p = textured_pair(cols, rows, ndisp);
  SgmOptions o;
  o.paths = paths;
  const DisparityRange range{0, ndisp - 1};  // ndisp values, as OpenCV's numDisparities
  const auto matcher = noctua::stereo::make_sgm_matcher(o);
  const auto plan = noctua::stereo::sgm_plan(p.left.size(), range, o);
  cv::Mat out;
  const double ms = time_frames(state, [&] {
    noctua::run_with_threads(threads, [&] { out = matcher->match(p.left, p.right, range); });
  });
  state.counters["ms"] = ms;
  state.counters["peak_MB"] = plan.peak_bytes / 1048576.0;
  state.counters["stripes"] = plan.stripes;
  state.counters["rss_MB"] = rss_mb();
  const auto it = sgbm_ms().find({cols, rows, ndisp, threads});
  if (it != sgbm_ms().end()) state.counters["sgbm_over_ours"] = it->second / ms;
}

void BM_Sgm4(benchmark::State& state) { run_sgm(state, 4); }
void BM_Sgm8(benchmark::State& state) { run_sgm(state, 8); }

void sizes(benchmark::internal::Benchmark* b) {
  for (auto s : {std::tuple{640, 512, 64}, {320, 256, 32}, {640, 480, 128}, {1280, 720, 128}})
    for (int t : {1, 2}) b->Args({std::get<0>(s), std::get<1>(s), std::get<2>(s), t});
  b->ArgNames({"cols", "rows", "ndisp", "threads"})->UseManualTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_OpenCvSgbm3Way)->Apply(sizes);
BENCHMARK(BM_Sgm4)->Apply(sizes);
BENCHMARK(BM_Sgm8)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
