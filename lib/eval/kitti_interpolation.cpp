#include "eval/kitti_interpolation.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace noctua::eval {

namespace {

bool valid(float d) { return std::isfinite(d); }

void fill_row(float* row, int width) {
  // Pass 1: a run is only filled once its right end is seen, so a run that
  // reaches the right border is never filled here; u1 > 0 excludes the left one.
  int count = 0;
  for (int u = 0; u < width; ++u) {
    if (!valid(row[u])) {
      ++count;
      continue;
    }
    if (count > 0) {
      const int u1 = u - count;
      if (u1 > 0) {
        const float d = std::min(row[u1 - 1], row[u]);
        std::fill(row + u1, row + u, d);
      }
    }
    count = 0;
  }

  // Pass 2: left and right extrapolation.
  int first = 0;
  while (first < width && !valid(row[first])) ++first;
  if (first == width) return;  // no valid pixel: left for the column pass
  std::fill(row, row + first, row[first]);
  int last = width - 1;
  while (!valid(row[last])) --last;
  std::fill(row + last + 1, row + width, row[last]);
}

}  // namespace

cv::Mat kitti_interpolate_background(const cv::Mat& disp) {
  if (disp.empty()) throw_usage("kitti_interpolation", "", "disp", "empty", "image is empty");
  if (disp.type() != CV_32FC1) {
    throw_usage("kitti_interpolation", "", "disp.type", std::to_string(disp.type()),
                "disparity must be CV_32FC1");
  }
  cv::Mat out = disp.clone();  // clone() is continuous even when disp is a view
  const int w = out.cols;
  const int h = out.rows;
  for (int v = 0; v < h; ++v) fill_row(out.ptr<float>(v), w);

  // Pass 3: after pass 2 each row is either fully valid or fully invalid, so the
  // first/last valid pixel of a column is the same row for every column; the
  // per-column loop is kept anyway so that the code reads like the definition.
  for (int u = 0; u < w; ++u) {
    int first = 0;
    while (first < h && !valid(out.at<float>(first, u))) ++first;
    if (first == h) continue;
    const float top = out.at<float>(first, u);
    for (int v = 0; v < first; ++v) out.at<float>(v, u) = top;
    int last = h - 1;
    while (!valid(out.at<float>(last, u))) --last;
    const float bottom = out.at<float>(last, u);
    for (int v = last + 1; v < h; ++v) out.at<float>(v, u) = bottom;
  }
  return out;
}

}  // namespace noctua::eval
