// noctua-grid: maps for a planner or a gait controller from disparity sequences
// with poses. Subcommands: `occupancy` (3D log-odds voxel map, its 2D projection,
// a map_server costmap and a PLY of occupied voxels) and `query` (steps up and down and
// worst class along a path on a terrain map; query.cpp).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "app/provenance.hpp"
#include "app/reproducible.hpp"
#include "app/tool.hpp"
#include "core/parallel.hpp"
#include "grid/occupancy.hpp"
#include "grid/projection.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/point_cloud.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"
#include "map_inputs.hpp"
#include "poses.hpp"
#include "query.hpp"
#include "terrain.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

const char* kOccupancyStage = "noctua-grid occupancy";
const char* kOutputs[] = {"occupancy.exr", "costmap.png", "costmap.yaml", "occupied.ply", "map.json"};

void declare_occupancy(app::Tool& tool) {
  tool.io_option("manifest", "Sequence manifest (frame ids, order, t, poses world_from_rig, rig.rig_from_left_camera)");
  grid_tool::declare_pose_input(tool);
  tool.io_option("input", "Directory of disparities <id><input_suffix> with sidecars (noctua-disparity/-filter --out)");
  tool.io_option("out", "Output directory (occupancy.exr, costmap.png + .yaml, occupied.ply, map.json)");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"input_suffix", OptionType::kString, ".exr", "", "File name of a frame's disparity after its id"});
  opt({"projection.z_min", OptionType::kDouble, 0.2, "m", "Lower end of the height band of the 2D projection, above the ground plane"});
  opt({"projection.z_max", OptionType::kDouble, 2.0, "m", "Upper end of the height band of the 2D projection, above the ground plane"});
  // The band's ground: z = ground_z_m + ground_slope_x x + ground_slope_y y (default: flat at map z = 0).
  opt({"projection.ground_z_m", OptionType::kDouble, 0.0, "m", "Ground plane of the band: height at x = y = 0 (map z)"});
  opt({"projection.ground_slope_x", OptionType::kDouble, 0.0, "", "Ground plane of the band: dz/dx", -1.0, 1.0});
  opt({"projection.ground_slope_y", OptionType::kDouble, 0.0, "", "Ground plane of the band: dz/dy", -1.0, 1.0});
  opt({"cloud_encoding", OptionType::kString, "binary", "", "occupied.ply encoding", std::nullopt, std::nullopt, {"ascii", "binary"}});
  declare_options(tool.options(), "occupancy.", grid::OccupancyOptions{});
  tool.validator([](const OptionSet& o) {
    auto v = load_options<grid::OccupancyOptions>(o, "occupancy.").violations();
    if (!(o.get_double("projection.z_min") < o.get_double("projection.z_max")))
      v.push_back("projection.z_max = " + o.value("projection.z_max").dump() + ": must be greater than projection.z_min");
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    return grid_tool::missing_required(o, {"manifest", "input", "out"}, "one map integrates every frame");
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-grid occupancy --manifest run/lwir/manifest.json --input run/disp --out run/grid\n"
      "  noctua-grid occupancy --manifest m.json --input filt/ --out grid/ --occupancy.x_min 0 --occupancy.x_max 60\n");
}

struct FrameInput {
  std::string id, disparity;
  Rigid world_from_camera;
};

std::vector<FrameInput> frames_from_manifest(const OptionSet& o) {
  const std::string m = o.get_string("manifest");
  const io::Sequence seq = io::read_manifest(m);
  if (seq.frames.empty()) throw_usage(kOccupancyStage, m, "frames", "[]", "no frames to map");
  const std::vector<Rigid> poses = grid_tool::camera_poses(o, seq, m);
  std::vector<FrameInput> out;
  for (size_t i = 0; i < seq.frames.size(); ++i)
    out.push_back({seq.frames[i].id,
                   (fs::path(o.get_string("input")) / (seq.frames[i].id + o.get_string("input_suffix"))).string(),
                   poses[i]});
  return out;
}

