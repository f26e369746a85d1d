// AVX2 build of the kernels in sad_kernels.hpp, vectorised over disparities
// (16 uint16 or 8 uint32 lanes). Compiled with -mavx2; it must stay bit-identical
// to the scalar reference in sad_kernels.cpp.
//
// This file avoids std:: templates and inline functions shared with other
// translation units: an out-of-line copy compiled here with AVX2 could be picked
// by the linker for code that runs on CPUs without it.
#include <immintrin.h>

#include <cstdlib>

#include "stereo/sad_kernels.hpp"

namespace noctua::stereo::kernels {
namespace {

// Lane operations for a cost type.
template <class T>
struct Lanes;

template <>
struct Lanes<uint16_t> {
  static constexpr int N = 16;
  static __m256i add(__m256i a, __m256i b) { return _mm256_add_epi16(a, b); }
  static __m256i sub(__m256i a, __m256i b) { return _mm256_sub_epi16(a, b); }
  static __m256i min(__m256i a, __m256i b) { return _mm256_min_epu16(a, b); }
  static __m256i max(__m256i a, __m256i b) { return _mm256_max_epu16(a, b); }
  static __m256i eq(__m256i a, __m256i b) { return _mm256_cmpeq_epi16(a, b); }
  static __m256i set1(int v) { return _mm256_set1_epi16(static_cast<short>(v)); }
  // |a - b| for values below 2^15 (8-bit pixels).
  static __m256i absdiff(__m256i a, __m256i b) { return _mm256_abs_epi16(_mm256_sub_epi16(a, b)); }
  static __m256i iota() {
    return _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  }
  static uint32_t hmin(__m256i v) {
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m))) & 0xFFFFu;
  }
};

template <>
struct Lanes<uint32_t> {
  static constexpr int N = 8;
  static __m256i add(__m256i a, __m256i b) { return _mm256_add_epi32(a, b); }
  static __m256i sub(__m256i a, __m256i b) { return _mm256_sub_epi32(a, b); }
  static __m256i min(__m256i a, __m256i b) { return _mm256_min_epu32(a, b); }
  static __m256i max(__m256i a, __m256i b) { return _mm256_max_epu32(a, b); }
  static __m256i eq(__m256i a, __m256i b) { return _mm256_cmpeq_epi32(a, b); }
  static __m256i set1(int v) { return _mm256_set1_epi32(v); }
  // |a - b| for values below 2^31 (8- and 16-bit pixels).
  static __m256i absdiff(__m256i a, __m256i b) { return _mm256_abs_epi32(_mm256_sub_epi32(a, b)); }
  static __m256i iota() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
  static uint32_t hmin(__m256i v) {
    __m128i m = _mm_min_epu32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    m = _mm_min_epu32(m, _mm_shuffle_epi32(m, 0x4E));
    m = _mm_min_epu32(m, _mm_shuffle_epi32(m, 0xB1));
    return static_cast<uint32_t>(_mm_cvtsi128_si32(m));
  }
};

// N consecutive pixels widened to cost lanes.
template <class P, class T>
struct Pixels;
template <>
struct Pixels<uint8_t, uint16_t> {
  static __m256i load(const uint8_t* p) {
    return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  }
};
template <>
struct Pixels<uint8_t, uint32_t> {
  static __m256i load(const uint8_t* p) {
    return _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
  }
};
template <>
struct Pixels<uint16_t, uint32_t> {
  static __m256i load(const uint16_t* p) {
    return _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  }
};

inline __m256i ld(const void* p) { return _mm256_load_si256(static_cast<const __m256i*>(p)); }
inline void st(void* p, __m256i v) { _mm256_store_si256(static_cast<__m256i*>(p), v); }

template <class P, class T>
void update_columns(T* col, int n, int stride, const P* l_add, const P* r_add, const P* l_sub,
                    const P* r_sub) {
  using L = Lanes<T>;
  using X = Pixels<P, T>;
  for (int j = 0; j < n; ++j) {
    T* c = col + static_cast<size_t>(j) * stride;
    const __m256i la = L::set1(l_add[j]);
    const P* ra = r_add - j;
    if (l_sub) {
      const __m256i ls = L::set1(l_sub[j]);
      const P* rs = r_sub - j;
      for (int k = 0; k < stride; k += L::N) {
        const __m256i a = L::absdiff(la, X::load(ra + k));
        const __m256i s = L::absdiff(ls, X::load(rs + k));
        st(c + k, L::sub(L::add(ld(c + k), a), s));
      }
    } else {
      for (int k = 0; k < stride; k += L::N) st(c + k, L::add(ld(c + k), L::absdiff(la, X::load(ra + k))));
    }
  }
}

