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

constexpr const char* kSgmStage = "sgm";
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

// Memory of one stripe task, kept by the matcher between calls (a volume's first
// touch costs as much as aggregating it).
struct Workspace {
  Buffer<uint16_t> sum;      // S of the stripe's output rows, + kLanes (right-view reads)
  Buffer<uint16_t> spare;    // S row of overlap rows (their sums are never used)
  Buffer<uint8_t> cost;      // C of the stripe's output rows, + one row for overlap rows
  Buffer<uint16_t> lines;    // 3 directions x ring of (W + 1) x dp
  Buffer<uint16_t> mins;     // 3 directions x (W + 1)
  Buffer<uint16_t> p2;       // 3 directions x W
  Buffer<uint16_t> p2_h;     // 4 x W: P2 of the horizontal steps (2 rows)
  Buffer<uint16_t> hbuf;     // horizontal-pass scratch
  Buffer<uint16_t> zeros;
  Buffer<int32_t> best_k, right_k;
  Buffer<uint16_t> best, second;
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

// Objects handed out to concurrent calls and taken back for reuse.
template <class T>
class Pool {
 public:
  // The object returns to the pool when the lease ends (also on exceptions).
  struct Lease {
    Pool* pool;
    std::unique_ptr<T> object;
    Lease(Lease&&) = default;
    ~Lease() {
      if (object) pool->release(std::move(object));
    }
    T* operator->() const { return object.get(); }
    T& operator*() const { return *object; }
  };
  Lease acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return {this, std::make_unique<T>()};
    Lease l{this, std::move(free_.back())};
    free_.pop_back();
    return l;
  }

 private:
  void release(std::unique_ptr<T> object) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(object));
  }
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> free_;
};

// Read-only inputs of one match, shared by the stripe tasks.
struct Context {
  const sgm::Kernels* k = nullptr;
  cv::Mat left, right;      // one channel, 8U or 16U
  cv::Mat intensity;        // CV_32S copy of left (adaptive P2), else empty
  CensusImage cl, cr;
  int W = 0, H = 0, dmin = 0, D = 0, dp = 0;
  MatchResult* out = nullptr;
};

class SgmMatcher : public Matcher {
 public:
  explicit SgmMatcher(SgmOptions o) : o_(std::move(o)) {}

  void compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
               bool with_confidence) const override;

 private:
  void run_stripe(const Context& c, Workspace& ws, int y0, int y1, int out0, int out1) const;
  void cost_row(const Context& c, int y, uint8_t* out) const;
  void finish_row(const Context& c, Workspace& ws, const uint8_t* cost, const uint16_t* srow, int y) const;

  SgmOptions o_;
  // Buffers kept across calls (stripe workspaces, per-frame census images), so
  // a batch of frames does not pay page faults for fresh buffers every frame.
  mutable Pool<Workspace> workspaces_;
  mutable Pool<Context> contexts_;
};

void SgmMatcher::cost_row(const Context& c, int y, uint8_t* out) const {
  if (o_.cost == "census")
    c.k->census_cost(c.cl.row(y), c.cr.row(y), c.W, c.dmin, c.D, c.dp, out);
  else if (c.left.depth() == CV_8U)
    c.k->sad_cost_8u(c.left.ptr<uint8_t>(y), c.right.ptr<uint8_t>(y), c.W, c.dmin, c.D, c.dp, o_.sad_shift, out);
  else
    c.k->sad_cost_16u(c.left.ptr<uint16_t>(y), c.right.ptr<uint16_t>(y), c.W, c.dmin, c.D, c.dp, o_.sad_shift, out);
}

