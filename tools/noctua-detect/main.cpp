// noctua-detect: per-frame obstacles and decisions from disparity maps: the
// VISTA chain (lib/detect/segment_obstacles: foveation, affinity graph,
// recursive min s-t cut, edge-consistent regions as 3D ellipsoids) with Kalman
// tracking and a collision corridor (lib/detect/obstacle_tracker), the ground
// robot's window-based avoidance decision (lib/detect/avoidance_windows) and the
// depth of detector boxes (lib/detect/roi_depth); each frame gets <id>.json and
// an overlay <id>.overlay.png.
//
// Three passes: segmentation of every frame (parallel; frames are independent),
// tracking (sequential, in the frames' order: a filter's state depends on every
// frame before), then each frame's outputs (parallel, with resume). A resumed
// run therefore still segments and tracks every frame, which keeps the tracks
// of the frames it writes the same as in one uninterrupted run.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "core/parallel.hpp"
#include "detect/avoidance_windows.hpp"
#include "detect/disparity_validity.hpp"
#include "detect/obstacle_overlay.hpp"
#include "detect/obstacle_tracker.hpp"
#include "detect/roi_depth.hpp"
#include "detect/segment_obstacles.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"
#include "stereo/input_conversion.hpp"
#include "stereo/pyramid.hpp"
#include "viz/colorize.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

const char* kTool = "noctua-detect";
void declare(app::Tool& tool) {
  tool.io_option("disparity", "Disparity of a single frame (camera model from its sidecar)");
  tool.io_option("input", "Directory of disparities <id><input_suffix> with sidecars (noctua-disparity/-filter --out)");
  tool.io_option("manifest", "Sequence manifest: frame ids and order, left images (overlay.background = left); with --input");
  tool.io_option("boxes", "Detector boxes: JSON {\"frames\": {\"<id>\": [{\"label\", \"score\", \"box\": [x0, y0, x1, y1]}]}}");
  tool.io_option("out", "Output directory: <id>.json and <id>.overlay.png per frame");
  tool.positionals({"disparity"}, "DISPARITY");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"input_suffix", OptionType::kString, ".exr", "", "With --input: file name of a frame's disparity after its id"});
  opt({"overlay.background", OptionType::kString, "disparity", "",
       "Overlay background: the disparity colour-mapped, or the frame's left image", std::nullopt, std::nullopt,
       {"disparity", "left"}});
  opt({"obstacles", OptionType::kBool, true, "",
       "VISTA segmentation and tracking of obstacles (needs each frame's left image and time)"});
  declare_options(tool.options(), "avoid.", detect::AvoidanceOptions{});
  declare_options(tool.options(), "roi.", detect::RoiDepthOptions{});
  declare_options(tool.options(), "", detect::SegmentObstaclesOptions{});
  declare_options(tool.options(), detect::kTrackPrefix, detect::TrackerOptions{});
  declare_options(tool.options(), detect::kCorridorPrefix, detect::CorridorOptions{});
  tool.validator([](const OptionSet& o) {
    // The declared ranges are checked already; add what they cannot say, once per key.
    std::set<std::string> seen;
    for (const auto& m : o.violations()) seen.insert(m.substr(0, m.find(" = ")));
    std::vector<std::string> v;
    auto add = [&](std::vector<std::string> ms) {
      for (auto& m : ms)
        if (seen.insert(m.substr(0, m.find(" = "))).second) v.push_back(std::move(m));
    };
    add(load_options<detect::AvoidanceOptions>(o, "avoid.").violations());
    add(load_options<detect::RoiDepthOptions>(o, "roi.").violations());
    add(load_options<detect::SegmentObstaclesOptions>(o, "").violations());
    add(load_options<detect::TrackerOptions>(o, detect::kTrackPrefix).violations());
    add(load_options<detect::CorridorOptions>(o, detect::kCorridorPrefix).violations());
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    const bool single = !o.get_string("disparity").empty(), dir = !o.get_string("input").empty();
    if (single == dir) v.push_back("give either DISPARITY or --input DIR");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output directory is required (--out)");
    if (!o.get_string("manifest").empty() && !dir) v.push_back("manifest goes with --input");
    if (o.get_bool("obstacles") && o.get_string("shard") != "0/1")
      v.push_back("shard = " + o.get_string("shard") +
                  ": tracking needs the whole sequence in order (shard over sequences, or obstacles = false)");
    return v;
  });
  tool.epilog(
      "\nPer frame: regions and obstacles of the VISTA segmentation (ellipse, 3D centre and size) with their\n"
      "tracks (id, confidence, distance, collision flag) and the nearest collision obstacle (obstacles = true:\n"
      "needs the left images, from --manifest or the disparity sidecars' provenance, and frame times); the\n"
      "avoidance decision (forward, left, right, turn_around) and steering angle from 3 or 5 disparity windows;\n"
      "the depth of detector boxes (--boxes).\n"
      "\nExamples:\n"
      "  noctua-detect disp/000000.exr --out detect/\n"
      "  noctua-detect --input disp/ --out detect/ --avoid.method multi_threshold --avoid.band_bottom 0.6\n"
      "  noctua-detect --input disp/ --manifest run/manifest.json --boxes yolo.json --out detect/ "
      "--overlay.background left\n");
}

