#pragma once
// Poses as TUM RGB-D benchmark text: one pose per line, "t x y z qx qy qz qw"
// (seconds, metres, unit quaternion), whitespace separated; blank lines and lines
// starting with '#' are ignored. Each line is sensor-to-world, i.e. world_from_X
// (DESIGN.md naming) of the frame stamped t.
#include <optional>
#include <string>
#include <vector>

#include "core/rigid.hpp"

namespace noctua::io {

struct StampedPose {
  double t = 0;  // seconds
  Rigid pose;    // world_from_X
  int line = 0;  // 1-based line in its file (0 when not read from one)
};

// Throws a usage Error "<path>: line <n> = <text>: <why>" on a line that is not 8
// finite numbers, on a quaternion off unit length by more than 1e-3 (TUM's own
// files round to 4 decimals, so it is normalised within that), on decreasing
// time stamps and on a file without poses.
std::vector<StampedPose> read_tum_poses(const std::string& path);

// The file text: a '#' header line, then one line per pose (t with 9 decimals,
// positions with 6, quaternion with 9).
std::string tum_text(const std::vector<StampedPose>& poses, const std::string& header);

// How frames find their pose in a TUM file.
//   "time":  the pose whose stamp is nearest the frame's t, within tolerance_s
//            (no interpolation: a frame without a pose that close is an error);
//   "order": the i-th pose for the i-th frame; the counts must agree.
// A frame without a time stamp (nullopt) is an error with "time".
// Throws a usage Error naming `poses_path` (or frame_source and the frame).
std::vector<Rigid> match_poses(const std::vector<StampedPose>& poses, const std::string& poses_path,
                               const std::vector<std::string>& frame_ids, const std::vector<std::optional<double>>& frame_t,
                               const std::string& frame_source, const std::string& mode, double tolerance_s);

}  // namespace noctua::io
