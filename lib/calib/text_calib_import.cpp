// Plain-text calibration files: Middlebury calib.txt and KITTI calib_cam_to_cam.txt.
#include <map>
#include <sstream>

#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "core/error.hpp"

namespace noctua::calib {
namespace {

// "key<sep>values" lines -> key -> numbers ('[', ']' and ';' are separators too).
std::map<std::string, std::vector<double>> parse_lines(const TextFile& f, char sep) {
  std::map<std::string, std::vector<double>> out;
  std::istringstream in(f.text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    size_t at = line.find(sep);
    if (at == std::string::npos || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::string key = line.substr(0, at);
    key.erase(key.find_last_not_of(" \t") + 1);
    std::string rest = line.substr(at + 1);
    for (char& ch : rest)
      if (ch == '[' || ch == ']' || ch == ';' || ch == ',') ch = ' ';
    std::istringstream vs(rest);
    std::vector<double> v;
    for (std::string tok; vs >> tok;) {
      try {
        size_t used = 0;
        v.push_back(std::stod(tok, &used));
        if (used != tok.size()) throw std::invalid_argument(tok);
      } catch (const std::exception&) {
        v.clear();  // a text value (calib_time, vmin notes): not a number field
        break;
      }
    }
    if (!v.empty()) out[key] = v;
  }
  return out;
}

const std::vector<double>& need(const std::map<std::string, std::vector<double>>& m, const std::string& key,
                                size_t count, const std::string& source) {
  auto it = m.find(key);
  if (it == m.end()) throw_usage("", source, key, "missing", "required");
  if (it->second.size() != count)
    throw_usage("", source, key, std::to_string(it->second.size()) + " values", "expected " + std::to_string(count));
  return it->second;
}

}  // namespace

Calibration import_middlebury(const TextFile& f) {
  auto m = parse_lines(f, '=');
  auto k0 = need(m, "cam0", 9, f.path), k1 = need(m, "cam1", 9, f.path);
  cv::Size size = checked_image_size(need(m, "width", 1, f.path)[0], need(m, "height", 1, f.path)[0], f.path, "width", "height");
  Calibration c;
  c.source = {{"imported", "middlebury"}};
  c.left = intrinsics_from_coefficients(cv::Matx33d(k0.data()), {0, 0, 0, 0, 0}, size, false, f.path, "cam0");
  c.right = intrinsics_from_coefficients(cv::Matx33d(k1.data()), {0, 0, 0, 0, 0}, size, false, f.path, "cam1");
  // Rectified images: identical orientation, the right camera baseline (mm) along +x.
  c.T = cv::Vec3d(-need(m, "baseline", 1, f.path)[0] / 1000.0, 0, 0);
  validate_calibration(c, f.path);
  c.rect = compute_rectification(c, 0.0, size);
  return c;
}

Calibration import_kitti(const TextFile& f, const ImportOptions& o) {
  auto m = parse_lines(f, ':');
  auto cam = [&](int i, cv::Matx33d& R, cv::Vec3d& T) {
    char id[8];
    std::snprintf(id, sizeof id, "%02d", i);
    const std::string s(id);
    auto K = need(m, "K_" + s, 9, f.path), S = need(m, "S_" + s, 2, f.path);
    R = cv::Matx33d(need(m, "R_" + s, 9, f.path).data());
    auto t = need(m, "T_" + s, 3, f.path);
    T = cv::Vec3d(t[0], t[1], t[2]);
    return intrinsics_from_coefficients(cv::Matx33d(K.data()), need(m, "D_" + s, 5, f.path),
                                        checked_image_size(S[0], S[1], f.path, "S_" + s, "S_" + s), false, f.path,
                                        "D_" + s);
  };
  Calibration c;
  c.source = {{"imported", "kitti"}, {"cameras", {o.kitti_left, o.kitti_right}}};
  cv::Matx33d Rl, Rr;
  cv::Vec3d Tl, Tr;
  c.left = cam(o.kitti_left, Rl, Tl);
  c.right = cam(o.kitti_right, Rr, Tr);
  // R_0i, T_0i map camera 0 to camera i: x_i = R_0i x_0 + T_0i.
  c.R = Rr * Rl.t();
  c.T = Tr - c.R * Tl;
  validate_calibration(c, f.path);
  c.rect = compute_rectification(c, 0.0, c.left.size);
  return c;
}

}  // namespace noctua::calib