struct FrameFiles {
  std::string id, disparity, left;  // left: the manifest's left image, or ""
  std::optional<double> t;          // the manifest's time
  std::optional<Rigid> world_from_camera;
};

std::vector<FrameFiles> list_frames(const OptionSet& o) {
  if (!o.get_string("disparity").empty()) {
    const std::string d = o.get_string("disparity");
    return {{fs::path(d).stem().string(), d, "", std::nullopt, std::nullopt}};
  }
  const std::string dir = o.get_string("input"), suffix = o.get_string("input_suffix");
  auto path = [&](const std::string& id) { return (fs::path(dir) / (id + suffix)).string(); };
  std::vector<FrameFiles> out;
  if (const std::string m = o.get_string("manifest"); !m.empty()) {
    const io::Sequence seq = io::read_manifest(m);
    const std::vector<std::optional<Rigid>> poses = io::camera_poses(seq);
    for (size_t i = 0; i < seq.frames.size(); ++i)
      out.push_back({seq.frames[i].id, path(seq.frames[i].id), seq.frames[i].left, seq.frames[i].t, poses[i]});
    if (out.empty()) throw_usage(kTool, m, "frames", "[]", "no frames");
    return out;
  }
  for (const auto& id : io::disparity_ids(dir, suffix)) out.push_back({id, path(id), "", std::nullopt, std::nullopt});
  return out;
}

// Segmentation and tracking of one frame (passes 1 and 2), kept until it is written.
struct FrameObstacles {
  std::vector<detect::ObstacleObservation> observations;
  std::vector<detect::RegionSummary> regions;
  std::vector<int> node_label;  // region per foveation node, for the overlay
  detect::TrackerFrame tracks;
};

struct Job {
  std::vector<FrameFiles> frames;
  bool obstacles = true;
  detect::SegmentObstaclesOptions segment;
  std::vector<FrameObstacles> found;  // per frame when obstacles
  std::map<std::string, std::vector<detect::DetectorBox>> boxes;
  std::string out, boxes_source, background;
  detect::AvoidanceOptions avoid;
  detect::RoiDepthOptions roi;
  std::string base(size_t i) const { return (fs::path(out) / frames[i].id).string(); }
  // The overlay first: its sidecar, written last, marks the frame complete.
  std::vector<std::string> outputs(size_t i) const { return {base(i) + ".overlay.png", base(i) + ".json"}; }
};

template <class T>
json opt_json(const std::optional<T>& v) {
  return v ? json(*v) : json();
}

