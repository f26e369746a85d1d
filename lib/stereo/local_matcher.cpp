#include "stereo/local_matcher.hpp"

#include <algorithm>
#include <atomic>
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

// Grow-only scratch, one set per worker thread; 64-byte aligned so that no AVX-512
// access to a whole column splits a cache line; 64 bytes of slack past the end.
class Buffer {
 public:
  template <class T>
  T* get(size_t count) {
    const size_t bytes = count * sizeof(T) + 64;
    if (bytes > cap_) {
      mem_.reset(static_cast<uint8_t*>(std::aligned_alloc(64, (bytes + 63) / 64 * 64)));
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

// Per-thread scratch. col and box keep the running sums after a stripe: the next
// stripe of the same frame, when this thread gets it, goes on from them instead of
// summing its halo rows again (the sums are exact, so both ways give the same bits).
struct Scratch {
  Buffer col, box, work, rev, best, best_cost, dminus, dplus, second, right, disp, conf, grad, texture;
  uint64_t frame = 0;  // frame whose running sums col and box hold
  int next_box = -1;   // the next box row they would produce
};

// Everything a stripe needs, fixed before the parallel loop.
struct Plan {
  uint64_t frame;  // unique per local_match call
  bool five, eight, u16;  // five-window; 8-bit input; uint16 costs (else uint32)
  int W, H, rx, ry, sx, sy, w, h;
  int dmin, ndisp, stride;
  int xa, xb, n;    // matched columns [xa, xb], n = xb - xa + 1
  int x_full;       // first column whose support fits for every disparity (partial_border: > xa)
  uint32_t box_max;  // the largest box sum of one window: what a box that does not fit gets
  int out0, out1;   // matched rows [out0, out1)
  int ncol, nbox;   // column sums from x = xa - sx, box sums from x = xa - (sx - rx)
  int nring;        // box rows kept: those of the neighbour windows
  int lr_max_diff;
  double texture_threshold;
  bool force_scalar;
  WtaParams wta;
};

// The bytes of one worker's scratch at its largest (a whole stripe of rows).
size_t scratch_bytes(const Plan& p, bool with_confidence) {
  const size_t cost = p.u16 ? 2 : 4, pixel = p.eight ? 1 : 2, S = static_cast<size_t>(p.stride), n = p.n;
  const size_t work = cost * (p.u16 ? kernels::winners_work_lanes<uint16_t>(p.n, p.stride)
                                    : kernels::winners_work_lanes<uint32_t>(p.n, p.stride));
  const size_t rev_rows = static_cast<size_t>(kStripeRows + 2 * p.sy + 2);
  size_t bytes = cost * S * (static_cast<size_t>(p.ncol) + static_cast<size_t>(p.nring) * p.nbox) + work +
                 pixel * rev_rows * (p.W + S) + n * (4 + 4 * cost + 4 * (with_confidence ? 2 : 1)) +
                 4 * (n + p.ndisp);
  if (p.texture_threshold > 0) bytes += 8 * ((rev_rows + 1) * (n + 2 * p.rx) + n);  // gradients, sums, texture
  return bytes;
}

void fill_texture_row(const Plan& p, int y, const int64_t* grad, int gx0, int gstride, int grow0, int64_t* out) {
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
}

// |I(x+1) - I(x-1)| (replicated border) over rows [grow0, grow0 + grows) and columns
// [gx0, gx0 + gcols): what the centre windows of a stripe cover.
template <class P>
void fill_gradients(const cv::Mat& left, int grow0, int grows, int gx0, int gcols, int64_t* grad) {
  const int W = left.cols;
  for (int r = 0; r < grows; ++r) {
    const P* l = left.ptr<P>(grow0 + r);
    for (int i = 0; i < gcols; ++i) {
      const int x = gx0 + i;
      const int a = l[std::min(x + 1, W - 1)], b = l[std::max(x - 1, 0)];
      grad[static_cast<size_t>(r) * gcols + i] = std::abs(a - b);
    }
  }
}

// partial_border: in box row `box` (columns from x = xa - (sx - rx)), every
// disparity whose window leaves the right image (d > x - rx) gets box_max.
template <class T>
void mask_border_boxes(const Plan& p, T* box) {
  const size_t S = static_cast<size_t>(p.stride);
  const int x0 = p.xa - (p.sx - p.rx);
  for (int b = 0; b < p.nbox; ++b) {
    const int fit = x0 + b - p.rx - p.dmin + 1;  // disparity indices k < fit fit
    if (fit >= p.ndisp) break;
    std::fill(box + b * S + std::max(0, fit), box + b * S + p.ndisp, static_cast<T>(p.box_max));
  }
}

// NaN over output columns [x0, x1) of a row.
void fill_nan(float* row, int x0, int x1) {
  std::fill(row + x0, row + x1, std::numeric_limits<float>::quiet_NaN());
}

// Output rows [y0, y1) (matched rows of the stripe), plus the unmatched rows above
// or below when the stripe is the first or the last one.
template <class P, class T>
void match_stripe(const cv::Mat& left, const cv::Mat& right, const Plan& p, int y0, int y1, cv::Mat& disp,
                  cv::Mat* conf, Scratch& s) {
  const auto& K = kernels::sad_kernels<P, T>(p.force_scalar);
  const auto& R = kernels::cost_row_kernels<T>(p.force_scalar);
  const int stride = p.stride;
  const size_t S = static_cast<size_t>(stride);

  for (cv::Mat* m : {&disp, conf}) {
    if (!m) continue;
    for (int y = (y0 == p.out0 ? 0 : y0); y < y0; ++y) fill_nan(m->ptr<float>(y), 0, p.W);
    for (int y = y1; y < (y1 == p.out1 ? p.H : y1); ++y) fill_nan(m->ptr<float>(y), 0, p.W);
  }

  // Box rows [first_box, last_box] give the stripe's outputs; resuming from the
  // previous stripe starts at the first one the sums do not hold yet.
  const int halo = p.five ? p.ry : 0;
  const int first_box = y0 - halo, last_box = y1 - 1 + halo;
  const bool resume = s.frame == p.frame && s.next_box == y0 + halo;
  const int start = resume ? y0 + halo : first_box;

  // The right rows this stripe reads, mirrored left-right and zero-padded by
  // `stride` columns (padding lanes may read past the row start).
  const int rr0 = std::max(0, start - p.ry - 1), rr1 = last_box + p.ry + 1;
  const size_t rstride = static_cast<size_t>(p.W + stride);
  P* rev = s.rev.get<P>(static_cast<size_t>(rr1 - rr0) * rstride);
  cv::Mat rev_rows(rr1 - rr0, p.W + stride, left.type(), rev, rstride * sizeof(P));
  rev_rows.colRange(p.W, p.W + stride).setTo(0);
  cv::Mat rev_image = rev_rows.colRange(0, p.W);
  cv::flip(right.rowRange(rr0, rr1), rev_image, 1);

  const int cx0 = p.xa - p.sx, ncol = p.ncol, nbox = p.nbox, nring = p.nring;
  auto lrow = [&](int r) { return left.ptr<P>(r) + cx0; };
  auto rrow = [&](int r) { return rev + static_cast<size_t>(r - rr0) * rstride + (p.W - 1 - cx0 + p.dmin); };

  T* col = s.col.get<T>(static_cast<size_t>(ncol) * S);
  T* ring = s.box.get<T>(static_cast<size_t>(nring) * nbox * S);
  auto slot = [&](int r) { return ring + static_cast<size_t>(r % nring) * nbox * S; };
  T* work = s.work.get<T>(kernels::winners_work_lanes<T>(p.n, stride));
  const kernels::RowWinners<T> win{s.best.get<int32_t>(p.n),
                                   s.best_cost.get<T>(p.n),
                                   wta_needs_second(p.wta, conf != nullptr) ? s.second.get<T>(p.n) : nullptr,
                                   s.dminus.get<T>(p.n),
                                   s.dplus.get<T>(p.n),
                                   p.lr_max_diff >= 0 ? s.right.get<int32_t>(p.n + p.ndisp) : nullptr};
  int32_t* best = win.best;
  float* drow = s.disp.get<float>(p.n);
  float* crow = conf ? s.conf.get<float>(p.n) : nullptr;

  int64_t* grad = nullptr;
  int64_t* tex = nullptr;
  const int gx0 = p.xa - p.rx, gcols = p.n + 2 * p.rx, grow0 = y0 - p.ry;
  if (p.texture_threshold > 0) {
    const int grows = (y1 - 1 + p.ry) - grow0 + 1;
    grad = s.grad.get<int64_t>(static_cast<size_t>(grows) * gcols);
    tex = s.texture.get<int64_t>(p.n);
    fill_gradients<P>(left, grow0, grows, gx0, gcols, grad);
  }

  if (!resume) {
    std::memset(col, 0, sizeof(T) * ncol * S);
    for (int r = first_box - p.ry; r <= first_box + p.ry; ++r)
      K.update_box(col, r == first_box + p.ry ? slot(first_box) : nullptr, ncol, p.w, stride, lrow(r), rrow(r),
                   nullptr, nullptr);
    if (p.x_full > p.xa) mask_border_boxes(p, slot(first_box));
  }
  s.frame = 0;  // the sums are in flux until the stripe is done
  const T tmax = std::numeric_limits<T>::max();
  const float dmin = static_cast<float>(p.dmin);
  for (int r = start; r <= last_box; ++r) {
    if (resume || r > start) {
      K.update_box(col, slot(r), ncol, p.w, stride, lrow(r + p.ry), rrow(r + p.ry), lrow(r - p.ry - 1),
                   rrow(r - p.ry - 1));
      if (p.x_full > p.xa) mask_border_boxes(p, slot(r));
    }
    const int y = r - halo;
    if (y < y0) continue;
    if (p.five) {
      R.winners_row(slot(y - p.ry), slot(y), slot(y + p.ry), p.n, p.rx, p.ndisp, stride, work, win);
    } else {
      T* c = slot(y);
      if (p.ndisp < stride)
        for (int j = 0; j < p.n; ++j) std::fill(c + j * S + p.ndisp, c + (j + 1) * S, tmax);
      R.winners_row(nullptr, c, nullptr, p.n, 0, p.ndisp, stride, work, win);
    }
    if (win.right_best) R.lr_check_row(best, win.right_best, p.n, p.ndisp, p.lr_max_diff);
    // partial_border: not at the column's largest fitting disparity.
    for (int j = 0; j < std::min(p.x_full - p.xa, p.n); ++j)
      if (best[j] >= p.xa + j - p.rx - p.dmin) best[j] = -1;
    wta_row<T>(win, p.n, p.wta, drow, crow);
    if (tex) {
      fill_texture_row(p, y, grad, gx0, gcols, grow0, tex);
      for (int j = 0; j < p.n; ++j)
        if (static_cast<double>(tex[j]) < p.texture_threshold) best[j] = -1;
    }
    float* out = disp.ptr<float>(y);
    fill_nan(out, 0, p.xa);
    fill_nan(out, p.xb + 1, p.W);
    out += p.xa;
    for (int j = 0; j < p.n; ++j) out[j] = keep_or_nan(best[j] >= 0, drow[j] + dmin);
    if (conf) {
      float* cout = conf->ptr<float>(y);
      fill_nan(cout, 0, p.xa);
      fill_nan(cout, p.xb + 1, p.W);
      cout += p.xa;
      for (int j = 0; j < p.n; ++j) cout[j] = keep_or_nan(best[j] >= 0, crow[j]);
    }
  }
  s.frame = p.frame;
  s.next_box = last_box + 1;
}

std::string str(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

class LocalMatcher : public Matcher {
 public:
  LocalMatcher(LocalMatcherOptions o, bool five) : o_(std::move(o)), five_(five) {}
  void compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
               bool with_confidence) const override {
    local_match(left, right, range, o_, five_, out, with_confidence);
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

namespace {

// Fixes the geometry, the cost type and the checks for valid options (usage Errors
// naming the key for an input type, range or size they do not fit).
Plan make_plan(cv::Size size, int type, const DisparityRange& range, const LocalMatcherOptions& o, bool five) {
  const char* stage = five ? "sad5" : "sad";
  const std::string prefix = std::string(stage) + ".";
  if (type != CV_8UC1 && type != CV_16UC1) throw_usage(stage, "", "", "", "needs 8- or 16-bit single-channel input");
  if (range.max < range.min)
    throw_usage(stage, "", "max_disparity", std::to_string(range.max),
                "must be >= min_disparity (" + std::to_string(range.min) + ")");

  Plan p{};
  p.five = five;
  p.W = size.width;
  p.H = size.height;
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
  p.x_full = p.sx + std::max(0, range.max);
  // The reversed right rows are padded by `stride` columns: from x = sx + max(0, min)
  // on, every lane the box sums read stays inside them.
  p.xa = o.partial_border ? std::min(p.x_full, p.sx + std::max(0, range.min)) : p.x_full;
  p.xb = p.W - 1 - p.sx - std::max(0, -range.min);
  p.n = p.xb - p.xa + 1;
  if (p.n <= 0)
    throw_usage(stage, "", "max_disparity", std::to_string(range.max),
                "image width " + std::to_string(p.W) + " leaves no column where the window and every disparity in [" +
                    std::to_string(range.min) + ", " + std::to_string(range.max) + "] fit");
  p.out0 = p.sy;
  p.out1 = p.H - p.sy;
  p.ncol = p.n + 2 * p.sx;
  p.nbox = p.n + 2 * (p.sx - p.rx);
  p.nring = five ? 2 * p.ry + 1 : 1;

  p.eight = CV_MAT_DEPTH(type) == CV_8U;
  const double windows = five ? 3 : 1;
  const double largest = (p.eight ? 255.0 : 65535.0) * p.w * p.h * windows;
  p.u16 = p.eight && largest <= 65534;
  p.box_max = static_cast<uint32_t>((p.eight ? 255 : 65535) * p.w * p.h);
  const int lanes = p.u16 ? kernels::cost_lanes<uint16_t>() : kernels::cost_lanes<uint32_t>();
  p.stride = (p.ndisp + lanes - 1) / lanes * lanes;
  p.lr_max_diff = o.lr_max_diff;
  p.texture_threshold = o.texture_threshold;
  p.force_scalar = o.force_scalar;
  p.wta.uniqueness = o.uniqueness;
  p.wta.max_cost = o.max_cost * p.w * p.h * windows;
  p.wta.subpixel = parse_subpixel(o.subpixel);
  return p;
}

}  // namespace

MatchResult local_match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range,
                        const LocalMatcherOptions& o, bool five, bool with_confidence) {
  MatchResult result;
  local_match(left, right, range, o, five, result, with_confidence);
  return result;
}

void local_match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, const LocalMatcherOptions& o,
                 bool five, MatchResult& result, bool with_confidence) {
  const char* stage = five ? "sad5" : "sad";
  throw_violations(stage, o.violations(std::string(stage) + "."));
  if (left.size() != right.size() || left.type() != right.type())
    throw_usage(stage, "", "", "", "left and right images differ in size or type");
  Plan p = make_plan(left.size(), left.type(), range, o, five);

  result.disparity.create(left.size(), CV_32FC1);  // every pixel written by the stripes
  if (with_confidence)
    result.confidence.create(left.size(), CV_32FC1);
  else
    result.confidence.release();
  cv::Mat* conf = with_confidence ? &result.confidence : nullptr;

  static std::atomic<uint64_t> frames{0};
  p.frame = ++frames;
  const int nstripes = (p.out1 - p.out0 + kStripeRows - 1) / kStripeRows;
  parallel_for_each_index(static_cast<size_t>(nstripes), [&](size_t i) {
    thread_local Scratch scratch;
    const int y0 = p.out0 + static_cast<int>(i) * kStripeRows, y1 = std::min(p.out1, y0 + kStripeRows);
    if (!p.eight)
      match_stripe<uint16_t, uint32_t>(left, right, p, y0, y1, result.disparity, conf, scratch);
    else if (p.u16)
      match_stripe<uint8_t, uint16_t>(left, right, p, y0, y1, result.disparity, conf, scratch);
    else
      match_stripe<uint8_t, uint32_t>(left, right, p, y0, y1, result.disparity, conf, scratch);
  });
}

size_t local_match_peak_bytes(cv::Size size, int type, const DisparityRange& range, const LocalMatcherOptions& o,
                              bool five, bool with_confidence, int threads) {
  throw_violations(five ? "sad5" : "sad", o.violations(five ? "sad5." : "sad."));
  const Plan p = make_plan(size, type, range, o, five);
  const size_t maps = static_cast<size_t>(size.area()) * sizeof(float) * (with_confidence ? 2 : 1);
  return maps + static_cast<size_t>(std::max(1, threads)) * scratch_bytes(p, with_confidence);
}

MatcherInfo sad_info() { return local_info<false>(); }
MatcherInfo sad5_info() { return local_info<true>(); }

}  // namespace noctua::stereo
