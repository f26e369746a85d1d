// noctua-synth: a scene description (JSON) -> rectified stereo sequences of every
// rig (visible, NIR or LWIR images) with exact ground truth, poses, manifests that
// noctua-disparity and noctua-evaluate read, and the scene's elevation/class grid.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "core/parallel.hpp"
#include "core/sha256.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/sidecar.hpp"
#include "calib/calibration_json.hpp"
#include "synth/board.hpp"
#include "synth/camera.hpp"
#include "synth/elevation_map.hpp"
#include "synth/frame.hpp"
#include "synth/preview.hpp"
#include "synth/rig_calibration.hpp"
#include "synth/scene.hpp"
#include "synth/trajectory.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

void declare(app::Tool& tool) {
  tool.io_option("scene", "Scene description JSON (datasets/synth/README.md)");
  tool.io_option("out", "Output directory");
  tool.positionals({"scene"}, "SCENE");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"seed", OptionType::kInt, 1, "", "Seed of the sensor noise (the scene's own seeds shape the world)", 0.0,
       2147483647.0});
  opt({"frames", OptionType::kInt, 0, "", "Frames to render from the start (0 = the scene's sequence.frames)", 0.0,
       1000000.0});
  opt({"supersampling", OptionType::kInt, 3, "", "N x N rays in pixels on geometric edges (1 = one ray per pixel)",
       1.0, 8.0});
  opt({"noise_free", OptionType::kBool, false, "", "Sensors without noise (blur and quantisation only)"});
  opt({"preview", OptionType::kBool, false, "",
       "Also write <rig>/preview/<id>.png (left image | GT disparity | surface ids | non-occlusion) and map/preview.png"});
  opt({"preview_width", OptionType::kInt, 320, "px", "Width of each preview panel", 16.0, 4096.0});
  opt({"rigs", OptionType::kString, "", "", "Comma-separated rig names to render (empty = every rig)"});
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    if (o.get_string("scene").empty()) v.push_back("scene = \"\": a scene file is required (SCENE)");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output directory is required (--out)");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-synth datasets/synth/lwir-road.json --out runs/synth/lwir-road --frames 10\n"
      "  noctua-synth scene.json --out run/ --noise_free --rigs short --resume\n"
      "  noctua-disparity --manifest runs/synth/lwir-road/lwir/manifest.json --out runs/synth/lwir-road/disp\n");
}

std::string frame_id(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", i);
  return b;
}

json field_stats(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_64F);
  size_t valid = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  for (auto it = f.begin<double>(); it != f.end<double>(); ++it)
    if (std::isfinite(*it)) ++valid, sum += *it, lo = std::min(lo, *it), hi = std::max(hi, *it);
  json s{{"pixels", m.total()}, {"valid", valid}, {"density", double(valid) / m.total()}};
  if (valid) s["min"] = lo, s["max"] = hi, s["mean"] = sum / valid;
  return s;
}

io::CameraModel camera_model(const synth::Rig& r, synth::View v) {
  io::CameraModel c;
  c.width = r.width, c.height = r.height, c.fx = r.fx, c.fy = r.fy;
  c.cx = v == synth::View::kLeft ? r.cx : r.cx + r.doffs, c.cy = r.cy;
  c.baseline_m = r.baseline_m, c.doffs = r.doffs;
  return c;
}

struct Job {
  synth::Scene scene;
  std::string scene_path, out;
  std::vector<size_t> rigs;
  int frames = 0;
  synth::FrameSettings settings;
  bool preview = false;
  int preview_width = 320;
  json options;
  std::string hash;

