// OpenCV YAML (stereo_calib style) import and export.
#include <opencv2/core.hpp>

#include <cmath>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "calib/yaml_text.hpp"
#include "core/error.hpp"

namespace noctua::calib {

const std::vector<std::string>& import_formats() {
  static const std::vector<std::string> f{"opencv-yaml", "ros", "kalibr", "middlebury", "kitti"};
  return f;
}
const std::vector<std::string>& export_formats() {
  static const std::vector<std::string> f{"opencv-yaml", "ros", "kalibr"};
  return f;
}

cv::Size checked_image_size(double width, double height, const std::string& source, const std::string& width_key,
                            const std::string& height_key) {
  auto check = [&](double v, const std::string& key) {
    if (!(v >= 1 && v <= kMaxImportSide) || v != std::floor(v))
      throw_usage("", source, key, yaml_number(v),
                  "an image side must be a whole number in [1, " + std::to_string(static_cast<int>(kMaxImportSide)) + "]");
  };
  check(width, width_key);
  check(height, height_key);
  return cv::Size(static_cast<int>(width), static_cast<int>(height));
}

CameraIntrinsics intrinsics_from_coefficients(const cv::Matx33d& K, std::vector<double> d, cv::Size size,
                                              bool fisheye, const std::string& source, const std::string& key) {
  DistortionModel model = DistortionModel::kRadTan;
  if (fisheye) {
    model = DistortionModel::kFisheye;
    if (d.size() != 4) throw_usage("", source, key, std::to_string(d.size()) + " values", "fisheye needs 4");
  } else {
    if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14)
      throw_usage("", source, key, std::to_string(d.size()) + " values", "expected 4, 5, 8, 12 or 14 coefficients");
    d.resize(14, 0.0);
    for (size_t i = 8; i < 14; ++i)
      if (d[i] != 0) throw_usage("", source, key, yaml_number(d[i]), "thin-prism / tilt terms are not supported");
    if (d[5] != 0 || d[6] != 0 || d[7] != 0) model = DistortionModel::kRational;
  }
  cv::Mat D(d, true);
  return CameraIntrinsics::from(K, D, size, model);
}

namespace {

// First present key of `names` across all files.
cv::FileNode find(const std::vector<cv::FileStorage>& fs, std::initializer_list<const char*> names) {
  for (const auto& f : fs)
    for (const char* n : names)
      if (!f[n].empty() && !f[n].isNone()) return f[n];
  return cv::FileNode();
}

// A calibration matrix is at most 4x4 (or 1x14 coefficients): anything larger is
// refused before `n >> m` allocates rows x cols as the file declares them.
constexpr int kMaxMatrixEntries = 64;

std::string shown(const cv::FileNode& n) {
  if (n.isInt()) return std::to_string(static_cast<int>(n));
  if (n.isReal()) return yaml_number(static_cast<double>(n));
  return n.isString() ? n.string() : "?";
}

cv::Mat matrix(const cv::FileNode& n, const std::string& source, const std::string& key, int rows, int cols) {
  if (n.isMap()) {
    const cv::FileNode r = n["rows"], c = n["cols"];
    const double nr = r.isInt() || r.isReal() ? static_cast<double>(r) : -1;
    const double nc = c.isInt() || c.isReal() ? static_cast<double>(c) : -1;
    if (!(nr >= 0 && nc >= 0 && nr * nc <= kMaxMatrixEntries))
      throw_usage("", source, key, shown(r) + "x" + shown(c),
                  "not a calibration matrix (rows x cols at most " + std::to_string(kMaxMatrixEntries) + ")");
  }
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& e) {
    throw_usage("", source, key, "", "not an OpenCV matrix: " + e.err);
  }
  if (m.empty()) throw_usage("", source, key, "missing", "required");
  m.convertTo(m, CV_64F);
  if (rows > 0 && (m.rows != rows || m.cols != cols))
    throw_usage("", source, key, std::to_string(m.rows) + "x" + std::to_string(m.cols),
                "expected " + std::to_string(rows) + "x" + std::to_string(cols));
  return m;
}

}  // namespace

