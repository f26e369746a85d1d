#include "calib/calibration_json.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace noctua::calib {
using nlohmann::json;

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

json camera_json(const CameraIntrinsics& c) {
  return {{"width", c.size.width}, {"height", c.size.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx},
          {"cy", c.cy}, {"model", model_name(c.model)}, {"distortion", c.dist}};
}

double number(const json& j, const std::string& key, const std::string& source, const std::string& where) {
  if (!j.contains(key)) throw_usage("", source, where + key, "missing", "required");
  const json& v = j[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw_usage("", source, where + key, v.dump(), "expected a finite number");
  return v.get<double>();
}

CameraIntrinsics camera_from_json(const json& j, const std::string& source, const std::string& where) {
  if (!j.is_object()) throw_usage("", source, where, j.dump(), "expected an object");
  CameraIntrinsics c;
  auto whole = [&](const char* key) {
    double v = number(j, key, source, where + ".");
    if (v != std::floor(v) || v < 1 || v > 1e5)
      throw_usage("", source, where + "." + key, num(v), "image size must be a whole number of pixels in [1, 100000]");
    return static_cast<int>(v);
  };
  c.size = cv::Size(whole("width"), whole("height"));
  c.fx = number(j, "fx", source, where + ".");
  c.fy = number(j, "fy", source, where + ".");
  c.cx = number(j, "cx", source, where + ".");
  c.cy = number(j, "cy", source, where + ".");
  c.model = model_from_name(j.value("model", "radtan"), source, where + ".model");
  if (!j.contains("distortion") || !j["distortion"].is_array())
    throw_usage("", source, where + ".distortion", j.value("distortion", json()).dump(), "expected an array");
  for (const auto& d : j["distortion"]) {
    if (!d.is_number() || !std::isfinite(d.get<double>()))
      throw_usage("", source, where + ".distortion", d.dump(), "expected finite numbers");
    c.dist.push_back(d.get<double>());
  }
  return c;
}

void check_camera(const CameraIntrinsics& c, const std::string& source, const std::string& where) {
  auto bad = [&](const std::string& key, double v, const std::string& why) {
    throw_usage("", source, where + "." + key, num(v), why);
  };
  for (auto [key, v] : {std::pair<const char*, double>{"fx", c.fx}, {"fy", c.fy}})
    if (!(v > 0) || !std::isfinite(v)) bad(key, v, "focal length must be > 0 px");
  if (c.size.width < 1 || c.size.height < 1) bad("width", c.size.width, "image size must be positive");
  // OpenCV counts pixels in int: rectifying a larger image overflows (cv::Size::area).
  if (c.size.width > 100000 || c.size.height > 100000 ||
      static_cast<int64_t>(c.size.width) * c.size.height > std::numeric_limits<int>::max())
    throw_usage("", source, where + ".size", std::to_string(c.size.width) + "x" + std::to_string(c.size.height),
                "image size must be at most 100000 px a side and 2^31 - 1 px in all");
  if (!(c.cx >= 0 && c.cx <= c.size.width))
    bad("cx", c.cx, "principal point outside the " + std::to_string(c.size.width) + "x" +
                        std::to_string(c.size.height) + " image (wrong image size?)");
  if (!(c.cy >= 0 && c.cy <= c.size.height))
    bad("cy", c.cy, "principal point outside the " + std::to_string(c.size.width) + "x" +
                        std::to_string(c.size.height) + " image (wrong image size?)");
  if (c.dist.size() != distortion_count(c.model))
    throw_usage("", source, where + ".distortion", std::to_string(c.dist.size()) + " coefficients",
                "model " + model_name(c.model) + " has " + std::to_string(distortion_count(c.model)));
}

// x, y, z, w of the unit quaternion of a rotation matrix (Shepperd's method).
std::vector<double> quaternion_xyzw(const cv::Matx33d& R) {
  double t = R(0, 0) + R(1, 1) + R(2, 2), x, y, z, w;
  if (t > 0) {
    double s = std::sqrt(t + 1.0) * 2;
    w = s / 4, x = (R(2, 1) - R(1, 2)) / s, y = (R(0, 2) - R(2, 0)) / s, z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    double s = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2)) * 2;
    w = (R(2, 1) - R(1, 2)) / s, x = s / 4, y = (R(0, 1) + R(1, 0)) / s, z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    double s = std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2)) * 2;
    w = (R(0, 2) - R(2, 0)) / s, x = (R(0, 1) + R(1, 0)) / s, y = s / 4, z = (R(1, 2) + R(2, 1)) / s;
  } else {
    double s = std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1)) * 2;
    w = (R(1, 0) - R(0, 1)) / s, x = (R(0, 2) + R(2, 0)) / s, y = (R(1, 2) + R(2, 1)) / s, z = s / 4;
  }
  if (w < 0) x = -x, y = -y, z = -z, w = -w;  // one canonical sign
  return {x, y, z, w};
}

}  // namespace

