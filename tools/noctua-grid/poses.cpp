#include "poses.hpp"

#include <chrono>
#include <iostream>

#include "map_inputs.hpp"
#include "app/log.hpp"
#include "app/provenance.hpp"
#include "io/atomic_file.hpp"
#include "io/kit_ins.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"
#include "io/tum_poses.hpp"

namespace noctua::grid_tool {
using nlohmann::json;

void declare_pose_input(app::Tool& tool) {
  tool.io_option("poses", "TUM pose file (t x y z qx qy qz qw per line) instead of the manifest's poses");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"poses_match", OptionType::kString, "time", "",
       "How --poses lines find their frames: time (nearest stamp to the manifest frame's t) or order (i-th line, i-th frame)",
       std::nullopt, std::nullopt, {"time", "order"}});
  opt({"poses_time_tolerance_s", OptionType::kDouble, 0.005, "s",
       "poses_match time: largest |stamp - t| accepted (no interpolation)", 0.0, 1e6});
  opt({"poses_frame", OptionType::kString, "camera", "",
       "What --poses gives: camera (world_from_left_camera, x right, y down, z forward; as ins-to-tum writes) or rig "
       "(world_from_rig, times the manifest's rig.rig_from_left_camera)",
       std::nullopt, std::nullopt, {"camera", "rig"}});
}

std::vector<Rigid> camera_poses(const OptionSet& o, const io::Sequence& seq, const std::string& m) {
  const std::string poses = o.get_string("poses");
  const bool need_mount = poses.empty() || o.get_string("poses_frame") == "rig";
  Rigid rig_from_cam;
  if (need_mount) {
    if (!seq.rig.is_object() || !seq.rig.contains("rig_from_left_camera"))
      throw_usage("", m, "rig.rig_from_left_camera", "missing", "poses are world_from_rig; the left camera's mount is needed");
    rig_from_cam = io::pose_from_json(seq.rig["rig_from_left_camera"], m, "rig.rig_from_left_camera");
  }
  std::vector<Rigid> out;
  if (poses.empty()) {
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      const std::string key = "frames[" + std::to_string(i) + "].pose";
      if (seq.frames[i].pose.is_null()) throw_usage("", m, key, "missing", "every frame of a map needs a pose (or give --poses)");
      out.push_back(io::pose_from_json(seq.frames[i].pose, m, key) * rig_from_cam);
    }
    return out;
  }
  std::vector<std::string> ids;
  std::vector<std::optional<double>> t;
  for (const auto& f : seq.frames) ids.push_back(f.id), t.push_back(f.t);
  out = io::match_poses(io::read_tum_poses(poses), poses, ids, t, m, o.get_string("poses_match"),
                        o.get_double("poses_time_tolerance_s"));
  if (need_mount)
    for (Rigid& p : out) p = p * rig_from_cam;
  return out;
}

int run_ins_to_tum(int argc, char** argv) {
  using clock = std::chrono::steady_clock;
  const char* stage = "noctua-grid ins-to-tum";
  app::Tool tool(stage, "KITTI/Karlsruhe INS text (insdata.txt) to TUM poses of the left camera, checked against the motion");
  tool.io_option("ins", "INS text: timestamp lat lon alt x y z and three angles per line");
  tool.io_option("out", "TUM file to write (world_from_left_camera per line) and its .json sidecar");
  tool.positionals({"ins"}, "INS");
  declare_options(tool.options(), "ins.", io::InsOptions{});
  tool.requirement([](const OptionSet& o) { return missing_required(o, {"ins", "out"}, "one file holds every pose"); });
  tool.epilog(
      "\nExample (KIT drive_0023: the yaw column breaks at frame 97, so heading from the motion):\n"
      "  noctua-grid ins-to-tum $NOCTUA_DATA/sequences/kit-2010_03_09_drive_0023/2010_03_09_drive_0023_Images/insdata.txt \\\n"
      "      --out run/poses.tum --ins.attitude travel --ins.mount_z_m 1.58 --ins.mount_pitch_deg 5.2\n");
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601(), in = o.get_string("ins"), out = o.get_string("out");
  tool.check_io({{in}, {}, {out}, {}, {}});
  if (io::file_exists(out) && !tool.overwrite()) throw_usage(stage, out, "out", out, "exists; use --overwrite");
  const auto opt = load_options<io::InsOptions>(o, "ins.");
  const auto conv = io::ins_to_camera_poses(io::read_kit_ins(in, opt.time_unit), opt, in);
  const json stats{{"poses", conv.poses.size()},
                   {"moving_frames", conv.moving_frames},
                   {"yaw_column_vs_travel_deg", {{"max", conv.yaw_error_max_deg}, {"median", conv.yaw_error_median_deg}}},
                   {"yaw_disagreeing_frames", conv.yaw_disagreeing},
                   {"first_disagreeing_line", conv.first_disagreeing_line}};
  const json options = o.output_options_json();
  io::write_text_atomic(out, io::tum_text(conv.poses, "noctua-grid ins-to-tum " + in +
                                                          ": world_from_left_camera (world x east, y north, z up)"));
  io::write_sidecar(out, {{"kind", "poses"},
                          {"format", "tum: t x y z qx qy qz qw"},
                          {"pose", "world_from_left_camera (camera x right, y down, z forward)"},
                          {"world", opt.origin == "first" ? "x east, y north, z up; origin at the first INS position"
                                                          : "x east, y north, z up; the INS file's positions"},
                          {"stats", stats},
                          {"provenance", app::provenance(tool, options, o.options_hash(), {in}, started,
                                                         std::chrono::duration<double>(clock::now() - t0).count())}});
  std::cout << json{{"out", out}, {"stats", stats}}.dump(2) << "\n";
  return 0;
}

}  // namespace noctua::grid_tool