// Up to four vectors of disparities at a time, running sums kept in registers.
template <class T, int NV>
void box_group(const T* col, T* box, int n, int w, int stride) {
  using L = Lanes<T>;
  __m256i s[NV];
  for (int v = 0; v < NV; ++v) s[v] = _mm256_setzero_si256();
  for (int i = 0; i < w; ++i)
    for (int v = 0; v < NV; ++v) s[v] = L::add(s[v], ld(col + static_cast<size_t>(i) * stride + v * L::N));
  for (int v = 0; v < NV; ++v) st(box + v * L::N, s[v]);
  for (int j = 1; j < n; ++j) {
    const T* add = col + static_cast<size_t>(j + w - 1) * stride;
    const T* sub = col + static_cast<size_t>(j - 1) * stride;
    T* b = box + static_cast<size_t>(j) * stride;
    for (int v = 0; v < NV; ++v) {
      s[v] = L::sub(L::add(s[v], ld(add + v * L::N)), ld(sub + v * L::N));
      st(b + v * L::N, s[v]);
    }
  }
}

template <class T>
void box_row(const T* col, T* box, int n, int w, int stride) {
  constexpr int N = Lanes<T>::N;
  for (int k = 0; k < stride;) {
    const int left = (stride - k) / N;
    if (left >= 4) {
      box_group<T, 4>(col + k, box + k, n, w, stride);
      k += 4 * N;
    } else if (left == 3) {
      box_group<T, 3>(col + k, box + k, n, w, stride);
      k += 3 * N;
    } else if (left == 2) {
      box_group<T, 2>(col + k, box + k, n, w, stride);
      k += 2 * N;
    } else {
      box_group<T, 1>(col + k, box + k, n, w, stride);
      k += N;
    }
  }
}

template <class T>
void combine5(const T* top, const T* mid, const T* bot, T* out, int n, int rx, int stride) {
  using L = Lanes<T>;
  const size_t s = static_cast<size_t>(stride);
  for (int j = 0; j < n; ++j) {
    const T* tl = top + j * s;
    const T* tr = top + (j + 2 * rx) * s;
    const T* bl = bot + j * s;
    const T* br = bot + (j + 2 * rx) * s;
    const T* m = mid + (j + rx) * s;
    T* o = out + j * s;
    for (int k = 0; k < stride; k += L::N) {
      const __m256i vtl = ld(tl + k), vtr = ld(tr + k), vbl = ld(bl + k), vbr = ld(br + k);
      const __m256i a = L::min(vtl, vtr), b = L::max(vtl, vtr);
      const __m256i c = L::min(vbl, vbr), d = L::max(vbl, vbr);
      const __m256i two = L::add(L::min(a, c), L::min(L::max(a, c), L::min(b, d)));
      st(o + k, L::add(ld(m + k), two));
    }
  }
}

// One pass keeps, per lane, the running minimum and the first vector reaching it;
// the winner is the smallest index among the lanes holding the overall minimum.
// The second pass (only when asked) masks the winner and its neighbours with a
// sliding window of ones: table[t] = max for t in [P-1, P+1].
// NV > 0: that many vectors per column, kept in registers between the passes.
template <class T, int NV>
void argmin_impl(const T* cost, int n, int stride, int32_t* best, T* best_cost, T* second_cost,
                 const T* table, int P) {
  using L = Lanes<T>;
  const int nv = NV > 0 ? NV : stride / L::N;
  const __m256i iota = L::iota(), step = L::set1(L::N), ones = L::set1(-1);
  __m256i regs[NV > 0 ? NV : 1];
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    auto vec = [&](int v) { return NV > 0 ? regs[v] : ld(c + v * L::N); };
    if (NV > 0)
      for (int v = 0; v < nv; ++v) regs[v] = ld(c + v * L::N);
    __m256i m = vec(0), idx = iota, kv = iota;
    for (int v = 1; v < nv; ++v) {
      kv = L::add(kv, step);
      const __m256i x = vec(v);
      const __m256i nm = L::min(m, x);
      idx = _mm256_blendv_epi8(kv, idx, L::eq(nm, m));  // m <= x: the earlier index stays
      m = nm;
    }
    const uint32_t bc = L::hmin(m);
    const __m256i others = _mm256_xor_si256(L::eq(m, L::set1(static_cast<int>(bc))), ones);
    const int b = static_cast<int>(L::hmin(_mm256_or_si256(idx, others)));
    best[j] = b;
    best_cost[j] = static_cast<T>(bc);
    if (!second_cost) continue;
    const T* mask = table + (P - b);
    __m256i s = ones;
    for (int v = 0; v < nv; ++v)
      s = L::min(s, _mm256_or_si256(vec(v), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mask + v * L::N))));
    second_cost[j] = static_cast<T>(L::hmin(s));
  }
}

template <class T>
void argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* best, T* best_cost,
                T* second_cost) {
  constexpr int N = Lanes<T>::N;
  const int P = stride + N;
  T* table = nullptr;
  if (second_cost) {
    table = static_cast<T*>(std::aligned_alloc(32, sizeof(T) * 2 * P));
    for (int t = 0; t < 2 * P; ++t) table[t] = (t >= P - 1 && t <= P + 1) ? static_cast<T>(~T(0)) : T(0);
  }
  switch (stride / N) {
    case 1: argmin_impl<T, 1>(cost, n, stride, best, best_cost, second_cost, table, P); break;
    case 2: argmin_impl<T, 2>(cost, n, stride, best, best_cost, second_cost, table, P); break;
    case 3: argmin_impl<T, 3>(cost, n, stride, best, best_cost, second_cost, table, P); break;
    case 4: argmin_impl<T, 4>(cost, n, stride, best, best_cost, second_cost, table, P); break;
    default: argmin_impl<T, 0>(cost, n, stride, best, best_cost, second_cost, table, P); break;
  }
  std::free(table);
}

