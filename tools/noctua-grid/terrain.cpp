// noctua-grid terrain: tiles of voxel columns -> elevation, variance, slope,
// roughness, step height, negative step, count, age and classes over a window
// (lib/grid/terrain_map.hpp), written as lib/grid/terrain_layers.hpp says.
#include "terrain.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "app/provenance.hpp"
#include "app/reproducible.hpp"
#include "app/tool.hpp"
#include "core/parallel.hpp"
#include "grid/terrain_map.hpp"
#include "grid/vegetation_classifier.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/terrain_update.hpp"
#include "grid/vegetation_pixels.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"
#include "stereo/pyramid.hpp"
#include "viz/colorize.hpp"
#include "map_inputs.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace noctua::grid_tool {

namespace {

const char* kTerrainStage = "noctua-grid terrain";

struct FloatLayer {
  const char* name;
  cv::Mat grid::TerrainLayers::*field;
  const char* unit;
};
const FloatLayer kFloatLayers[] = {
    {"elevation", &grid::TerrainLayers::elevation, "m"},   {"variance", &grid::TerrainLayers::variance, "m^2"},
    {"slope", &grid::TerrainLayers::slope, "deg"},         {"roughness", &grid::TerrainLayers::roughness, "m"},
    {"step_height", &grid::TerrainLayers::step_height, "m"}, {"negative_step", &grid::TerrainLayers::negative_step, "m"},
    {"count", &grid::TerrainLayers::count, "points"},      {"age", &grid::TerrainLayers::age, "s"}};

std::vector<std::string> output_files() {
  std::vector<std::string> f;
  for (const auto& l : kFloatLayers) f.push_back(std::string(l.name) + ".exr"), f.push_back(std::string(l.name) + ".png");
  f.insert(f.end(), {"classes.png", "classes.preview.png", "map.json"});
  return f;
}

// Bytes this tool holds for an output window of cols x rows cells besides the
// tile pool: layers() (8 float layers and the classes, 33 B per cell), the
// window's vegetation counts (8 B per cell), and the largest preview: its flipped
// float copy (4 B per cell) and, at `scale` (at least 480 px across), the
// enlarged float and RGB images (7 B per preview pixel).
double window_bytes(double cols, double rows) {
  const double scale = std::max(1.0, std::ceil(480 / cols));
  return cols * rows * (33 + 8 + 4) + cols * rows * scale * scale * 7;
}

// "" when the window's bytes plus the pool's fit terrain.max_memory_mb (and the
// window fits an int), else why not, with the bytes needed.
std::string window_over_budget(const grid::TerrainOptions& t, double cols, double rows) {
  const double need = window_bytes(cols, rows) + grid::terrain_pool_bytes(t);
  if (need <= double(t.max_memory_mb) * (1 << 20) && cols <= INT32_MAX && rows <= INT32_MAX) return "";
  std::ostringstream w;
  w.precision(cols < 1e15 && rows < 1e15 ? 17 : 3);
  w << "a window of " << cols << " x " << rows << " cells and the tile pool need " << grid::bytes_text(need)
    << ", more than terrain.max_memory_mb = " << t.max_memory_mb;
  return w.str();
}

void declare_terrain(app::Tool& tool) {
  tool.io_option("manifest", "Sequence manifest (frame ids, order, times t, poses world_from_rig, rig.rig_from_left_camera)");
  tool.io_option("input", "Directory of disparities <id><input_suffix> with sidecars (noctua-disparity/-filter --out)");
  tool.io_option("out", "Output directory (<layer>.exr + .png previews, classes.png, map.json)");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"input_suffix", OptionType::kString, ".exr", "", "File name of a frame's disparity after its id"});
  opt({"window.auto", OptionType::kBool, true, "", "Output window = bounding box of the known cells (else window.x_min..y_max)"});
  opt({"window.x_min", OptionType::kDouble, -20.0, "m", "Output window lower x (map frame; a multiple of terrain.resolution_m)"});
  opt({"window.x_max", OptionType::kDouble, 20.0, "m", "Output window upper x"});
  opt({"window.y_min", OptionType::kDouble, -20.0, "m", "Output window lower y"});
  opt({"window.y_max", OptionType::kDouble, 20.0, "m", "Output window upper y"});
  declare_options(tool.options(), "terrain.", grid::TerrainOptions{});
  opt({"vegetation.enable", OptionType::kBool, true, "",
       "Sparse-vegetation classes from the manifest's left images (lib/grid/vegetation_*)"});
  declare_options(tool.options(), "vegetation.", grid::VegetationPixelOptions{});
  declare_options(tool.options(), "vegetation.", grid::VegetationClassOptions{});
  tool.validator([](const OptionSet& o) {
    auto v = load_options<grid::TerrainOptions>(o, "terrain.").violations();
    for (auto&& x : load_options<grid::VegetationPixelOptions>(o, "vegetation.").violations()) v.push_back(x);
    for (auto&& x : load_options<grid::VegetationClassOptions>(o, "vegetation.").violations()) v.push_back(x);
    if (!o.get_bool("window.auto")) {
      double cells[2] = {0, 0};
      const double res = o.get_double("terrain.resolution_m");
      for (int k = 0; k < 2; ++k) {
        const std::string a = k ? "y" : "x", lo = "window." + a + "_min", hi = "window." + a + "_max";
        if (!(o.get_double(lo) < o.get_double(hi))) v.push_back(hi + " = " + o.value(hi).dump() + ": must be greater than " + lo);
        cells[k] = std::ceil(o.get_double(hi) / res - 1e-9) - std::floor(o.get_double(lo) / res + 1e-9);  // as run_terrain
      }
      // Checked in double before any frame: +-1e6 m would otherwise be integrated, then fail to allocate.
      if (v.empty() && res > 0) {
        const auto t = load_options<grid::TerrainOptions>(o, "terrain.");
        const std::string key = cells[0] >= cells[1] ? "window.x_max" : "window.y_max";
        if (auto why = window_over_budget(t, cells[0], cells[1]); !why.empty())
          v.push_back(key + " = " + o.value(key).dump() + ": " + why);
      }
    }
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    return missing_required(o, {"manifest", "input", "out"}, "one map integrates every frame");
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-grid terrain --manifest run/half/manifest.json --input run/half/gt --out run/terrain\n"
      "  noctua-grid terrain --manifest m.json --input disp/ --out t/ --set terrain.outlier_rejection=false\n");
}