// Steps 3-5 on one finished row of S: both views' winners, uniqueness, sub-pixel
// fit, left-right check; writes the output row y.
void SgmMatcher::finish_row(const Context& c, Workspace& ws, const uint8_t* cost, const uint16_t* srow,
                            int y) const {
  const int W = c.W, dp = c.dp;
  int32_t* bk = ws.best_k.data();
  int32_t* rk = ws.right_k.data();
  uint16_t* best = ws.best.data();
  uint16_t* second = ws.second.data();
  if (o_.lr_max_diff >= 0 && c.k->wta_both) {
    c.k->wta_both(srow, W, dp, c.dmin, c.D, bk, best, second, rk);
  } else {
    c.k->wta(srow, W, 0, W, dp, c.dmin, c.D, bk, best, second);
    if (o_.lr_max_diff >= 0) c.k->right_wta(srow, W, 0, W, dp, c.dmin, c.D, rk);
  }
  const Fit fit = fit_of(o_.subpixel);
  float* od = c.out->disparity.ptr<float>(y);
  float* oc = c.out->confidence.ptr<float>(y);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int x = 0; x < W; ++x) {
    const int k = bk[x];
    const int s1 = best[x], s2 = second[x];
    bool ok = k >= 0 && !(o_.uniqueness > 0 && s2 != 0xFFFF &&
                          int64_t(s2) * (100 - o_.uniqueness) < int64_t(s1) * 100);
    if (ok && o_.lr_max_diff >= 0) {
      const int xr = x - (c.dmin + k);
      ok = xr >= 0 && xr < W && rk[xr] >= 0 && std::abs(rk[xr] - k) <= o_.lr_max_diff;
    }
    if (!ok) {
      od[x] = nan, oc[x] = nan;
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
      for (int wx = wx0; wx <= wx1; ++wx) {
        const uint8_t* q = cost + size_t(wx) * dp + k;
        cm += q[-1], c0 += q[0], cp += q[1];
      }
      const uint16_t* s = srow + size_t(x) * dp;
      off = (c0 <= cm && c0 <= cp) ? subpixel_offset(fit, cm, c0, cp)
                                   : subpixel_offset(fit, s[k - 1], s[k], s[k + 1]);
    }
    od[x] = float(c.dmin + k) + off;
    oc[x] = (s2 == 0xFFFF || s2 == 0) ? 0.f : 1.f - float(s1) / float(s2);
  }
}

