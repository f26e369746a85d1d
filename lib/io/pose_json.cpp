#include "io/pose_json.hpp"

#include <cmath>

#include "core/error.hpp"

namespace noctua::io {

Rigid pose_from_json(const nlohmann::json& j, const std::string& source, const std::string& key) {
  auto vec = [&](const char* name, size_t n) {
    if (!j.is_object() || !j.contains(name) || !j[name].is_array() || j[name].size() != n)
      throw_usage("", source, key + "." + name, j.is_object() && j.contains(name) ? j[name].dump() : "missing",
                  "must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> v;
    for (const auto& e : j[name]) {
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        throw_usage("", source, key + "." + name, j[name].dump(), "must hold finite numbers");
      v.push_back(e.get<double>());
    }
    return v;
  };
  const auto t = vec("translation", 3), q = vec("rotation_xyzw", 4);
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(n - 1) > 1e-6)
    throw_usage("", source, key + ".rotation_xyzw", j["rotation_xyzw"].dump(), "must be a unit quaternion");
  return rigid_from_quaternion(q[0], q[1], q[2], q[3], cv::Vec3d(t[0], t[1], t[2]));
}

std::array<double, 4> quaternion_xyzw(const cv::Matx33d& R) {
  // Shepperd's method: the largest of w, x, y, z first, for accuracy.
  std::array<double, 4> q;  // x, y, z, w
  const double tr = R(0, 0) + R(1, 1) + R(2, 2);
  if (tr > 0) {
    const double s = std::sqrt(tr + 1) * 2;
    q[3] = s / 4, q[0] = (R(2, 1) - R(1, 2)) / s, q[1] = (R(0, 2) - R(2, 0)) / s, q[2] = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const double s = std::sqrt(1 + R(0, 0) - R(1, 1) - R(2, 2)) * 2;
    q[3] = (R(2, 1) - R(1, 2)) / s, q[0] = s / 4, q[1] = (R(0, 1) + R(1, 0)) / s, q[2] = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    const double s = std::sqrt(1 + R(1, 1) - R(0, 0) - R(2, 2)) * 2;
    q[3] = (R(0, 2) - R(2, 0)) / s, q[0] = (R(0, 1) + R(1, 0)) / s, q[1] = s / 4, q[2] = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = std::sqrt(1 + R(2, 2) - R(0, 0) - R(1, 1)) * 2;
    q[3] = (R(1, 0) - R(0, 1)) / s, q[0] = (R(0, 2) + R(2, 0)) / s, q[1] = (R(1, 2) + R(2, 1)) / s, q[2] = s / 4;
  }
  if (q[3] < 0) for (double& c : q) c = -c;
  return q;
}

Rigid rigid_from_quaternion(double x, double y, double z, double w, const cv::Vec3d& t) {
  Rigid p;
  p.R = cv::Matx33d(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y));
  p.t = t;
  return p;
}

nlohmann::json pose_to_json(const Rigid& p) {
  const auto q = quaternion_xyzw(p.R);
  return {{"translation", {p.t[0], p.t[1], p.t[2]}}, {"rotation_xyzw", {q[0], q[1], q[2], q[3]}}};
}

}  // namespace noctua::io
