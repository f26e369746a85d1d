#include "stereo/local_matcher.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "stereo/sad_kernels.hpp"
#include "stereo/wta.hpp"

namespace noctua::stereo {
namespace {

constexpr int kStripeRows = 32;  // fixed: the partition must not depend on the thread count

// Grow-only 32-byte aligned scratch, one set per worker thread.
class Buffer {
 public:
  template <class T>
  T* get(size_t count) {
    const size_t bytes = count * sizeof(T) + 64;
    if (bytes > cap_) {
      mem_.reset(static_cast<uint8_t*>(std::aligned_alloc(32, (bytes + 31) / 32 * 32)));
      cap_ = bytes;
    }
    return reinterpret_cast<T*>(mem_.get());
  }

 private:
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  std::unique_ptr<uint8_t, Free> mem_;
  size_t cap_ = 0;
};

struct Scratch {
  Buffer col, box, cost, winner, right, disp, conf, grad, texture;
};

// Everything a stripe needs, fixed before the parallel loop.
struct Plan {
  const char* stage;
  bool five;
  int W, H, rx, ry, sx, sy, w, h;
  int dmin, ndisp, stride;
  int xa, xb, n;  // matched columns [xa, xb], n = xb - xa + 1
  int lr_max_diff;
  double texture_threshold;
  bool force_scalar;
  WtaParams wta;
};

template <class P>
void fill_texture_row(const cv::Mat& left, const Plan& p, int y, const int64_t* grad, int gx0, int gstride,
                      int grow0, int64_t* out) {
  // grad rows hold |I(x+1) - I(x-1)| for columns [gx0, gx0 + gstride), rows from grow0.
  const int ncols = p.n + 2 * p.rx;
  thread_local std::vector<int64_t> colsum;
  colsum.assign(ncols, 0);
  for (int r = y - p.ry; r <= y + p.ry; ++r) {
    const int64_t* g = grad + static_cast<size_t>(r - grow0) * gstride + (p.xa - p.rx - gx0);
    for (int i = 0; i < ncols; ++i) colsum[i] += g[i];
  }
  int64_t s = 0;
  for (int i = 0; i < p.w; ++i) s += colsum[i];
  out[0] = s;
  for (int j = 1; j < p.n; ++j) {
    s += colsum[j + p.w - 1] - colsum[j - 1];
    out[j] = s;
  }
  (void)left;
}

template <class P, class T>
void match_stripe(const cv::Mat& left, const cv::Mat& rev, const Plan& p, int y0, int y1, cv::Mat& disp,
                  cv::Mat* conf, Scratch& s) {
  const auto& K = kernels::sad_kernels<P, T>(p.force_scalar);
  const int stride = p.stride;
  const size_t S = static_cast<size_t>(stride);

  // rev: the right image mirrored left-right and zero-padded by `stride` columns
  // (padding lanes may read past the row start), made once per frame.
  const int cx0 = p.xa - p.sx;              // first column-sum column
  const int ncol = p.n + 2 * p.sx;
  const int nbox = p.n + 2 * (p.sx - p.rx);  // box columns start at x = xa - (sx - rx)
  auto lrow = [&](int r) { return left.ptr<P>(r) + cx0; };
  auto rrow = [&](int r) { return rev.ptr<P>(r) + (p.W - 1 - cx0 + p.dmin); };

  T* col = s.col.get<T>(static_cast<size_t>(ncol) * S);
  const int nring = p.five ? 2 * p.ry + 1 : 1;
  T* ring = s.box.get<T>(static_cast<size_t>(nring) * nbox * S);
  auto slot = [&](int r) { return ring + static_cast<size_t>(((r % nring) + nring) % nring) * nbox * S; };
  T* cost = p.five ? s.cost.get<T>(static_cast<size_t>(p.n) * S) : nullptr;
  int32_t* winner = s.winner.get<int32_t>(p.n);
  int32_t* rwin = s.right.get<int32_t>(p.n + p.ndisp);
  float* drow = s.disp.get<float>(p.n);
  float* crow = s.conf.get<float>(p.n);

  // Texture: |I(x+1) - I(x-1)| (replicated border) over the rows and columns the
  // centre windows of this stripe cover.
  int64_t* grad = nullptr;
  int64_t* tex = nullptr;
  const int gx0 = p.xa - p.rx, gcols = p.n + 2 * p.rx, grow0 = y0 - p.ry;
  if (p.texture_threshold > 0) {
    const int grows = (y1 - 1 + p.ry) - grow0 + 1;
    grad = s.grad.get<int64_t>(static_cast<size_t>(grows) * gcols);
    tex = s.texture.get<int64_t>(p.n);
    for (int r = 0; r < grows; ++r) {
      const P* l = left.ptr<P>(grow0 + r);
      for (int i = 0; i < gcols; ++i) {
        const int x = gx0 + i;
        const int a = l[std::min(x + 1, p.W - 1)], b = l[std::max(x - 1, 0)];
        grad[static_cast<size_t>(r) * gcols + i] = std::abs(a - b);
      }
    }
  }

  const int first_box = p.five ? y0 - p.ry : y0, last_box = p.five ? y1 - 1 + p.ry : y1 - 1;
  std::memset(col, 0, sizeof(T) * ncol * S);
  for (int r = first_box - p.ry; r <= first_box + p.ry; ++r)
    K.update_columns(col, ncol, stride, lrow(r), rrow(r), nullptr, nullptr);
  const T tmax = std::numeric_limits<T>::max();
  const float nan = std::numeric_limits<float>::quiet_NaN();

  for (int r = first_box; r <= last_box; ++r) {
    if (r > first_box)
      K.update_columns(col, ncol, stride, lrow(r + p.ry), rrow(r + p.ry), lrow(r - p.ry - 1), rrow(r - p.ry - 1));
    T* box = slot(r);
    K.box_row(col, box, nbox, p.w, stride);
    const int y = p.five ? r - p.ry : r;
    if (y < y0) continue;
    T* c = box;
    if (p.five) {
      K.combine5(slot(y - p.ry), slot(y), slot(y + p.ry), cost, p.n, p.rx, stride);
      c = cost;
    }
    if (p.ndisp < stride)
      for (int j = 0; j < p.n; ++j) std::fill(c + j * S + p.ndisp, c + (j + 1) * S, tmax);

    wta_row<T>(c, p.n, p.ndisp, stride, p.wta, p.force_scalar, winner, drow, conf ? crow : nullptr);
    if (p.lr_max_diff >= 0) {
      right_winners_row<T>(c, p.n, p.ndisp, stride, p.force_scalar, rwin);
      lr_check_row(winner, rwin, p.n, p.ndisp, p.lr_max_diff);
    }
    if (tex) {
      fill_texture_row<P>(left, p, y, grad, gx0, gcols, grow0, tex);
      for (int j = 0; j < p.n; ++j)
        if (static_cast<double>(tex[j]) < p.texture_threshold) winner[j] = -1;
    }
    float* out = disp.ptr<float>(y) + p.xa;
    float* cout = conf ? conf->ptr<float>(y) + p.xa : nullptr;
    const float dmin = static_cast<float>(p.dmin);
    for (int j = 0; j < p.n; ++j) {
      const bool ok = winner[j] >= 0;
      out[j] = ok ? drow[j] + dmin : nan;
      if (cout) cout[j] = ok ? crow[j] : nan;
    }
  }
}

std::string str(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

class LocalMatcher : public Matcher {
 public:
  LocalMatcher(LocalMatcherOptions o, bool five) : o_(std::move(o)), five_(five) {}
  cv::Mat match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range) const override {
    return local_match(left, right, range, o_, five_, false).disparity;
  }
  MatchResult match_with_confidence(const cv::Mat& left, const cv::Mat& right,
                                    const DisparityRange& range) const override {
    return local_match(left, right, range, o_, five_, true);
  }

 private:
  LocalMatcherOptions o_;
  bool five_;
};

template <bool Five>
MatcherInfo local_info() {
  return {Five ? "sad5" : "sad",
          Five ? "Five-window SAD correlation (Hirschmueller 2002), 8/16-bit, LR check from one cost volume"
               : "SAD window correlation with incremental box sums, 8/16-bit, LR check from one cost volume",
          Five ? "sad5." : "sad.", true,
          [](OptionSet& o) { declare_options(o, Five ? "sad5." : "sad.", LocalMatcherOptions{}, Five ? "sad5" : "sad"); },
          [](const OptionSet& o) {
            return load_options<LocalMatcherOptions>(o, Five ? "sad5." : "sad.").violations(Five ? "sad5." : "sad.");
          },
          [](const OptionSet& o) -> std::unique_ptr<Matcher> {
            auto opts = load_options<LocalMatcherOptions>(o, Five ? "sad5." : "sad.");
            throw_violations(Five ? "sad5" : "sad", opts.violations(Five ? "sad5." : "sad."));
            return std::make_unique<LocalMatcher>(opts, Five);
          }};
}

}  // namespace

std::vector<std::string> LocalMatcherOptions::violations(const std::string& prefix) const {
  std::vector<std::string> v;
  auto range = [&](const char* key, double value, double lo, double hi) {
    if (value < lo || value > hi)
      v.push_back(prefix + key + " = " + str(value) + ": must be in [" + str(lo) + ", " + str(hi) + "]");
  };
  range("window_width", window_width, 3, 101);
  range("window_height", window_height, 3, 101);
  if (window_width % 2 == 0) v.push_back(prefix + "window_width = " + std::to_string(window_width) + ": must be odd");
  if (window_height % 2 == 0)
    v.push_back(prefix + "window_height = " + std::to_string(window_height) + ": must be odd");
  range("uniqueness", uniqueness, 0, 100);
  if (lr_max_diff < -1) v.push_back(prefix + "lr_max_diff = " + std::to_string(lr_max_diff) + ": must be >= -1");
  if (!(texture_threshold >= 0)) v.push_back(prefix + "texture_threshold = " + str(texture_threshold) + ": must be >= 0");
  if (!(max_cost >= 0)) v.push_back(prefix + "max_cost = " + str(max_cost) + ": must be >= 0");
  if (subpixel != "equiangular" && subpixel != "parabolic" && subpixel != "none")
    v.push_back(prefix + "subpixel = " + subpixel + ": must be one of equiangular, parabolic, none");
  return v;
}

MatchResult local_match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range,
                        const LocalMatcherOptions& o, bool five, bool with_confidence) {
  const char* stage = five ? "sad5" : "sad";
  const std::string prefix = std::string(stage) + ".";
  throw_violations(stage, o.violations(prefix));
  if (left.size() != right.size() || left.type() != right.type())
    throw_usage(stage, "", "", "", "left and right images differ in size or type");
  if (left.type() != CV_8UC1 && left.type() != CV_16UC1)
    throw_usage(stage, "", "", "", "needs 8- or 16-bit single-channel input");
  if (range.max < range.min)
    throw_usage(stage, "", "max_disparity", std::to_string(range.max),
                "must be >= min_disparity (" + std::to_string(range.min) + ")");

  Plan p{};
  p.stage = stage;
  p.five = five;
  p.W = left.cols;
  p.H = left.rows;
  p.w = o.window_width;
  p.h = o.window_height;
  p.rx = (p.w - 1) / 2;
  p.ry = (p.h - 1) / 2;
  p.sx = five ? 2 * p.rx : p.rx;
  p.sy = five ? 2 * p.ry : p.ry;
  const std::string with5 = five ? " with its neighbour windows" : "";
  if (2 * p.sx + 1 > p.W)
    throw_usage(stage, "", prefix + "window_width", std::to_string(p.w),
                "window" + with5 + " spans " + std::to_string(2 * p.sx + 1) + " px, wider than the image (" +
                    std::to_string(p.W) + " px)");
  if (2 * p.sy + 1 > p.H)
    throw_usage(stage, "", prefix + "window_height", std::to_string(p.h),
                "window" + with5 + " spans " + std::to_string(2 * p.sy + 1) + " px, higher than the image (" +
                    std::to_string(p.H) + " px)");
  p.dmin = range.min;
  p.ndisp = range.max - range.min + 1;
  p.xa = p.sx + std::max(0, range.max);
  p.xb = p.W - 1 - p.sx - std::max(0, -range.min);
  p.n = p.xb - p.xa + 1;
  if (p.n <= 0)
    throw_usage(stage, "", "max_disparity", std::to_string(range.max),
                "image width " + std::to_string(p.W) + " leaves no column where the window and every disparity in [" +
                    std::to_string(range.min) + ", " + std::to_string(range.max) + "] fit");

  const bool eight = left.depth() == CV_8U;
  const double windows = five ? 3 : 1;
  const double largest = (eight ? 255.0 : 65535.0) * p.w * p.h * windows;
  const bool u16 = eight && largest <= 65534;
  const int lanes = u16 ? kernels::cost_lanes<uint16_t>() : kernels::cost_lanes<uint32_t>();
  p.stride = (p.ndisp + lanes - 1) / lanes * lanes;
  p.lr_max_diff = o.lr_max_diff;
  p.texture_threshold = o.texture_threshold;
  p.force_scalar = o.force_scalar;
  p.wta.uniqueness = o.uniqueness;
  p.wta.max_cost = o.max_cost * p.w * p.h * windows;
  p.wta.subpixel = parse_subpixel(o.subpixel);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  MatchResult result;
  result.disparity = cv::Mat(left.size(), CV_32FC1, cv::Scalar(nan));
  if (with_confidence) result.confidence = cv::Mat(left.size(), CV_32FC1, cv::Scalar(nan));
  cv::Mat* conf = with_confidence ? &result.confidence : nullptr;

  cv::Mat rev(p.H, p.W + p.stride, left.type(), cv::Scalar(0));
  cv::Mat rev_image = rev.colRange(0, p.W);
  cv::flip(right, rev_image, 1);
  const int out0 = p.sy, out1 = p.H - p.sy;  // output rows [out0, out1)
  const int nstripes = std::max(0, (out1 - out0 + kStripeRows - 1) / kStripeRows);
  parallel_for_each_index(static_cast<size_t>(nstripes), [&](size_t i) {
    thread_local Scratch scratch;
    const int y0 = out0 + static_cast<int>(i) * kStripeRows, y1 = std::min(out1, y0 + kStripeRows);
    if (!eight)
      match_stripe<uint16_t, uint32_t>(left, rev, p, y0, y1, result.disparity, conf, scratch);
    else if (u16)
      match_stripe<uint8_t, uint16_t>(left, rev, p, y0, y1, result.disparity, conf, scratch);
    else
      match_stripe<uint8_t, uint32_t>(left, rev, p, y0, y1, result.disparity, conf, scratch);
  });
  return result;
}

MatcherInfo sad_info() { return local_info<false>(); }
MatcherInfo sad5_info() { return local_info<true>(); }

}  // namespace noctua::stereo