// The frame's left image, grey at the disparity's pyramid level (input depth).
cv::Mat left_grey(const FrameFiles& f, const json& side, int level, cv::Size size, const std::string& why) {
  std::string path = f.left;
  if (path.empty() && side.contains("provenance") && side["provenance"].contains("inputs") &&
      side["provenance"]["inputs"].is_array() && !side["provenance"]["inputs"].empty())
    path = side["provenance"]["inputs"][0].value("path", "");
  if (path.empty() || !io::file_exists(path))
    throw_usage(kTool, path.empty() ? io::sidecar_path(f.disparity) : path, why.substr(0, why.find('=')),
                why.substr(why.find('=') + 1),
                "the frame's left image is needed (a manifest's left, or the sidecar's provenance.inputs[0])");
  cv::Mat grey = stereo::pyramid_level(stereo::to_gray(io::read_image(path), path), level);
  if (grey.size() != size)
    throw_usage(kTool, path, "left", path,
                "its level " + std::to_string(level) + " differs in size from the disparity " + f.disparity);
  return grey;
}

// A frame's disparity in pixels of its own level, with its sidecar and camera.
struct FrameData {
  cv::Mat disparity;
  json side;
  io::CameraModel cam;
  stereo::StereoGeometry geom;
};

FrameData read_frame(const FrameFiles& f) {
  if (!io::file_exists(f.disparity)) throw_usage(kTool, f.disparity, "disparity", f.disparity, "not found");
  FrameData d;
  d.disparity = io::read_disparity(f.disparity);
  const std::string side_path = io::sidecar_path(f.disparity);
  d.side = io::read_sidecar(f.disparity).value_or(json::object());
  if (!d.side.contains("camera") || d.side["camera"].is_null())
    throw_usage(kTool, side_path, "camera", "missing", "the steering angle and depths need the disparity's camera model");
  d.cam = io::CameraModel::from_json(d.side["camera"], side_path);
  if (d.cam.width != d.disparity.cols || d.cam.height != d.disparity.rows)
    throw_usage(kTool, side_path, "camera.width", std::to_string(d.cam.width),
                "camera is " + std::to_string(d.cam.width) + "x" + std::to_string(d.cam.height) +
                    " but the disparity is " + std::to_string(d.disparity.cols) + "x" + std::to_string(d.disparity.rows));
  // Thresholds and depth are in pixels of the image's own level.
  if (d.side.value("disparity_units", "px") == "L0 px") d.disparity *= std::ldexp(1.0, -d.cam.level);
  d.geom = {d.cam.fx, d.cam.fy, d.cam.cx, d.cam.cy, d.cam.baseline_m, d.cam.doffs};
  return d;
}

// The frame's time: the manifest's, else the disparity sidecar's frame.t (a
// single frame needs none).
double frame_time(const FrameFiles& f, const json& side, bool single) {
  if (f.t) return *f.t;
  if (side.contains("frame") && side["frame"].contains("t") && side["frame"]["t"].is_number())
    return side["frame"]["t"].get<double>();
  if (single) return 0;
  throw_usage(kTool, io::sidecar_path(f.disparity), "frame.t", "missing",
              "tracking needs frame times (a manifest's t, or the sidecar's frame.t), or obstacles = false");
}

// Passes 1 and 2: segment every frame (in parallel), then track in order.
void find_obstacles(app::Tool& tool, Job& job, const detect::TrackerOptions& track_opt,
                    const detect::CorridorOptions& corridor) {
  job.found.assign(job.frames.size(), {});
  std::vector<double> times(job.frames.size());
  run_with_threads(tool.threads(), [&] {
    parallel_for_each_index(job.frames.size(), [&](size_t i) {
      thread_local detect::SegmentScratch scratch;  // foveation geometry and buffers, reused
      const FrameData d = read_frame(job.frames[i]);
      times[i] = frame_time(job.frames[i], d.side, job.frames.size() == 1);
      const cv::Mat grey = left_grey(job.frames[i], d.side, d.cam.level, d.disparity.size(), "obstacles=true");
      FrameObstacles& r = job.found[i];
      r.observations = detect::segment_obstacles(grey, d.disparity, d.geom, job.segment, scratch);
      r.regions = scratch.summaries;
      r.node_label = scratch.segmentation.label;
    });
  });
  detect::ObstacleTracker tracker(track_opt, corridor);
  for (size_t i = 0; i < job.frames.size(); ++i)
    job.found[i].tracks = tracker.update(job.found[i].observations, times[i], job.frames[i].world_from_camera);
}

