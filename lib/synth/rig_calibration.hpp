#pragma once
// The exact calibration of a rig as noctua-calibrate writes it and noctua-rectify
// reads it (calib::Calibration, lib/calib/calibration_json.hpp): intrinsics and
// radial-tangential distortion of both cameras (raw mode), or the ideal pinholes
// (rectified rigs: no distortion, right cx = cx + doffs), and the extrinsics in
// OpenCV's stereoCalibrate convention x_right = R x_left + T (camera frames x right,
// y down, z forward; T in metres). The rectification is recomputed from them
// (alpha 0, the image size), residuals are 0 and `source` says it is synthetic.
#include "calib/camera_model.hpp"
#include "synth/scene.hpp"

namespace noctua::synth {

calib::Calibration rig_calibration(const Rig& rig, const nlohmann::json& target);

}  // namespace noctua::synth
