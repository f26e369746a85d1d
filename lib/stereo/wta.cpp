#include "stereo/wta.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "stereo/sad_kernels.hpp"

namespace noctua::stereo {

Subpixel parse_subpixel(const std::string& name) {
  if (name == "none") return Subpixel::kNone;
  if (name == "parabolic") return Subpixel::kParabolic;
  if (name == "equiangular") return Subpixel::kEquiangular;
  throw std::invalid_argument("unknown subpixel mode " + name);
}

namespace {
// dm = c(b-1) - c(b), dp = c(b+1) - c(b); both >= 0 at a minimum. Written without
// branches so that the row loops vectorise.
inline float clamp_half(float t) { return t < -0.5f ? -0.5f : (t > 0.5f ? 0.5f : t); }
inline float parabolic(float dm, float dp) {
  const float den = 2.0f * (dm + dp);
  return clamp_half(den > 0.0f ? (dm - dp) / den : 0.0f);
}
inline float equiangular(float dm, float dp) {
  const float den = 2.0f * (dm > dp ? dm : dp);
  return clamp_half(den > 0.0f ? (dm - dp) / den : 0.0f);
}
}  // namespace

float subpixel_offset(Subpixel mode, double cm, double c0, double cp) {
  const float dm = static_cast<float>(cm - c0), dp = static_cast<float>(cp - c0);
  if (mode == Subpixel::kParabolic) return parabolic(dm, dp);
  if (mode == Subpixel::kEquiangular) return equiangular(dm, dp);
  return 0.0f;
}

template <class T>
void wta_row(const T* cost, int n, int ndisp, int stride, const WtaParams& p, bool force_scalar,
             int32_t* winner, float* disparity, float* confidence) {
  thread_local std::vector<T> best_cost, second_cost;
  thread_local std::vector<float> dminus, dplus;
  if (best_cost.size() < static_cast<size_t>(n)) {
    best_cost.resize(n);
    second_cost.resize(n);
    dminus.resize(n);
    dplus.resize(n);
  }
  // The second-best search costs as much as the first: only when something uses it.
  const bool need_second = p.uniqueness > 0 || confidence;
  kernels::cost_row_kernels<T>(force_scalar)
      .argmin_row(cost, n, ndisp, stride, winner, best_cost.data(), need_second ? second_cost.data() : nullptr);

  // Subpixel in three branch-free passes (gather, offsets, checks) so that the
  // divisions vectorise: c(b-1) - c(b) and c(b+1) - c(b), exact integers, 0 at the
  // ends of the range (offset 0).
  float* dm = dminus.data();
  float* dp = dplus.data();
  for (int j = 0; j < n; ++j) {
    const T* c = cost + static_cast<size_t>(j) * stride;
    const int b = winner[j];
    const bool inner = b > 0 && b < ndisp - 1;
    dm[j] = inner ? static_cast<float>(c[b - 1] - c[b]) : 0.0f;
    dp[j] = inner ? static_cast<float>(c[b + 1] - c[b]) : 0.0f;
  }
  float* off = dm;  // in place
  if (p.subpixel == Subpixel::kParabolic) {
    for (int j = 0; j < n; ++j) off[j] = parabolic(dm[j], dp[j]);
  } else if (p.subpixel == Subpixel::kEquiangular) {
    for (int j = 0; j < n; ++j) off[j] = equiangular(dm[j], dp[j]);
  } else {
    for (int j = 0; j < n; ++j) off[j] = 0.0f;
  }

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const T none = std::numeric_limits<T>::max();
  const uint64_t uq = 100 + static_cast<uint64_t>(p.uniqueness);
  for (int j = 0; j < n; ++j) {
    const uint64_t c0 = best_cost[j], c2 = need_second ? second_cost[j] : 0;
    const bool has_second = need_second && second_cost[j] != none;
    bool ok = true;
    if (p.uniqueness > 0 && has_second && !(c2 * 100 > c0 * uq)) ok = false;
    if (p.max_cost > 0 && static_cast<double>(c0) > p.max_cost) ok = false;
    if (!ok) {
      winner[j] = -1;
      disparity[j] = nan;
      if (confidence) confidence[j] = nan;
      continue;
    }
    disparity[j] = static_cast<float>(winner[j]) + off[j];
    if (confidence) {
      if (!has_second) confidence[j] = 1.0f;
      else if (c2 == 0) confidence[j] = 0.0f;
      else confidence[j] = static_cast<float>(1.0 - static_cast<double>(c0) / static_cast<double>(c2));
    }
  }
}

template <class T>
void right_winners_row(const T* cost, int n, int ndisp, int stride, bool force_scalar,
                       int32_t* right_winner) {
  kernels::cost_row_kernels<T>(force_scalar).right_argmin_row(cost, n, ndisp, stride, right_winner);
}

void lr_check_row(int32_t* winner, const int32_t* right_winner, int n, int ndisp, int max_diff) {
  if (max_diff < 0) return;
  for (int j = 0; j < n; ++j) {
    const int b = winner[j];
    if (b < 0) continue;
    const int r = right_winner[j - b + ndisp - 1];
    if (r < 0 || std::abs(r - b) > max_diff) winner[j] = -1;
  }
}

void lr_check(cv::Mat& left, const cv::Mat& right, int max_diff) {
  CV_Assert(left.type() == CV_32FC1 && right.type() == CV_32FC1 && left.size() == right.size());
  if (max_diff < 0) return;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < left.rows; ++y) {
    float* l = left.ptr<float>(y);
    const float* r = right.ptr<float>(y);
    for (int x = 0; x < left.cols; ++x) {
      if (!std::isfinite(l[x])) continue;
      const long dl = std::lround(l[x]);
      const long xr = x - dl;
      if (xr < 0 || xr >= left.cols || !std::isfinite(r[xr]) || std::labs(dl - std::lround(r[xr])) > max_diff)
        l[x] = nan;
    }
  }
}

template void wta_row<uint16_t>(const uint16_t*, int, int, int, const WtaParams&, bool, int32_t*, float*, float*);
template void wta_row<uint32_t>(const uint32_t*, int, int, int, const WtaParams&, bool, int32_t*, float*, float*);
template void right_winners_row<uint16_t>(const uint16_t*, int, int, int, bool, int32_t*);
template void right_winners_row<uint32_t>(const uint32_t*, int, int, int, bool, int32_t*);

}  // namespace noctua::stereo
