// AVX-512 build of the SGM kernels whose work grows with W x H x D (compiled with
// -mavx512f -mavx512bw -mavx512vl -mavx512vpopcntdq; chosen at run time when the
// CPU has them). Each computes exactly what its portable twin in sgm_kernels.cpp
// computes. The census cost counts 8 codes per VPOPCNTQ where scalar popcnt counts
// one; path steps and winner searches take 32 uint16 slots per instruction. Path
// steps for slot counts that are not a multiple of 32 use the AVX2 kernels.
#include <immintrin.h>

#include <algorithm>
#include <vector>

#include "stereo/sgm_kernels.hpp"

namespace noctua::stereo::sgm {
namespace {

constexpr int kLanes512 = 32;

// Costs of slots [k, k + 8) as 8 bytes (low half): popcount where the slot is in
// [lo, hi], kInvalidCost elsewhere; slot k reads rrev[j].
inline __m128i masked(int k, __m512i vlo, __m512i vhi, const uint64_t* rrev, long long j, __m512i vl) {
  const __m512i idx = _mm512_add_epi64(_mm512_set1_epi64(k), _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7));
  const __mmask8 m = _mm512_cmpge_epi64_mask(idx, vlo) & _mm512_cmple_epi64_mask(idx, vhi);
  const __m512i invalid = _mm512_set1_epi64(kInvalidCost);
  if (!m) return _mm512_cvtepi64_epi8(invalid);
  // Some lane is valid, so j >= -7: inside the row's padding; only lanes in m
  // are read.
  const __m512i v = _mm512_maskz_loadu_epi64(m, rrev + j);
  return _mm512_cvtepi64_epi8(_mm512_mask_mov_epi64(invalid, m, _mm512_popcnt_epi64(_mm512_xor_si512(v, vl))));
}

void census_cost(const uint64_t* left, const uint64_t* right, int width, int dmin, int ndisp, int dp,
                 uint8_t* out) {
  // The right row reversed and padded by dp codes on both sides, so that slot k
  // of pixel x reads rrev[jbase + k] with increasing addresses; masked loads
  // never touch the lanes outside [lo, hi].
  thread_local std::vector<uint64_t> buf;
  buf.resize(static_cast<size_t>(width) + 2 * dp);
  uint64_t* rrev = buf.data() + dp;
  for (int j = 0; j < width; ++j) rrev[j] = right[width - 1 - j];
  for (int x = 0; x < width; ++x) {
    uint8_t* o = out + static_cast<size_t>(x) * dp;
    // Valid slots: right pixel x - dmin - k in [0, width), k < ndisp.
    const int lo = std::max(0, x - dmin - (width - 1)), hi = std::min(ndisp - 1, x - dmin);
    const __m512i vlo = _mm512_set1_epi64(lo), vhi = _mm512_set1_epi64(hi);
    const __m512i vl = _mm512_set1_epi64(static_cast<long long>(left[x]));
    // Right pixel of slot k: x - dmin - k = width - 1 - j, so j = width - 1 - x + dmin + k.
    const long long jbase = static_cast<long long>(width) - 1 - x + dmin;
    // dp is a multiple of 16: blocks of 16 slots, unmasked where all are valid.
    for (int k = 0; k < dp; k += 16) {
      __m128i lo8, hi8;
      if (k >= lo && k + 15 <= hi) {
        const uint64_t* r = rrev + (jbase + k);
        lo8 = _mm512_cvtepi64_epi8(_mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(r), vl)));
        hi8 = _mm512_cvtepi64_epi8(_mm512_popcnt_epi64(_mm512_xor_si512(_mm512_loadu_si512(r + 8), vl)));
      } else {
        lo8 = masked(k, vlo, vhi, rrev, jbase + k, vl);
        hi8 = masked(k + 8, vlo, vhi, rrev, jbase + k + 8, vl);
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + k), _mm_unpacklo_epi64(lo8, hi8));
    }
  }
}

