#include "stereo/sgm_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "stereo/census.hpp"
#include "stereo/sgm_kernels.hpp"

namespace noctua::stereo {
namespace {

using sgm::kGuard;
using sgm::kLanes;

constexpr const char* kStage = "sgm";
constexpr int kRowBlock = 4;       // rows per task of the horizontal pass
constexpr int kColumnChunk = 64;   // columns per task of the vertical/diagonal passes
constexpr int kRightChunk = 256;   // right pixels per task of the right-view WTA
constexpr int kMaxDisparities = 16384;
constexpr int kFitRadius = 2;     // 5 x 1 window of the sub-pixel fit (this row: in cache)

// Zero-initialised, 64-byte aligned; large blocks ask for transparent huge pages,
// which saves most of the page faults of first touching a volume.
template <class T>
class Buffer {
 public:
  void resize(size_t n) {
    if (n <= cap_) return;
    release();
    const size_t align = n * sizeof(T) >= (size_t{8} << 20) ? (size_t{2} << 20) : 64;
    const size_t bytes = (n * sizeof(T) + align - 1) / align * align;
    p_ = static_cast<T*>(std::aligned_alloc(align, bytes));
    if (!p_) throw std::bad_alloc();
#ifdef __linux__
    if (align > 64) madvise(p_, bytes, MADV_HUGEPAGE);
#endif
    std::memset(static_cast<void*>(p_), 0, bytes);
    cap_ = n;
  }
  T* data() { return p_; }
  ~Buffer() { release(); }
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

 private:
  void release() {
    std::free(p_);
    p_ = nullptr;
    cap_ = 0;
  }
  T* p_ = nullptr;
  size_t cap_ = 0;
};

// Per-match memory, kept by the matcher between calls (a volume's first touch
// costs as much as aggregating it).
struct Workspace {
  Buffer<uint8_t> cost;
  Buffer<uint16_t> sum;
  Buffer<uint16_t> lines;   // 3 directions x 2 lines x (W x dp + 2 guards)
  Buffer<uint16_t> mins;    // 3 directions x 2 lines x W
  Buffer<uint16_t> p2;      // 3 directions x W
  Buffer<uint16_t> zeros;
  Buffer<int32_t> best_k, right_k;
  Buffer<float> disp, conf;
};

// Checks each field against its own Meta range / choices (the OptionSet does the
// same for tools; this covers options built in code).
struct RangeCheck {
  std::vector<std::string>& out;
  template <class T>
  void operator()(const std::string& name, const T& field, const Meta& m) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if ((m.lo && field < *m.lo) || (m.hi && field > *m.hi))
        out.push_back("sgm." + name + " = " + std::to_string(field) + ": must be in [" +
                      std::to_string(static_cast<long long>(m.lo.value_or(0))) + ", " +
                      std::to_string(static_cast<long long>(m.hi.value_or(0))) + "]");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!m.choices.empty() && std::find(m.choices.begin(), m.choices.end(), field) == m.choices.end())
        out.push_back("sgm." + name + " = " + field + ": must be one of the listed choices");
    }
  }
};

inline uint16_t adapt_p2(int p1, int p2, bool adaptive, int di) {
  if (!adaptive) return static_cast<uint16_t>(p2);
  return static_cast<uint16_t>(std::max(p1 + 1, p2 / (std::abs(di) + 1)));
}

enum class Fit { kNone, kParabolic, kEquiangular };

Fit fit_of(const std::string& mode) {
  return mode == "parabolic" ? Fit::kParabolic : mode == "equiangular" ? Fit::kEquiangular : Fit::kNone;
}

float subpixel_offset(Fit fit, int sm, int s0, int sp) {
  float off = 0;
  if (fit == Fit::kParabolic) {
    const int den = sm + sp - 2 * s0;
    if (den > 0) off = float(sm - sp) / float(2 * den);
  } else if (fit == Fit::kEquiangular) {
    const int den = std::max(sm - s0, sp - s0);
    if (den > 0) off = float(sm - sp) / float(2 * den);
  }
  return std::clamp(off, -0.5f, 0.5f);
}

class SgmMatcher : public Matcher {
 public:
  explicit SgmMatcher(SgmOptions o) : o_(std::move(o)) {}