json vec_json(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }

// The frame's regions, obstacles (with their tracks) and tracks.
json obstacles_json(const FrameObstacles& r) {
  json regions = json::array(), obstacles = json::array(), tracks = json::array();
  for (const auto& g : r.regions)
    regions.push_back({{"id", g.region}, {"nodes", g.nodes}, {"pixels", g.pixels}, {"boundary_pixels", g.boundary_pixels},
                       {"boundary_disparity", std::isfinite(g.boundary_disparity) ? json(g.boundary_disparity) : json()},
                       {"boundary_disparity_var",
                        std::isfinite(g.boundary_disparity_var) ? json(g.boundary_disparity_var) : json()},
                       {"verdict", g.verdict}});
  auto track_of = [&](int id) -> const detect::Track* {
    for (const auto& t : r.tracks.tracks)
      if (t.id == id) return &t;
    return nullptr;
  };
  for (size_t i = 0; i < r.observations.size(); ++i) {
    const auto& o = r.observations[i];
    const int id = r.tracks.observation_track[i];
    const detect::Track* t = track_of(id);
    obstacles.push_back({{"region", o.region},
                         {"track_id", id >= 0 ? json(id) : json()},
                         {"ellipse", {{"centre_px", {o.centre_px.x, o.centre_px.y}},
                                      {"semi_major_px", o.semi_major_px},
                                      {"semi_minor_px", o.semi_minor_px},
                                      {"angle_deg", o.angle_rad * 180 / CV_PI}}},
                         {"centre_m", vec_json(o.centre_m)},
                         {"size_m", vec_json(2 * o.semi_axes_m)},
                         {"boundary_disparity", o.boundary_disparity},
                         {"mean_intensity", o.mean_intensity},
                         {"confidence", t ? json(t->confidence) : json()},
                         {"distance_m", t ? json(t->range_m) : json()},
                         {"collision", t ? json(t->collision) : json()}});
  }
  for (const auto& t : r.tracks.tracks)
    tracks.push_back({{"id", t.id}, {"position_m", vec_json(t.position)}, {"velocity_m_s", vec_json(t.velocity)},
                      {"position_sigma_m", {std::sqrt(t.covariance(0, 0)), std::sqrt(t.covariance(1, 1)),
                                            std::sqrt(t.covariance(2, 2))}},
                      {"confidence", t.confidence}, {"is_hypothesis", t.is_hypothesis}, {"associated", t.associated},
                      {"age", t.age}, {"hits", t.hits}, {"range_m", t.range_m}, {"in_corridor", t.in_corridor},
                      {"collision", t.collision}, {"path_distance_m", t.path_distance_m}});
  const json nearest = r.tracks.nearest_collision_id < 0
                           ? json()
                           : json{{"track_id", r.tracks.nearest_collision_id},
                                  {"distance_m", r.tracks.nearest_collision_distance_m}};
  return {{"tracking_frame", r.tracks.world_frame ? "world" : "camera"},
          {"regions", regions},
          {"obstacles", obstacles},
          {"tracks", tracks},
          {"nearest_collision", nearest},
          {"born", r.tracks.born},
          {"dropped", r.tracks.dropped_left.size() + r.tracks.dropped_missed.size()}};
}