struct TerrainFrame {
  std::string id, disparity, left;
  double t = 0, ground_z = 0;
  Rigid world_from_camera;
};

// Frames with their camera pose, time (the manifest's t, else the frame index /
// 10 s) and the ground height under the vehicle (the rig origin's z: rigs stand
// on the ground in the map frame, as noctua-synth's do).
std::vector<TerrainFrame> frames_from_manifest(const OptionSet& o) {
  const std::string m = o.get_string("manifest");
  const io::Sequence seq = io::read_manifest(m);
  if (seq.frames.empty()) throw_usage(kTerrainStage, m, "frames", "[]", "no frames to map");
  if (!seq.rig.is_object() || !seq.rig.contains("rig_from_left_camera"))
    throw_usage(kTerrainStage, m, "rig.rig_from_left_camera", "missing", "poses are world_from_rig; the left camera's mount is needed");
  const Rigid rig_from_cam = io::pose_from_json(seq.rig["rig_from_left_camera"], m, "rig.rig_from_left_camera");
  std::vector<TerrainFrame> out;
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const std::string key = "frames[" + std::to_string(i) + "].pose";
    if (seq.frames[i].pose.is_null()) throw_usage(kTerrainStage, m, key, "missing", "every frame of a map needs a pose");
    const Rigid world_from_rig = io::pose_from_json(seq.frames[i].pose, m, key);
    const double t = seq.frames[i].t.value_or(double(i) / 10);
    if (!out.empty() && t < out.back().t)
      throw_usage(kTerrainStage, m, "frames[" + std::to_string(i) + "].t", std::to_string(t), "frame times must not decrease");
    out.push_back({seq.frames[i].id,
                   (fs::path(o.get_string("input")) / (seq.frames[i].id + o.get_string("input_suffix"))).string(),
                   seq.frames[i].left, t,
                   world_from_rig.t[2], world_from_rig * rig_from_cam});
  }
  return out;
}

