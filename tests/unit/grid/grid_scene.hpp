#pragma once
// A road scene with exact stereo ground truth for the grid tests and benchmark:
// flat ground (z = 0), three barrel-sized boxes in front of the camera and a
// container wall to the right, seen by a camera 1.6 m above the ground looking
// along +x, pitched 4 degrees down (lwir-road's rig: fx = 764.7 px at 640 px,
// B = 0.75 m); optionally a backdrop (a tree line at 60 m, beyond the 20 m
// range: every pixel a point, as issue 7's "about 330k points" per 640x512
// frame). Each pixel's disparity is fx B / Z of the first surface its ray
// meets (NaN for the sky), so the points are exact. Surfaces sit off the 0.1 m
// voxel lattice (ground at z = 0.043, faces at x.x3): on a lattice face, float
// rounding alone would decide which voxel a point falls in.
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "core/rigid.hpp"
#include "stereo/range.hpp"

namespace noctua::grid_test {

struct Box {
  cv::Vec3d lo, hi;
};

inline std::vector<Box> scene_boxes() {
  return {{{9.73, 1.13, 0}, {10.33, 1.73, 0.93}},     // barrel-sized, 10 m, left
          {{12.73, -2.23, 0}, {13.33, -1.63, 0.93}},  // 13 m, right
          {{15.73, 0.03, 0}, {16.33, 0.63, 0.93}},    // 16 m, centre
          {{8.03, -8.03, 0}, {20.03, -5.53, 2.63}}};  // container wall, right
}

struct Scene {
  cv::Mat disparity;  // CV_32FC1, NaN = sky
  stereo::StereoGeometry cam;
  Rigid world_from_camera;
  std::vector<cv::Point3f> points;  // the valid pixels' points, map frame
};

inline Rigid road_camera_pose(double pitch_deg = 4.0) {
  const double th = pitch_deg * CV_PI / 180;
  Rigid p;
  // Columns: camera x (right) -> world -y, camera y (down), camera z (forward).
  const cv::Vec3d cx(0, -1, 0), cy(-std::sin(th), 0, -std::cos(th)), cz(std::cos(th), 0, -std::sin(th));
  for (int r = 0; r < 3; ++r) p.R(r, 0) = cx[r], p.R(r, 1) = cy[r], p.R(r, 2) = cz[r];
  p.t = {0, 0, 1.6};
  return p;
}

// First hit of o + t d (t > 0) with the ground, a box or the backdrop; +inf for none.
inline double first_hit(const cv::Vec3d& o, const cv::Vec3d& d, bool backdrop = false) {
  constexpr double kGround = 0.043, kBackdropX = 60.03;
  double best = std::numeric_limits<double>::infinity();
  if (d[2] < 0) best = (kGround - o[2]) / d[2];
  if (backdrop && d[0] > 0) best = std::min(best, (kBackdropX - o[0]) / d[0]);
  for (const Box& b : scene_boxes()) {
    double t0 = 0, t1 = best;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (d[a] == 0) {
        hit = o[a] >= b.lo[a] && o[a] <= b.hi[a];
        continue;
      }
      double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta), t1 = std::min(t1, tb);
      hit = t0 < t1;
    }
    if (hit) best = t0;
  }
  return best;
}

// width x height frame (fx scales with width: same field of view at any size).
inline Scene road_scene(int width = 640, int height = 512, bool backdrop = false) {
  Scene s;
  const double fx = 764.7 * width / 640.0;
  s.cam = stereo::StereoGeometry{fx, fx, (width - 1) / 2.0, (height - 1) / 2.0, 0.75, 0};
  s.world_from_camera = road_camera_pose();
  s.disparity.create(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const cv::Vec3d dc((u - s.cam.cx) / fx, (v - s.cam.cy) / fx, 1);
      const cv::Vec3d dw = s.world_from_camera.R * dc;
      const double t = first_hit(s.world_from_camera.t, dw, backdrop);  // t in units of depth (dc.z = 1)
      if (!std::isfinite(t) || t > 1e4) {
        s.disparity.at<float>(v, u) = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      s.disparity.at<float>(v, u) = float(fx * 0.75 / t);
      // The point from the stored (float) disparity, as a stereo pipeline would see it.
      const double z = fx * 0.75 / double(s.disparity.at<float>(v, u));
      const cv::Vec3d p = s.world_from_camera * (dc * z);
      s.points.emplace_back(float(p[0]), float(p[1]), float(p[2]));
    }
  return s;
}

}  // namespace noctua::grid_test

namespace noctua::grid_test {

// The same world seen by a walking robot's rig (nir-trail's `half`: 1.1 m high,
// pitched 15 degrees down, fx = 400 px at 512 px, B = 0.5 m): the terrain map's
// benchmark frame (most pixels on the ground within 12 m); the camera at x = `x`.
inline Scene trail_scene(int width = 512, int height = 384, double x = 0) {
  Scene s;
  const double fx = 400.0 * width / 512.0, B = 0.5;
  s.cam = stereo::StereoGeometry{fx, fx, (width - 1) / 2.0, (height - 1) / 2.0, B, 0};
  s.world_from_camera = road_camera_pose(15);
  s.world_from_camera.t = {x, 0, 1.1};
  s.disparity.create(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const cv::Vec3d dc((u - s.cam.cx) / fx, (v - s.cam.cy) / fx, 1);
      const double t = first_hit(s.world_from_camera.t, s.world_from_camera.R * dc);
      s.disparity.at<float>(v, u) = std::isfinite(t) && t < 1e4 ? float(fx * B / t) : std::numeric_limits<float>::quiet_NaN();
    }
  return s;
}

}  // namespace noctua::grid_test
