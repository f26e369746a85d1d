#pragma once
// Sequences of stereo frames. A tool takes one pair, two globs, or a manifest:
//   {"version": 1, "frames": [{"id", "t"?, "left", "right", "pose"?, ...}], "rig"?}
// The ground-truth manifest of ../shared/datasets ({"pairs": [{"id", "left",
// "right", "gt", "gt_encoding", "max_disparity", "masks"?, ...}]}) reads the same
// way. Relative paths are relative to the manifest's directory; ids are stable
// strings ("000042", "middlebury/tsukuba") that name every stage's outputs.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/rigid.hpp"

namespace noctua::io {

struct Frame {
  std::string id;
  std::string left, right;          // absolute or cwd-relative after loading
  std::string gt, gt_right;         // optional ground truth disparity ("" = none)
  nlohmann::json gt_encoding;       // null when absent
  std::map<std::string, std::string> masks;  // region name -> mask image
  std::optional<int> max_disparity;
  std::optional<double> t;          // seconds
  nlohmann::json pose;              // world_from_rig {translation, rotation_xyzw} or null
};

struct Sequence {
  std::string source;  // where it came from, for messages and provenance
  std::vector<Frame> frames;
  nlohmann::json rig;  // null when absent
};

// Throws a usage Error naming the manifest, the frame index and key on bad content
// (missing keys, duplicate or unsafe ids).
Sequence read_manifest(const std::string& path);
// Sorted matches of both globs; counts must agree; ids are the left file stems.
// Here, in single_pair and in read_manifest (its own path), a name that is not
// valid UTF-8 is a usage Error (io/input_file.hpp check_utf8_name).
Sequence sequence_from_globs(const std::string& left_glob, const std::string& right_glob);
// One pair; id is the left file's stem.
Sequence single_pair(const std::string& left, const std::string& right);

// world_from_left_camera of each frame: frames[i].pose * rig.rig_from_left_camera,
// nullopt for a frame without a pose. Throws a usage Error (naming `seq.source`)
// when some frame has a pose but the rig's mount is missing, or a pose is bad.
std::vector<std::optional<Rigid>> camera_poses(const Sequence& seq);

// Frame ids of the disparities <id><suffix> under `dir` (recursively: ids may
// hold directories, "kitti2015/000045"), sorted. Skipped: the derived files
// noctua-disparity and noctua-filter write beside a disparity (.confidence.exr,
// .depth.exr, .sigma.exr, .removed.exr, .right.exr) and, for suffix ".exr", the
// other pyramid levels <id>.L<k>.exr, and files being written (or left by a killed
// writer) whose names begin with io::kTempPrefix. Links that cannot be followed (a
// loop, a dangling target) are listed: reading them fails that frame alone. Throws a
// usage Error (key "input") when `dir` is no directory, holds none, or holds a
// name that is not valid UTF-8.
std::vector<std::string> disparity_ids(const std::string& dir, const std::string& suffix);

// An id usable as a relative output path: non-empty, no "..", not absolute, and no
// part beginning with the temporary-file prefix (refuse_temp_id).
void check_frame_id(const std::string& id, const std::string& source);
// Throws a usage Error naming `source` and the id when a part of `id` begins with
// io::kTempPrefix: such an output could be taken for a dead writer's temporary file.
void refuse_temp_id(const std::string& id, const std::string& source);

}  // namespace noctua::io