// One stripe, single-threaded: extended rows [y0, y1), output rows [out0, out1).
void SgmMatcher::run_stripe(const Context& c, Workspace& ws, int y0, int y1, int out0, int out1) const {
  const int W = c.W, dp = c.dp;
  const size_t row_slots = static_cast<size_t>(W) * dp;
  const sgm::Kernels& K = *c.k;
  const uint16_t p1 = static_cast<uint16_t>(o_.P1);
  const bool adaptive = o_.adaptive_p2;
  auto intensity = [&](int y, int x) { return c.intensity.ptr<int32_t>(y)[x]; };
  auto p2_of = [&](int y, int x, int py, int px) {
    return adapt_p2(o_.P1, o_.P2, true, intensity(y, x) - intensity(py, px));
  };
  // C of output row y (kept from the downward pass), or the spare row.
  auto cost_of = [&](int y) {
    return ws.cost.data() + (y >= out0 && y < out1 ? size_t(y - out0) : size_t(out1 - out0)) * row_slots;
  };
  uint8_t* cost = nullptr;        // the row the vertical step works on
  uint16_t* p2_h = ws.p2_h.data();  // P2 of the horizontal steps, 2 rows x (lr, rl) x W
  uint16_t* hbuf = ws.hbuf.data() + ((32 - reinterpret_cast<uintptr_t>(ws.hbuf.data()) % 32) % 32) / 2;
  std::fill(p2_h, p2_h + 4 * W, static_cast<uint16_t>(o_.P2));

  // Vertical (and diagonal) directions, advanced one row at a time; `dy` is the
  // predecessor row's offset. Each direction's ring offset moves by its dx per row.
  const int ndirs = o_.paths == 8 ? 3 : 1;
  const int dxs[3] = {0, -1, 1};
  const int ring = W + 1;
  int offsets[3] = {0, 0, 0};
  auto vertical = [&](int y, int dy, bool first, uint16_t* srow) {
    sgm::LineDir dirs[3];
    for (int j = 0; j < ndirs; ++j) {
      uint16_t* p2 = ws.p2.data() + j * W;
      for (int x = 0; x < W; ++x) {
        const int px = x + dxs[j];
        p2[x] = (adaptive && !first && px >= 0 && px < W) ? p2_of(y, x, y + dy, px)
                                                          : static_cast<uint16_t>(o_.P2);
      }
      offsets[j] = first ? 0 : (offsets[j] + dxs[j] + ring) % ring;
      dirs[j] = {dxs[j], offsets[j], first, ws.lines.data() + size_t(j) * ring * dp, ws.mins.data() + size_t(j) * ring, p2};
    }
    K.line(cost, W, 0, W, dp, p1, dirs, ndirs, ws.zeros.data(), srow);
  };

  // Downward, two rows per step where both are output rows (their horizontal
  // sweeps run interleaved); rows above the output rows feed only the vertical
  // paths.
  auto sum_of = [&](int y) {
    return y >= out0 && y < out1 ? ws.sum.data() + size_t(y - out0) * row_slots : ws.spare.data();
  };
  for (int y = y0; y < out1;) {
    const int n = y >= out0 && y + 1 < out1 ? 2 : 1;
    sgm::HorizontalRow rows[2];
    int nh = 0;
    for (int i = 0; i < n; ++i) {
      const int yy = y + i;
      cost_row(c, yy, cost_of(yy));
      if (yy < out0) continue;
      uint16_t* lr = p2_h + 2 * size_t(i) * W;
      uint16_t* rl = lr + W;
      if (adaptive)
        for (int x = 0; x < W; ++x) {
          if (x > 0) lr[x] = p2_of(yy, x, yy, x - 1);
          if (x + 1 < W) rl[x] = p2_of(yy, x, yy, x + 1);
        }
      rows[nh++] = {cost_of(yy), lr, rl, sum_of(yy)};
    }
    if (nh) K.horizontal(rows, nh, W, dp, p1, hbuf);
    for (int i = 0; i < n; ++i) {
      cost = cost_of(y + i);
      vertical(y + i, -1, y + i == y0, sum_of(y + i));
    }
    y += n;
  }
  // Upward: rows below the output rows feed only the vertical paths; each output
  // row is final once its upward paths are in.
  for (int y = y1 - 1; y >= out0; --y) {
    const bool out = y < out1;
    cost = cost_of(y);
    if (!out) cost_row(c, y, cost);
    uint16_t* srow = sum_of(y);
    vertical(y, 1, y == y1 - 1, srow);
    if (out) finish_row(c, ws, cost, srow, y);
  }
}