json process_frame(app::Tool& tool, const Job& job, size_t i, const json& options, const std::string& hash) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601();
  const FrameFiles& f = job.frames[i];
  const FrameData d = read_frame(f);
  const cv::Mat& disp = d.disparity;
  const json& side = d.side;
  const io::CameraModel& cam = d.cam;
  const stereo::StereoGeometry& geom = d.geom;

  const detect::AvoidanceResult avoid = detect::decide_avoidance(disp, geom, job.avoid, f.disparity);
  const cv::Rect centre = avoid.windows[avoid.windows.size() / 2].rect;
  std::vector<detect::BoxDepth> boxes;
  if (auto it = job.boxes.find(f.id); it != job.boxes.end())
    for (const auto& b : it->second) boxes.push_back(detect::roi_depth(disp, cam.level, geom, b, job.roi, centre));

  json windows = json::array();
  for (size_t k = 0; k < avoid.windows.size(); ++k) {
    const auto& w = avoid.windows[k];
    windows.push_back({{"index", k}, {"x0", w.rect.x}, {"x1", w.rect.x + w.rect.width}, {"y0", w.rect.y},
                       {"y1", w.rect.y + w.rect.height}, {"centre_u", w.centre_u}, {"pixels", w.pixels},
                       {"valid", w.valid}, {"missing", w.missing}, {"near", w.near},
                       {"mean_disparity", opt_json(w.mean)}, {"near_rate", w.near_rate},
                       {"blocked_score", w.blocked_score}, {"blind", w.blind}, {"blocked", w.blocked}});
  }
  json box_list = json::array();
  for (const auto& b : boxes)
    box_list.push_back({{"label", b.box.label}, {"score", opt_json(b.box.score)},
                        {"box", {b.box.x0, b.box.y0, b.box.x1, b.box.y1}}, {"pixels", b.pixels}, {"valid", b.valid},
                        {"median_disparity", opt_json(b.median_disparity)},
                        {"mean_disparity", opt_json(b.mean_disparity)}, {"median_depth_m", opt_json(b.median_depth_m)},
                        {"mean_depth_m", opt_json(b.mean_depth_m)}, {"lateral_min_m", opt_json(b.lateral_min_m)},
                        {"lateral_max_m", opt_json(b.lateral_max_m)}, {"in_path", opt_json(b.in_path)}});
  const auto angle = avoid.steer_angle_rad;
  const json decision{{"method", job.avoid.method},
                      {"decision", detect::decision_name(avoid.decision)},
                      {"window", avoid.window},
                      {"steer_angle_rad", opt_json(angle)},
                      {"steer_angle_deg", angle ? json(*angle * 180 / CV_PI) : json()},
                      {"windows", windows}};

  cv::Mat rgb;
  if (job.background == "left") {
    cv::Mat grey8;
    cv::normalize(left_grey(f, side, cam.level, disp.size(), "overlay.background=left"), grey8, 0, 255, cv::NORM_MINMAX,
                  CV_8U);  // 16-bit thermal images too
    cv::cvtColor(grey8, rgb, cv::COLOR_GRAY2RGB);
  } else {
    // Invalid values (1e30, negative) shown as invalid, not as the nearest colour.
    const cv::Mat valid = detect::valid_disparity_mask(disp);
    cv::Mat shown(disp.size(), CV_32FC1, cv::Scalar(NAN));
    disp.copyTo(shown, valid);
    double lo = 0, hi = 0;
    cv::minMaxLoc(disp, &lo, &hi, nullptr, nullptr, valid);
    rgb = viz::colorize_with_legend(shown, 0, hi > 0 ? hi : 1, "px");
  }
  if (job.obstacles) {
    const FrameObstacles& r = job.found[i];
    thread_local std::unique_ptr<detect::Foveation> fov;  // pixel->node map, rebuilt when the geometry changes
    if (!fov || fov->image_size() != disp.size()) fov = std::make_unique<detect::Foveation>(disp.size(), job.segment.fovea);
    thread_local cv::Mat pixel_region;
    detect::rasterize_regions(*fov, r.node_label, pixel_region);
    cv::Mat image_part = rgb(cv::Rect(0, 0, disp.cols, disp.rows));  // above the colour bar, if any
    detect::draw_regions(image_part, pixel_region, r.regions);
    detect::draw_obstacles(rgb, r.observations, r.tracks.observation_track, r.tracks.tracks);
  }
  detect::draw_avoidance(rgb, avoid);
  detect::draw_boxes(rgb, boxes);

  std::vector<std::string> inputs{f.disparity};
  if (!job.boxes_source.empty()) inputs.push_back(job.boxes_source);
  const std::string b = job.base(i);
  const json prov = app::provenance(tool, options, hash, inputs, started,
                                    std::chrono::duration<double>(clock::now() - t0).count());
  const json frame = side.value("frame", json{{"id", f.id}});
  json out{{"kind", "detection"}, {"schema", io::kSidecarSchema}, {"frame", frame},  {"camera", cam.to_json()},
           {"avoidance", decision}, {"boxes", box_list}, {"provenance", prov}};
  if (job.obstacles) out.update(obstacles_json(job.found[i]));
  io::write_json_atomic(b + ".json", out);
  io::write_image(b + ".overlay.png", rgb);
  io::write_sidecar(b + ".overlay.png", {{"kind", "detection_overlay"}, {"of", fs::path(b + ".json").filename().string()},
                                         {"frame", frame}, {"camera", cam.to_json()},
                                         {"background", job.background}, {"provenance", prov}});
  json stats{{"decision", detect::decision_name(avoid.decision)}, {"boxes", boxes.size()}};
  if (job.obstacles) stats["obstacles"] = job.found[i].observations.size();
  return stats;
}