// out[j] = v[j - 1], out[0] = before[31].
inline __m512i lanes_up(__m512i before, __m512i v) {
  const __m512i idx = _mm512_set_epi16(62, 61, 60, 59, 58, 57, 56, 55, 54, 53, 52, 51, 50, 49, 48, 47, 46, 45,
                                       44, 43, 42, 41, 40, 39, 38, 37, 36, 35, 34, 33, 32, 31);
  return _mm512_permutex2var_epi16(before, idx, v);
}
// out[j] = v[j + 1], out[31] = after[0].
inline __m512i lanes_down(__m512i v, __m512i after) {
  const __m512i idx = _mm512_set_epi16(32, 31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15,
                                       14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1);
  return _mm512_permutex2var_epi16(v, idx, after);
}

inline uint16_t hmin16(__m512i v) {
  const __m256i h = _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
  return static_cast<uint16_t>(_mm_extract_epi16(_mm_minpos_epu16(m), 0));
}

inline __m512i cost32(const uint8_t* c) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c)));
}

// The path recurrence for 32 slots: C + min(L, L(k-1) + P1, L(k+1) + P1, jump) - pmin,
// given lm1 = L(k-1) + P1 and lu1 = L(k+1) + P1. Callers add P1 (saturating)
// to each predecessor vector once and shift that: shifting commutes with the
// add, also for the saturated "no slot" lanes, so it saves an add per shift.
inline __m512i recur(__m512i c, __m512i l, __m512i lm1, __m512i lu1, __m512i jump, __m512i pmin) {
  const __m512i t = _mm512_min_epu16(_mm512_min_epu16(l, jump), _mm512_min_epu16(lm1, lu1));
  return _mm512_add_epi16(c, _mm512_sub_epi16(t, pmin));
}

// Sweep state of one row: the previous pixel's L held in registers (a sweep is a
// chain from pixel to pixel; see the AVX2 build).
template <int NV>
struct SweepRow {
  __m512i L[NV], pmin, jump;
  const uint8_t* cost;
  const uint16_t* p2;
  uint16_t* sum;
};

template <int NV, bool kAdd>
inline void sweep_step(SweepRow<NV>& r, int i, int x, __m512i vp1) {
  constexpr int dp = NV * kLanes512;
  const __m512i inf = _mm512_set1_epi16(-1);
  const uint8_t* c = r.cost + static_cast<size_t>(x) * dp;
  uint16_t* s = r.sum + static_cast<size_t>(x) * dp;
  if (i > 0) r.jump = _mm512_adds_epu16(r.pmin, _mm512_set1_epi16(static_cast<short>(r.p2[x])));
  __m512i next[NV], l1[NV];
  for (int v = 0; v < NV; ++v) l1[v] = _mm512_adds_epu16(r.L[v], vp1);
  __m512i mins = inf;
  for (int v = 0; v < NV; ++v) {
    const __m512i lm1 = lanes_up(v == 0 ? inf : l1[v - 1], l1[v]);
    const __m512i lu1 = lanes_down(l1[v], v + 1 == NV ? inf : l1[v + 1]);
    next[v] = recur(cost32(c + v * kLanes512), r.L[v], lm1, lu1, r.jump, r.pmin);
    mins = _mm512_min_epu16(mins, next[v]);
    uint16_t* o = s + v * kLanes512;
    _mm512_storeu_si512(o, kAdd ? _mm512_adds_epu16(_mm512_loadu_si512(o), next[v]) : next[v]);
  }
  for (int v = 0; v < NV; ++v) r.L[v] = next[v];
  r.pmin = _mm512_set1_epi16(static_cast<short>(hmin16(mins)));
}

