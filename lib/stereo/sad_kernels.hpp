#pragma once
// Inner loops of the local correlation matchers (local_matcher.hpp) and of the
// winner-take-all over a cost row (wta.hpp), in two builds that give bit-identical
// results: a portable scalar reference (sad_kernels.cpp) and AVX2 intrinsics
// (sad_kernels_avx2.cpp), chosen at run time with cv::checkHardwareSupport.
// All arithmetic is on unsigned integers, so the two builds cannot differ.
//
// Cost-row layout. A row of image columns j = 0..n-1 holds `stride` lanes per
// column, column-major in disparity: element [j * stride + k] is the cost of
// column j at disparity index k (disparity = range.min + k). Lanes k >= ndisp are
// padding; stride is a multiple of the vector width (16 lanes for uint16 costs,
// 8 for uint32) and buffers are 32-byte aligned.
//
// Types: P is the pixel type (uint8_t or uint16_t), T the cost type. The matcher
// uses uint16_t costs for 8-bit input when the largest possible cost fits
// (255 x pixels summed <= 65534), uint32_t otherwise. Sums are modular in T; the
// matcher picks T so that every box sum is exact.
#include <cstdint>

namespace noctua::stereo::kernels {

// Column sums, SAD box sums and the five-window combination for one image row.
template <class P, class T>
struct SadKernels {
  // col[j * stride + k] += |l_add[j] - r_add[k - j]|  -  |l_sub[j] - r_sub[k - j]|
  // for j < n, k < stride. r_* point into a reversed right row (rev[i] = right[W-1-i])
  // placed so that r[k - j] is the right pixel that column j meets at index k.
  // l_sub == nullptr adds only (initialisation).
  void (*update_columns)(T* col, int n, int stride, const P* l_add, const P* r_add,
                         const P* l_sub, const P* r_sub);
  // box[j * stride + k] = sum over i < w of col[(j + i) * stride + k], j < n:
  // a horizontal running sum (two operations per element whatever w is).
  void (*box_row)(const T* col, T* box, int n, int w, int stride);
  // Five-window cost, Hirschmüller et al. 2002:
  // out[j] = mid[j + rx] + the two smallest of {top[j], top[j + 2rx], bot[j], bot[j + 2rx]}
  // (whole columns of `stride` lanes; top/mid/bot are box rows y - ry, y, y + ry).
  void (*combine5)(const T* top, const T* mid, const T* bot, T* out, int n, int rx, int stride);
};

// Minimum searches over a cost row. Lanes >= ndisp must hold the maximum of T and
// real costs must be below it.
template <class T>
struct CostRowKernels {
  // Per column j < n: best[j] = smallest k < ndisp with the minimum cost,
  // best_cost[j] = that cost, second_cost[j] = minimum over k with |k - best| >= 2
  // (max of T when there is none). second_cost == nullptr skips the second search.
  void (*argmin_row)(const T* cost, int n, int ndisp, int stride, int32_t* best, T* best_cost,
                     T* second_cost);
  // Right-view winners from the same row: right pixel q (q = j - k, so
  // q in [-(ndisp-1), n-1]) gathers cost[j * stride + k] over every (j, k) with
  // j - k = q; right_best[q + ndisp - 1] = the smallest such k with the minimum cost.
  void (*right_argmin_row)(const T* cost, int n, int ndisp, int stride, int32_t* right_best);
};

// force_scalar selects the reference build; otherwise AVX2 where the CPU has it.
template <class P, class T>
const SadKernels<P, T>& sad_kernels(bool force_scalar);
template <class T>
const CostRowKernels<T>& cost_row_kernels(bool force_scalar);

// True when the AVX2 build is present and the CPU supports it.
bool avx2_available();

// Vector width in lanes for cost type T (the stride granularity).
template <class T>
constexpr int cost_lanes() {
  return 32 / static_cast<int>(sizeof(T));
}

// The AVX2 builds (sad_kernels_avx2.cpp); call only when avx2_available().
template <class P, class T>
const SadKernels<P, T>& sad_kernels_avx2();
template <class T>
const CostRowKernels<T>& cost_row_kernels_avx2();

}  // namespace noctua::stereo::kernels
