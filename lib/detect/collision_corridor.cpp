#include "detect/collision_corridor.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace noctua::detect {

namespace {

// Below this, a candidate up direction is taken as parallel to the path (about 6 degrees).
constexpr double kMinOrthogonal = 0.1;

// Half-extent of the ellipsoid along unit direction e.
double half_extent(const cv::Vec3d& e, const cv::Matx33d& axes, const cv::Vec3d& s) {
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    const double p = s[k] * (e[0] * axes(0, k) + e[1] * axes(1, k) + e[2] * axes(2, k));
    sum += p * p;
  }
  return std::sqrt(sum);
}

}  // namespace

std::vector<std::string> CorridorOptions::violations(const std::string& p) const { return range_violations(*this, p); }

Corridor make_corridor(const CorridorOptions& o, const Rigid& fc, const cv::Vec3d& velocity, const cv::Vec3d& up) {
  throw_violations("corridor", o.violations());
  Corridor c;
  c.origin = fc.t;
  c.width_m = o.width_m, c.height_m = o.height_m, c.length_m = o.length_m;
  const double speed = cv::norm(velocity);
  // min_speed_m_s may be 0: a zero velocity still has no direction.
  c.from_velocity = speed > 0 && speed >= o.min_speed_m_s;
  c.along = c.from_velocity ? velocity / speed : fc.R * cv::Vec3d(0, 0, 1);
  // Camera -y and +z are orthogonal, so u cannot be parallel to both: one of
  // the fallbacks always has an orthogonal part of at least 1/sqrt(2).
  const cv::Vec3d candidates[3] = {up, fc.R * cv::Vec3d(0, -1, 0), fc.R * cv::Vec3d(0, 0, 1)};
  for (const cv::Vec3d& cand : candidates) {
    const cv::Vec3d ortho = cand - cand.dot(c.along) * c.along;
    if (cv::norm(ortho) >= kMinOrthogonal) {
      c.vertical = ortho / cv::norm(ortho);
      break;
    }
  }
  // Right-handed (along, lateral, vertical) is not needed: the box is symmetric about the path line.
  c.lateral = c.vertical.cross(c.along);
  return c;
}

CorridorHit corridor_hit(const Corridor& c, const cv::Vec3d& centre, const cv::Matx33d& axes, const cv::Vec3d& s) {
  const cv::Vec3d d = centre - c.origin;
  const double su = d.dot(c.along), sl = d.dot(c.lateral), sv = d.dot(c.vertical);
  const double hu = half_extent(c.along, axes, s), hl = half_extent(c.lateral, axes, s),
               hv = half_extent(c.vertical, axes, s);
  CorridorHit hit;
  hit.distance_m = std::max(0.0, su - hu);
  hit.intersects = su + hu >= 0 && su - hu <= c.length_m && std::abs(sl) - hl <= 0.5 * c.width_m &&
                   std::abs(sv) - hv <= 0.5 * c.height_m;
  return hit;
}

}  // namespace noctua::detect
