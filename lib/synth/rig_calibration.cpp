#include "synth/rig_calibration.hpp"

#include "synth/camera.hpp"

namespace noctua::synth {

namespace {

calib::CameraIntrinsics intrinsics(const Rig& rig, View v) {
  calib::CameraIntrinsics c;
  c.size = cv::Size(rig.width, rig.height);
  c.model = calib::DistortionModel::kRadTan;
  if (rig.raw.enabled) {
    const RawCamera& r = v == View::kLeft ? rig.raw.left : rig.raw.right;
    c.fx = r.fx, c.fy = r.fy, c.cx = r.cx, c.cy = r.cy;
    c.dist.assign(r.distortion.begin(), r.distortion.end());
  } else {
    c.fx = rig.fx, c.fy = rig.fy, c.cx = v == View::kLeft ? rig.cx : rig.cx + rig.doffs, c.cy = rig.cy;
    c.dist.assign(5, 0.0);
  }
  return c;
}

}  // namespace

calib::Calibration rig_calibration(const Rig& rig, const nlohmann::json& target) {
  calib::Calibration c;
  c.left = intrinsics(rig, View::kLeft);
  c.right = intrinsics(rig, View::kRight);
  // left_from_right = (R^T, C); OpenCV's right_from_left: R, T = -R C.
  const Pose right_from_left = left_from_right_camera(rig).inverse();
  for (int i = 0; i < 3; ++i) {
    c.T[i] = right_from_left.translation()[i];
    for (int j = 0; j < 3; ++j) c.R(i, j) = right_from_left.linear()(i, j);
  }
  c.rect = calib::compute_rectification(c, 0.0, c.left.size);
  c.std_dev = nullptr;
  c.target = target;
  c.source = {{"synthetic", {{"tool", "noctua-synth"}, {"rig", rig.name}, {"raw", rig.raw.enabled}}}};
  return c;
}

}  // namespace noctua::synth