// Lanes shifted up by one: lane 0 <- top lane of `lower`, lane i <- cur lane i-1.
template <class T>
inline __m256i shift_in(__m256i cur, __m256i lower) {
  const __m256i t = _mm256_permute2x128_si256(cur, lower, 0x03);  // lower.hi | cur.lo
  return _mm256_alignr_epi8(cur, t, 16 - static_cast<int>(sizeof(T)));
}

// Right-view winners with a shift register: after column j, lane k holds the
// running minimum (cost, k) of right pixel q = j - k; lane ndisp-1 is then complete.
// NV > 0: that many vectors in registers; NV == 0: stride / N vectors in memory.
template <class T, int NV>
void right_impl(const T* cost, int n, int ndisp, int stride, int32_t* right_best, __m256i* mem, T* top_out) {
  using L = Lanes<T>;
  const int nv = NV > 0 ? NV : stride / L::N;
  __m256i regs[NV > 0 ? 2 * NV : 1];
  __m256i* C = NV > 0 ? regs : mem;
  __m256i* I = C + nv;
  const __m256i none = L::set1(-1);
  for (int v = 0; v < nv; ++v) {
    C[v] = none;
    I[v] = none;
  }
  const int top = ndisp - 1, top_v = top / L::N, top_lane = top % L::N;
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    for (int v = nv - 1; v >= 0; --v) {
      const __m256i sc = shift_in<T>(C[v], v > 0 ? C[v - 1] : none);
      const __m256i si = shift_in<T>(I[v], v > 0 ? I[v - 1] : none);
      const __m256i x = ld(c + v * L::N);
      const __m256i m = L::min(sc, x);
      const __m256i keep = L::eq(m, sc);  // old <= new: the smaller k stays
      C[v] = m;
      I[v] = _mm256_blendv_epi8(L::add(L::iota(), L::set1(v * L::N)), si, keep);
    }
    // Whole vector out now, the lane read later: no store-to-load stall per column.
    st(top_out + static_cast<size_t>(j) * L::N, I[top_v]);
  }
  for (int j = 0; j < n; ++j) right_best[j] = static_cast<int32_t>(top_out[static_cast<size_t>(j) * L::N + top_lane]);
  // Pixels q = n-1-k for k < ndisp-1 have had every candidate.
  for (int v = 0; v <= top_v; ++v) {
    st(top_out, I[v]);
    for (int i = 0; i < L::N; ++i) {
      const int k = v * L::N + i;
      if (k < top) right_best[n + ndisp - 2 - k] = static_cast<int32_t>(top_out[i]);
    }
  }
}

template <class T>
void right_argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* right_best) {
  constexpr int N = Lanes<T>::N;
  const int nv = stride / N;
  T* out = static_cast<T*>(std::aligned_alloc(32, sizeof(T) * N * (static_cast<size_t>(n) + 1)));
  switch (nv) {
    case 1: right_impl<T, 1>(cost, n, ndisp, stride, right_best, nullptr, out); break;
    case 2: right_impl<T, 2>(cost, n, ndisp, stride, right_best, nullptr, out); break;
    case 3: right_impl<T, 3>(cost, n, ndisp, stride, right_best, nullptr, out); break;
    case 4: right_impl<T, 4>(cost, n, ndisp, stride, right_best, nullptr, out); break;
    default: {
      void* mem = std::aligned_alloc(32, 2 * static_cast<size_t>(nv) * sizeof(__m256i));
      right_impl<T, 0>(cost, n, ndisp, stride, right_best, static_cast<__m256i*>(mem), out);
      std::free(mem);
    }
  }
  std::free(out);
}

}  // namespace

template <class P, class T>
const SadKernels<P, T>& sad_kernels_avx2() {
  static const SadKernels<P, T> k{&update_columns<P, T>, &box_row<T>, &combine5<T>};
  return k;
}

template <class T>
const CostRowKernels<T>& cost_row_kernels_avx2() {
  static const CostRowKernels<T> k{&argmin_row<T>, &right_argmin_row<T>};
  return k;
}

template const SadKernels<uint8_t, uint16_t>& sad_kernels_avx2<uint8_t, uint16_t>();
template const SadKernels<uint8_t, uint32_t>& sad_kernels_avx2<uint8_t, uint32_t>();
template const SadKernels<uint16_t, uint32_t>& sad_kernels_avx2<uint16_t, uint32_t>();
template const CostRowKernels<uint16_t>& cost_row_kernels_avx2<uint16_t>();
template const CostRowKernels<uint32_t>& cost_row_kernels_avx2<uint32_t>();

}  // namespace noctua::stereo::kernels
