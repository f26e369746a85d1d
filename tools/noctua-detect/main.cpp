// noctua-detect: per-frame decisions from disparity maps. Today: the ground
// robot's window-based avoidance decision (lib/detect/avoidance_windows) and the
// depth of detector boxes (lib/detect/roi_depth); each frame gets <id>.json and
// an overlay <id>.overlay.png. The VISTA segmentation and tracking of issue 8 are
// not part of this tool yet.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "detect/avoidance_windows.hpp"
#include "detect/roi_depth.hpp"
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
// Derived files of noctua-disparity / noctua-filter beside a disparity: not frames.
const std::vector<std::string> kAuxSuffixes = {".confidence.exr", ".depth.exr", ".sigma.exr", ".removed.exr",
                                               ".right.exr"};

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
  declare_options(tool.options(), "avoid.", detect::AvoidanceOptions{});
  declare_options(tool.options(), "roi.", detect::RoiDepthOptions{});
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
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    const bool single = !o.get_string("disparity").empty(), dir = !o.get_string("input").empty();
    if (single == dir) v.push_back("give either DISPARITY or --input DIR");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output directory is required (--out)");
    if (!o.get_string("manifest").empty() && !dir) v.push_back("manifest goes with --input");
    return v;
  });
  tool.epilog(
      "\nWhat it does today: the avoidance decision (forward, left, right, turn_around) and steering angle from\n"
      "3 or 5 disparity windows, and the depth of detector boxes (--boxes). It does not segment or track\n"
      "obstacles yet: the output has no regions or obstacles.\n"
      "\nExamples:\n"
      "  noctua-detect disp/000000.exr --out detect/\n"
      "  noctua-detect --input disp/ --out detect/ --avoid.method multi_threshold --avoid.band_bottom 0.6\n"
      "  noctua-detect --input disp/ --manifest run/manifest.json --boxes yolo.json --out detect/ "
      "--overlay.background left\n");
}

struct FrameFiles {
  std::string id, disparity, left;  // left: the manifest's left image, or ""
};

std::vector<FrameFiles> list_frames(const OptionSet& o) {
  if (!o.get_string("disparity").empty()) {
    const std::string d = o.get_string("disparity");
    return {{fs::path(d).stem().string(), d, ""}};
  }
  const std::string dir = o.get_string("input"), suffix = o.get_string("input_suffix");
  auto path = [&](const std::string& id) { return (fs::path(dir) / (id + suffix)).string(); };
  std::vector<FrameFiles> out;
  if (const std::string m = o.get_string("manifest"); !m.empty()) {
    for (const auto& f : io::read_manifest(m).frames) out.push_back({f.id, path(f.id), f.left});
    if (out.empty()) throw_usage(kTool, m, "frames", "[]", "no frames");
    return out;
  }
  if (!fs::is_directory(dir)) throw_usage(kTool, dir, "input", dir, "not a directory");
  std::vector<std::string> ids;
  auto ends_with = [](const std::string& s, const std::string& e) {
    return s.size() > e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  // Ids may hold directories ("kitti2015/000045"), as noctua-disparity writes them.
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).generic_string();
    if (!e.is_regular_file() || !ends_with(name, suffix)) continue;
    bool aux = false;
    for (const auto& a : kAuxSuffixes) aux = aux || (a != suffix && ends_with(name, a));
    const std::string id = name.substr(0, name.size() - suffix.size());
    // noctua-disparity's multi-level outputs <id>.L<k>.exr are other levels of <id>.
    const bool level = suffix == ".exr" && id.size() > 3 && id[id.size() - 3] == '.' && id[id.size() - 2] == 'L';
    if (!aux && !level) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) throw_usage(kTool, dir, "input", dir, "holds no *" + suffix + " disparity");
  for (const auto& id : ids) out.push_back({id, path(id), ""});
  return out;
}

