// Kalibr camchain YAML: cam0 (left), cam1 (right) with T_cn_cnm1 = cam1_from_cam0.
#include <opencv2/core.hpp>
#include <sstream>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "calib/yaml_text.hpp"
#include "core/error.hpp"

namespace noctua::calib {
namespace {

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml_number(v[i]);
  return s + "]";
}

void write_cam(std::ostringstream& s, const std::string& name, const CameraIntrinsics& cam) {
  std::vector<double> d = cam.dist;
  if (cam.model == DistortionModel::kRational)
    throw_usage("export", "", "calib.model", "rational", "Kalibr has no rational model (use radtan or fisheye)");
  if (cam.model == DistortionModel::kRadTan) {
    if (d[4] != 0) throw_usage("export", "", "k3", yaml_number(d[4]), "Kalibr radtan has no k3 (calibrate with calib.fix_k3)");
    d.resize(4);
  }
  s << name << ":\n  camera_model: pinhole\n  intrinsics: " << list({cam.fx, cam.fy, cam.cx, cam.cy})
    << "\n  distortion_model: " << (cam.model == DistortionModel::kFisheye ? "equidistant" : "radtan")
    << "\n  distortion_coeffs: " << list(d) << "\n  resolution: [" << cam.size.width << ", " << cam.size.height
    << "]\n  rostopic: /" << name << "/image_raw\n";
}

CameraIntrinsics read_cam(const cv::FileNode& n, const std::string& source, const std::string& name) {
  if (n.empty()) throw_usage("", source, name, "missing", "required");
  std::string cm = n["camera_model"].isString() ? n["camera_model"].string() : "";
  if (cm != "pinhole") throw_usage("", source, name + ".camera_model", cm, "only pinhole cameras are supported");
  std::string dm = n["distortion_model"].isString() ? n["distortion_model"].string() : "";
  if (dm != "radtan" && dm != "equidistant")
    throw_usage("", source, name + ".distortion_model", dm, "expected radtan or equidistant");
  auto in = yaml_numbers(n["intrinsics"], source, name + ".intrinsics", 4);
  auto res = yaml_numbers(n["resolution"], source, name + ".resolution", 2);
  auto d = yaml_numbers(n["distortion_coeffs"], source, name + ".distortion_coeffs", 4);
  cv::Matx33d K(in[0], 0, in[2], 0, in[1], in[3], 0, 0, 1);
  return intrinsics_from_coefficients(K, d, checked_image_size(res[0], res[1], source, name + ".resolution", name + ".resolution"),
                                      dm == "equidistant", source, name + ".distortion_coeffs");
}

}  // namespace

std::string export_kalibr(const Calibration& c) {
  std::ostringstream s;
  write_cam(s, "cam0", c.left);
  if (c.stereo()) {
    s << "cam1:\n  T_cn_cnm1:\n";
    for (int r = 0; r < 3; ++r)
      s << "  - " << list({c.R(r, 0), c.R(r, 1), c.R(r, 2), c.T[r]}) << "\n";
    s << "  - [0.0, 0.0, 0.0, 1.0]\n";
    std::ostringstream cam1;
    write_cam(cam1, "cam1", *c.right);
    s << cam1.str().substr(cam1.str().find('\n') + 1);  // cam1's fields under the same key
  }
  return s.str();
}

static Calibration read_kalibr(const TextFile& f) {
  cv::FileStorage fs = open_yaml(f.text, f.path);
  Calibration c;
  c.source = {{"imported", "kalibr"}};
  c.left = read_cam(fs["cam0"], f.path, "cam0");
  if (!fs["cam1"].empty()) {
    c.right = read_cam(fs["cam1"], f.path, "cam1");
    const cv::FileNode T = fs["cam1"]["T_cn_cnm1"];
    if (!T.isSeq() || T.size() < 3) throw_usage("", f.path, "cam1.T_cn_cnm1", "missing", "expected a 4x4 matrix");
    for (int r = 0; r < 3; ++r) {
      auto row = yaml_numbers(T[r], f.path, "cam1.T_cn_cnm1", 4);
      for (int k = 0; k < 3; ++k) c.R(r, k) = row[k];
      c.T[r] = row[3];
    }
  }
  validate_calibration(c, f.path);
  if (c.stereo()) c.rect = compute_rectification(c, 0.0, c.left.size);
  return c;
}

Calibration import_kalibr(const TextFile& f) {
  return guard_yaml(f.path, [&] { return read_kalibr(f); });
}

}  // namespace noctua::calib