// One direction of nrows rows, stepped together so that their chains overlap.
template <int NV, bool kAdd>
void sweep(const HorizontalRow* rows, int nrows, int width, int dir, uint16_t p1) {
  const __m512i vp1 = _mm512_set1_epi16(static_cast<short>(p1));
  SweepRow<NV> r[2];
  for (int j = 0; j < nrows; ++j) {
    for (int v = 0; v < NV; ++v) r[j].L[v] = _mm512_setzero_si512();  // zero predecessor: L = C
    r[j].pmin = r[j].jump = _mm512_setzero_si512();
    r[j].cost = rows[j].cost;
    r[j].p2 = dir > 0 ? rows[j].p2_lr : rows[j].p2_rl;
    r[j].sum = rows[j].sum;
  }
  for (int i = 0; i < width; ++i) {
    const int x = dir > 0 ? i : width - 1 - i;
    sweep_step<NV, kAdd>(r[0], i, x, vp1);
    if (nrows == 2) sweep_step<NV, kAdd>(r[1], i, x, vp1);
  }
}

template <int NV>
void horizontal_n(const HorizontalRow* rows, int nrows, int width, uint16_t p1) {
  for (int j = 0; j < nrows; j += 2) {
    const int n = std::min(2, nrows - j);
    sweep<NV, false>(rows + j, n, width, 1, p1);
    sweep<NV, true>(rows + j, n, width, -1, p1);
  }
}

void horizontal(const HorizontalRow* rows, int nrows, int width, int dp, uint16_t p1, uint16_t* scratch) {
  switch (dp) {
    case 32: return horizontal_n<1>(rows, nrows, width, p1);
    case 64: return horizontal_n<2>(rows, nrows, width, p1);
    case 96: return horizontal_n<3>(rows, nrows, width, p1);
    case 128: return horizontal_n<4>(rows, nrows, width, p1);
    case 160: return horizontal_n<5>(rows, nrows, width, p1);
    case 192: return horizontal_n<6>(rows, nrows, width, p1);
    case 224: return horizontal_n<7>(rows, nrows, width, p1);
    case 256: return horizontal_n<8>(rows, nrows, width, p1);
    default: return avx2_kernels()->horizontal(rows, nrows, width, dp, p1, scratch);
  }
}

// N ring directions (see LineDir); DP fixes dp at compile time. As in the AVX2
// build, each predecessor vector is loaded one vector ahead of the in-place store
// and its neighbouring slots come from registers.
template <int N, int DP>
void line_n(const uint8_t* cost, int width, int x0, int x1, uint16_t p1, const LineDir* dirs,
            const uint16_t* zeros, uint16_t* sum) {
  constexpr int dp = DP, nv = DP / kLanes512;
  const int ring = width + 1;
  const __m512i vp1 = _mm512_set1_epi16(static_cast<short>(p1)), inf = _mm512_set1_epi16(-1);
  for (int x = x0; x < x1; ++x) {
    const uint16_t* src[N];
    uint16_t* dst[N];
    int slot[N];
    // cur1, before1: cur and its predecessor vector plus P1 (see recur).
    __m512i pmin[N], jump[N], cur[N], cur1[N], before1[N], mins[N];
    for (int i = 0; i < N; ++i) {
      const LineDir& d = dirs[i];
      const int px = x + d.dx;
      const bool start = d.first || px < 0 || px >= width;
      slot[i] = x + d.offset < ring ? x + d.offset : x + d.offset - ring;
      dst[i] = d.line + static_cast<size_t>(slot[i]) * dp;
      src[i] = start ? zeros + kGuard : dst[i];
      const uint16_t m = start ? 0 : d.mins[slot[i]];
      pmin[i] = _mm512_set1_epi16(static_cast<short>(m));
      jump[i] = _mm512_set1_epi16(static_cast<short>(std::min<uint32_t>(uint32_t(m) + d.p2[x], 0xFFFF)));
      cur[i] = _mm512_loadu_si512(src[i]);
      cur1[i] = _mm512_adds_epu16(cur[i], vp1);
      before1[i] = inf;
      mins[i] = inf;
    }
    const uint8_t* c = cost + static_cast<size_t>(x) * dp;
    uint16_t* s = sum + static_cast<size_t>(x) * dp;
    for (int v = 0; v < nv; ++v) {
      const __m512i vc = cost32(c + v * kLanes512);
      __m512i vs = _mm512_loadu_si512(s + v * kLanes512);
      for (int i = 0; i < N; ++i) {
        const __m512i next = v + 1 < nv ? _mm512_loadu_si512(src[i] + (v + 1) * kLanes512) : inf;
        const __m512i next1 = _mm512_adds_epu16(next, vp1);
        const __m512i L =
            recur(vc, cur[i], lanes_up(before1[i], cur1[i]), lanes_down(cur1[i], next1), jump[i], pmin[i]);
        _mm512_storeu_si512(dst[i] + v * kLanes512, L);
        mins[i] = _mm512_min_epu16(mins[i], L);
        vs = _mm512_adds_epu16(vs, L);
        before1[i] = cur1[i];
        cur[i] = next;
        cur1[i] = next1;
      }
      _mm512_storeu_si512(s + v * kLanes512, vs);
    }
    for (int i = 0; i < N; ++i) dirs[i].mins[slot[i]] = hmin16(mins[i]);
  }
}

