#pragma once
// Inputs shared by the benchmarks: the same synthetic pair for Noctua and OpenCV.
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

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

}  // namespace noctua::bench