// Display range of a layer: fixed for bounded quantities, else the data's.
std::pair<double, double> display_range(const std::string& name, const cv::Mat& m) {
  double lo = 0, hi = 0;
  bool any = false;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const float v = m.at<float>(r, c);
      if (!std::isfinite(v)) continue;
      lo = any ? std::min(lo, double(v)) : v, hi = any ? std::max(hi, double(v)) : v, any = true;
    }
  if (name == "slope") return {0, 45};
  if (name != "elevation") lo = 0;
  if (!(hi > lo)) hi = lo + 1;
  return {lo, hi};
}

// Classes as colours (noctua-synth's preview palette), looking down on the map,
// with a legend strip. RGB.
cv::Mat classes_preview(const cv::Mat& cls) {
  const cv::Vec3b colour[5] = {{0, 0, 0}, {150, 150, 150}, {220, 40, 40}, {40, 80, 230}, {40, 200, 60}};
  const char* names[5] = {"unknown", "ground", "positive", "negative", "vegetation"};
  const int scale = std::max(1, (480 + cls.cols - 1) / std::max(1, cls.cols)), w = std::max(cls.cols * scale, 400);
  cv::Mat img(cls.rows * scale + 24, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < cls.rows; ++r)
    for (int c = 0; c < cls.cols; ++c) {
      const uint8_t k = std::min<uint8_t>(cls.at<uint8_t>(r, c), 4);
      img(cv::Rect(c * scale, (cls.rows - 1 - r) * scale, scale, scale)).setTo(colour[k]);
    }
  for (int k = 0; k < 5; ++k) {
    const int x = 4 + k * (w / 5);
    cv::rectangle(img, cv::Rect(x, cls.rows * scale + 6, 12, 12), cv::Scalar(colour[k]), cv::FILLED);
    cv::putText(img, names[k], {x + 16, cls.rows * scale + 17}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return img;
}

// The frame's rectified left image at the disparity's size (a disparity at
// pyramid level L is 2^L times smaller: the image is reduced as the matcher's
// pyramid does) and its white level (the sidecar's encoding.bits, else the
// type's full scale).
std::pair<cv::Mat, double> read_left(const TerrainFrame& f, cv::Size disparity_size) {
  if (f.left.empty() || !io::file_exists(f.left))
    throw_usage(kTerrainStage, f.left.empty() ? f.id : f.left, "vegetation.enable", "true",
                "the vegetation classes need the frame's left image (or --set vegetation.enable=false)");
  cv::Mat left = io::read_image(f.left);
  if (left.channels() != 1) throw_usage(kTerrainStage, f.left, "left", std::to_string(left.channels()) + " channels", "expected grey");
  for (int level = 1; level <= 3 && left.size() != disparity_size && left.cols >= 2 * disparity_size.width; ++level)
    left = stereo::pyramid_level(left, 1);
  if (left.size() != disparity_size)
    throw_usage(kTerrainStage, f.left, "left", std::to_string(left.cols) + "x" + std::to_string(left.rows),
                "no pyramid level of the left image matches the disparity's size");
  int bits = left.depth() == CV_8U ? 8 : 16;
  if (auto side = io::read_sidecar(f.left); side && side->contains("encoding")) bits = (*side)["encoding"].value("bits", bits);
  return {left, std::ldexp(1.0, bits) - 1};
}

// Where vegetation points can land: the cameras' xy extent grown by the labelling
// range, on the terrain's cell boundaries (so it crops into any map window).
grid::CellWindow vegetation_reach(const std::vector<TerrainFrame>& frames, double range_m, double res) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& f : frames) {
    x0 = std::min(x0, f.world_from_camera.t[0]), x1 = std::max(x1, f.world_from_camera.t[0]);
    y0 = std::min(y0, f.world_from_camera.t[1]), y1 = std::max(y1, f.world_from_camera.t[1]);
  }
  grid::CellWindow w;
  w.resolution = res;
  const double c0 = std::floor((x0 - range_m) / res), r0 = std::floor((y0 - range_m) / res);
  w.x0 = c0 * res, w.y0 = r0 * res;
  w.cols = int(std::ceil((x1 + range_m) / res) - c0), w.rows = int(std::ceil((y1 + range_m) / res) - r0);
  return w;
}
}  // namespace