int run_occupancy(int argc, char** argv) {
  using clock = std::chrono::steady_clock;
  app::Tool tool(kOccupancyStage, "3D occupancy map (log-odds, stereo inverse sensor model, DDA ray casting) and costmap");
  declare_occupancy(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601(), out = o.get_string("out");
  const json options = o.output_options_json();
  const std::string hash = o.options_hash();
  tool.check_io(grid_tool::map_plan(o, out, {std::begin(kOutputs), std::end(kOutputs)}));
  if (grid_tool::map_is_current_or_writable(kOccupancyStage, tool.resume(), tool.overwrite(), out,
                                            {std::begin(kOutputs), std::end(kOutputs)}, hash)) {
    std::cout << json{{"frames", 0}, {"skipped", true}, {"out", out}}.dump(2) << "\n";
    return 0;
  }
  const auto opt = load_options<grid::OccupancyOptions>(o, "occupancy.");
  // The budget with this run's inserting threads (each has its own marks), before any frame.
  const int threads = tool.threads() > 0 ? tool.threads() : int(std::max(1u, std::thread::hardware_concurrency()));
  if (const double need = grid::occupancy_bytes(opt, threads); need > double(opt.max_memory_mb) * (1 << 20))
    throw_usage(kOccupancyStage, "", "occupancy.max_memory_mb", std::to_string(opt.max_memory_mb),
                "the voxel box needs " + grid::bytes_text(need) + " with " + std::to_string(threads) +
                    " inserting threads (4 B per voxel + 1 B per voxel and thread)");
  const std::vector<FrameInput> frames = frames_from_manifest(o);
  grid::OccupancyMap map(opt);
  json per_frame = json::array();
  std::vector<std::string> inputs{o.get_string("manifest")};
  if (!o.get_string("poses").empty()) inputs.push_back(o.get_string("poses"));
  double insert_ms = 0;
  for (const FrameInput& f : frames) {
    const auto [disp, cam] = grid_tool::read_disparity_with_camera(kOccupancyStage, f.disparity);
    const auto a = clock::now();
    grid::FrameStats st;
    run_with_threads(tool.threads(), [&] { st = map.insert_disparity(disp, cam, f.world_from_camera); });
    const double ms = std::chrono::duration<double, std::milli>(clock::now() - a).count();
    insert_ms += ms;
    per_frame.push_back({{"id", f.id}, {"rays", st.rays}, {"hits", st.hits}, {"far", st.far},
                         {"cleared_invalid", st.cleared_invalid}, {"updated_voxels", st.updated_voxels}});
    app::put_measured(per_frame.back(), "insert_ms", ms);
    inputs.push_back(f.disparity);
    tool.log().info("frame " + f.id + ": " + std::to_string(st.rays) + " rays, " +
                    std::to_string(st.updated_voxels) + " voxels updated");
  }
  const auto& g = map.geometry();
  const double zb0 = o.get_double("projection.z_min"), zb1 = o.get_double("projection.z_max");
  const grid::GroundPlane ground{o.get_double("projection.ground_z_m"), o.get_double("projection.ground_slope_x"),
                                 o.get_double("projection.ground_slope_y")};
  const cv::Mat prob = grid::project_max_probability(g, map.log_odds(), zb0, zb1, ground);
  const cv::Mat cost = grid::costmap_image(prob, opt.occupied_thresh, opt.free_thresh);
  std::vector<cv::Point3f> centres;
  std::vector<float> p_occ;
  grid::occupied_voxels(g, map.log_odds(), opt.occupied_thresh, centres, p_occ);
  const grid::VoxelCounts counts = grid::count_voxels(map.log_odds(), opt.occupied_thresh, opt.free_thresh);
  auto path = [&](const char* f) { return (fs::path(out) / f).string(); };
  const json prov = app::provenance(tool, options, hash, inputs, started,
                                    std::chrono::duration<double>(clock::now() - t0).count());
  const json frame_block{{"map_frame", "world (the poses' frame: x forward, y left, z up)"},
                         {"resolution_m", g.resolution},
                         {"origin", {g.min_corner[0], g.min_corner[1], g.min_corner[2]}},
                         {"voxels", {g.nx, g.ny, g.nz}},
                         {"image_orientation", "column i: x = origin.x + (i + 0.5) res; row j: y = y_max - (j + 0.5) res"},
                         {"band_m", {zb0, zb1}},
                         {"band_ground", {{"z0_m", ground.z0}, {"slope_x", ground.slope_x}, {"slope_y", ground.slope_y}}}};
  io::write_image(path("occupancy.exr"), prob);
  io::write_sidecar(path("occupancy.exr"), {{"kind", "occupancy_probability"}, {"grid", frame_block},
                                            {"encoding", {{"type", "float"}, {"units", "probability"}, {"invalid", "nan"}}},
                                            {"provenance", prov}});
  io::write_image(path("costmap.png"), cost);
  io::write_sidecar(path("costmap.png"),
                    {{"kind", "costmap"}, {"grid", frame_block}, {"yaml", "costmap.yaml"},
                     {"encoding", {{"type", "png8"}, {"occupied", grid::kCostmapOccupied}, {"free", grid::kCostmapFree},
                                   {"unknown", grid::kCostmapUnknown}}},
                     {"occupied_thresh", opt.occupied_thresh}, {"free_thresh", opt.free_thresh}, {"provenance", prov}});
  io::write_text_atomic(path("costmap.yaml"), grid::costmap_yaml("costmap.png", g));
  io::write_point_cloud(path("occupied.ply"), centres, p_occ, io::cloud_encoding_from_name(o.get_string("cloud_encoding")));
  io::write_sidecar(path("occupied.ply"), {{"kind", "occupied_voxel_centres"}, {"grid", frame_block},
                                           {"intensity", "occupancy probability"}, {"provenance", prov}});
  json stats{{"known_voxels", counts.known}, {"occupied_voxels", counts.occupied}, {"free_voxels", counts.free},
             {"frames", frames.size()}};
  app::put_measured(stats, "insert_ms_total", insert_ms);
  app::put_measured(stats, "insert_ms_per_frame", insert_ms / double(frames.size()));
  const json mapj{{"kind", "occupancy_map"}, {"schema", io::kSidecarSchema}, {"grid", frame_block},
                  {"layers", {{"probability", "occupancy.exr"}, {"costmap", "costmap.png"}, {"costmap_yaml", "costmap.yaml"},
                              {"occupied_voxels", "occupied.ply"}}},
                  {"stats", stats}, {"frames", per_frame}, {"provenance", prov},
                  {"files", grid_tool::map_files_block(out, {std::begin(kOutputs), std::end(kOutputs)})}};
  io::write_text_atomic(path("map.json"), mapj.dump(2) + "\n");  // last: marks the map complete
  std::cout << json{{"frames", frames.size()}, {"out", out}, {"stats", stats}}.dump(2) << "\n";
  return 0;
}

int run(int argc, char** argv) {
  const std::string sub = argc > 1 ? argv[1] : "";
  if (sub == "occupancy") return run_occupancy(argc - 1, argv + 1);
  if (sub == "terrain") return grid_tool::run_terrain(argc - 1, argv + 1);
  if (sub == "ins-to-tum") return grid_tool::run_ins_to_tum(argc - 1, argv + 1);
  if (sub == "query") return grid_tool::run_query(argc - 1, argv + 1);
  if (sub == "--version") return run_occupancy(argc, argv);
  if (sub.empty() || sub == "--help" || sub == "-h") {
    std::cout << "noctua-grid: maps from disparity sequences with poses\n\n"
                 "Usage: noctua-grid SUBCOMMAND [OPTIONS]\n\n"
                 "Subcommands:\n"
                 "  occupancy   3D occupancy voxels, probability EXR, map_server costmap, PLY (--help for its options)\n"
                 "  terrain     2.5D terrain layers (elevation, slope, steps, negative obstacles) and classes\n"
                 "  query       max step up / down and worst class along a path on a terrain map\n"
                 "  ins-to-tum  KITTI/Karlsruhe INS text to TUM poses of the left camera (for occupancy --poses)\n";
    return sub.empty() ? 2 : 0;
  }
  throw_usage("noctua-grid", "", "subcommand", sub, "unknown; available: occupancy, terrain, query, ins-to-tum");
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-grid", [&] { return run(argc, argv); });
}
