// Portable scalar reference of the kernels in sad_kernels.hpp. The AVX2 build must
// match it bit for bit (tests/unit/stereo/local_matcher_test.cpp compares them).
#include "stereo/sad_kernels.hpp"

#include <limits>
#include <vector>
#include <opencv2/core.hpp>

namespace noctua::stereo::kernels {
namespace {

template <class P, class T>
inline T absdiff(P a, P b) {
  return static_cast<T>(a > b ? a - b : b - a);
}

template <class P, class T>
void update_columns(T* col, int n, int stride, const P* l_add, const P* r_add, const P* l_sub,
                    const P* r_sub) {
  for (int j = 0; j < n; ++j) {
    T* c = col + static_cast<size_t>(j) * stride;
    const P la = l_add[j];
    const P* ra = r_add - j;
    if (l_sub) {
      const P ls = l_sub[j];
      const P* rs = r_sub - j;
      for (int k = 0; k < stride; ++k)
        c[k] = static_cast<T>(c[k] + absdiff<P, T>(la, ra[k]) - absdiff<P, T>(ls, rs[k]));
    } else {
      for (int k = 0; k < stride; ++k) c[k] = static_cast<T>(c[k] + absdiff<P, T>(la, ra[k]));
    }
  }
}

template <class T>
void box_row(const T* col, T* box, int n, int w, int stride) {
  for (int k = 0; k < stride; ++k) {
    T s = 0;
    for (int i = 0; i < w; ++i) s = static_cast<T>(s + col[static_cast<size_t>(i) * stride + k]);
    box[k] = s;
  }
  for (int j = 1; j < n; ++j) {
    const T* add = col + static_cast<size_t>(j + w - 1) * stride;
    const T* sub = col + static_cast<size_t>(j - 1) * stride;
    const T* prev = box + static_cast<size_t>(j - 1) * stride;
    T* b = box + static_cast<size_t>(j) * stride;
    for (int k = 0; k < stride; ++k) b[k] = static_cast<T>(prev[k] + add[k] - sub[k]);
  }
}

template <class T>
inline T min_t(T a, T b) {
  return a < b ? a : b;
}
template <class T>
inline T max_t(T a, T b) {
  return a < b ? b : a;
}

template <class T>
void combine5(const T* top, const T* mid, const T* bot, T* out, int n, int rx, int stride) {
  const size_t s = static_cast<size_t>(stride);
  for (int j = 0; j < n; ++j) {
    const T* tl = top + j * s;
    const T* tr = top + (j + 2 * rx) * s;
    const T* bl = bot + j * s;
    const T* br = bot + (j + 2 * rx) * s;
    const T* m = mid + (j + rx) * s;
    T* o = out + j * s;
    for (int k = 0; k < stride; ++k) {
      // Sort the pairs, then the smallest is min(a, c) and the second smallest
      // min(max(a, c), min(b, d)); the same network as the AVX2 build.
      const T a = min_t(tl[k], tr[k]), b = max_t(tl[k], tr[k]);
      const T c = min_t(bl[k], br[k]), d = max_t(bl[k], br[k]);
      o[k] = static_cast<T>(m[k] + min_t(a, c) + min_t(max_t(a, c), min_t(b, d)));
    }
  }
}

template <class T>
void argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* best, T* best_cost,
                T* second_cost) {
  const T none = std::numeric_limits<T>::max();
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    int b = 0;
    for (int k = 1; k < ndisp; ++k)
      if (c[k] < c[b]) b = k;
    best[j] = b;
    best_cost[j] = c[b];
    if (!second_cost) continue;
    T second = none;
    for (int k = 0; k < ndisp; ++k)
      if ((k < b - 1 || k > b + 1) && c[k] < second) second = c[k];
    second_cost[j] = second;
  }
}

template <class T>
void right_argmin_row(const T* cost, int n, int ndisp, int stride, int32_t* right_best) {
  const int nq = n + ndisp - 1;
  std::vector<T> bestc(nq, std::numeric_limits<T>::max());
  for (int q = 0; q < nq; ++q) right_best[q] = -1;
  // For a fixed right pixel the candidates arrive in increasing k, so strict
  // "less than" keeps the smallest k among equal costs.
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    for (int k = 0; k < ndisp; ++k) {
      const int q = j - k + ndisp - 1;
      if (c[k] < bestc[q]) {
        bestc[q] = c[k];
        right_best[q] = k;
      }
    }
  }
}

template <class P, class T>
const SadKernels<P, T>& scalar_sad() {
  static const SadKernels<P, T> k{&update_columns<P, T>, &box_row<T>, &combine5<T>};
  return k;
}

template <class T>
const CostRowKernels<T>& scalar_cost_row() {
  static const CostRowKernels<T> k{&argmin_row<T>, &right_argmin_row<T>};
  return k;
}

}  // namespace

bool avx2_available() {
  static const bool ok = cv::checkHardwareSupport(CV_CPU_AVX2);
  return ok;
}

template <class P, class T>
const SadKernels<P, T>& sad_kernels(bool force_scalar) {
  if (!force_scalar && avx2_available()) return sad_kernels_avx2<P, T>();
  return scalar_sad<P, T>();
}

template <class T>
const CostRowKernels<T>& cost_row_kernels(bool force_scalar) {
  if (!force_scalar && avx2_available()) return cost_row_kernels_avx2<T>();
  return scalar_cost_row<T>();
}

template const SadKernels<uint8_t, uint16_t>& sad_kernels<uint8_t, uint16_t>(bool);
template const SadKernels<uint8_t, uint32_t>& sad_kernels<uint8_t, uint32_t>(bool);
template const SadKernels<uint16_t, uint32_t>& sad_kernels<uint16_t, uint32_t>(bool);
template const CostRowKernels<uint16_t>& cost_row_kernels<uint16_t>(bool);
template const CostRowKernels<uint32_t>& cost_row_kernels<uint32_t>(bool);

}  // namespace noctua::stereo::kernels