  std::string rig_dir(size_t r) const { return (fs::path(out) / scene.rigs[r].name).string(); }
  std::string left(size_t r, int i) const { return rig_dir(r) + "/left/" + frame_id(i) + ".png"; }
  std::string right(size_t r, int i) const { return rig_dir(r) + "/right/" + frame_id(i) + ".png"; }
  std::string gt(size_t r, int i, const std::string& what) const { return rig_dir(r) + "/gt/" + frame_id(i) + what; }
  std::string preview_of(size_t r, int i) const { return rig_dir(r) + "/preview/" + frame_id(i) + ".png"; }
  bool raw(size_t r) const { return scene.rigs[r].raw.enabled; }
  // A rig's primary output: left disparity, or left depth for a raw rig (no disparity).
  std::string primary(size_t r, int i) const { return gt(r, i, raw(r) ? ".depth.exr" : ".exr"); }
  // Frame i's outputs; the first one's sidecar is written last and marks the frame complete.
  std::vector<std::string> outputs(int i) const {
    std::vector<std::string> o;
    for (size_t r : rigs) o.push_back(primary(r, i));
    for (size_t r : rigs) {
      for (auto p : {left(r, i), right(r, i), gt(r, i, ".nonocc.png"), gt(r, i, ".nonocc.right.png"), gt(r, i, ".ids.png")})
        o.push_back(p);
      if (raw(r)) continue;  // raw: no disparity, and the depth is the primary output
      o.push_back(gt(r, i, ".depth.exr"));
      o.push_back(gt(r, i, ".right.exr"));
    }
    if (preview)
      for (size_t r : rigs) o.push_back(preview_of(r, i));
    return o;
  }
  std::vector<std::string> sequence_outputs() const {
    std::vector<std::string> o{out + "/poses.json", out + "/map/elevation.exr", out + "/map/classes.png"};
    if (preview) o.push_back(out + "/map/preview.png");
    for (size_t r : rigs) o.push_back(rig_dir(r) + "/manifest.json"), o.push_back(rig_dir(r) + "/calibration.json");
    return o;
  }
};

// The sensor parameters of the image's modality, as the scene file names them.
json sensor_json(const synth::Sensor& s) {
  if (s.modality == "visible")
    return {{"gain", s.gain}, {"gamma", s.gamma}, {"full_well_e", s.full_well_e}, {"read_noise_e", s.read_noise_e}};
  if (s.modality == "nir")
    return {{"exposure_s", s.exposure_s}, {"saturation", s.saturation}, {"full_well_e", s.full_well_e},
            {"read_noise_e", s.read_noise_e}, {"bits", s.bits}};
  return {{"counts_per_k", s.counts_per_k}, {"reference_c", s.reference_c}, {"reference_counts", s.reference_counts},
          {"blur_sigma_px", s.blur_sigma_px}, {"fpn_offset_counts", s.fpn_offset_counts},
          {"fpn_column_counts", s.fpn_column_counts}, {"fpn_gain", s.fpn_gain},
          {"temporal_noise_counts", s.temporal_noise_counts}, {"integration_s", s.integration_s},
          {"motion_samples", s.motion_samples}};
}

json surface_legend(const synth::Scene& s) {
  json l{{"0", "sky"}, {"1", "terrain"}};
  for (size_t k = 0; k < s.objects.size(); ++k) l[std::to_string(synth::object_id(k))] = s.objects[k].name;
  return l;
}

