#pragma once
// The collision volume: a straight corridor along the vehicle's path, and the
// test of an obstacle ellipsoid against it.
//
// The corridor starts at the camera centre and runs `length_m` along the path
// direction u: the vehicle's velocity when it is known and at least
// `min_speed_m_s`, else the camera's optical axis (+z). Its cross-section is a
// `width_m` x `height_m` rectangle centred on the path line; "height" is
// measured along the up direction (world +z when poses are given, camera -y
// otherwise) made orthogonal to u, "width" along the third axis. When up is
// (nearly) parallel to u (a vertical climb), camera -y and then camera +z take
// its place.
//
// An ellipsoid (centre c, orthonormal axes a_k, semi-axes s_k) intersects the
// corridor when its bounding box in the corridor's frame ("centre +- semi-axes"
// projected onto each corridor axis e: half-extent sqrt(sum_k (s_k e.a_k)^2))
// overlaps the corridor's box. That is conservative: near the corridor's edges
// an ellipsoid whose box overlaps may itself just miss it, which for collision
// avoidance is the safe side. The distance along the path is that of the
// ellipsoid's near side, clamped at 0 when the camera is inside its extent.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "core/rigid.hpp"

namespace noctua::detect {

inline const char* const kCorridorPrefix = "corridor.";

struct CorridorOptions {
  double width_m = 2.0;        // cross-section, across the path (lateral)
  double height_m = 2.0;       // cross-section, along the up direction
  double length_m = 30.0;      // from the camera along the path
  double min_speed_m_s = 0.2;  // slower than this: the path is the camera's +z

  template <class V>
  void visit(V& v) {
    v("width_m", width_m, Meta("Collision corridor width across the path").in("m").range(0.01, 1000));
    v("height_m", height_m, Meta("Collision corridor height (along up, orthogonal to the path)").in("m").range(0.01, 1000));
    v("length_m", length_m, Meta("Collision corridor length from the camera along the path").in("m").range(0.01, 1e5));
    v("min_speed_m_s", min_speed_m_s,
      Meta("Below this vehicle speed the path direction is the camera's optical axis").in("m/s").range(0, 1000));
  }
  // Every violation "<prefix><key> = <value>: must be in [lo, hi]".
  std::vector<std::string> violations(const std::string& prefix = kCorridorPrefix) const;
};

// The corridor in the tracking frame (world with poses, camera otherwise).
struct Corridor {
  cv::Vec3d origin{0, 0, 0};     // the camera centre
  cv::Vec3d along{0, 0, 1};      // unit path direction u
  cv::Vec3d lateral{1, 0, 0};    // unit, across the path (width)
  cv::Vec3d vertical{0, -1, 0};  // unit, up made orthogonal to u (height)
  double width_m = 0, height_m = 0, length_m = 0;
  bool from_velocity = false;    // u is the vehicle's velocity (else the camera's +z)
};

// The corridor for a camera at `frame_from_camera` moving with `velocity`
// (tracking frame, m/s; pass zeros when unknown). `up` is the tracking frame's
// up direction (unit). Throws a usage Error listing every violation of `o`.
Corridor make_corridor(const CorridorOptions& o, const Rigid& frame_from_camera, const cv::Vec3d& velocity,
                       const cv::Vec3d& up);

struct CorridorHit {
  bool intersects = false;
  double distance_m = 0;  // along the path from the camera to the ellipsoid's near side (>= 0)
};

// The ellipsoid (tracking frame; `axes` columns orthonormal, semi-axes >= 0)
// against the corridor, as described above.
CorridorHit corridor_hit(const Corridor& c, const cv::Vec3d& centre, const cv::Matx33d& axes,
                         const cv::Vec3d& semi_axes_m);

}  // namespace noctua::detect