int run_terrain(int argc, char** argv) {
  using clock = std::chrono::steady_clock;
  app::Tool tool(kTerrainStage, "LS3-style terrain map (voxel-column tiles, outlier rejection, layers, negative obstacles)");
  declare_terrain(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601(), out = o.get_string("out");
  const json options = o.output_options_json();
  const std::string hash = o.options_hash();
  tool.check_io(map_plan(o, out, output_files()));
  if (map_is_current_or_writable(kTerrainStage, tool.resume(), tool.overwrite(), out, output_files(), hash)) {
    std::cout << json{{"frames", 0}, {"skipped", true}, {"out", out}}.dump(2) << "\n";
    return 0;
  }
  const std::vector<TerrainFrame> frames = frames_from_manifest(o);
  const auto opt = load_options<grid::TerrainOptions>(o, "terrain.");
  grid::TerrainMap map(opt);
  const bool vegetation = o.get_bool("vegetation.enable");
  const auto veg_px = load_options<grid::VegetationPixelOptions>(o, "vegetation.");
  grid::VegetationCounts veg_counts;
  if (vegetation) veg_counts.reset(vegetation_reach(frames, veg_px.max_range_m, opt.resolution_m));
  cv::Mat texture, labels;  // reused frame after frame
  json per_frame = json::array();
  std::vector<std::string> inputs{o.get_string("manifest")};
  double update_ms = 0, vegetation_ms = 0;
  for (const TerrainFrame& f : frames) {
    const auto [disp, cam] = read_disparity_with_camera(kTerrainStage, f.disparity);
    std::pair<cv::Mat, double> left;
    if (vegetation) left = read_left(f, disp.size()), inputs.push_back(f.left);
    // The terrain and vegetation steps run concurrently; each reports its own time.
    grid::VegetationStep veg;
    if (vegetation) veg = {left.first, left.second, veg_px, &texture, &labels, &veg_counts};
    grid::TerrainUpdateTimes times;
    grid::TerrainFrameStats st;
    run_with_threads(tool.threads(), [&] {
      st = grid::update_terrain_frame(map, disp, cam, f.world_from_camera, f.ground_z, f.t, veg, &times);
    });
    const double ms = times.terrain_ms, veg_ms = times.vegetation_ms;
    update_ms += ms, vegetation_ms += veg_ms;
    per_frame.push_back({{"id", f.id}, {"points", st.points}, {"out_of_band", st.out_of_band},
                         {"dropped_pool", st.dropped_pool}, {"dirty_cells", st.dirty_cells},
                         {"tiles_in_use", st.tiles_in_use}, {"tiles_recycled", st.tiles_recycled},
                         {"negative_cells", st.negative_cells}, {"seen_through", st.seen_through}});
    app::put_measured(per_frame.back(), "update_ms", ms);
    app::put_measured(per_frame.back(), "vegetation_ms", vegetation ? json(veg_ms) : json());
    inputs.push_back(f.disparity);
    tool.log().info("frame " + f.id + ": " + std::to_string(st.points) + " points, " + std::to_string(st.dirty_cells) +
                    " cells updated");
  }
  grid::CellWindow win;
  if (o.get_bool("window.auto")) {
    win = map.known_extent();
  } else {
    const double res = opt.resolution_m;
    const double x0 = std::floor(o.get_double("window.x_min") / res + 1e-9), y0 = std::floor(o.get_double("window.y_min") / res + 1e-9);
    win.resolution = res, win.x0 = x0 * res, win.y0 = y0 * res;
    win.cols = int(std::ceil(o.get_double("window.x_max") / res - 1e-9) - x0);
    win.rows = int(std::ceil(o.get_double("window.y_max") / res - 1e-9) - y0);
  }
  if (win.cols <= 0 || win.rows <= 0) throw_runtime(kTerrainStage, o.get_string("manifest"), "no cell of the map was observed");
  // An explicit window was checked up front; the observed extent can only be checked now.
  if (auto why = window_over_budget(opt, win.cols, win.rows); !why.empty())
    throw_usage(kTerrainStage, o.get_string("manifest"), "window.auto", "true",
                why + " (the observed extent; give window.x_min .. window.y_max)");
  grid::TerrainLayers L = map.layers(win);
  json veg_stats;
  if (vegetation) {
    grid::VegetationCounts in_window;
    grid::VegetationScratch scratch;
    grid::crop_counts(veg_counts, win, in_window);
    const auto v = grid::classify_vegetation(in_window, load_options<grid::VegetationClassOptions>(o, "vegetation."), L, scratch);
    veg_stats = {{"obstacle_cells", v.obstacle_cells}, {"vegetation_cells", v.vegetation_cells}};
    app::put_measured(veg_stats, "ms_total", vegetation_ms);
    app::put_measured(veg_stats, "ms_per_frame", vegetation_ms / double(frames.size()));
  }
  auto path = [&](const std::string& f) { return (fs::path(out) / f).string(); };
  const json prov = app::provenance(tool, options, hash, inputs, started,
                                    std::chrono::duration<double>(clock::now() - t0).count());
  const json window{{"x0", win.x0}, {"y0", win.y0}, {"resolution_m", win.resolution}, {"cols", win.cols}, {"rows", win.rows}};
  const json frame_block{{"map_frame", "world (the poses' frame: x forward, y left, z up)"}, {"window", window},
                         {"orientation", "row r, column c: x0 + [c, c+1) res, y0 + [r, r+1) res (PNG previews flipped: y up)"}};
  json layers = json::object();
  json class_counts = json::object();
  for (const auto& l : kFloatLayers) {
    const cv::Mat& m = L.*(l.field);
    const std::string exr = std::string(l.name) + ".exr", png = std::string(l.name) + ".png";
    io::write_image(path(exr), m);
    io::write_sidecar(path(exr), {{"kind", std::string("terrain_") + l.name}, {"grid", frame_block},
                                  {"encoding", {{"type", "float"}, {"units", l.unit}, {"invalid", "nan"}}},
                                  {"provenance", prov}});
    const auto [lo, hi] = display_range(l.name, m);
    // Looking down (y up), cells enlarged to at least 480 px across so the legend's labels fit.
    cv::Mat flipped, shown;
    cv::flip(m, flipped, 0);
    const int scale = std::max(1, (480 + m.cols - 1) / std::max(1, m.cols));
    cv::resize(flipped, shown, {}, scale, scale, cv::INTER_NEAREST);
    io::write_image(path(png), viz::colorize_with_legend(shown, lo, hi, l.unit));
    io::write_sidecar(path(png), {{"kind", std::string("terrain_preview_") + l.name}, {"grid", frame_block},
                                  {"colour_map", "turbo"}, {"range", {lo, hi}}, {"units", l.unit},
                                  {"orientation", "looking down: x to the right, y up; black = unknown"},
                                  {"provenance", prov}});
    layers[l.name] = exr;
  }
  io::write_image(path("classes.png"), L.classes);
  const char* names[5] = {"unknown", "ground", "positive_obstacle", "negative_obstacle", "sparse_vegetation"};
  json legend = json::object();
  for (int k = 0; k < 5; ++k) legend[std::to_string(k)] = names[k], class_counts[names[k]] = cv::countNonZero(L.classes == k);
  io::write_sidecar(path("classes.png"), {{"kind", "terrain_classes"}, {"grid", frame_block},
                                          {"encoding", {{"type", "png8"}, {"values", legend}}}, {"provenance", prov}});
  io::write_image(path("classes.preview.png"), classes_preview(L.classes));
  io::write_sidecar(path("classes.preview.png"), {{"kind", "terrain_classes_preview"}, {"grid", frame_block},
                                                  {"orientation", "looking down: x to the right, y up"},
                                                  {"colours", "black unknown, grey ground, red positive obstacle, "
                                                              "blue negative obstacle, green sparse vegetation"},
                                                  {"provenance", prov}});
  layers["classes"] = "classes.png";
  json stats{{"frames", frames.size()}, {"classes", class_counts}, {"vegetation", veg_stats}};
  app::put_measured(stats, "update_ms_total", update_ms);
  app::put_measured(stats, "update_ms_per_frame", update_ms / double(frames.size()));
  const json mapj{{"kind", "terrain_map"}, {"schema", io::kSidecarSchema}, {"window", window}, {"grid", frame_block},
                  {"layers", layers}, {"stats", stats}, {"frames", per_frame}, {"provenance", prov},
                  {"files", map_files_block(out, output_files())}};
  io::write_text_atomic(path("map.json"), mapj.dump(2) + "\n");  // last: marks the map complete
  std::cout << json{{"frames", frames.size()}, {"out", out}, {"window", window}, {"stats", stats}}.dump(2) << "\n";
  return 0;
}

}  // namespace noctua::grid_tool