json process_frame(app::Tool& tool, const Job& job, const synth::FrameContext& ctx, int i) {
  auto t0 = std::chrono::steady_clock::now();
  std::string started = app::utc_now_iso8601();
  auto frames = synth::render_frame(ctx, i, job.rigs, job.settings);
  const double t = job.scene.frame_time(i);
  std::vector<std::pair<std::string, json>> sidecars;  // written after every image, primary last
  json stats = json::object();
  for (size_t k = 0; k < job.rigs.size(); ++k) {
    const size_t r = job.rigs[k];
    const synth::Rig& rig = job.scene.rigs[r];
    const synth::RigFrame& f = frames[k];
    synth::StereoCamera cam(rig, f.world_from_rig);
    json common{{"frame", {{"id", frame_id(i)}, {"t", t}}}, {"rig", rig.name}, {"ground_truth", true}};
    auto with = [&](json extra, synth::View v) {
      json j = common;
      j.update(extra);
      if (rig.raw.enabled)  // no rectified camera model: the lens and extrinsics are in calibration.json
        j["calibration"] = "calibration.json", j["raw"] = true;
      else
        j["camera"] = camera_model(rig, v).to_json();
      j["world_from_camera"] = synth::pose_to_json(cam.world_from_camera(v));
      return j;
    };
    const bool wide = f.left.depth() == CV_16U;
    const int bits = rig.sensor.modality == "lwir" ? 14 : rig.sensor.bits;
    json enc{{"type", wide ? "png16" : "png8"}, {"bits", bits}, {"units", rig.sensor.modality == "lwir" ? "counts" : "DN"}};
    for (auto [img, path, v] : {std::tuple{&f.left, job.left(r, i), synth::View::kLeft},
                                std::tuple{&f.right, job.right(r, i), synth::View::kRight}}) {
      io::write_image(path, *img);
      sidecars.emplace_back(path, with({{"kind", "image"}, {"view", v == synth::View::kLeft ? "left" : "right"},
                                        {"modality", rig.sensor.modality}, {"sensor", sensor_json(rig.sensor)},
                                        {"noise", job.settings.noise},
                                        {"encoding", enc}, {"stats", field_stats(*img)}}, v));
    }
    const io::DisparityEncoding fenc = io::DisparityEncoding::float_exr();
    if (!rig.raw.enabled) {
      io::write_disparity(job.gt(r, i, ".right.exr"), f.disparity_right, fenc);
      sidecars.emplace_back(job.gt(r, i, ".right.exr"),
                            with({{"kind", "disparity"}, {"view", "right"}, {"encoding", fenc.to_json()},
                                  {"stats", field_stats(f.disparity_right)}}, synth::View::kRight));
    }
    io::write_image(job.gt(r, i, ".depth.exr"), f.depth);
    sidecars.emplace_back(job.gt(r, i, ".depth.exr"),
                          with({{"kind", "depth"}, {"view", "left"}, {"units", "m"}, {"invalid", "nan"},
                                {"model", rig.raw.enabled ? "Z along the raw left camera's optical axis (calibration.json)"
                                                          : "Z = fx * baseline_m / (d + doffs)"},
                                {"stats", field_stats(f.depth)}},
                               synth::View::kLeft));
    io::write_image(job.gt(r, i, ".nonocc.png"), f.nonocc);
    sidecars.emplace_back(job.gt(r, i, ".nonocc.png"),
                          with({{"kind", "mask"}, {"view", "left"}, {"region", "nonocc"},
                                {"values", {{"255", "surface seen by both cameras"}, {"0", "occluded, out of the right view, or sky"}}},
                                {"stats", {{"pixels", f.nonocc.total()}, {"nonocc", cv::countNonZero(f.nonocc)}}}},
                               synth::View::kLeft));
    io::write_image(job.gt(r, i, ".nonocc.right.png"), f.nonocc_right);
    sidecars.emplace_back(job.gt(r, i, ".nonocc.right.png"),
                          with({{"kind", "mask"}, {"view", "right"}, {"region", "nonocc"},
                                {"values", {{"255", "surface of a right pixel seen by both cameras"},
                                            {"0", "occluded, out of the left view, or sky"}}},
                                {"stats", {{"pixels", f.nonocc_right.total()}, {"nonocc", cv::countNonZero(f.nonocc_right)}}}},
                               synth::View::kRight));
    io::write_image(job.gt(r, i, ".ids.png"), f.ids);
    sidecars.emplace_back(job.gt(r, i, ".ids.png"), with({{"kind", "surface_ids"}, {"view", "left"},
                                                          {"legend", surface_legend(job.scene)}}, synth::View::kLeft));
    if (job.preview) {
      io::write_image(job.preview_of(r, i), synth::preview_strip(f, job.preview_width));
      sidecars.emplace_back(job.preview_of(r, i),
                            json{{"kind", "preview"}, {"frame", common["frame"]}, {"rig", rig.name},
                                 {"panels", rig.raw.enabled
                                                ? json{"left raw image (percentile stretch)", "right raw image",
                                                       "GT left depth (turbo, min..max, black: none)", "non-occlusion mask"}
                                                : json{"left image (percentile stretch)", "GT disparity (turbo, 0..max, black: none)",
                                                       "surface ids", "non-occlusion mask"}}});
    }
    if (rig.raw.enabled) {
      stats[rig.name] = field_stats(f.depth);
      continue;  // the depth sidecar (written above) is this rig's primary one
    }
    io::write_disparity(job.gt(r, i, ".exr"), f.disparity, fenc);
    json ds = field_stats(f.disparity);
    // The largest disparity of either view: the search range this frame needs.
    double dmax = std::max(ds.value("max", 0.0), field_stats(f.disparity_right).value("max", 0.0));
    stats[rig.name] = ds;
    sidecars.emplace_back(job.gt(r, i, ".exr"), with({{"kind", "disparity"}, {"view", "left"}, {"encoding", fenc.to_json()},
                                                      {"stats", ds}, {"max_disparity", dmax}}, synth::View::kLeft));
  }
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json prov = app::provenance(tool, job.options, job.hash, {job.scene_path}, started, secs);
  // The primary sidecars (first rig's left disparity first in outputs()) go last.
  const std::string primary = job.outputs(i).front();
  std::stable_partition(sidecars.begin(), sidecars.end(), [&](const auto& s) { return s.first != primary; });
  for (auto& [path, side] : sidecars) {
    side["provenance"] = prov;
    io::write_sidecar(path, side);
  }
  return stats;
}

