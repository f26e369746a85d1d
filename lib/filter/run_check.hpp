#pragma once
// Whole-chunk tests for the row scans of blob and fattening: most of a disparity
// row is a smooth run, which these let a scan skip 16 pixels at a time. SSE2
// where available (GCC does not vectorise the early-exit scalar forms); the
// scalar fallback gives the same answers.
#include <cmath>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace noctua::filter {

constexpr int kRunChunk = 16;

// |p[k] - p[k - 1]| <= t for every k in [0, 16) (p[-1] must be readable);
// false when any of them is NaN (or the difference is).
inline bool steps_within(const float* p, float t) {
#if defined(__SSE2__)
  const __m128 tv = _mm_set1_ps(t), abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  __m128 ok = _mm_castsi128_ps(_mm_set1_epi32(-1));
  for (int k = 0; k < kRunChunk; k += 4) {
    const __m128 d = _mm_and_ps(_mm_sub_ps(_mm_loadu_ps(p + k), _mm_loadu_ps(p + k - 1)), abs_mask);
    ok = _mm_and_ps(ok, _mm_cmple_ps(d, tv));  // unordered (NaN) compares false
  }
  return _mm_movemask_ps(ok) == 0xf;
#else
  for (int k = 0; k < kRunChunk; ++k)
    if (!(std::abs(p[k] - p[k - 1]) <= t)) return false;
  return true;
#endif
}

// Every one of p[0, 16) is NaN or inf.
inline bool all_invalid(const float* p) {
#if defined(__SSE2__)
  const __m128i e = _mm_set1_epi32(0x7f800000);
  __m128i all = _mm_set1_epi32(-1);
  for (int k = 0; k < kRunChunk; k += 4) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + k));
    all = _mm_and_si128(all, _mm_cmpeq_epi32(_mm_and_si128(v, e), e));
  }
  return _mm_movemask_epi8(all) == 0xffff;
#else
  for (int k = 0; k < kRunChunk; ++k)
    if (std::isfinite(p[k])) return false;
  return true;
#endif
}

}  // namespace noctua::filter
