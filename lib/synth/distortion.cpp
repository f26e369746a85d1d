#include "synth/distortion.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace noctua::synth {

Vec2 distort_normalized(const std::array<double, 5>& k, const Vec2& p) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

Vec2 undistort_normalized(const std::array<double, 5>& k, const Vec2& q) {
  Vec2 p = q;
  for (int it = 0; it < 30; ++it) {
    const double x = p.x(), y = p.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const double dradial = k[0] + r2 * (2 * k[1] + 3 * k[4] * r2);  // d radial / d r2
    Vec2 err = distort_normalized(k, p) - q;
    if (err.squaredNorm() < 1e-28) break;
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2 * x * x * dradial + 2 * k[2] * y + 6 * k[3] * x;
    J(0, 1) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y;
    J(1, 0) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y;
    J(1, 1) = radial + 2 * y * y * dradial + 6 * k[2] * y + 2 * k[3] * x;
    p -= J.inverse() * err;
  }
  return p;
}

Vec3 raw_ray(const RawCamera& c, double u, double v) {
  Vec2 n = undistort_normalized(c.distortion, Vec2((u - c.cx) / c.fx, (v - c.cy) / c.fy));
  return {n.x(), n.y(), 1.0};
}

Vec2 raw_project(const RawCamera& c, const Vec3& p) {
  Vec2 d = distort_normalized(c.distortion, Vec2(p.x() / p.z(), p.y() / p.z()));
  return {c.fx * d.x() + c.cx, c.fy * d.y() + c.cy};
}

}  // namespace noctua::synth