static Calibration read_opencv_yaml(const std::vector<TextFile>& files, const ImportOptions& o) {
  std::vector<cv::FileStorage> fs;
  std::string source;
  for (const auto& f : files) fs.push_back(open_yaml(f.text, f.path)), source += (source.empty() ? "" : "+") + f.path;
  cv::Size size = o.size;
  if (auto n = find(fs, {"imageSize", "image_size"}); !n.empty()) {
    auto v = yaml_numbers(n, source, "imageSize", 2);
    size = checked_image_size(v[0], v[1], source, "imageSize", "imageSize");
  }
  if (size.area() <= 0) throw_usage("", source, "imageSize", "missing", "the file has no image size: give --import.width/--import.height");
  const cv::FileNode model = find(fs, {"distortion_model"});
  const bool fisheye = !model.empty() && model.isString() && model.string() == "fisheye";
  auto camera = [&](std::initializer_list<const char*> kn, std::initializer_list<const char*> dn, const char* key) {
    cv::Mat K = matrix(find(fs, kn), source, std::string(key) + " camera matrix", 3, 3);
    cv::Mat D = matrix(find(fs, dn), source, std::string(key) + " distortion", -1, -1);
    std::vector<double> d(D.begin<double>(), D.end<double>());
    return intrinsics_from_coefficients(cv::Matx33d(K), d, size, fisheye, source, std::string(key) + " distortion");
  };
  Calibration c;
  c.source = {{"imported", "opencv-yaml"}};
  c.left = camera({"M1", "cameraMatrix1", "camera_matrix", "K1"}, {"D1", "distCoeffs1", "distortion_coefficients"}, "M1");
  if (!find(fs, {"M2", "cameraMatrix2", "K2"}).empty()) {
    c.right = camera({"M2", "cameraMatrix2", "K2"}, {"D2", "distCoeffs2"}, "M2");
    c.R = cv::Matx33d(matrix(find(fs, {"R"}), source, "R", 3, 3));
    cv::Mat T = matrix(find(fs, {"T"}), source, "T", 3, 1);
    double scale = o.metres_per_unit;
    if (auto u = find(fs, {"T_units"}); !u.empty() && u.isString()) {
      const std::string unit = u.string();
      scale = unit == "m" ? 1.0 : unit == "cm" ? 0.01 : unit == "mm" ? 0.001 : -1.0;
      if (scale < 0) throw_usage("", source, "T_units", unit, "expected m, cm or mm");
    }
    c.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2)) * scale;
  }
  validate_calibration(c, source);
  if (c.stereo()) c.rect = compute_rectification(c, 0.0, size);
  return c;
}

std::string export_opencv_yaml(const Calibration& c) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "imageSize" << std::vector<int>{c.left.size.width, c.left.size.height};
  fs << "distortion_model" << (c.left.model == DistortionModel::kFisheye ? "fisheye" : "opencv");
  fs << "M1" << cv::Mat(c.left.K()) << "D1" << c.left.D();
  if (c.stereo()) {
    fs << "M2" << cv::Mat(c.right->K()) << "D2" << c.right->D();
    fs << "R" << cv::Mat(c.R) << "T" << cv::Mat(c.T) << "T_units" << "m";
    fs << "E" << cv::Mat(c.E()) << "F" << cv::Mat(c.F());
    fs << "R1" << cv::Mat(c.rect.R1) << "R2" << cv::Mat(c.rect.R2) << "P1" << cv::Mat(c.rect.P1) << "P2"
       << cv::Mat(c.rect.P2) << "Q" << cv::Mat(c.rect.Q);
  }
  return fs.releaseAndGetString();
}

Calibration import_opencv_yaml(const std::vector<TextFile>& files, const ImportOptions& o) {
  return guard_yaml(files.empty() ? std::string() : files[0].path, [&] { return read_opencv_yaml(files, o); });
}

}  // namespace noctua::calib
