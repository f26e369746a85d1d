// noctua-rectify: raw stereo pairs + a Noctua calibration -> rectified pairs (8/16-bit
// kept) whose sidecars carry the rectified camera model, a vertical-residual check
// per frame, and a manifest of the rectified pairs for noctua-disparity.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "calib/calibration_json.hpp"
#include "calib/detect.hpp"
#include "calib/rectify_maps.hpp"
#include "calib/vertical_residual.hpp"
#include "core/sha256.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"
#include "stereo/pyramid.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

const char* kTool = "noctua-rectify";

void declare(app::Tool& tool) {
  tool.io_option("left", "Left raw image, or a glob of them");
  tool.io_option("right", "Right raw image, or a glob of them");
  tool.io_option("manifest", "Manifest of raw pairs (instead of left/right)");
  tool.io_option("calibration", "Noctua calibration JSON (noctua-calibrate --out)");
  tool.io_option("out", "Output directory: left/<id>.png, right/<id>.png, manifest.json");
  tool.positionals({"left", "right"}, "LEFT RIGHT");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"alpha", OptionType::kDouble, 0.0, "",
       "Free scaling: 0 keeps only valid pixels, 1 keeps every source pixel, -1 OpenCV's default", -1.0, 1.0});
  opt({"width", OptionType::kInt, 0, "px", "Rectified width at L0 (0 = the calibration's image width)", 0.0, 100000.0});
  opt({"height", OptionType::kInt, 0, "px", "Rectified height at L0 (0 = the calibration's image height)", 0.0, 100000.0});
  opt({"level", OptionType::kInt, 0, "", "Pyramid level of the written images (2x2 averaging per level)", 0.0,
       static_cast<double>(stereo::kMaxPyramidLevel)});
  opt({"verify", OptionType::kBool, true, "", "Measure the vertical residual of matched features per frame"});
  declare_options(tool.options(), "residual.", calib::ResidualOptions{}, "verification");
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    bool pair = !o.get_string("left").empty() || !o.get_string("right").empty();
    if (pair == !o.get_string("manifest").empty()) v.push_back("give either LEFT RIGHT (--left/--right) or --manifest");
    if (pair && (o.get_string("left").empty() || o.get_string("right").empty()))
      v.push_back("left and right go together");
    if (o.get_string("calibration").empty()) v.push_back("calibration = \"\": required (--calibration)");
    if (o.get_string("out").empty()) v.push_back("out = \"\": an output directory is required (--out)");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-rectify raw/left/000.png raw/right/000.png --calibration rig.json --out rect/\n"
      "  noctua-rectify --manifest raw/manifest.json --calibration rig.json --out rect/ --level 1 --resume\n"
      "  noctua-disparity --manifest rect/manifest.json --out disp/ --depth\n");
}

struct Job {
  io::Sequence seq;
  std::string out;
  calib::RectifyMaps maps;
  calib::RectifiedCamera cam0;  // L0 model
  int level = 0;
  bool verify = true;
  calib::ResidualOptions residual;
  std::string calibration_path;
  std::string output(size_t i, bool right) const {
    return (fs::path(out) / (right ? "right" : "left") / (seq.frames[i].id + ".png")).string();
  }
};

// The camera block of a level-L rectified image (DESIGN.md: values for this image).
io::CameraModel camera_at(const Job& job, bool right, cv::Size size) {
  io::CameraModel c;
  const double s = stereo::level_scale(job.level);
  c.width = size.width, c.height = size.height;
  c.fx = job.cam0.fx / s, c.fy = job.cam0.fy / s;
  c.cx = stereo::level_coordinate(right ? job.cam0.cx_right : job.cam0.cx_left, job.level);
  c.cy = stereo::level_coordinate(job.cam0.cy, job.level);
  c.baseline_m = job.cam0.baseline_m;
  c.doffs = job.cam0.doffs / s;
  c.level = job.level;
  return c;
}

