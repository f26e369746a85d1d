#pragma once
// A stereo pair at one instant. Rectified (default): two pinhole cameras with the
// same orientation, the right one `baseline_m` along the left one's x axis,
// principal points cx (left) and cx + doffs (right). Raw (rig.raw.enabled): each
// camera has its own intrinsics and distortion, and the right one is displaced by
// the rig's rotation/translation error (scene.hpp, RawMode). Pixel centres are at
// integer coordinates (OpenCV). Cameras are x right, y down, z forward; the rig
// frame is x forward, y left, z up.
#include "synth/scene.hpp"
#include "synth/trajectory.hpp"

namespace noctua::synth {

enum class View { kLeft = 0, kRight = 1 };

// The fixed rotation from camera axes to rig axes (camera z = rig x, x = -y, y = -z).
Eigen::Matrix3d rig_from_camera_axes();
// rig_from_camera of the rig's left camera (mount translation and orientation).
Pose rig_from_left_camera(const Rig& rig);
// left_camera_from_right_camera: the ideal (baseline_m, 0, 0) offset, plus the raw
// mode's errors. Its inverse is OpenCV's (R, T): x_right = R x_left + T.
Pose left_from_right_camera(const Rig& rig);

class StereoCamera {
 public:
  StereoCamera(const Rig& rig, const Pose& world_from_rig);

  const Rig& rig() const { return rig_; }
  const Pose& world_from_camera(View v) const { return world_from_cam_[static_cast<int>(v)]; }
  double cx(View v) const { return v == View::kLeft ? rig_.cx : rig_.cx + rig_.doffs; }
  // Centre of projection and unit ray direction (world) through pixel (u, v).
  Vec3 center(View v) const { return world_from_camera(v).translation(); }
  Vec3 ray(View v, double u, double y) const;
  // Pixel of a world point in view v (raw: through the lens model); false when it
  // lies behind the camera.
  bool project(View v, const Vec3& world, double& u, double& y) const;
  // Camera-frame point of a world point.
  Vec3 to_camera(View v, const Vec3& world) const { return camera_from_world_[static_cast<int>(v)] * world; }

 private:
  Rig rig_;
  Pose world_from_cam_[2], camera_from_world_[2];
};

}  // namespace noctua::synth
