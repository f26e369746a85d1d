#include "io/tum_poses.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/pose_json.hpp"

namespace noctua::io {

std::vector<StampedPose> read_tum_poses(const std::string& path) {
  if (!file_exists(path)) throw_usage("", path, "poses", path, "not found");
  std::istringstream in(read_text_file(path));
  std::vector<StampedPose> out;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    const size_t first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    if (text.back() == '\r') text.pop_back();
    const std::string key = "line " + std::to_string(n);
    std::istringstream fields(text);
    std::vector<double> v;
    std::string f;
    while (fields >> f) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      if (end != f.c_str() + f.size() || !std::isfinite(x))
        throw_usage("", path, key, text, "'" + f + "' is not a finite number");
      v.push_back(x);
    }
    if (v.size() != 8) throw_usage("", path, key, text, "must be 8 numbers: t x y z qx qy qz qw");
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (std::abs(norm - 1) > 1e-3) throw_usage("", path, key, text, "quaternion qx qy qz qw must have unit length");
    if (!out.empty() && v[0] < out.back().t)
      throw_usage("", path, key, text, "time stamps must not decrease (previous line " + std::to_string(out.back().line) + ")");
    out.push_back({v[0], rigid_from_quaternion(v[4] / norm, v[5] / norm, v[6] / norm, v[7] / norm,
                                               cv::Vec3d(v[1], v[2], v[3])),
                   n});
  }
  if (out.empty()) throw_usage("", path, "poses", path, "holds no pose line");
  return out;
}

std::string tum_text(const std::vector<StampedPose>& poses, const std::string& header) {
  std::string s = "# " + header + "\n# t x y z qx qy qz qw\n";
  char buf[256];
  for (const auto& p : poses) {
    const auto q = quaternion_xyzw(p.pose.R);
    std::snprintf(buf, sizeof buf, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p.t, p.pose.t[0], p.pose.t[1],
                  p.pose.t[2], q[0], q[1], q[2], q[3]);
    s += buf;
  }
  return s;
}

std::vector<Rigid> match_poses(const std::vector<StampedPose>& poses, const std::string& poses_path,
                               const std::vector<std::string>& frame_ids,
                               const std::vector<std::optional<double>>& frame_t, const std::string& frame_source,
                               const std::string& mode, double tolerance_s) {
  std::vector<Rigid> out;
  if (mode == "order") {
    if (poses.size() != frame_ids.size())
      throw_usage("", poses_path, "poses_match", "order",
                  std::to_string(poses.size()) + " poses for " + std::to_string(frame_ids.size()) + " frames");
    for (const auto& p : poses) out.push_back(p.pose);
    return out;
  }
  if (mode != "time") throw_usage("", poses_path, "poses_match", mode, "must be time or order");
  for (size_t i = 0; i < frame_ids.size(); ++i) {
    const std::string key = "frames[" + std::to_string(i) + "].t";
    if (!frame_t[i]) throw_usage("", frame_source, key, "missing", "poses_match=time needs every frame's t (or use order)");
    const double t = *frame_t[i];
    // Stamps are sorted (read_tum_poses): the nearest is at the first stamp >= t or just before it.
    auto it = std::lower_bound(poses.begin(), poses.end(), t, [](const StampedPose& p, double v) { return p.t < v; });
    if (it == poses.end() || (it != poses.begin() && t - std::prev(it)->t < it->t - t)) it = std::prev(it);
    if (!(std::abs(it->t - t) <= tolerance_s)) {
      std::ostringstream v;
      v.precision(17);
      v << t;
      throw_usage("", frame_source, key, v.str(),
                  "frame " + frame_ids[i] + " has no pose in " + poses_path + " within poses_time_tolerance_s");
    }
    out.push_back(it->pose);
  }
  return out;
}

}  // namespace noctua::io
