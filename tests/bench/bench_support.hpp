#pragma once
// Inputs and helpers shared by the benchmarks: the same synthetic pair for Noctua
// and OpenCV, medians, and the process's peak memory.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <vector>

namespace noctua::bench {

struct Pair {
  cv::Mat left, right;
};

// Random texture (fixed seed), lightly smoothed, right(x) = left(x + d) with d a
// third of the range.
inline Pair textured_pair(int cols, int rows, int ndisp) {
  const int d = ndisp / 3;
  cv::Mat base(rows, cols + d, CV_8UC1);
  cv::theRNG().state = 12345;
  cv::randu(base, 0, 256);
  cv::GaussianBlur(base, base, cv::Size(3, 3), 0.8);
  return {base.colRange(0, cols).clone(), base.colRange(d, cols + d).clone()};
}

using Key = std::tuple<int, int, int, int>;  // cols, rows, ndisp, threads

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Peak resident set of the process so far [MiB].
inline double rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: KiB
}

// Process CPU time (user + system) so far [s]: what work costs on an idle core,
// which wall-clock medians cannot show on a loaded machine.
inline double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace noctua::bench
