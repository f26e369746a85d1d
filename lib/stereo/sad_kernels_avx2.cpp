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

template <class T>
void argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* best, T* best_cost,
                T* second_cost) {
  using L = Lanes<T>;
  const __m256i iota = L::iota(), two = L::set1(2);
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    __m256i m = ld(c);
    for (int k = L::N; k < stride; k += L::N) m = L::min(m, ld(c + k));
    const uint32_t bc = L::hmin(m);
    const __m256i bv = L::set1(static_cast<int>(bc));
    int b = 0;
    for (int k = 0; k < stride; k += L::N) {
      const unsigned mask = static_cast<unsigned>(_mm256_movemask_epi8(L::eq(ld(c + k), bv)));
      if (mask) {
        b = k + static_cast<int>(__builtin_ctz(mask) / sizeof(T));
        break;
      }
    }
    // Second best over |k - b| >= 2: lanes with (k - (b - 1)) unsigned <= 2 are
    // forced to the maximum before the minimum.
    const __m256i bm1 = L::set1(b - 1);
    __m256i s = L::set1(-1);
    for (int k = 0; k < stride; k += L::N) {
      const __m256i diff = L::sub(L::add(iota, L::set1(k)), bm1);
      const __m256i near = L::eq(L::min(diff, two), diff);
      s = L::min(s, _mm256_or_si256(ld(c + k), near));
    }
    best[j] = b;
    best_cost[j] = static_cast<T>(bc);
    second_cost[j] = static_cast<T>(L::hmin(s));
  }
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
void right_impl(const T* cost, int n, int ndisp, int stride, int32_t* right_best, __m256i* mem) {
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
  alignas(32) T lanes[32 / sizeof(T)];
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
    st(lanes, I[top_v]);
    right_best[j] = static_cast<int32_t>(lanes[top_lane]);
  }
  // Pixels q = n-1-k for k < ndisp-1 have had every candidate.
  for (int v = 0; v <= top_v; ++v) {
    st(lanes, I[v]);
    for (int i = 0; i < L::N; ++i) {
      const int k = v * L::N + i;
      if (k < top) right_best[n + ndisp - 2 - k] = static_cast<int32_t>(lanes[i]);
    }
  }
}

template <class T>
void right_argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* right_best) {
  switch (stride / Lanes<T>::N) {
    case 1: return right_impl<T, 1>(cost, n, ndisp, stride, right_best, nullptr);
    case 2: return right_impl<T, 2>(cost, n, ndisp, stride, right_best, nullptr);
    case 3: return right_impl<T, 3>(cost, n, ndisp, stride, right_best, nullptr);
    case 4: return right_impl<T, 4>(cost, n, ndisp, stride, right_best, nullptr);
    default: break;
  }
  const size_t bytes = 2 * static_cast<size_t>(stride / Lanes<T>::N) * sizeof(__m256i);
  void* mem = std::aligned_alloc(32, bytes);
  right_impl<T, 0>(cost, n, ndisp, stride, right_best, static_cast<__m256i*>(mem));
  std::free(mem);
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
