#pragma once
// Poses in JSON (DESIGN.md): {"translation": [x, y, z], "rotation_xyzw": [x, y, z, w]}
// (metres, unit quaternion; a quaternion off unit length by more than 1e-6 is an
// error rather than silently normalised, since it usually means a column mix-up).
#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "core/rigid.hpp"

namespace noctua::io {

// Throws a usage Error "<source>: <key> = <value>: <why>".
Rigid pose_from_json(const nlohmann::json& j, const std::string& source, const std::string& key);
nlohmann::json pose_to_json(const Rigid& p);

// The rotation of a unit quaternion (x, y, z, w; not checked) and translation t.
Rigid rigid_from_quaternion(double x, double y, double z, double w, const cv::Vec3d& t);
// The unit quaternion (x, y, z, w) of a rotation matrix, w >= 0.
std::array<double, 4> quaternion_xyzw(const cv::Matx33d& R);

}  // namespace noctua::io
