#include "grid/vegetation_pixels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace noctua::grid {
namespace {

const char* kVegetationStage = "vegetation";
// Fixed row chunks: the split does not depend on the thread count, and each
// chunk writes only its own rows.
constexpr int kChunkRows = 32;

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Column sums are integers for 8/16-bit input (exact, and vectorisable) and
// double for float input; a row is added or taken away without residue either
// way (integer values below 2^17 are exact in double).
template <class T>
using ColumnSum = std::conditional_t<std::is_integral_v<T>, int32_t, double>;

template <class T>
void add_row_differences(const cv::Mat& image, int y, bool add, std::vector<ColumnSum<T>>& col) {
  const T* p = image.ptr<T>(y);
  const int n = image.cols - 1;
  ColumnSum<T>* c = col.data();
  if (add)
    for (int x = 0; x < n; ++x) c[x] += ColumnSum<T>(std::abs(ColumnSum<T>(p[x + 1]) - ColumnSum<T>(p[x])));
  else
    for (int x = 0; x < n; ++x) c[x] -= ColumnSum<T>(std::abs(ColumnSum<T>(p[x + 1]) - ColumnSum<T>(p[x])));
}

template <class T>
void texture_rows(const cv::Mat& image, double scale, int ww, int wh, int y0, int y1, cv::Mat& out) {
  const int W = image.cols, H = image.rows, hw = ww / 2, hh = wh / 2;
  // Per column: sum of the differences of the window's rows (a per-thread
  // buffer reused across chunks and frames).
  thread_local std::vector<ColumnSum<T>> col;
  col.assign(size_t(W), ColumnSum<T>(0));
  // Rows y0 - hh - 1 .. y0 + hh - 1: the first step below adds y0 + hh and takes
  // y0 - hh - 1 away again, leaving row y0's window.
  for (int y = std::max(0, y0 - hh - 1); y < std::min(H, y0 + hh); ++y) add_row_differences<T>(image, y, true, col);
  for (int y = y0; y < y1; ++y) {
    if (y + hh < H) add_row_differences<T>(image, y + hh, true, col);
    if (y - hh - 1 >= 0) add_row_differences<T>(image, y - hh - 1, false, col);
    const int rows = std::min(H - 1, y + hh) - std::max(0, y - hh) + 1;
    float* o = out.ptr<float>(y);
    // int64 / double running sum over the window's columns: exact, as before.
    std::conditional_t<std::is_integral_v<T>, int64_t, double> s = 0;
    for (int x = 0; x < std::min(W, hw); ++x) s += col[size_t(x)];
    for (int x = 0; x < W; ++x) {
      if (x + hw < W) s += col[size_t(x + hw)];
      if (x - hw - 1 >= 0) s -= col[size_t(x - hw - 1)];
      const int cols = std::min(W - 1, x + hw) - std::max(0, x - hw) + 1;
      o[x] = float(double(s) * scale / double(rows * cols));
    }
  }
}

}  // namespace

std::vector<std::string> VegetationPixelOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  if (window_width < 1 || window_width % 2 == 0)
    v.push_back(p + "window_width = " + std::to_string(window_width) + ": must be odd and >= 1");
  if (window_height < 1 || window_height % 2 == 0)
    v.push_back(p + "window_height = " + std::to_string(window_height) + ": must be odd and >= 1");
  if (!(std::isfinite(min_texture) && min_texture >= 0))
    v.push_back(p + "min_texture = " + str(min_texture) + ": must be finite and >= 0");
  if (!(min_jump > 0 && min_jump < 1)) v.push_back(p + "min_jump = " + str(min_jump) + ": must be in (0, 1)");
  if (!(std::isfinite(invalid_min_texture) && invalid_min_texture >= 0))
    v.push_back(p + "invalid_min_texture = " + str(invalid_min_texture) + ": must be finite and >= 0");
  if (jump_radius_px < 1) v.push_back(p + "jump_radius_px = " + std::to_string(jump_radius_px) + ": must be >= 1");
  if (!(std::isfinite(max_range_m) && max_range_m > 0))
    v.push_back(p + "max_range_m = " + str(max_range_m) + ": must be finite and > 0");
  return v;
}

void texture_measure(const cv::Mat& image, double full_scale, int ww, int wh, cv::Mat& out) {
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F))
    throw_usage(kVegetationStage, "", "image", "type " + std::to_string(image.type()), "must be one channel 8U, 16U or 32F");
  if (!(std::isfinite(full_scale) && full_scale > 0)) throw_usage(kVegetationStage, "", "full_scale", str(full_scale), "must be > 0");
  if (ww < 1 || wh < 1 || ww % 2 == 0 || wh % 2 == 0)
    throw_usage(kVegetationStage, "", "window", std::to_string(ww) + "x" + std::to_string(wh), "sides must be odd and >= 1");
  out.create(image.size(), CV_32F);
  const double scale = 255.0 / full_scale;
  const int chunks = (image.rows + kChunkRows - 1) / kChunkRows;
  parallel_for_each_index(size_t(chunks), [&](size_t c) {
    const int y0 = int(c) * kChunkRows, y1 = std::min(image.rows, y0 + kChunkRows);
    if (image.depth() == CV_8U) texture_rows<uint8_t>(image, scale, ww, wh, y0, y1, out);
    else if (image.depth() == CV_16U) texture_rows<uint16_t>(image, scale, ww, wh, y0, y1, out);
    else texture_rows<float>(image, scale, ww, wh, y0, y1, out);
  });
}