template <int N>
bool line_dp(const uint8_t* cost, int width, int x0, int x1, int dp, uint16_t p1, const LineDir* dirs,
             const uint16_t* zeros, uint16_t* sum) {
  switch (dp) {
    case 32: return line_n<N, 32>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    case 64: return line_n<N, 64>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    case 96: return line_n<N, 96>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    case 128: return line_n<N, 128>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    case 192: return line_n<N, 192>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    case 256: return line_n<N, 256>(cost, width, x0, x1, p1, dirs, zeros, sum), true;
    default: return false;
  }
}

void line(const uint8_t* cost, int width, int x0, int x1, int dp, uint16_t p1, const LineDir* dirs,
          int ndirs, const uint16_t* zeros, uint16_t* sum) {
  bool done = false;
  switch (ndirs) {
    case 1: done = line_dp<1>(cost, width, x0, x1, dp, p1, dirs, zeros, sum); break;
    case 2: done = line_dp<2>(cost, width, x0, x1, dp, p1, dirs, zeros, sum); break;
    case 3: done = line_dp<3>(cost, width, x0, x1, dp, p1, dirs, zeros, sum); break;
    default: break;
  }
  if (!done) avx2_kernels()->line(cost, width, x0, x1, dp, p1, dirs, ndirs, zeros, sum);
}

// Lanes j of the 32 slots [k, k + 32) with lo <= k + j <= hi.
inline __mmask32 slots_in(int k, int lo, int hi) {
  const int a = std::clamp(lo - k, 0, 32), b = std::clamp(hi - k + 1, 0, 32);
  return static_cast<__mmask32>(((uint64_t{1} << b) - 1) & ~((uint64_t{1} << a) - 1));
}

// wta of one pixel whose NV * 32 slots are all valid, from registers.
template <int NV>
inline void wta_full(const __m512i (&v)[NV], int32_t* best_k, uint16_t* best, uint16_t* second) {
  __m512i vmin = v[0];
  for (int i = 1; i < NV; ++i) vmin = _mm512_min_epu16(vmin, v[i]);
  const uint16_t bv = hmin16(vmin);
  const __m512i vb = _mm512_set1_epi16(static_cast<short>(bv));
  int bk = 0;
  for (int i = 0; i < NV; ++i)
    if (const uint32_t hit = _mm512_cmpeq_epu16_mask(v[i], vb)) {
      bk = i * kLanes512 + __builtin_ctz(hit);
      break;
    }
  // Second best: the (at most two) vectors holding bk - 1 .. bk + 1 are masked.
  const __m512i ones = _mm512_set1_epi16(-1);
  __m512i vsec = ones;
  for (int i = 0; i < NV; ++i) {
    const int k = i * kLanes512;
    vsec = (k + kLanes512 <= bk - 1 || k > bk + 1)
               ? _mm512_min_epu16(vsec, v[i])
               : _mm512_min_epu16(vsec, _mm512_mask_mov_epi16(ones, ~slots_in(k, bk - 1, bk + 1), v[i]));
  }
  *best_k = bk;
  *best = bv;
  *second = hmin16(vsec);
}

