#pragma once
// Conversions between Calibration and other tools' calibration files. Every
// converter works on text (the tools read and write the files), names the source
// in its errors, and runs validate_calibration on what it imports.
//
//  opencv-yaml  cv::FileStorage keys as OpenCV's stereo_calib sample writes them:
//               M1 D1 M2 D2 (intrinsics.yml), R T R1 R2 P1 P2 Q (extrinsics.yml);
//               cameraMatrix1/distCoeffs1/... and imageSize are read too. Export adds
//               E, F, imageSize, distortion_model and T_units ("m").
//  ros          ROS camera_info YAML, one file per camera (plumb_bob,
//               rational_polynomial, equidistant); the right camera's projection
//               carries Tx = -fx * baseline.
//  kalibr       Kalibr camchain YAML (cam0, cam1 with T_cn_cnm1 = right_from_left;
//               pinhole with radtan (4 coefficients) or equidistant).
//  middlebury   calib.txt of the Middlebury 2014+ datasets (rectified; baseline in mm).
//  kitti        calib_cam_to_cam.txt (raw K_0i, D_0i, R_0i, T_0i, S_0i per camera).
#include <string>
#include <vector>

#include "calib/camera_model.hpp"

namespace noctua::calib {

struct ImportOptions {
  double metres_per_unit = 1.0;  // translation unit of the file (OpenCV YAML without T_units)
  cv::Size size;                 // image size when the file has none (OpenCV intrinsics.yml)
  int kitti_left = 2, kitti_right = 3;  // KITTI camera numbers of the pair
};

struct TextFile {
  std::string path;  // for messages
  std::string text;
};

// `files`: one or more OpenCV YAML files whose keys are merged (intrinsics.yml and
// extrinsics.yml). Without M2 / cameraMatrix2 the result is a mono calibration.
Calibration import_opencv_yaml(const std::vector<TextFile>& files, const ImportOptions& options);
std::string export_opencv_yaml(const Calibration& c);

Calibration import_ros(const TextFile& left, const TextFile* right);
// Left and right camera_info YAML (right empty for a mono calibration).
std::pair<std::string, std::string> export_ros(const Calibration& c);

Calibration import_kalibr(const TextFile& camchain);
// Throws a usage Error for what Kalibr cannot express (rational model, k3 != 0).
std::string export_kalibr(const Calibration& c);

Calibration import_middlebury(const TextFile& calib_txt);
Calibration import_kitti(const TextFile& calib_cam_to_cam, const ImportOptions& options);

const std::vector<std::string>& import_formats();  // opencv-yaml ros kalibr middlebury kitti
const std::vector<std::string>& export_formats();  // opencv-yaml ros kalibr

// Image size from a file's two numbers, checked in double before the cast to int:
// whole numbers in [1, kMaxImportSide] (so that width x height fits an int), else a
// usage Error "<source>: <width_key|height_key> = <value>: ...". Every importer reads sizes through it.
inline constexpr double kMaxImportSide = 32768;
cv::Size checked_image_size(double width, double height, const std::string& source, const std::string& width_key,
                            const std::string& height_key);

// Intrinsics from a camera matrix and a coefficient vector of any of OpenCV's
// lengths (4, 5, 8, 12, 14): fisheye when `fisheye`, rational when k4..k6 are not
// all zero, else radtan; a thin-prism or tilt term that is not zero is an error.
CameraIntrinsics intrinsics_from_coefficients(const cv::Matx33d& K, std::vector<double> d, cv::Size size,
                                              bool fisheye, const std::string& source, const std::string& key);

}  // namespace noctua::calib
