#include "calib/rotation_refit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

namespace noctua::calib {

namespace {

constexpr double kDeg = 180.0 / CV_PI;

cv::Matx33d skew(const cv::Vec3d& a) { return {0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0}; }

cv::Matx33d exp_so3(const cv::Vec3d& w) {
  cv::Matx33d R;
  cv::Rodrigues(w, R);
  return R;
}

// The model of one match at dR, and the derivative of its residual with respect to
// a left-multiplied update dR <- exp(d) dR (d in radians).
struct Linearised {
  double r = 0;
  cv::Vec3d J;
  bool valid = false;
};

Linearised linearise(const RayMatch& m, const Calibration& c, const cv::Matx33d& dR) {
  Linearised out;
  const double fy = c.rect.P1(1, 1);
  const cv::Vec3d a = c.rect.R1 * m.left;
  const cv::Matx33d A = c.rect.R2 * dR.t();
  const cv::Vec3d z = A * m.right;
  if (!(a[2] > 1e-9) || !(z[2] > 1e-9)) return out;  // behind a rectified camera
  out.r = fy * (a[1] / a[2] - z[1] / z[2]);
  // dR^T exp(-d) x = dR^T (x + x cross d) to first order: dz/dd = A [x]x.
  const cv::Matx33d dz = A * skew(m.right);
  const cv::Vec3d g(0, -fy / z[2], fy * z[1] / (z[2] * z[2]));
  for (int k = 0; k < 3; ++k) out.J[k] = g[0] * dz(0, k) + g[1] * dz(1, k) + g[2] * dz(2, k);
  out.valid = true;
  return out;
}

double median_abs(std::vector<double> v) {
  if (v.empty()) return 0;
  for (auto& x : v) x = std::abs(x);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

constexpr int kYaw = 1;  // the right camera's y axis in a rotation vector

// A normal matrix and gradient with the yaw row and column taken out when yaw is
// held: the solve then gives d[kYaw] = 0.
void hold_yaw_in(cv::Matx33d& H, cv::Vec3d& g, bool hold) {
  if (!hold) return;
  for (int k = 0; k < 3; ++k) H(kYaw, k) = H(k, kYaw) = 0;
  H(kYaw, kYaw) = 1, g[kYaw] = 0;
}

// Levenberg-Marquardt on the selected matches from dR (yaw updates zero when
// held); returns the new dR.
cv::Matx33d refine(const std::vector<RayMatch>& m, const std::vector<size_t>& sel, const Calibration& c,
                   cv::Matx33d dR, bool hold_yaw) {
  double lambda = 1e-3;
  auto cost = [&](const cv::Matx33d& R) {
    double s = 0;
    for (size_t i : sel) {
      double r = rotation_residual(m[i], c, R);
      s += std::isfinite(r) ? r * r : 1e6;
    }
    return s;
  };
  double current = cost(dR);
  for (int it = 0; it < 30; ++it) {
    cv::Matx33d H = cv::Matx33d::zeros();
    cv::Vec3d g;
    for (size_t i : sel) {
      Linearised l = linearise(m[i], c, dR);
      if (!l.valid) continue;
      H += l.J * l.J.t();
      g += l.J * l.r;
    }
    hold_yaw_in(H, g, hold_yaw);
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      cv::Matx33d Hd = H;
      for (int k = 0; k < 3; ++k) Hd(k, k) *= 1 + lambda;
      cv::Vec3d d;
      if (!cv::solve(Hd, -g, d, cv::DECOMP_CHOLESKY)) break;
      cv::Matx33d cand = exp_so3(d) * dR;
      double cc = cost(cand);
      if (cc <= current) {
        improved = cv::norm(d) > 1e-12 && cc < current;
        dR = cand, current = cc, lambda = std::max(lambda / 10, 1e-9);
        if (!improved) tries = 10;  // converged: nothing left to gain
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return dR;
}

std::vector<size_t> inliers_of(const std::vector<RayMatch>& m, const Calibration& c, const cv::Matx33d& dR, double px) {
  std::vector<size_t> in;
  for (size_t i = 0; i < m.size(); ++i)
    if (std::abs(rotation_residual(m[i], c, dR)) < px) in.push_back(i);
  return in;
}

}  // namespace

double rotation_residual(const RayMatch& m, const Calibration& c, const cv::Matx33d& dR) {
  Linearised l = linearise(m, c, dR);
  return l.valid ? l.r : std::numeric_limits<double>::infinity();
}

double rotation_angle_deg(const cv::Matx33d& R) {
  const double cosang = std::clamp((cv::trace(R) - 1) / 2, -1.0, 1.0);
  return std::acos(cosang) * kDeg;
}

namespace {

// One fit: all three axes, or pitch and roll with yaw held.
RotationFit fit_axes(const std::vector<RayMatch>& m, const Calibration& c, const RotationFitOptions& o, bool hold_yaw) {
  RotationFit f;
  f.matches = static_cast<int>(m.size());
  if (!c.stereo()) return f.failure = "a mono calibration has no stereo rotation", f;
  if (static_cast<int>(m.size()) < std::max(3, o.min_inliers))
    return f.failure = std::to_string(m.size()) + " matches, fewer than min_inliers", f;
  // Linearised at dR = I once: a hypothesis is then scored by r + J d, which for the
  // fractions of a degree a bump causes is within a few thousandths of a pixel of
  // the exact residual.
  std::vector<Linearised> lin(m.size());
  for (size_t i = 0; i < m.size(); ++i) lin[i] = linearise(m[i], c, cv::Matx33d::eye());
  cv::RNG rng(static_cast<uint64_t>(o.seed) * 2654435761u + 1);
  cv::Vec3d best;
  int best_count = -1;
  const int n = static_cast<int>(m.size());
  for (int it = 0; it < o.ransac_iterations; ++it) {
    int s[3] = {rng.uniform(0, n), rng.uniform(0, n), rng.uniform(0, n)};
    if (s[0] == s[1] || (!hold_yaw && (s[1] == s[2] || s[0] == s[2]))) continue;
    cv::Matx33d A;
    cv::Vec3d b;
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      if (hold_yaw && k == 2) {  // 2-match samples; the third row says d_yaw = 0
        A(k, 0) = A(k, 2) = 0, A(k, kYaw) = 1, b[k] = 0;
        continue;
      }
      const Linearised& l = lin[s[k]];
      valid = valid && l.valid;
      for (int j = 0; j < 3; ++j) A(k, j) = l.J[j];
      b[k] = -l.r;
    }
    cv::Vec3d d;
    if (!valid || !cv::solve(A, b, d, cv::DECOMP_LU) || !(cv::norm(d) < 0.2)) continue;  // > ~11 deg: not a bump
    int count = 0;
    for (const auto& l : lin)
      if (l.valid && std::abs(l.r + l.J.dot(d)) < o.inlier_px) ++count;
    if (count > best_count) best_count = count, best = d;
  }
  cv::Matx33d dR = exp_so3(best);
  std::vector<size_t> in = inliers_of(m, c, dR, o.inlier_px);
  for (int round = 0; round < o.refine_rounds; ++round) {
    if (static_cast<int>(in.size()) < o.min_inliers) break;
    dR = refine(m, in, c, dR, hold_yaw);
    in = inliers_of(m, c, dR, o.inlier_px);
  }
  f.inliers = static_cast<int>(in.size());
  if (f.inliers < o.min_inliers)
    return f.failure = std::to_string(f.inliers) + " inliers of " + std::to_string(m.size()) + ", fewer than min_inliers", f;
  std::vector<double> before, after;
  for (size_t i : in) before.push_back(rotation_residual(m[i], c, cv::Matx33d::eye())), after.push_back(rotation_residual(m[i], c, dR));
  f.median_before_px = median_abs(before);
  f.median_after_px = median_abs(after);
  double ss = 0;
  for (double r : after) ss += r * r;
  f.rms_after_px = std::sqrt(ss / after.size());
  // Covariance sigma^2 (J^T J)^-1 of the final linearisation. A held yaw is no
  // parameter: its row and column leave the normal matrix (its variance is 0), and
  // the scatter has one degree of freedom more.
  cv::Matx33d Hf = cv::Matx33d::zeros();
  cv::Vec3d unused;
  for (size_t i : in) {
    Linearised l = linearise(m[i], c, dR);
    if (l.valid) Hf += l.J * l.J.t();
  }
  hold_yaw_in(Hf, unused, hold_yaw);
  const size_t params = hold_yaw ? 2 : 3;
  cv::Matx33d cov = Hf.inv(cv::DECOMP_SVD) * (ss / std::max<size_t>(1, after.size() - params));
  if (hold_yaw) cov(kYaw, kYaw) = 0;
  for (int k = 0; k < 3; ++k) f.std_deg[k] = std::sqrt(std::max(0.0, cov(k, k))) * kDeg;
  cv::Vec3d w;
  cv::Rodrigues(dR, w);
  f.dR = dR;
  f.rvec_deg = w * kDeg;
  f.angle_deg = cv::norm(w) * kDeg;
  f.yaw_refit = !hold_yaw;
  f.ok = true;
  return f;
}

}  // namespace

RotationFit fit_right_rotation(const std::vector<RayMatch>& m, const Calibration& c, const RotationFitOptions& o) {
  RotationFit all = fit_axes(m, c, o, false);
  if (!all.ok) return all;
  all.free_std_deg = all.std_deg;
  if (!(all.std_deg[kYaw] > o.yaw_sigma_max_deg)) return all;
  RotationFit held = fit_axes(m, c, o, true);
  held.free_std_deg = all.std_deg;
  return held;
}

Calibration rotate_right_camera(const Calibration& c, const cv::Matx33d& dR) {
  Calibration out = c;
  out.R = dR * c.R;
  out.T = dR * c.T;
  out.rect = compute_rectification(out, c.rect.alpha, c.rect.size);
  return out;
}

}  // namespace noctua::calib
