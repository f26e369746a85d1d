#pragma once
// Per-frame timing figures of a pipeline stage for the run report: median and
// 95th percentile of per-frame durations, and the frame rate they imply.
#include <string>
#include <vector>

namespace noctua::eval {

struct TimingSummary {
  std::size_t n = 0;   // number of samples
  double median = 0;   // nearest-rank 50th percentile (NaN when n == 0)
  double p95 = 0;      // nearest-rank 95th percentile (NaN when n == 0)
  double total = 0;    // sum of the samples
};

// Nearest-rank percentiles as in disparity_metrics.hpp: with the n values sorted
// ascending v_1 <= ... <= v_n, P_q = v_k with k = max(1, ceil(q/100 n)).
// Non-finite samples are left out.
TimingSummary summarize_timings(std::vector<double> samples);

// Frames per second of a stage: frames / wall seconds when the wall time is known
// (> 0; the stage's run time in run.json, threads included), else 1000 / median
// per-frame milliseconds (one thread's view). NaN when neither is known.
double frames_per_second(std::size_t frames, double wall_seconds, double median_ms);

}  // namespace noctua::eval