void label_vegetation_pixels(const cv::Mat& left, double full_scale, const cv::Mat& disparity,
                             const stereo::StereoGeometry& g, const VegetationPixelOptions& o, cv::Mat& texture,
                             cv::Mat& labels) {
  throw_violations(kVegetationStage, g.violations());
  throw_violations(kVegetationStage, o.violations());
  if (disparity.type() != CV_32FC1)
    throw_usage(kVegetationStage, "", "disparity", "type " + std::to_string(disparity.type()), "must be CV_32FC1");
  if (left.size() != disparity.size())
    throw_usage(kVegetationStage, "", "left", std::to_string(left.cols) + "x" + std::to_string(left.rows),
                "differs from the disparity's " + std::to_string(disparity.cols) + "x" +
                    std::to_string(disparity.rows));
  texture_measure(left, full_scale, o.window_width, o.window_height, texture);
  labels.create(disparity.size(), CV_8U);
  const int W = disparity.cols, H = disparity.rows, r = o.jump_radius_px;
  const double fb = g.fx * g.baseline_m;
  const float inf = std::numeric_limits<float>::infinity();
  // Holes at least this textured count as jumps (never, without invalid_is_jump).
  const float hole_texture = o.invalid_is_jump ? float(o.invalid_min_texture) : inf;
  // Key per pixel: the shifted disparity s = d + doffs where valid (depth is
  // f B / s, so a relative drop in s is a relative growth of depth), -1 for a
  // hole that counts as a jump (invalid_is_jump, textured enough), +inf for any
  // other hole. p has a jump iff the minimum key over its neighbourhood is at
  // most s_p (1 - min_jump): one separable minimum filter instead of a scan of
  // every neighbour.
  const int chunks = (H + kChunkRows - 1) / kChunkRows;
  parallel_for_each_index(size_t(chunks), [&](size_t c) {
    const int y0 = int(c) * kChunkRows, y1 = std::min(H, y0 + kChunkRows);
    const int h0 = std::max(0, y0 - r), h1 = std::min(H, y1 + r);
    // Horizontal minima of rows h0..h1-1 (a per-thread buffer, reused across
    // chunks and frames: no page faults per frame).
    thread_local std::vector<float> hmin, row, vmin;
    hmin.resize(size_t(h1 - h0) * size_t(W));
    row.resize(size_t(W));
    vmin.resize(size_t(W));
    for (int y = h0; y < h1; ++y) {
      const float* d = disparity.ptr<float>(y);
      const float* t = texture.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        const double s = double(d[x]) + g.doffs;
        row[size_t(x)] = s > 0 ? float(s) : t[x] >= hole_texture ? -1.0f : inf;  // NaN compares false
      }
      // Minimum over [x - r, x + r] clipped: one shifted pass per offset, no
      // per-pixel bounds (vectorisable; min is exact, so any order gives the same).
      float* m = hmin.data() + size_t(y - h0) * size_t(W);
      const float* q = row.data();
      std::copy(q, q + W, m);
      for (int k = 1; k <= r && k < W; ++k) {
        for (int x = k; x < W; ++x) m[x] = std::min(m[x], q[x - k]);
        for (int x = 0; x + k < W; ++x) m[x] = std::min(m[x], q[x + k]);
      }
    }
    const double keep = 1 - o.min_jump;
    for (int y = y0; y < y1; ++y) {
      const float* t = texture.ptr<float>(y);
      const float* d = disparity.ptr<float>(y);
      uint8_t* l = labels.ptr<uint8_t>(y);
      const int v0 = std::max(0, y - r) - h0, v1 = std::min(H - 1, y + r) - h0;
      float* cm = vmin.data();
      std::copy(hmin.data() + size_t(v0) * size_t(W), hmin.data() + size_t(v0 + 1) * size_t(W), cm);
      for (int v = v0 + 1; v <= v1; ++v) {
        const float* m = hmin.data() + size_t(v) * size_t(W);
        for (int x = 0; x < W; ++x) cm[x] = std::min(cm[x], m[x]);
      }
      // Branch-free labels: none (no point within range), point, textured, discontinuity.
      for (int x = 0; x < W; ++x) {
        const double s = double(d[x]) + g.doffs;
        const int in = (s > 0) & (fb / s <= o.max_range_m);
        const int tex = double(t[x]) >= o.min_texture ? 1 : 0;  // NaN: untextured
        const int jump = double(cm[x]) <= s * keep ? 1 : 0;
        l[x] = uint8_t(in * (1 + tex * (1 + jump)));
      }
    }
  });
}

}  // namespace noctua::grid