json matrix_json(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  json rows = json::array();
  for (int r = 0; r < d.rows; ++r) {
    json row = json::array();
    for (int c = 0; c < d.cols; ++c) row.push_back(d.at<double>(r, c));
    rows.push_back(row);
  }
  return rows;
}

cv::Mat matrix_from_json(const json& j, int rows, int cols, const std::string& source, const std::string& key) {
  cv::Mat m(rows, cols, CV_64F);
  bool ok = j.is_array() && static_cast<int>(j.size()) == rows;
  for (int r = 0; ok && r < rows; ++r) {
    ok = j[r].is_array() && static_cast<int>(j[r].size()) == cols;
    for (int c = 0; ok && c < cols; ++c) {
      ok = j[r][c].is_number() && std::isfinite(j[r][c].get<double>());
      if (ok) m.at<double>(r, c) = j[r][c].get<double>();
    }
  }
  if (!ok) throw_usage("", source, key, j.dump(), "expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
                                                     " matrix of finite numbers (rows of arrays)");
  return m;
}

void validate_calibration(const Calibration& c, const std::string& source) {
  check_camera(c.left, source, "cameras.left");
  if (!c.stereo()) return;
  check_camera(*c.right, source, "cameras.right");
  cv::Matx33d should_be_eye = c.R.t() * c.R;
  if (cv::norm(should_be_eye - cv::Matx33d::eye()) > 1e-5 || std::abs(cv::determinant(c.R) - 1) > 1e-5)
    throw_usage("", source, "extrinsics.R", matrix_json(cv::Mat(c.R)).dump(), "not a rotation matrix");
  const double b = c.baseline_m();
  if (!(b >= kMinBaselineM))
    throw_usage("", source, "extrinsics.T", matrix_json(cv::Mat(c.T).t()).dump(),
                "zero baseline (" + num(b) + " m): the cameras coincide");
  if (!(b <= kMaxBaselineM))
    throw_usage("", source, "extrinsics.T", matrix_json(cv::Mat(c.T).t()).dump(),
                "implausible baseline " + num(b) + " m (T must be in metres; millimetres?)");
}

json calibration_to_json(const Calibration& c) {
  json j{{"kind", "noctua-calibration"}, {"schema", kCalibrationSchema}};
  j["cameras"]["left"] = camera_json(c.left);
  int used = 0, rejected = 0;
  json views = json::array();
  for (const auto& v : c.views) {
    (v.used ? used : rejected)++;
    json e{{"id", v.id}, {"points", v.points}, {"rms_left_px", v.rms_left_px}, {"used", v.used}};
    if (c.stereo()) e["rms_right_px"] = v.rms_right_px, e["epipolar_px"] = v.epipolar_px;
    if (!v.used) e["rejected"] = v.rejected;
    views.push_back(e);
  }
  j["quality"] = {{"rms_px", c.rms_px}, {"rms_left_px", c.rms_left_px}, {"views_used", used},
                  {"views_rejected", rejected}};
  if (c.stereo()) {
    j["cameras"]["right"] = camera_json(*c.right);
    j["extrinsics"] = {{"convention", "x_right = R * x_left + T (right_from_left, metres)"},
                       {"R", matrix_json(cv::Mat(c.R))},
                       {"T", {c.T[0], c.T[1], c.T[2]}},
                       {"baseline_m", c.baseline_m()},
                       {"E", matrix_json(cv::Mat(c.E()))},
                       {"F", matrix_json(cv::Mat(c.F()))},
                       {"right_from_left", {{"translation", {c.T[0], c.T[1], c.T[2]}},
                                            {"rotation_xyzw", quaternion_xyzw(c.R)}}}};
    const Rectification& r = c.rect;
    j["rectification"] = {{"alpha", r.alpha}, {"width", r.size.width}, {"height", r.size.height},
                          {"R1", matrix_json(cv::Mat(r.R1))}, {"R2", matrix_json(cv::Mat(r.R2))},
                          {"P1", matrix_json(cv::Mat(r.P1))}, {"P2", matrix_json(cv::Mat(r.P2))},
                          {"Q", matrix_json(cv::Mat(r.Q))}};
    j["quality"]["rms_right_px"] = c.rms_right_px;
    j["quality"]["epipolar_mean_px"] = c.epipolar_mean_px;
  }
  j["views"] = views;
  j["std_dev"] = c.std_dev;
  j["target"] = c.target;
  j["source"] = c.source;
  return j;
}