// wta of one pixel over the valid slots [lo, hi] only (masked loads).
inline void wta_masked(const uint16_t* s, int lo, int hi, int32_t* best_k, uint16_t* best, uint16_t* second) {
  const __m512i ones = _mm512_set1_epi16(-1);
  const int k0 = lo / kLanes512 * kLanes512;
  __m512i vmin = ones;
  for (int k = k0; k <= hi; k += kLanes512)
    vmin = _mm512_min_epu16(vmin, _mm512_mask_loadu_epi16(ones, slots_in(k, lo, hi), s + k));
  const uint16_t bv = hmin16(vmin);
  const __m512i vb = _mm512_set1_epi16(static_cast<short>(bv));
  int bk = -1;
  for (int k = k0; k <= hi && bk < 0; k += kLanes512) {
    const __mmask32 m = slots_in(k, lo, hi);
    const uint32_t hit = _mm512_mask_cmpeq_epu16_mask(m, _mm512_mask_loadu_epi16(ones, m, s + k), vb);
    if (hit) bk = k + __builtin_ctz(hit);
  }
  // Second best: slots bk - 1 .. bk + 1 left out.
  __m512i vsec = ones;
  for (int k = k0; k <= hi; k += kLanes512) {
    const __mmask32 m = slots_in(k, lo, hi) & ~slots_in(k, bk - 1, bk + 1);
    vsec = _mm512_min_epu16(vsec, _mm512_mask_loadu_epi16(ones, m, s + k));
  }
  *best_k = bk;
  *best = bv;
  *second = hmin16(vsec);
}

// Masked loads and stores touch only the slots in [lo, hi], whatever dp is.
void wta(const uint16_t* sum, int width, int x0, int x1, int dp, int dmin, int ndisp, int32_t* best_k,
         uint16_t* best, uint16_t* second) {
  for (int x = x0; x < x1; ++x) {
    const uint16_t* s = sum + static_cast<size_t>(x) * dp;
    const int lo = std::max(0, x - dmin - (width - 1)), hi = std::min(ndisp - 1, x - dmin);
    if (lo > hi)
      best_k[x] = -1, best[x] = 0xFFFF, second[x] = 0xFFFF;
    else
      wta_masked(s, lo, hi, best_k + x, best + x, second + x);
  }
}

// The right view's running minima. As in the AVX2 build: one scan of the left
// pixels, right pixels in reversed order (entry j = xr1 - 1 - xr) so that
// consecutive slots update consecutive entries; sums are capped at 32766 so that
// a signed compare orders them.
struct RightMinima {
  std::vector<int16_t> cost, k;
  void reset(int n) {
    cost.assign(n, 0x7FFF);
    k.assign(n, -1);
  }
  // Slots [k, k + 32) of one left pixel whose entry for slot k is jbase + k.
  void update(__m512i sums, int k, int jbase, __mmask32 m) {
    const __m512i lanes = _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14,
                                           13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i c = _mm512_min_epu16(sums, _mm512_set1_epi16(0x7FFE));
    int16_t* pb = cost.data() + (jbase + k);  // lanes in m address entries in [0, n) only
    const __m512i old = _mm512_maskz_loadu_epi16(m, pb);
    const __mmask32 better = _mm512_mask_cmpgt_epi16_mask(m, old, c);
    _mm512_mask_storeu_epi16(pb, better, c);
    _mm512_mask_storeu_epi16(this->k.data() + (jbase + k), better,
                             _mm512_add_epi16(_mm512_set1_epi16(static_cast<short>(k)), lanes));
  }
};