  cv::Mat match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range) const override {
    return match_with_confidence(left, right, range).disparity;
  }

  MatchResult match_with_confidence(const cv::Mat& left, const cv::Mat& right,
                                    const DisparityRange& range) const override;

 private:
  struct Context;
  void run_stripe(Context& c, int y0, int y1, int out0, int out1) const;
  std::unique_ptr<Workspace> acquire() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pool_.empty()) return std::make_unique<Workspace>();
    auto w = std::move(pool_.back());
    pool_.pop_back();
    return w;
  }
  void release(std::unique_ptr<Workspace> w) const {
    std::lock_guard<std::mutex> lock(mutex_);
    pool_.push_back(std::move(w));
  }

  SgmOptions o_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Workspace>> pool_;
};

struct SgmMatcher::Context {
  const sgm::Kernels* k = nullptr;
  cv::Mat left, right;      // one channel, 8U or 16U
  cv::Mat intensity;        // CV_32S copy of left (adaptive P2), else empty
  CensusImage cl, cr;
  int W = 0, H = 0, dmin = 0, D = 0, dp = 0;
  Workspace* ws = nullptr;
  MatchResult* out = nullptr;
  int stripe_rows = 0;      // extended rows the workspace holds
};

void SgmMatcher::run_stripe(Context& c, int y0, int y1, int out0, int out1) const {
  const int W = c.W, dp = c.dp, h = y1 - y0;
  const size_t row_slots = static_cast<size_t>(W) * dp;
  const size_t line_slots = row_slots + 2 * kGuard;
  const sgm::Kernels& K = *c.k;
  Workspace& ws = *c.ws;
  uint8_t* cost = ws.cost.data();
  uint16_t* sum = ws.sum.data();
  const uint16_t p1 = static_cast<uint16_t>(o_.P1);
  const bool adaptive = o_.adaptive_p2;
  const Fit fit = fit_of(o_.subpixel);
  auto intensity = [&](int y, int x) { return c.intensity.ptr<int32_t>(y)[x]; };

  // Pass 1, parallel over fixed row blocks: cost and the two horizontal paths.
  const int blocks = (h + kRowBlock - 1) / kRowBlock;
  parallel_for_each_index(blocks, [&](size_t b) {
    std::vector<uint16_t> scratch(2 * (dp + 2 * kGuard) + 2 * kLanes);
    uint16_t* s = scratch.data() + ((32 - reinterpret_cast<uintptr_t>(scratch.data()) % 32) % 32) / 2;
    std::vector<uint16_t> p2_lr(W, o_.P2), p2_rl(W, o_.P2);
    for (int r = int(b) * kRowBlock; r < std::min(h, int(b + 1) * kRowBlock); ++r) {
      const int y = y0 + r;
      uint8_t* crow = cost + r * row_slots;
      if (o_.cost == "census") {
        K.census_cost(c.cl.row(y), c.cr.row(y), W, c.dmin, c.D, dp, crow);
      } else if (c.left.depth() == CV_8U) {
        K.sad_cost_8u(c.left.ptr<uint8_t>(y), c.right.ptr<uint8_t>(y), W, c.dmin, c.D, dp, o_.sad_shift, crow);
      } else {
        K.sad_cost_16u(c.left.ptr<uint16_t>(y), c.right.ptr<uint16_t>(y), W, c.dmin, c.D, dp, o_.sad_shift, crow);
      }
      if (adaptive)
        for (int x = 0; x < W; ++x) {
          if (x > 0) p2_lr[x] = adapt_p2(o_.P1, o_.P2, true, intensity(y, x) - intensity(y, x - 1));
          if (x + 1 < W) p2_rl[x] = adapt_p2(o_.P1, o_.P2, true, intensity(y, x) - intensity(y, x + 1));
        }
      K.horizontal(crow, W, dp, p1, p2_lr.data(), p2_rl.data(), s, sum + r * row_slots);
    }
  });

  // Passes 2 (downwards) and 3 (upwards): vertical and, for 8 paths, diagonal
  // directions, one row after the other, parallel over fixed column chunks.
  const int ndirs = o_.paths == 8 ? 3 : 1;
  const int dxs[3] = {0, -1, 1};
  const int chunks = (W + kColumnChunk - 1) / kColumnChunk;
  const int rchunks = (W + kRightChunk - 1) / kRightChunk;
  for (int pass = 0; pass < 2; ++pass) {
    const int dy = pass == 0 ? -1 : 1;  // predecessor row offset
    int side = 0;                        // which of the two lines is "cur"
    for (int i = 0; i < h; ++i) {
      const int r = pass == 0 ? i : h - 1 - i;
      const int y = y0 + r;
      sgm::LineDir dirs[3];
      for (int j = 0; j < ndirs; ++j) {
        uint16_t* base = ws.lines.data() + (2 * j) * line_slots + kGuard;
        uint16_t* mins = ws.mins.data() + (2 * j) * W;
        dirs[j].dx = dxs[j];
        dirs[j].prev = i == 0 ? nullptr : base + (1 - side) * line_slots;
        dirs[j].prev_min = mins + (1 - side) * W;
        dirs[j].cur = base + side * line_slots;
        dirs[j].cur_min = mins + side * W;
        dirs[j].p2 = ws.p2.data() + j * W;
      }
      const bool wta_row = pass == 1 && y >= out0 && y < out1;
      const int prev_r = r + 1;  // upward pass: the row finished in the previous step
      const bool right_prev = pass == 1 && i > 0 && y0 + prev_r >= out0 && y0 + prev_r < out1;
      const size_t tasks = chunks + (right_prev ? rchunks : 0);
      parallel_for_each_index(tasks, [&](size_t t) {
        if (int(t) >= chunks) {  // right-view WTA of the previous (finished) row
          const int q = int(t) - chunks;
          K.right_wta(sum + prev_r * row_slots, W, q * kRightChunk, std::min(W, (q + 1) * kRightChunk),
                      dp, c.dmin, c.D, ws.right_k.data() + size_t(prev_r) * W);
          return;
        }
        const int x0 = int(t) * kColumnChunk, x1 = std::min(W, x0 + kColumnChunk);
        for (int j = 0; j < ndirs; ++j) {
          uint16_t* p2 = ws.p2.data() + j * W;
          for (int x = x0; x < x1; ++x) {
            const int px = x + dxs[j], py = y + dy;
            p2[x] = (adaptive && i > 0 && px >= 0 && px < W)
                        ? adapt_p2(o_.P1, o_.P2, true, intensity(y, x) - intensity(py, px))
                        : static_cast<uint16_t>(o_.P2);
          }
        }
        uint16_t* srow = sum + r * row_slots;
        K.line(cost + r * row_slots, W, x0, x1, dp, p1, dirs, ndirs, ws.zeros.data(), srow);
        if (!wta_row) return;
        int32_t* bk = ws.best_k.data() + size_t(r) * W;
        uint16_t best[kColumnChunk], second[kColumnChunk];
        K.wta(srow, W, x0, x1, dp, c.dmin, c.D, bk, best - x0, second - x0);
        float* disp = ws.disp.data() + size_t(r) * W;
        float* conf = ws.conf.data() + size_t(r) * W;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int x = x0; x < x1; ++x) {
          const int k = bk[x];
          const int s1 = best[x - x0], s2 = second[x - x0];
          if (k < 0 || (o_.uniqueness > 0 && s2 != 0xFFFF &&
                        int64_t(s2) * (100 - o_.uniqueness) < int64_t(s1) * 100)) {
            bk[x] = -1, disp[x] = nan, conf[x] = nan;
            continue;
          }
          const int lo = std::max(0, x - c.dmin - (W - 1)), hi = std::min(c.D - 1, x - c.dmin);
          float off = 0.f;
          if (k > lo && k < hi && fit != Fit::kNone) {
            // Near its minimum S is shaped by the centre pixel's cost plus a V of
            // slope paths * P1 (a path switches to the neighbouring disparity for
            // P1), which pulls fits towards the integer. The raw cost summed over a
            // window has no such V and less noise; S is the fallback where the
            // window sum has no minimum at k.
            int cm = 0, c0 = 0, cp = 0;
            const int wx0 = std::max(0, x - kFitRadius), wx1 = std::min(W - 1, x + kFitRadius);
            const uint8_t* cc = cost + r * row_slots + k;
            for (int wx = wx0; wx <= wx1; ++wx) {
              const uint8_t* q = cc + size_t(wx) * dp;
              cm += q[-1], c0 += q[0], cp += q[1];
            }
            const uint16_t* s = srow + size_t(x) * dp;
            off = (c0 <= cm && c0 <= cp) ? subpixel_offset(fit, cm, c0, cp)
                                         : subpixel_offset(fit, s[k - 1], s[k], s[k + 1]);
          }
          disp[x] = float(c.dmin + k) + off;
          conf[x] = (s2 == 0xFFFF || s2 == 0) ? 0.f : 1.f - float(s1) / float(s2);
        }
      });
      side = 1 - side;
    }
  }
  // Right-view WTA of the last row of the upward pass.
  if (y0 >= out0 && y0 < out1)
    parallel_for_each_index(rchunks, [&](size_t q) {
      K.right_wta(sum, W, int(q) * kRightChunk, std::min(W, int(q + 1) * kRightChunk), dp, c.dmin, c.D,
                  ws.right_k.data());
    });

  // Left-right check and output rows.
  parallel_for_each_index(out1 - out0, [&](size_t i) {
    const int y = out0 + int(i), r = y - y0;
    const int32_t* bk = ws.best_k.data() + size_t(r) * W;
    const int32_t* rk = ws.right_k.data() + size_t(r) * W;
    const float* disp = ws.disp.data() + size_t(r) * W;
    const float* conf = ws.conf.data() + size_t(r) * W;
    float* od = c.out->disparity.ptr<float>(y);
    float* oc = c.out->confidence.ptr<float>(y);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int x = 0; x < W; ++x) {
      bool ok = bk[x] >= 0;
      if (ok && o_.lr_max_diff >= 0) {
        const int xr = x - (c.dmin + bk[x]);
        ok = xr >= 0 && xr < W && rk[xr] >= 0 && std::abs(rk[xr] - bk[x]) <= o_.lr_max_diff;
      }
      od[x] = ok ? disp[x] : nan;
      oc[x] = ok ? conf[x] : nan;
    }
  });
}