int run(int argc, char** argv) {
  app::Tool tool(kTool, "Obstacles (segmentation and tracking), avoidance decisions and the depth of detector boxes");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  Job job;
  job.avoid = load_options<detect::AvoidanceOptions>(o, "avoid.");
  job.roi = load_options<detect::RoiDepthOptions>(o, "roi.");
  job.background = o.get_string("overlay.background");
  job.out = o.get_string("out");
  job.frames = list_frames(o);
  job.obstacles = o.get_bool("obstacles");
  job.segment = load_options<detect::SegmentObstaclesOptions>(o, "");
  if (const std::string bx = o.get_string("boxes"); !bx.empty()) {
    job.boxes_source = bx;
    job.boxes = detect::boxes_from_json(io::read_json_file(bx), bx);  // every entry checked before any frame
    std::set<std::string> ids;
    for (const auto& f : job.frames) ids.insert(f.id);
    size_t unknown = 0;
    for (const auto& [id, list] : job.boxes) unknown += ids.count(id) ? 0 : 1;
    if (unknown) tool.log().warn(bx + ": boxes of " + std::to_string(unknown) + " frame ids not in the input are ignored");
  }
  const json options = o.output_options_json();
  const std::string hash = o.options_hash();
  app::BatchSpec spec;
  for (const auto& f : job.frames) spec.ids.push_back(f.id);
  spec.options_hash = hash;
  spec.outputs = [&](size_t i) { return job.outputs(i); };
  spec.inputs = [&](size_t i) {
    std::vector<std::string> in{job.frames[i].disparity};
    if (!job.frames[i].left.empty()) in.push_back(job.frames[i].left);
    return in;
  };
  for (const char* key : {"input", "manifest", "boxes"})
    if (!o.get_string(key).empty()) spec.io.inputs.push_back(o.get_string(key));
  spec.io.output_dirs = {job.out};
  tool.check_io(app::batch_plan(tool, spec), false);  // before the tracking pass reads every frame
  if (job.obstacles)
    find_obstacles(tool, job, load_options<detect::TrackerOptions>(o, detect::kTrackPrefix),
                   load_options<detect::CorridorOptions>(o, detect::kCorridorPrefix));
  spec.process = [&](size_t i) { return process_frame(tool, job, i, options, hash); };
  const app::BatchResult r = app::run_batch(tool, spec);
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main(kTool, [&] { return run(argc, argv); });
}