struct Job {
  std::vector<FrameFiles> frames;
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

// The frame's left image, grey 8-bit at the disparity's pyramid level, as RGB.
cv::Mat left_background(const FrameFiles& f, const json& side, int level, cv::Size size) {
  std::string path = f.left;
  if (path.empty() && side.contains("provenance") && side["provenance"].contains("inputs") &&
      side["provenance"]["inputs"].is_array() && !side["provenance"]["inputs"].empty())
    path = side["provenance"]["inputs"][0].value("path", "");
  if (path.empty() || !io::file_exists(path))
    throw_usage(kTool, path.empty() ? io::sidecar_path(f.disparity) : path, "overlay.background", "left",
                "the frame's left image is needed (a manifest's left, or the sidecar's provenance.inputs[0])");
  cv::Mat grey = stereo::pyramid_level(stereo::to_gray(io::read_image(path), path), level), grey8, rgb;
  if (grey.size() != size)
    throw_usage(kTool, path, "overlay.background", "left",
                "its level " + std::to_string(level) + " differs in size from the disparity " + f.disparity);
  cv::normalize(grey, grey8, 0, 255, cv::NORM_MINMAX, CV_8U);  // 16-bit thermal images too
  cv::cvtColor(grey8, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

json process_frame(app::Tool& tool, const Job& job, size_t i, const json& options, const std::string& hash) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::string started = app::utc_now_iso8601();
  const FrameFiles& f = job.frames[i];
  if (!io::file_exists(f.disparity)) throw_usage(kTool, f.disparity, "disparity", f.disparity, "not found");
  cv::Mat disp = io::read_disparity(f.disparity);
  const std::string side_path = io::sidecar_path(f.disparity);
  const json side = io::read_sidecar(f.disparity).value_or(json::object());
  if (!side.contains("camera") || side["camera"].is_null())
    throw_usage(kTool, side_path, "camera", "missing", "the steering angle and depths need the disparity's camera model");
  const io::CameraModel cam = io::CameraModel::from_json(side["camera"], side_path);
  if (cam.width != disp.cols || cam.height != disp.rows)
    throw_usage(kTool, side_path, "camera.width", std::to_string(cam.width),
                "camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + " but the disparity is " +
                    std::to_string(disp.cols) + "x" + std::to_string(disp.rows));
  // Thresholds and depth are in pixels of the image's own level.
  if (side.value("disparity_units", "px") == "L0 px") disp *= std::ldexp(1.0, -cam.level);
  const stereo::StereoGeometry geom{cam.fx, cam.fy, cam.cx, cam.cy, cam.baseline_m, cam.doffs};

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
                       {"blocked_score", w.blocked_score}, {"blocked", w.blocked}});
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
    rgb = left_background(f, side, cam.level, disp.size());
  } else {
    double lo = 0, hi = 0;
    const cv::Mat finite = (disp == disp) & (cv::abs(disp) <= FLT_MAX);  // NaN != NaN; inf is invalid too
    cv::minMaxLoc(disp, &lo, &hi, nullptr, nullptr, finite);
    rgb = viz::colorize_with_legend(disp, 0, hi > 0 ? hi : 1, "px");
  }
  detect::draw_avoidance(rgb, avoid);
  detect::draw_boxes(rgb, boxes);

  std::vector<std::string> inputs{f.disparity};
  if (!job.boxes_source.empty()) inputs.push_back(job.boxes_source);
  const std::string b = job.base(i);
  const json prov = app::provenance(tool, options, hash, inputs, started,
                                    std::chrono::duration<double>(clock::now() - t0).count());
  const json frame = side.value("frame", json{{"id", f.id}});
  io::write_json_atomic(b + ".json", {{"kind", "detection"}, {"schema", io::kSidecarSchema}, {"frame", frame},
                                      {"camera", cam.to_json()}, {"avoidance", decision}, {"boxes", box_list},
                                      {"provenance", prov}});
  io::write_image(b + ".overlay.png", rgb);
  io::write_sidecar(b + ".overlay.png", {{"kind", "detection_overlay"}, {"of", fs::path(b + ".json").filename().string()},
                                         {"frame", frame}, {"camera", cam.to_json()},
                                         {"background", job.background}, {"provenance", prov}});
  return {{"decision", detect::decision_name(avoid.decision)}, {"boxes", boxes.size()}};
}

int run(int argc, char** argv) {
  app::Tool tool(kTool, "Avoidance decisions from disparity windows and the depth of detector boxes");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  Job job;
  job.avoid = load_options<detect::AvoidanceOptions>(o, "avoid.");
  job.roi = load_options<detect::RoiDepthOptions>(o, "roi.");
  job.background = o.get_string("overlay.background");
  job.out = o.get_string("out");
  job.frames = list_frames(o);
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
  spec.process = [&](size_t i) { return process_frame(tool, job, i, options, hash); };
  const app::BatchResult r = app::run_batch(tool, spec);
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main(kTool, [&] { return run(argc, argv); });
}
