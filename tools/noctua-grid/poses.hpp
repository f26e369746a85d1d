#pragma once
// noctua-grid's pose inputs: the manifest's poses or a TUM file (--poses), and
// the `ins-to-tum` subcommand converting KITTI/Karlsruhe INS text to TUM.
#include <string>
#include <vector>

#include "app/tool.hpp"
#include "core/rigid.hpp"
#include "io/manifest.hpp"

namespace noctua::grid_tool {

// Declares poses, poses_match, poses_time_tolerance_s, poses_frame (once, for CLI and config).
void declare_pose_input(app::Tool& tool);
// world_from_left_camera of every manifest frame: from --poses when given, else
// from the manifest (frames[i].pose * rig.rig_from_left_camera). Throws a usage
// Error naming the file and key.
std::vector<Rigid> camera_poses(const OptionSet& o, const io::Sequence& seq, const std::string& manifest);

// `noctua-grid ins-to-tum`: argv[0] is the subcommand. Returns the exit code.
int run_ins_to_tum(int argc, char** argv);

}  // namespace noctua::grid_tool