void SgmMatcher::compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
                         bool with_confidence) const {
  if (left.size() != right.size() || left.type() != right.type())
    throw_usage(kSgmStage, "", "", "", "left and right images differ in size or type");
  if (left.channels() != 1 || (left.depth() != CV_8U && left.depth() != CV_16U))
    throw_usage(kSgmStage, "", "", "", "needs 8- or 16-bit single-channel input");
  if (left.empty()) throw_usage(kSgmStage, "", "", "", "empty input images");
  const SgmPlan plan = sgm_plan(left.size(), range, o_);

  const auto context = contexts_.acquire();
  Context& c = *context;
  // The pooled context must not keep the caller's images and output alive after
  // the call, also when a stripe throws (destroyed before the lease returns it).
  struct ReleaseInputs {
    Context& c;
    ~ReleaseInputs() {
      c.left.release();
      c.right.release();
      c.out = nullptr;
    }
  } release_inputs{c};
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
    census_transform(left, o_.census_width, o_.census_height, c.cl);
    census_transform(right, o_.census_width, o_.census_height, c.cr);
  }
  // The confidence costs nothing beside the winner search: filled whether asked or not.
  (void)with_confidence;
  out.disparity.create(left.size(), CV_32FC1);
  out.confidence.create(left.size(), CV_32FC1);
  c.out = &out;

  const size_t row_slots = size_t(c.W) * c.dp, ring_slots = row_slots + c.dp;
  auto stripe = [&](int s) {
    const auto ws = workspaces_.acquire();
    ws->sum.resize(size_t(plan.stripe_rows) * row_slots + kLanes);
    ws->spare.resize(row_slots + kLanes);
    ws->cost.resize((size_t(plan.stripe_rows) + 1) * row_slots);
    ws->lines.resize(3 * ring_slots);
    ws->mins.resize(3 * (size_t(c.W) + 1));
    ws->p2.resize(3 * size_t(c.W));
    ws->p2_h.resize(4 * size_t(c.W));
    ws->hbuf.resize(2 * (c.dp + 2 * kGuard) + 2 * kLanes);
    ws->zeros.resize(c.dp + 2 * kGuard);
    ws->best_k.resize(c.W);
    ws->right_k.resize(c.W);
    ws->best.resize(c.W);
    ws->second.resize(c.W);
    const int out0 = s * plan.stripe_rows, out1 = std::min(c.H, out0 + plan.stripe_rows);
    run_stripe(c, *ws, std::max(0, out0 - kStripeOverlap), std::min(c.H, out1 + kStripeOverlap), out0, out1);
  };
  // Waves of at most plan.concurrent stripes keep the volumes in flight within
  // the budget whatever the thread count.
  for (int s0 = 0; s0 < plan.stripes; s0 += plan.concurrent)
    parallel_for_each_index(std::min(plan.concurrent, plan.stripes - s0), [&](size_t i) { stripe(s0 + int(i)); });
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
    throw_usage(kSgmStage, "", "max_disparity", std::to_string(range.max), "must be >= min_disparity");
  const long long n = static_cast<long long>(range.max) - range.min + 1;
  if (n > kMaxDisparities)
    throw_usage(kSgmStage, "", "max_disparity", std::to_string(range.max),
                "at most " + std::to_string(kMaxDisparities) + " disparities");
  p.disparities = static_cast<int>(n);
  p.slots = (p.disparities + kLanes - 1) / kLanes * kLanes;
  const size_t W = size.width, H = size.height;
  if (H == 0) return p;
  const size_t row_bytes = W * p.slots * 3;  // one row of S (2 B) and of C (1 B)
  const size_t budget = static_cast<size_t>(o.max_memory_mb) << 20;
  const size_t fit_rows = budget / row_bytes;
  if (fit_rows < 8)
    throw_usage(kSgmStage, "", "sgm.max_memory_mb", std::to_string(o.max_memory_mb),
                "too small for " + std::to_string(W) + " px x " + std::to_string(p.slots) +
                    " disparity slots (needs at least " + std::to_string((8 * row_bytes >> 20) + 1) + ")");
  // Even stripes of at most stripe_rows rows (and at most what the budget holds).
  const size_t cap = std::min<size_t>(o.stripe_rows, fit_rows);
  p.stripes = static_cast<int>((H + cap - 1) / cap);
  p.stripe_rows = static_cast<int>((H + p.stripes - 1) / p.stripes);
  p.volume_bytes = p.stripe_rows * row_bytes;
  p.concurrent = static_cast<int>(std::clamp<size_t>(budget / p.volume_bytes, 1, p.stripes));
  const size_t census = o.cost == "census" ? 2 * W * H * 8 : 0;
  const size_t task = row_bytes + 3 * (W + 1) * p.slots * 2 + 14 * W * 2 + W * 16;
  const size_t result = 2 * W * H * 4;  // disparity + confidence
  const size_t intensity = o.adaptive_p2 ? W * H * 4 : 0;
  p.peak_bytes = p.concurrent * (p.volume_bytes + task) + census + result + intensity;
  return p;
}

std::unique_ptr<Matcher> make_sgm_matcher(const SgmOptions& options) {
  std::vector<std::string> v;
  RangeCheck rc{v};
  SgmOptions copy = options;
  copy.visit(rc);
  for (auto& s : options.violations()) v.push_back(std::move(s));
  throw_violations(kSgmStage, v);
  return std::make_unique<SgmMatcher>(options);
}

MatcherInfo sgm_info() {
  return {"sgm", "Semi-global matching, census or SAD cost, 4 or 8 paths (8- and 16-bit)", "sgm.", true,
          [](OptionSet& o) { declare_options(o, "sgm.", SgmOptions{}, "sgm"); },
          [](const OptionSet& o) { return load_options<SgmOptions>(o, "sgm.").violations(); },
          [](const OptionSet& o) { return make_sgm_matcher(load_options<SgmOptions>(o, "sgm.")); }};
}

}  // namespace noctua::stereo
