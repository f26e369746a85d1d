#include "eval/timing_summary.hpp"

#include <algorithm>
#include <cmath>

namespace noctua::eval {

TimingSummary summarize_timings(std::vector<double> samples) {
  samples.erase(std::remove_if(samples.begin(), samples.end(), [](double v) { return !std::isfinite(v); }),
                samples.end());
  TimingSummary s;
  s.n = samples.size();
  if (samples.empty()) {
    s.median = s.p95 = std::nan("");
    return s;
  }
  std::sort(samples.begin(), samples.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q / 100.0 * double(samples.size())));
    return samples[std::max<std::size_t>(k, 1) - 1];
  };
  s.median = rank(50), s.p95 = rank(95);
  for (double v : samples) s.total += v;
  return s;
}

double frames_per_second(std::size_t frames, double wall_seconds, double median_ms) {
  if (frames > 0 && std::isfinite(wall_seconds) && wall_seconds > 0) return double(frames) / wall_seconds;
  if (std::isfinite(median_ms) && median_ms > 0) return 1000.0 / median_ms;
  return std::nan("");
}

}  // namespace noctua::eval
