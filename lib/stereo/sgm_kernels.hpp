#pragma once
// Inner loops of semi-global matching (sgm_matcher.hpp), in a portable build
// (sgm_kernels.cpp) and an AVX2 build (sgm_kernels_avx2.cpp, 16 x uint16 lanes over
// disparities). Both produce the same bits for the same inputs; tests compare them.
//
// Layout. A cost or aggregated row holds `width` pixels of `dp` disparity slots
// each (pixel-major, slot k = disparity dmin + k). dp is the number of disparities
// rounded up to a multiple of kLanes; slots past the range (and (x, d) pairs whose
// right pixel x - d is outside the image) carry kInvalidCost.
//
// Path recurrence (Hirschmüller 2008), for one direction r and pixel p with
// predecessor q = p - r:
//   L(p, k) = C(p, k) + min(L(q, k), L(q, k-1) + P1, L(q, k+1) + P1, min_j L(q, j) + P2)
//             - min_j L(q, j)
// with L(q, -1) = L(q, dp) = infinity and L(p, k) = C(p, k) where p has no
// predecessor. Then 0 <= L <= C + P2, so with C <= 255 and P2 <= 8000 an L fits 16
// bits; sums over paths saturate at 65535 (only invalid slots can reach it).
#include <cstdint>

namespace noctua::stereo::sgm {

constexpr int kLanes = 16;            // uint16 lanes of one AVX2 register
constexpr int kGuard = kLanes;        // readable uint16 slots before and after an L line
constexpr uint8_t kInvalidCost = 255;

// One vertical or diagonal aggregation direction, as seen from the image row
// being computed. Its L values live in a ring of (width + 1) pixel slots, updated
// in place: pixel x of this row takes slot (x + offset) mod (width + 1), which on
// entry holds L of its predecessor x + dx on the previous row (the caller adds dx
// to offset from one row to the next). Every slot is read and written by one
// pixel only, so there is no second line buffer and the rows of all directions
// stay in cache together.
struct LineDir {
  int dx = 0;                    // predecessor of x is x + dx on the previous row
  int offset = 0;                // in [0, width + 1)
  bool first = false;            // no previous row: every pixel starts a path
  uint16_t* line = nullptr;      // (width + 1) x dp
  uint16_t* mins = nullptr;      // (width + 1): min over the slots of each pixel's L
  const uint16_t* p2 = nullptr;  // per x: P2 of the step into x (adaptive P2 applied)
};

// One row of the horizontal pass. p2_lr[x], p2_rl[x]: P2 of the step into x
// from x - 1 and from x + 1.
struct HorizontalRow {
  const uint8_t* cost = nullptr;
  const uint16_t* p2_lr = nullptr;
  const uint16_t* p2_rl = nullptr;
  uint16_t* sum = nullptr;
};

using CensusCostFn = void (*)(const uint64_t* left, const uint64_t* right, int width, int dmin,
                              int ndisp, int dp, uint8_t* out);

struct Kernels {
  const char* name;
  // out[x * dp + k] = popcount(left[x] ^ right[x - dmin - k]), kInvalidCost where
  // k >= ndisp or x - dmin - k is outside [0, width).
  CensusCostFn census_cost;
  // Same slots with min(|left - right| >> shift, 254) (254 keeps 255 for invalid
  // pairs distinguishable in a dump; it never matters for matching).
  void (*sad_cost_8u)(const uint8_t* left, const uint8_t* right, int width, int dmin, int ndisp,
                      int dp, int shift, uint8_t* out);
  void (*sad_cost_16u)(const uint16_t* left, const uint16_t* right, int width, int dmin,
                       int ndisp, int dp, int shift, uint8_t* out);
  // Left-to-right and right-to-left paths of nrows (1 or 2) independent rows:
  // sum = L_lr + L_rl per row (two rows let the pixel-to-pixel chains of both
  // overlap). scratch: 2 * (dp + 2 * kGuard) uint16, 32-byte aligned.
  void (*horizontal)(const HorizontalRow* rows, int nrows, int width, int dp, uint16_t p1, uint16_t* scratch);
  // One row step of ndirs (1..3) directions for pixels [x0, x1): updates each
  // direction's ring and adds each L into sum (saturating). zeros: dp + 2 * kGuard
  // zero slots (the predecessor of a path start).
  void (*line)(const uint8_t* cost, int width, int x0, int x1, int dp, uint16_t p1,
               const LineDir* dirs, int ndirs, const uint16_t* zeros, uint16_t* sum);
  // Winner-take-all of the left view for pixels [x0, x1), over the slots k whose
  // right pixel x - dmin - k lies in the image and k < ndisp: best_k (smallest k
  // among equal costs, -1 when no slot is valid), best cost and second cost = min
  // over valid k with |k - best_k| > 1 (65535 when none).
  void (*wta)(const uint16_t* sum, int width, int x0, int x1, int dp, int dmin, int ndisp,
              int32_t* best_k, uint16_t* best, uint16_t* second);
  // Winner-take-all of the right view from the same sums, for right pixels
  // [xr0, xr1): best_k = argmin over k of sum(xr + dmin + k, k) (smallest k on
  // ties, -1 when no slot is valid; sums above 32766 compare equal).
  void (*right_wta)(const uint16_t* sum, int width, int xr0, int xr1, int dp, int dmin,
                    int ndisp, int32_t* best_k);
  // wta and right_wta of a whole row ([0, width) both) in one pass over the sums;
  // nullptr where the build has none (then call the two).
  void (*wta_both)(const uint16_t* sum, int width, int dp, int dmin, int ndisp, int32_t* best_k,
                   uint16_t* best, uint16_t* second, int32_t* right_k);
};

const Kernels& scalar_kernels();
// nullptr when the AVX2 build is absent.
const Kernels* avx2_kernels();
// AVX-512 (sgm_kernels_avx512.cpp: census cost, path steps, winner searches; the rest from
// AVX2) when the CPU has AVX512F/BW/VL and VPOPCNTDQ, else nullptr.
const Kernels* avx512_kernels();
// The widest of AVX-512, AVX2 and portable that the CPU runs, unless force_scalar.
const Kernels& select_kernels(bool force_scalar);

}  // namespace noctua::stereo::sgm