void right_wta(const uint16_t* sum, int width, int xr0, int xr1, int dp, int dmin, int ndisp, int32_t* best_k) {
  const int n = xr1 - xr0;
  if (n <= 0) return;
  thread_local RightMinima r;
  r.reset(n);
  const int xa = std::max(0, xr0 + dmin), xb = std::min(width - 1, xr1 - 1 + dmin + ndisp - 1);
  for (int x = xa; x <= xb; ++x) {
    const int klo = std::max(0, x - dmin - (xr1 - 1)), khi = std::min(ndisp - 1, x - dmin - xr0);
    if (klo > khi) continue;
    const uint16_t* s = sum + static_cast<size_t>(x) * dp;
    const int jbase = xr1 - 1 - x + dmin;  // entry j of slot k is jbase + k, in [0, n) for valid k
    for (int k = klo / kLanes512 * kLanes512; k <= khi; k += kLanes512) {
      const __mmask32 m = slots_in(k, klo, khi);
      r.update(_mm512_maskz_loadu_epi16(m, s + k), k, jbase, m);
    }
  }
  for (int xr = xr0; xr < xr1; ++xr) best_k[xr] = r.k[xr1 - 1 - xr];
}

// wta and right_wta of a whole row in one pass: each pixel's sums are loaded
// once (a row of sums is larger than L1) and serve both views. For a whole row
// the right view's valid slots of left pixel x are the same [lo, hi] as its own.
template <int NV>
void wta_both_n(const uint16_t* sum, int width, int dmin, int ndisp, int32_t* best_k, uint16_t* best,
                uint16_t* second, int32_t* right_k) {
  constexpr int dp = NV * kLanes512;
  thread_local RightMinima r;
  r.reset(width);
  for (int x = 0; x < width; ++x) {
    const uint16_t* s = sum + static_cast<size_t>(x) * dp;
    const int lo = std::max(0, x - dmin - (width - 1)), hi = std::min(ndisp - 1, x - dmin);
    if (lo > hi) {
      best_k[x] = -1, best[x] = 0xFFFF, second[x] = 0xFFFF;
      continue;
    }
    const int jbase = width - 1 - x + dmin;
    if (lo == 0 && hi + 1 == dp) {  // all valid (most pixels): no masks
      __m512i v[NV];
      for (int i = 0; i < NV; ++i) v[i] = _mm512_loadu_si512(s + i * kLanes512);
      wta_full<NV>(v, best_k + x, best + x, second + x);
      for (int i = 0; i < NV; ++i) r.update(v[i], i * kLanes512, jbase, ~__mmask32{0});
      continue;
    }
    wta_masked(s, lo, hi, best_k + x, best + x, second + x);
    for (int k = lo / kLanes512 * kLanes512; k <= hi; k += kLanes512) {
      const __mmask32 m = slots_in(k, lo, hi);
      r.update(_mm512_maskz_loadu_epi16(m, s + k), k, jbase, m);
    }
  }
  for (int xr = 0; xr < width; ++xr) right_k[xr] = r.k[width - 1 - xr];
}

void wta_both(const uint16_t* sum, int width, int dp, int dmin, int ndisp, int32_t* best_k, uint16_t* best,
              uint16_t* second, int32_t* right_k) {
  switch (dp) {
    case 32: return wta_both_n<1>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    case 64: return wta_both_n<2>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    case 96: return wta_both_n<3>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    case 128: return wta_both_n<4>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    case 192: return wta_both_n<6>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    case 256: return wta_both_n<8>(sum, width, dmin, ndisp, best_k, best, second, right_k);
    default:
      wta(sum, width, 0, width, dp, dmin, ndisp, best_k, best, second);
      right_wta(sum, width, 0, width, dp, dmin, ndisp, right_k);
  }
}

}  // namespace

const Kernels* avx512_kernels() {
  static const Kernels* k = []() -> const Kernels* {
    const Kernels* avx2 = avx2_kernels();
    if (!avx2 || !__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512bw") ||
        !__builtin_cpu_supports("avx512vl") || !__builtin_cpu_supports("avx512vpopcntdq"))
      return nullptr;
    static Kernels k512 = *avx2;
    k512.name = "avx512";
    k512.census_cost = census_cost;
    k512.horizontal = horizontal;
    k512.line = line;
    k512.wta = wta;
    k512.right_wta = right_wta;
    k512.wta_both = wta_both;
    return &k512;
  }();
  return k;
}

}  // namespace noctua::stereo::sgm