json process_frame(app::Tool& tool, const Job& job, size_t i, const json& options, const std::string& hash) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = app::utc_now_iso8601();
  const io::Frame& f = job.seq.frames[i];
  cv::Mat raw[2] = {io::read_image(f.left), io::read_image(f.right)}, rect[2];
  for (int k = 0; k < 2; ++k) {
    if (raw[k].size() != job.maps.input_size)
      throw_usage(kTool, k ? f.right : f.left, "size", std::to_string(raw[k].cols) + "x" + std::to_string(raw[k].rows),
                  "the calibration " + job.calibration_path + " is for " + std::to_string(job.maps.input_size.width) +
                      "x" + std::to_string(job.maps.input_size.height) + " images");
    calib::rectify_image(job.maps, k == 1, raw[k], rect[k]);
    rect[k] = stereo::pyramid_level(rect[k], job.level);
  }
  json verification = nullptr;
  if (job.verify) {
    cv::Mat g[2];
    for (int k = 0; k < 2; ++k) {
      g[k] = rect[k];
      if (g[k].channels() > 1) cv::cvtColor(g[k], g[k], cv::COLOR_RGB2GRAY);
      g[k] = calib::prepare_for_features(g[k], job.residual);
    }
    auto r = calib::vertical_residual(g[0], g[1], job.residual);
    verification = {{"vertical_residual", {{"matches", r.matches}, {"outliers", r.outliers},
                                           {"median_px", r.median_px}, {"p95_px", r.p95_px},
                                           {"mean_dy_px", r.mean_dy_px}, {"units", "level px"},
                                           {"features", job.residual.features}}}};
    if (r.matches == 0) tool.log().warn(f.id + ": no feature matches for the vertical residual check");
  }
  const auto& R = job.maps.rect;
  json rectification{{"level0", {{"P1", calib::matrix_json(cv::Mat(R.P1))}, {"P2", calib::matrix_json(cv::Mat(R.P2))},
                                 {"Q", calib::matrix_json(cv::Mat(R.Q))}, {"R1", calib::matrix_json(cv::Mat(R.R1))},
                                 {"R2", calib::matrix_json(cv::Mat(R.R2))},
                                 {"width", R.size.width}, {"height", R.size.height}}},
                     {"alpha", R.alpha},
                     {"calibration", {{"path", job.calibration_path}, {"sha256", sha256_file(job.calibration_path)}}}};
  for (int k = 0; k < 2; ++k) io::write_image(job.output(i, k == 1), rect[k]);
  json prov = app::provenance(tool, options, hash, {f.left, f.right, job.calibration_path}, started,
                              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  for (int k = 1; k >= 0; --k) {  // the left sidecar last: it marks the frame complete
    json side{{"kind", "rectified"}, {"view", k ? "right" : "left"},
              {"frame", {{"id", f.id}, {"t", f.t ? json(*f.t) : json()}}},
              {"camera", camera_at(job, k == 1, rect[k].size()).to_json()},
              {"bit_depth", rect[k].depth() == CV_16U ? 16 : 8},
              {"rectification", rectification}, {"verification", verification}, {"provenance", prov}};
    io::write_sidecar(job.output(i, k == 1), side);
  }
  return verification;
}

// One manifest per shard, so that shards running at once never write the same file.
std::string manifest_path(const Job& job, const app::Shard& shard) {
  std::string name = shard.count == 1 ? "manifest.json"
                                      : "manifest.shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json";
  return (fs::path(job.out) / name).string();
}

void write_manifest(const Job& job, const app::Shard& shard) {
  json frames = json::array();
  for (size_t i = 0; i < job.seq.frames.size(); ++i) {
    if (!shard.selects(i) || !io::file_exists(io::sidecar_path(job.output(i, false)))) continue;
    const io::Frame& f = job.seq.frames[i];
    json e{{"id", f.id}, {"left", "left/" + f.id + ".png"}, {"right", "right/" + f.id + ".png"}};
    if (f.t) e["t"] = *f.t;
    if (!f.pose.is_null()) e["pose"] = f.pose;
    frames.push_back(e);
  }
  io::write_json_atomic(manifest_path(job, shard), {{"version", 1}, {"frames", frames}, {"rig", job.seq.rig}});
}

int run(int argc, char** argv) {
  app::Tool tool(kTool, "Rectify raw stereo pairs with a calibration");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  Job job;
  job.calibration_path = o.get_string("calibration");
  auto cal = calib::calibration_from_json(io::read_json_file(job.calibration_path), job.calibration_path);
  job.seq = !o.get_string("manifest").empty() ? io::read_manifest(o.get_string("manifest"))
                                              : io::sequence_from_globs(o.get_string("left"), o.get_string("right"));
  job.out = o.get_string("out");
  job.level = o.get_int("level");
  job.verify = o.get_bool("verify");
  job.residual = load_options<calib::ResidualOptions>(o, "residual.");
  // Computed once for the whole run; every frame only remaps.
  job.maps = calib::make_rectify_maps(cal, o.get_double("alpha"), cv::Size(o.get_int("width"), o.get_int("height")));
  job.cam0 = calib::rectified_camera(job.maps.rect, job.calibration_path);
  json options = o.output_options_json();
  // The calibration's content shapes every output, so --resume must see it change.
  std::string hash = sha256_hex(o.options_hash() + sha256_file(job.calibration_path));

  app::BatchSpec spec;
  for (const auto& f : job.seq.frames) spec.ids.push_back(f.id);
  spec.options_hash = hash;
  spec.outputs = [&](size_t i) { return std::vector<std::string>{job.output(i, false), job.output(i, true)}; };
  spec.inputs = [&](size_t i) { return std::vector<std::string>{job.seq.frames[i].left, job.seq.frames[i].right}; };
  spec.io.inputs = {job.calibration_path};
  if (!o.get_string("manifest").empty()) spec.io.inputs.push_back(o.get_string("manifest"));
  spec.io.outputs = {manifest_path(job, tool.shard())};
  spec.io.output_dirs = {job.out};
  spec.process = [&](size_t i) { return process_frame(tool, job, i, options, hash); };
  app::BatchResult r = app::run_batch(tool, spec);
  write_manifest(job, tool.shard());
  std::cout << r.summary.dump(2) << "\n";
  return static_cast<int>(r.code);
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main(kTool, [&] { return run(argc, argv); });
}