namespace {
Calibration parse_calibration(const json& j, const std::string& source) {
  if (!j.is_object() || j.value("kind", "") != "noctua-calibration")
    throw_usage("", source, "kind", j.is_object() ? j.value("kind", json()).dump() : "",
                "not a Noctua calibration file (expected \"kind\": \"noctua-calibration\")");
  if (j.value("schema", 0) != kCalibrationSchema)
    throw_usage("", source, "schema", j.value("schema", json()).dump(),
                "unsupported schema (expected " + std::to_string(kCalibrationSchema) + ")");
  if (!j.contains("cameras") || !j["cameras"].contains("left"))
    throw_usage("", source, "cameras.left", "missing", "required");
  Calibration c;
  c.left = camera_from_json(j["cameras"]["left"], source, "cameras.left");
  if (j["cameras"].contains("right")) {
    c.right = camera_from_json(j["cameras"]["right"], source, "cameras.right");
    if (!j.contains("extrinsics")) throw_usage("", source, "extrinsics", "missing", "required with two cameras");
    const json& e = j["extrinsics"];
    c.R = cv::Matx33d(matrix_from_json(e.value("R", json()), 3, 3, source, "extrinsics.R"));
    cv::Mat T = matrix_from_json(json::array({e.value("T", json())}), 1, 3, source, "extrinsics.T");
    c.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  }
  validate_calibration(c, source);
  if (c.stereo() && j.contains("rectification")) {
    const json& r = j["rectification"];
    c.rect.alpha = r.value("alpha", 0.0);
    c.rect.size = cv::Size(r.value("width", c.left.size.width), r.value("height", c.left.size.height));
    c.rect.R1 = cv::Matx33d(matrix_from_json(r.value("R1", json()), 3, 3, source, "rectification.R1"));
    c.rect.R2 = cv::Matx33d(matrix_from_json(r.value("R2", json()), 3, 3, source, "rectification.R2"));
    c.rect.P1 = cv::Matx34d(matrix_from_json(r.value("P1", json()), 3, 4, source, "rectification.P1"));
    c.rect.P2 = cv::Matx34d(matrix_from_json(r.value("P2", json()), 3, 4, source, "rectification.P2"));
    c.rect.Q = cv::Matx44d(matrix_from_json(r.value("Q", json()), 4, 4, source, "rectification.Q"));
  } else if (c.stereo()) {
    c.rect = compute_rectification(c, 0.0, c.left.size);
  }
  const json& q = j.value("quality", json::object());
  c.rms_px = q.value("rms_px", 0.0);
  c.rms_left_px = q.value("rms_left_px", 0.0);
  c.rms_right_px = q.value("rms_right_px", 0.0);
  c.epipolar_mean_px = q.value("epipolar_mean_px", 0.0);
  for (const auto& v : j.value("views", json::array())) {
    ViewStat s;
    s.id = v.value("id", "");
    s.points = v.value("points", 0);
    s.rms_left_px = v.value("rms_left_px", 0.0);
    s.rms_right_px = v.value("rms_right_px", 0.0);
    s.epipolar_px = v.value("epipolar_px", 0.0);
    s.used = v.value("used", true);
    s.rejected = v.value("rejected", "");
    c.views.push_back(s);
  }
  c.std_dev = j.value("std_dev", json());
  c.target = j.value("target", json());
  c.source = j.value("source", json());
  return c;
}

}  // namespace

Calibration calibration_from_json(const json& j, const std::string& source) {
  try {
    return parse_calibration(j, source);
  } catch (const json::exception& e) {
    throw_usage("", source, "", "", std::string("malformed calibration: ") + e.what());
  }
}

}  // namespace noctua::calib
