#include "io/kit_ins.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace noctua::io {
namespace {

constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180;

cv::Matx33d rot_x(double a) { return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)}; }
cv::Matx33d rot_y(double a) { return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)}; }
cv::Matx33d rot_z(double a) { return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}; }
cv::Matx33d rpy(double r, double p, double y) { return rot_z(y) * rot_y(p) * rot_x(r); }

// Angle a - b wrapped to (-pi, pi].
double angle_diff(double a, double b) {
  double d = std::fmod(a - b, 2 * kPi);
  if (d > kPi) d -= 2 * kPi;
  if (d <= -kPi) d += 2 * kPi;
  return d;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

std::vector<InsRecord> read_kit_ins(const std::string& path, const std::string& time_unit) {
  if (!file_exists(path)) throw_usage("", path, "ins", path, "not found");
  std::istringstream in(read_text_file(path));
  std::vector<InsRecord> out;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') continue;
    std::istringstream fields(text);
    std::vector<double> v;
    std::string f;
    long long stamp = 0;
    while (fields >> f) {
      char* end = nullptr;
      // The time stamp in ns does not fit a double's 53 bits exactly: read it as an integer.
      if (v.empty() && time_unit == "ns") {
        stamp = std::strtoll(f.c_str(), &end, 10);
        if (end != f.c_str() + f.size())
          throw_usage("", path, "line " + std::to_string(n), text, "time stamp '" + f + "' is not an integer (time_unit ns)");
        v.push_back(0);
        continue;
      }
      const double x = std::strtod(f.c_str(), &end);
      if (end != f.c_str() + f.size() || !std::isfinite(x))
        throw_usage("", path, "line " + std::to_string(n), text, "'" + f + "' is not a finite number");
      v.push_back(x);
    }
    if (v.size() < 10)
      throw_usage("", path, "line " + std::to_string(n), text, "must hold 10 numbers: timestamp lat lon alt x y z and three angles");
    InsRecord r;
    r.t = time_unit == "ns" ? double(stamp / 1000000000) + double(stamp % 1000000000) * 1e-9 : v[0];
    r.lat = v[1], r.lon = v[2], r.alt = v[3];
    r.position = {v[4], v[5], v[6]};
    for (int k = 0; k < 3; ++k) r.angle[k] = v[7 + k];
    r.line = n;
    out.push_back(r);
  }
  if (out.empty()) throw_usage("", path, "ins", path, "holds no INS line");
  return out;
}

InsConversion ins_to_camera_poses(const std::vector<InsRecord>& rec, const InsOptions& o, const std::string& source) {
  const int n = int(rec.size());
  const int col_r = int(o.angle_order.find('r')), col_p = int(o.angle_order.find('p')), col_y = int(o.angle_order.find('y'));
  // Direction of travel: central difference of the neighbours (one-sided at the ends).
  std::vector<double> travel_yaw(n, NAN), travel_pitch(n, NAN);
  InsConversion c;
  for (int i = 0; i < n; ++i) {
    const cv::Vec3d d = rec[std::min(i + 1, n - 1)].position - rec[std::max(i - 1, 0)].position;
    const double h = std::hypot(d[0], d[1]);
    if (h < o.min_travel_m) continue;
    travel_yaw[i] = std::atan2(d[1], d[0]);
    travel_pitch[i] = std::atan2(-d[2], h);  // nose down when going downhill
    ++c.moving_frames;
  }
  std::vector<double> errors;
  for (int i = 0; i < n; ++i) {
    if (std::isnan(travel_yaw[i])) continue;
    const double e = std::abs(angle_diff(rec[i].angle[col_y], travel_yaw[i])) / kDeg;
    errors.push_back(e);
    if (e > o.max_heading_error_deg && c.yaw_disagreeing++ == 0) c.first_disagreeing_line = rec[i].line;
    if (e > o.max_heading_error_deg && o.attitude == "ins")
      throw_usage("", source, "line " + std::to_string(rec[i].line), num(rec[i].angle[col_y]),
                  "yaw (angle column " + std::to_string(col_y + 1) + " of angle_order " + o.angle_order + ") is " +
                      num(e) + " deg from the direction of travel " + num(travel_yaw[i] / kDeg) +
                      " deg; check angle_order, or use attitude=travel");
  }
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    c.yaw_error_max_deg = errors.back();
    c.yaw_error_median_deg = errors[errors.size() / 2];
  }
  if (o.attitude == "travel") {
    if (c.moving_frames == 0)
      throw_usage("", source, "attitude", "travel", "no frame moves by min_travel_m: the travel direction is undefined");
    // A standing frame takes the direction of the nearest moving one (earlier first).
    for (int i = 0; i < n; ++i) {
      if (!std::isnan(travel_yaw[i])) continue;
      for (int k = 1; k < n; ++k) {
        const int j = i - k >= 0 && !std::isnan(travel_yaw[i - k]) ? i - k
                      : i + k < n && !std::isnan(travel_yaw[i + k]) ? i + k : -1;
        if (j >= 0) {
          travel_yaw[i] = travel_yaw[j], travel_pitch[i] = travel_pitch[j];
          break;
        }
      }
    }
  }
  const cv::Matx33d camera_axes(0, 0, 1, -1, 0, 0, 0, -1, 0);  // columns: camera x, y, z in the vehicle frame
  const Rigid vehicle_from_camera{
      rpy(o.mount_roll_deg * kDeg, o.mount_pitch_deg * kDeg, o.mount_yaw_deg * kDeg) * camera_axes,
      cv::Vec3d(o.mount_x_m, o.mount_y_m, o.mount_z_m)};
  const cv::Vec3d origin = o.origin == "first" ? rec.front().position : cv::Vec3d(0, 0, 0);
  for (int i = 0; i < n; ++i) {
    const double roll = rec[i].angle[col_r];
    const double pitch = o.attitude == "ins" ? rec[i].angle[col_p] : travel_pitch[i];
    const double yaw = o.attitude == "ins" ? rec[i].angle[col_y] : travel_yaw[i];
    for (auto [name, a] : {std::pair{"roll", roll}, std::pair{"pitch", pitch}})
      if (std::abs(a) > o.max_tilt_deg * kDeg)
        throw_usage("", source, "line " + std::to_string(rec[i].line), num(a),
                    std::string(name) + " is " + num(a / kDeg) + " deg, more than max_tilt_deg; check angle_order" +
                        (o.attitude == "ins" ? ", or use attitude=travel" : ""));
    const Rigid world_from_vehicle{rpy(roll, pitch, yaw), rec[i].position - origin};
    c.poses.push_back({rec[i].t, world_from_vehicle * vehicle_from_camera, rec[i].line});
  }
  return c;
}

}  // namespace noctua::io