MatchResult SgmMatcher::match_with_confidence(const cv::Mat& left, const cv::Mat& right,
                                              const DisparityRange& range) const {
  if (left.size() != right.size() || left.type() != right.type())
    throw_usage(kStage, "", "", "", "left and right images differ in size or type");
  if (left.channels() != 1 || (left.depth() != CV_8U && left.depth() != CV_16U))
    throw_usage(kStage, "", "", "", "needs 8- or 16-bit single-channel input");
  if (left.empty()) throw_usage(kStage, "", "", "", "empty input images");
  const SgmPlan plan = sgm_plan(left.size(), range, o_);

  Context c;
  c.k = &sgm::select_kernels(o_.force_scalar);
  c.left = left;
  c.right = right;
  c.W = left.cols;
  c.H = left.rows;
  c.dmin = range.min;
  c.D = plan.disparities;
  c.dp = plan.slots;
  if (o_.adaptive_p2) left.convertTo(c.intensity, CV_32S);
  if (o_.cost == "census") {
    c.cl = census_transform(left, o_.census_width, o_.census_height);
    c.cr = census_transform(right, o_.census_width, o_.census_height);
  }
  MatchResult out{cv::Mat(left.size(), CV_32FC1), cv::Mat(left.size(), CV_32FC1)};
  c.out = &out;

  std::unique_ptr<Workspace> ws = acquire();
  const int ext = std::min(c.H, plan.stripe_rows + 2 * kStripeOverlap);
  const size_t row_slots = size_t(c.W) * c.dp;
  ws->cost.resize(ext * row_slots);
  ws->sum.resize(ext * row_slots + kLanes);  // the right-view gathers read one slot past
  ws->lines.resize(6 * (row_slots + 2 * kGuard));
  ws->mins.resize(6 * size_t(c.W));
  ws->p2.resize(3 * size_t(c.W));
  ws->zeros.resize(c.dp + 2 * kGuard);
  ws->best_k.resize(ext * size_t(c.W));
  ws->right_k.resize(ext * size_t(c.W));
  ws->disp.resize(ext * size_t(c.W));
  ws->conf.resize(ext * size_t(c.W));
  c.ws = ws.get();
  try {
    for (int s = 0; s < plan.stripes; ++s) {
      const int out0 = s * plan.stripe_rows, out1 = std::min(c.H, out0 + plan.stripe_rows);
      const int y0 = plan.stripes == 1 ? 0 : std::max(0, out0 - kStripeOverlap);
      const int y1 = plan.stripes == 1 ? c.H : std::min(c.H, out1 + kStripeOverlap);
      run_stripe(c, y0, y1, out0, out1);
    }
  } catch (...) {
    release(std::move(ws));
    throw;
  }
  release(std::move(ws));
  return out;
}

}  // namespace

