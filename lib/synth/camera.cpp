#include "synth/camera.hpp"

#include <Eigen/Geometry>

#include "synth/distortion.hpp"

namespace noctua::synth {

Eigen::Matrix3d rig_from_camera_axes() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,   //
      -1, 0, 0,   //
      0, -1, 0;
  return r;
}

Pose rig_from_left_camera(const Rig& rig) {
  Pose p = Pose::Identity();
  p.linear() = rotation_rpy(rig.mount_roll, rig.mount_pitch, rig.mount_yaw) * rig_from_camera_axes();
  p.translation() = rig.mount;
  return p;
}

Pose left_from_right_camera(const Rig& rig) {
  Pose p = Pose::Identity();
  p.translation() = Vec3(rig.baseline_m, 0, 0);
  if (!rig.raw.enabled) return p;
  p.translation() += rig.raw.right_translation_error;
  const Vec3& w = rig.raw.right_rotation_error;
  // R = right_from_left rotation = Rodrigues(w); the pose holds left_from_right = R^T.
  if (w.norm() > 0) p.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix().transpose();
  return p;
}

StereoCamera::StereoCamera(const Rig& rig, const Pose& world_from_rig) : rig_(rig) {
  Pose left = world_from_rig * rig_from_left_camera(rig);
  Pose right = left * left_from_right_camera(rig);
  world_from_cam_[0] = left, world_from_cam_[1] = right;
  camera_from_world_[0] = left.inverse(), camera_from_world_[1] = right.inverse();
}

Vec3 StereoCamera::ray(View v, double u, double y) const {
  Vec3 d = rig_.raw.enabled ? raw_ray(v == View::kLeft ? rig_.raw.left : rig_.raw.right, u, y)
                            : Vec3((u - cx(v)) / rig_.fx, (y - rig_.cy) / rig_.fy, 1.0);
  return (world_from_camera(v).linear() * d).normalized();
}

bool StereoCamera::project(View v, const Vec3& world, double& u, double& y) const {
  Vec3 q = to_camera(v, world);
  if (q.z() <= 0) return false;
  if (rig_.raw.enabled) {
    Vec2 px = raw_project(v == View::kLeft ? rig_.raw.left : rig_.raw.right, q);
    u = px.x(), y = px.y();
  } else {
    u = rig_.fx * q.x() / q.z() + cx(v), y = rig_.fy * q.y() / q.z() + rig_.cy;
  }
  return true;
}

}  // namespace noctua::synth
