// ROS camera_info YAML (camera_calibration_parsers layout), one file per camera.
#include <opencv2/core.hpp>
#include <sstream>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "calib/yaml_text.hpp"
#include "core/error.hpp"

namespace noctua::calib {
namespace {

std::string ros_model(DistortionModel m) {
  switch (m) {
    case DistortionModel::kRadTan: return "plumb_bob";
    case DistortionModel::kRational: return "rational_polynomial";
    case DistortionModel::kFisheye: return "equidistant";
  }
  return "";
}

void block(std::ostringstream& s, const char* name, const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  s << name << ":\n  rows: " << d.rows << "\n  cols: " << d.cols << "\n  data: [";
  for (size_t i = 0; i < d.total(); ++i) s << (i ? ", " : "") << yaml_number(d.at<double>(static_cast<int>(i)));
  s << "]\n";
}

std::string camera_info(const CameraIntrinsics& cam, const std::string& name, const cv::Matx33d& R,
                        const cv::Matx34d& P) {
  std::ostringstream s;
  s << "image_width: " << cam.size.width << "\nimage_height: " << cam.size.height << "\ncamera_name: " << name << "\n";
  block(s, "camera_matrix", cv::Mat(cam.K()));
  s << "distortion_model: " << ros_model(cam.model) << "\n";
  block(s, "distortion_coefficients", cam.D());
  block(s, "rectification_matrix", cv::Mat(R));
  block(s, "projection_matrix", cv::Mat(P));
  return s.str();
}

struct RosCamera {
  CameraIntrinsics cam;
  cv::Matx33d R;
  cv::Matx34d P;
};

RosCamera parse(const TextFile& f) {
  cv::FileStorage fs = open_yaml(f.text, f.path);
  auto data = [&](const char* key, int count) { return yaml_numbers(fs[key]["data"], f.path, std::string(key) + ".data", count); };
  auto w = yaml_numbers(fs["image_width"], f.path, "image_width", 1), h = yaml_numbers(fs["image_height"], f.path, "image_height", 1);
  cv::Size size = checked_image_size(w[0], h[0], f.path, "image_width", "image_height");
  auto k = data("camera_matrix", 9);
  std::string model = fs["distortion_model"].isString() ? fs["distortion_model"].string() : "";
  if (model != "plumb_bob" && model != "rational_polynomial" && model != "equidistant")
    throw_usage("", f.path, "distortion_model", model, "expected plumb_bob, rational_polynomial or equidistant");
  RosCamera r;
  r.cam = intrinsics_from_coefficients(cv::Matx33d(k.data()), data("distortion_coefficients", -1), size,
                                       model == "equidistant", f.path, "distortion_coefficients");
  // A rational_polynomial file whose k4..k6 are zero still says rational.
  if (model == "rational_polynomial") {
    r.cam.model = DistortionModel::kRational;
    r.cam.dist.resize(8, 0.0);
  }
  r.R = cv::Matx33d(data("rectification_matrix", 9).data());
  r.P = cv::Matx34d(data("projection_matrix", 12).data());
  return r;
}

}  // namespace

std::pair<std::string, std::string> export_ros(const Calibration& c) {
  if (!c.stereo()) {
    cv::Matx34d P(c.left.fx, 0, c.left.cx, 0, 0, c.left.fy, c.left.cy, 0, 0, 0, 1, 0);
    return {camera_info(c.left, "left", cv::Matx33d::eye(), P), ""};
  }
  return {camera_info(c.left, "left", c.rect.R1, c.rect.P1), camera_info(*c.right, "right", c.rect.R2, c.rect.P2)};
}

static Calibration read_ros(const TextFile& left, const TextFile* right) {
  RosCamera l = parse(left);
  Calibration c;
  c.source = {{"imported", "ros"}};
  c.left = l.cam;
  std::string source = left.path;
  if (right) {
    RosCamera r = parse(*right);
    source += "+" + right->path;
    c.right = r.cam;
    // x_rect_l = R1 x_l, x_rect_r = R2 x_r and x_rect_r = x_rect_l + (Tx, 0, 0) with
    // Tx = P2(0,3) / P2(0,0); so x_r = R2^T R1 x_l + R2^T (Tx, 0, 0).
    if (!(r.P(0, 0) > 0)) throw_usage("", right->path, "projection_matrix", yaml_number(r.P(0, 0)), "fx' must be > 0");
    cv::Vec3d t(r.P(0, 3) / r.P(0, 0), r.P(1, 3) / r.P(0, 0), 0);
    c.R = r.R.t() * l.R;
    c.T = r.R.t() * t;
  }
  validate_calibration(c, source);
  if (c.stereo()) c.rect = compute_rectification(c, 0.0, c.left.size);
  return c;
}

Calibration import_ros(const TextFile& left, const TextFile* right) {
  return guard_yaml(left.path, [&] { return read_ros(left, right); });
}

}  // namespace noctua::calib