void write_sequence(app::Tool& tool, const Job& job, const synth::TerrainModel& terrain) {
  std::string started = app::utc_now_iso8601();
  auto t0 = std::chrono::steady_clock::now();
  auto prov = [&] {
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return app::provenance(tool, job.options, job.hash, {job.scene_path}, started, s);
  };
  json poses = json::array();
  for (int i = 0; i < job.frames; ++i)
    poses.push_back({{"id", frame_id(i)}, {"t", job.scene.frame_time(i)},
                     {"world_from_rig", synth::pose_to_json(synth::pose_at(job.scene.trajectory, job.scene.frame_time(i)))}});
  json rigs = json::array();
  for (size_t r : job.rigs) {
    const synth::Rig& rig = job.scene.rigs[r];
    synth::Pose left = synth::rig_from_left_camera(rig), right = left * synth::left_from_right_camera(rig);
    json rj{{"name", rig.name}, {"modality", rig.sensor.modality}, {"raw", rig.raw.enabled},
            {"rig_from_left_camera", synth::pose_to_json(left)}, {"rig_from_right_camera", synth::pose_to_json(right)},
            {"calibration", "calibration.json"}};
    if (!rig.raw.enabled) rj["camera"] = camera_model(rig, synth::View::kLeft).to_json();
    rigs.push_back(rj);
    // The exact calibration, in noctua-calibrate's format (noctua-rectify reads it).
    json target = nullptr;
    for (const auto& ob : job.scene.objects)
      if (ob.board) target = ob.board->target.to_json();
    json cal = calib::calibration_to_json(synth::rig_calibration(rig, target));
    cal["provenance"] = prov();
    io::write_json_atomic(job.rig_dir(r) + "/calibration.json", cal);
    json frames = json::array();
    double seq_max = 0;
    for (int i = 0; i < job.frames; ++i) {
      const std::string id = frame_id(i);
      json fj{{"id", id}, {"t", job.scene.frame_time(i)}, {"left", "left/" + id + ".png"}, {"right", "right/" + id + ".png"}};
      if (rig.raw.enabled) {
        fj["depth"] = "gt/" + id + ".depth.exr";
      } else {
        fj["gt"] = "gt/" + id + ".exr", fj["gt_right"] = "gt/" + id + ".right.exr";
        // The frame's largest ground-truth disparity (from its sidecar, when this or an
        // earlier run rendered it), rounded up to the multiple of 16 every matcher accepts.
        const std::string side = io::sidecar_path(job.gt(r, i, ".exr"));
        if (io::file_exists(side)) {
          double dmax = io::read_json_file(side).value("max_disparity", 0.0);
          if (dmax > 0) {
            fj["max_disparity"] = 16 * static_cast<int>(std::ceil(dmax / 16)), fj["gt_max_disparity"] = dmax;
            seq_max = std::max(seq_max, dmax);
          }
        }
      }
      fj["masks"] = {{"nonocc", "gt/" + id + ".nonocc.png"}, {"nonocc_right", "gt/" + id + ".nonocc.right.png"}};
      fj["pose"] = poses[i]["world_from_rig"];
      frames.push_back(fj);
    }
    json manifest{{"version", 1}, {"frames", frames}, {"rig", rj}, {"provenance", prov()}};
    if (seq_max > 0) manifest["max_disparity"] = 16 * static_cast<int>(std::ceil(seq_max / 16)), manifest["gt_max_disparity"] = seq_max;
    io::write_json_atomic(job.rig_dir(r) + "/manifest.json", manifest);
  }
  io::write_json_atomic(job.out + "/poses.json", {{"version", 1}, {"frames", poses}, {"rigs", rigs},
                                                   {"convention", "world_from_rig: rig x forward, y left, z up; quaternion [x, y, z, w]"},
                                                   {"provenance", prov()}});
  synth::ElevationMap map = synth::elevation_map(job.scene, terrain);
  const synth::Grid& g = job.scene.grid;
  json grid{{"origin", {g.origin.x(), g.origin.y()}}, {"resolution_m", g.resolution_m},
            {"rows", map.elevation.rows}, {"cols", map.elevation.cols},
            {"cell", "row r, col c covers x in origin.x + [c, c+1) * res, y in origin.y + [r, r+1) * res"},
            {"samples_per_cell", g.samples_per_cell}, {"obstacle_height_m", g.obstacle_height_m}};
  if (job.preview) {
    io::write_image(job.out + "/map/preview.png", synth::map_preview(map));
    io::write_sidecar(job.out + "/map/preview.png", {{"kind", "preview"}, {"grid", grid},
                                                     {"panels", {"elevation (turbo, min..max)",
                                                                 "classes (grey ground, red positive, blue negative, green sparse vegetation, black unknown)"}},
                                                     {"orientation", "world x to the right, y up"}});
  }
  io::write_image(job.out + "/map/elevation.exr", map.elevation);
  io::write_image(job.out + "/map/classes.png", map.classes);
  json legend = json::object();
  for (int c = 0; c <= 4; ++c) legend[std::to_string(c)] = synth::class_name(static_cast<synth::SurfaceClass>(c));
  io::write_sidecar(job.out + "/map/classes.png", {{"kind", "class_map"}, {"grid", grid}, {"legend", legend},
                                                   {"static_scene_only", true}, {"provenance", prov()}});
  io::write_sidecar(job.out + "/map/elevation.exr", {{"kind", "elevation_map"}, {"grid", grid}, {"units", "m (world z)"},
                                                     {"invalid", "nan"}, {"static_scene_only", true},
                                                     {"stats", field_stats(map.elevation)}, {"provenance", prov()}});
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-synth", "Render synthetic stereo sequences with exact ground truth from a scene description");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  Job job;
  job.scene_path = o.get_string("scene");
  job.scene = synth::parse_scene(io::read_json_file(job.scene_path), job.scene_path);
  job.out = o.get_string("out");
  job.frames = o.get_int("frames") > 0 ? std::min(o.get_int("frames"), job.scene.frames) : job.scene.frames;
  job.preview = o.get_bool("preview");
  job.preview_width = o.get_int("preview_width");
  job.settings = {o.get_int("supersampling"), !o.get_bool("noise_free"), static_cast<uint64_t>(o.get_int("seed"))};
  std::set<std::string> wanted;
  std::stringstream names(o.get_string("rigs"));
  for (std::string name; std::getline(names, name, ',');) wanted.insert(name);
  const bool all = wanted.empty();
  for (size_t r = 0; r < job.scene.rigs.size(); ++r)
    if (all || wanted.erase(job.scene.rigs[r].name)) job.rigs.push_back(r);
  if (!wanted.empty())
    throw_usage("noctua-synth", job.scene_path, "rigs", *wanted.begin(), "the scene has no rig of that name");
  // The scene's content shapes every output, so it is part of the hash --resume compares.
  job.options = o.output_options_json();
  job.options["scene_sha256"] = sha256_file(job.scene_path);
  job.hash = sha256_hex(job.options.dump());
  app::BatchSpec spec;
  tool.log().debug("effective configuration: " + o.effective_json().dump());

  spec.io = {{job.scene_path}, {}, job.sequence_outputs(), {job.out}, {}};
  spec.outputs = [&](size_t i) { return job.outputs(static_cast<int>(i)); };
  for (int i = 0; i < job.frames; ++i) spec.ids.push_back(frame_id(i));
  tool.check_io(app::batch_plan(tool, spec), false);
  for (const auto& p : job.sequence_outputs())
    if (io::file_exists(p) && !tool.overwrite() && !tool.resume())
      throw Error(ExitCode::kUsage, "noctua-synth: " + p + ": output exists (pass --overwrite to replace it or --resume)");
  synth::TerrainModel terrain(job.scene.terrain);
  synth::PlanckBand planck;
  const synth::BoardTextures boards = synth::board_textures(job.scene);
  synth::FrameContext ctx{job.scene, terrain, planck, &boards};
  spec.options_hash = job.hash;
  spec.process = [&](size_t i) { return process_frame(tool, job, ctx, static_cast<int>(i)); };
  app::BatchResult r = app::run_batch(tool, spec);
  // Sequence outputs are cheap next to the frames and identical in every shard: always rewritten.
  run_with_threads(tool.threads(), [&] { write_sequence(tool, job, terrain); });
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-synth", [&] { return run(argc, argv); });
}