std::vector<std::string> SgmOptions::violations() const {
  std::vector<std::string> v;
  if (census_width % 2 == 0) v.push_back("sgm.census_width = " + std::to_string(census_width) + ": must be odd");
  if (census_height % 2 == 0) v.push_back("sgm.census_height = " + std::to_string(census_height) + ": must be odd");
  if (paths != 4 && paths != 8) v.push_back("sgm.paths = " + std::to_string(paths) + ": must be 4 or 8");
  if (P2 <= P1)
    v.push_back("sgm.P2 = " + std::to_string(P2) + ": must be > sgm.P1 (" + std::to_string(P1) + ")");
  return v;
}

SgmPlan sgm_plan(cv::Size size, const DisparityRange& range, const SgmOptions& o) {
  SgmPlan p;
  if (range.max < range.min)
    throw_usage(kStage, "", "max_disparity", std::to_string(range.max), "must be >= min_disparity");
  const long long n = static_cast<long long>(range.max) - range.min + 1;
  if (n > kMaxDisparities)
    throw_usage(kStage, "", "max_disparity", std::to_string(range.max),
                "at most " + std::to_string(kMaxDisparities) + " disparities");
  p.disparities = static_cast<int>(n);
  p.slots = (p.disparities + kLanes - 1) / kLanes * kLanes;
  const size_t W = size.width, H = size.height;
  const size_t row_bytes = W * p.slots * 3;  // 1-byte cost + 2-byte sum
  const size_t budget = static_cast<size_t>(o.max_memory_mb) << 20;
  if (H * row_bytes <= budget) {
    p.stripe_rows = size.height;
  } else {
    const long long rows = static_cast<long long>(budget / row_bytes) - 2 * kStripeOverlap;
    if (rows < 8)
      throw_usage(kStage, "", "sgm.max_memory_mb", std::to_string(o.max_memory_mb),
                  "too small for " + std::to_string(W) + " px x " + std::to_string(p.slots) +
                      " disparity slots (needs at least " +
                      std::to_string(((8 + 2 * kStripeOverlap) * row_bytes >> 20) + 1) + ")");
    p.stripe_rows = static_cast<int>(rows);
  }
  p.stripes = size.height == 0 ? 0 : (size.height + p.stripe_rows - 1) / p.stripe_rows;
  const size_t ext = std::min<size_t>(H, p.stripe_rows + (p.stripes > 1 ? 2 * kStripeOverlap : 0));
  p.volume_bytes = ext * row_bytes;
  const size_t census = o.cost == "census" ? 2 * W * H * 8 : 0;
  const size_t lines = 6 * (W * p.slots + 2 * kGuard) * 2 + 9 * W * 2;
  const size_t rows_out = ext * W * 16;   // best_k, right_k, disp, conf
  const size_t result = 2 * W * H * 4;    // disparity + confidence
  const size_t intensity = o.adaptive_p2 ? W * H * 4 : 0;
  p.peak_bytes = p.volume_bytes + census + lines + rows_out + result + intensity;
  return p;
}

std::unique_ptr<Matcher> make_sgm_matcher(const SgmOptions& options) {
  std::vector<std::string> v;
  RangeCheck rc{v};
  SgmOptions copy = options;
  copy.visit(rc);
  for (auto& s : options.violations()) v.push_back(std::move(s));
  throw_violations(kStage, v);
  return std::make_unique<SgmMatcher>(options);
}

MatcherInfo sgm_info() {
  return {"sgm", "Semi-global matching, census or SAD cost, 4 or 8 paths (8- and 16-bit)", "sgm.", true,
          [](OptionSet& o) { declare_options(o, "sgm.", SgmOptions{}, "sgm"); },
          [](const OptionSet& o) { return load_options<SgmOptions>(o, "sgm.").violations(); },
          [](const OptionSet& o) { return make_sgm_matcher(load_options<SgmOptions>(o, "sgm.")); }};
}

}  // namespace noctua::stereo
