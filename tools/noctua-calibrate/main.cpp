// noctua-calibrate: chessboard / circle grid / ChArUco views -> Noctua calibration
// JSON (mono or stereo) with a report image and a coverage image; or an import of
// another tool's calibration; either one exported to OpenCV YAML, ROS or Kalibr; or
// (--online.input) decalibration detection and re-calibration over a sequence.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "calib/calibration_formats.hpp"
#include "calib/calibration_json.hpp"
#include "calib/coverage.hpp"
#include "calib/detect.hpp"
#include "calib/report_image.hpp"
#include "calib/stereo_calibration.hpp"
#include "core/parallel.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"
#include "online.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

const char* kTool = "noctua-calibrate";

struct ImportSettings {
  double metres_per_unit = 1.0;
  int width = 0, height = 0;
  int kitti_left = 2, kitti_right = 3;
  template <class V>
  void visit(V& v) {
    v("metres_per_unit", metres_per_unit, Meta("Translation unit of an OpenCV YAML file without T_units (0.001: mm)").in("m").range(1e-9, 1e3));
    v("width", width, Meta("Image width when the imported file has none (OpenCV intrinsics.yml)").in("px").range(0, 100000));
    v("height", height, Meta("Image height when the imported file has none").in("px").range(0, 100000));
    v("kitti_left", kitti_left, Meta("KITTI camera number of the left image").range(0, 3));
    v("kitti_right", kitti_right, Meta("KITTI camera number of the right image").range(0, 3));
  }
};

void declare(app::Tool& tool) {
  tool.io_option("left", "Left (or only) camera images: a glob ('calib/left*.png')");
  tool.io_option("right", "Right camera images: a glob, sorted like the left ones (absent: mono calibration)");
  tool.io_option("manifest", "Manifest of calibration pairs (instead of left/right)");
  tool.io_option("import.format", "Instead of calibrating, import a calibration of this format: " +
                                      std::string("opencv-yaml, ros, kalibr, middlebury, kitti"), "format");
  tool.io_option("import.from",
                 "Files to import, comma-separated (opencv-yaml: intrinsics.yml,extrinsics.yml; ros: left,right)");
  tool.io_option("calibration", "Instead of calibrating, read this Noctua calibration (to export it)");
  tool.io_option("out", "Calibration JSON to write; <stem>.report.png and <stem>.coverage.png go beside it");
  tool.io_option("export.opencv_yaml", "Also write the calibration as OpenCV YAML (stereo_calib keys)");
  tool.io_option("export.ros_left", "Also write the left camera as ROS camera_info YAML");
  tool.io_option("export.ros_right", "Also write the right camera as ROS camera_info YAML");
  tool.io_option("export.kalibr", "Also write the calibration as a Kalibr camchain YAML");
  tool.positionals({"left", "right"}, "[LEFT_GLOB [RIGHT_GLOB]]");
  declare_options(tool.options(), "target.", calib::TargetSpec{}, "target");
  declare_options(tool.options(), "detect.", calib::DetectOptions{}, "detection");
  declare_options(tool.options(), "calib.", calib::CalibOptions{}, "calibration");
  declare_options(tool.options(), "import.", ImportSettings{}, "import");
  calibrate_tool::declare_online(tool);
  tool.options().declare({"report_tile", OptionType::kInt, 320, "px", "Width of one view in the report image", 64.0, 4096.0});
  tool.options().declare({"residual_scale", OptionType::kDouble, 20.0, "", "Residual vectors in the report are drawn this many times longer", 1.0, 1000.0});
  tool.validator([](const OptionSet& o) {
    auto v = load_options<calib::TargetSpec>(o, "target.").violations();
    for (auto& s : load_options<calib::DetectOptions>(o, "detect.").violations()) v.push_back(s);
    for (auto& s : load_options<calib::CalibOptions>(o, "calib.").violations()) v.push_back(s);
    const std::string imp = o.get_string("import.format");
    const auto& f = calib::import_formats();
    if (!imp.empty() && std::find(f.begin(), f.end(), imp) == f.end())
      v.push_back("import.format = " + imp + ": unknown format (" + nearest_name(imp, f) + "?)");
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    if (calibrate_tool::online_requested(o)) {
      if (o.get_string("calibration").empty()) v.push_back("calibration = \"\": --online.input needs the calibration to monitor (--calibration)");
      if ((o.get_string("manifest").empty()) == (o.get_string("left").empty() || o.get_string("right").empty()))
        v.push_back("give either --manifest or LEFT_GLOB RIGHT_GLOB for --online.input");
      if (!o.get_string("import.format").empty()) v.push_back("import.format = " + o.get_string("import.format") + ": not with --online.input");
      if (o.get_string("out").empty()) v.push_back("out = \"\": the updated calibration JSON is required (--out)");
      return v;
    }
    int sources = !o.get_string("left").empty() + !o.get_string("manifest").empty() + !o.get_string("import.format").empty() +
                  !o.get_string("calibration").empty();
    if (sources != 1) v.push_back("give exactly one of LEFT_GLOB [RIGHT_GLOB], --manifest, --import.format or --calibration");
    if (!o.get_string("import.format").empty() && o.get_string("import.from").empty()) v.push_back("import.from = \"\": --import.format needs --import.from");
    bool exports = false;
    for (const char* k : {"export.opencv_yaml", "export.ros_left", "export.ros_right", "export.kalibr"})
      exports = exports || !o.get_string(k).empty();
    if (o.get_string("out").empty() && (o.get_string("calibration").empty() || !exports))
      v.push_back("out = \"\": an output is required (--out, or --calibration with an --export.*)");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-calibrate 'raw/left*.png' 'raw/right*.png' --target.cols 9 --target.rows 6 --target.square_m 0.025 --out rig.json\n"
      "  noctua-calibrate 'lwir/5003/*.png' 'lwir/5270/*.png' --detect.frontend thermal --target.square_m 0.0231 --out lwir.json\n"
      "  noctua-calibrate --import.format opencv-yaml --import.from intrinsics.yml,extrinsics.yml --import.metres_per_unit 0.001 --out rig.json\n"
      "  noctua-calibrate --calibration rig.json --export.ros_left left.yaml --export.ros_right right.yaml\n"
      "  noctua-calibrate --online.input raw --manifest drive/manifest.json --calibration rig.json --out rig.online.json\n");
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string p; std::getline(in, p, ',');)
    if (!p.empty()) out.push_back(p);
  return out;
}

calib::Calibration import_calibration(const OptionSet& o) {
  auto files = split(o.get_string("import.from"));
  std::vector<calib::TextFile> texts;
  for (const auto& f : files) texts.push_back({f, io::read_text_file(f)});
  auto s = load_options<ImportSettings>(o, "import.");
  calib::ImportOptions io{s.metres_per_unit, cv::Size(s.width, s.height), s.kitti_left, s.kitti_right};
  const std::string fmt = o.get_string("import.format");
  auto one = [&](size_t max) {
    if (texts.empty() || texts.size() > max)
      throw_usage(kTool, "", "import.from", o.get_string("import.from"), fmt + " takes " + (max == 1 ? "one file" : "one or two files"));
  };
  if (fmt == "opencv-yaml") return one(4), calib::import_opencv_yaml(texts, io);
  if (fmt == "ros") return one(2), calib::import_ros(texts[0], texts.size() > 1 ? &texts[1] : nullptr);
  if (fmt == "kalibr") return one(1), calib::import_kalibr(texts[0]);
  if (fmt == "middlebury") return one(1), calib::import_middlebury(texts[0]);
  return one(1), calib::import_kitti(texts[0], io);
}

cv::Mat to_gray(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_RGBA2GRAY : cv::COLOR_RGB2GRAY);
  return g;
}

struct Calibrated {
  calib::Calibration calibration;
  std::vector<calib::StereoView> views;
  std::vector<std::string> inputs;
};

Calibrated calibrate(app::Tool& tool) {
  const OptionSet& o = tool.options();
  io::Sequence seq;
  const bool stereo = !o.get_string("manifest").empty() || !o.get_string("right").empty();
  if (!o.get_string("manifest").empty())
    seq = io::read_manifest(o.get_string("manifest"));
  else if (stereo)
    seq = io::sequence_from_globs(o.get_string("left"), o.get_string("right"));
  else
    seq = io::sequence_from_globs(o.get_string("left"), o.get_string("left"));
  auto target = load_options<calib::TargetSpec>(o, "target.");
  auto det = load_options<calib::DetectOptions>(o, "detect.");
  const size_t n = seq.frames.size();
  std::vector<calib::Detection> dl(n), dr(n);
  std::vector<cv::Size> sl(n), sr(n);
  run_with_threads(tool.threads(), [&] {
    parallel_for_each_index(n * (stereo ? 2 : 1), [&](size_t k) {
      const bool right = k >= n;
      const io::Frame& f = seq.frames[k % n];
      cv::Mat img = to_gray(io::read_image(right ? f.right : f.left));
      (right ? sr : sl)[k % n] = img.size();
      (right ? dr : dl)[k % n] = calib::detect_target(img, target, det);
    });
  });
  Calibrated out;
  const cv::Size size = sl[0];
  for (size_t i = 0; i < n; ++i) {
    const io::Frame& f = seq.frames[i];
    for (auto [s, path] : {std::pair{sl[i], f.left}, std::pair{sr[i], f.right}}) {
      if (!stereo && path == f.right) continue;
      if (s != size)
        throw_usage(kTool, path, "size", std::to_string(s.width) + "x" + std::to_string(s.height),
                    "differs from " + seq.frames[0].left + " (" + std::to_string(size.width) + "x" +
                        std::to_string(size.height) + ")");
    }
    out.inputs.push_back(f.left);
    if (stereo) out.inputs.push_back(f.right);
    out.views.push_back(calib::make_stereo_view(f.id, &dl[i], stereo ? &dr[i] : nullptr, target));
    tool.log().debug(f.id + ": left " + (dl[i].found ? dl[i].method : "not found") +
                     (stereo ? ", right " + (dr[i].found ? dr[i].method : std::string("not found")) : ""));
  }
  auto copt = load_options<calib::CalibOptions>(o, "calib.");
  out.calibration = stereo ? calib::calibrate_stereo(out.views, size, copt) : calib::calibrate_single(out.views, size, copt);
  out.calibration.target = target.to_json();
  return out;
}

void check_writable(const OptionSet& o, const std::vector<std::string>& paths) {
  for (const auto& p : paths)
    if (!p.empty() && io::file_exists(p) && !o.get_bool("overwrite"))
      throw_usage(kTool, p, "", "", "exists (use --overwrite to replace it)");
}

// Report and coverage images, each with a sidecar.
json write_images(const Calibrated& c, const std::string& stem, const OptionSet& o, const json& prov) {
  std::vector<calib::ReportPanel> panels;
  std::vector<std::vector<cv::Point2f>> left_pts, right_pts;
  for (size_t i = 0; i < c.views.size(); ++i) {
    const auto& v = c.views[i];
    std::vector<cv::Point2f> rl, rr;
    calib::reproject_view(v, c.calibration, rl, rr);
    const bool used = c.calibration.views[i].used;
    const size_t cams = c.calibration.stereo() ? 2 : 1;
    for (size_t cam = 0; cam < cams; ++cam) {
      const auto& vp = cam ? v.right : v.left;
      calib::ReportPanel p;
      p.label = v.id + (cams > 1 ? (cam ? " R" : " L") : "");
      p.image = to_gray(io::read_image(c.inputs[i * cams + cam]));
      if (p.image.depth() == CV_16U) p.image = calib::to_8bit(p.image, 0.5, 99.5);
      if (vp) p.detected = vp->image, (cam ? right_pts : left_pts).push_back(vp->image);
      p.reprojected = cam ? rr : rl;
      p.used = used;
      panels.push_back(std::move(p));
    }
  }
  json out;
  const std::string report = stem + ".report.png";
  io::write_image(report, calib::render_report(panels, c.calibration.stereo() ? 4 : 3, o.get_int("report_tile"),
                                               o.get_double("residual_scale")));
  io::write_sidecar(report, {{"kind", "calibration_report"}, {"residual_scale", o.get_double("residual_scale")},
                             {"legend", "green: detected features; red: reprojection residual x residual_scale"},
                             {"provenance", prov}});
  out["report"] = report;
  for (size_t cam = 0; cam < (c.calibration.stereo() ? 2u : 1u); ++cam) {
    auto cov = calib::coverage_image(cam ? right_pts : left_pts, c.calibration.left.size);
    const std::string path = stem + (cam ? ".coverage.right.png" : ".coverage.png");
    io::write_image(path, cov.image);
    io::write_sidecar(path, {{"kind", "calibration_coverage"}, {"camera", cam ? "right" : "left"},
                             {"cells_covered", cov.cells_covered}, {"grid", {8, 6}}, {"provenance", prov}});
    out[cam ? "coverage_right" : "coverage_left"] = cov.cells_covered;
  }
  return out;
}

// Every export is rendered before any is written: one that the format cannot
// express (a Kalibr file of a k3 model) must not leave the others half done.
std::vector<std::pair<std::string, std::string>> render_exports(const calib::Calibration& c, const OptionSet& o) {
  std::vector<std::pair<std::string, std::string>> files;
  if (auto p = o.get_string("export.opencv_yaml"); !p.empty()) files.emplace_back(p, calib::export_opencv_yaml(c));
  if (auto p = o.get_string("export.kalibr"); !p.empty()) files.emplace_back(p, calib::export_kalibr(c));
  auto l = o.get_string("export.ros_left"), r = o.get_string("export.ros_right");
  if (!r.empty() && !c.stereo()) throw_usage(kTool, "", "export.ros_right", r, "a mono calibration has no right camera");
  if (!l.empty() || !r.empty()) {
    auto [lt, rt] = calib::export_ros(c);
    if (!l.empty()) files.emplace_back(l, lt);
    if (!r.empty()) files.emplace_back(r, rt);
  }
  return files;
}

// What the run reads (calibrations, imports, the target images) and writes, for Tool::check_io.
app::IoPlan io_plan(const OptionSet& o, const std::vector<std::string>& outputs) {
  app::IoPlan plan;
  plan.inputs = split(o.get_string("import.from"));
  for (const char* key : {"calibration", "manifest"})
    if (!o.get_string(key).empty()) plan.inputs.push_back(o.get_string(key));
  if (!o.get_string("manifest").empty() || !o.get_string("left").empty()) {
    const std::string right = o.get_string("right").empty() ? o.get_string("left") : o.get_string("right");
    const io::Sequence seq = !o.get_string("manifest").empty() ? io::read_manifest(o.get_string("manifest"))
                                                               : io::sequence_from_globs(o.get_string("left"), right);
    for (const auto& f : seq.frames) plan.inputs.push_back(f.left), plan.inputs.push_back(f.right);
  }
  for (const auto& p : outputs)
    if (!p.empty()) plan.outputs.push_back(p);
  return plan;
}

int run(int argc, char** argv) {
  app::Tool tool(kTool, "Calibrate a mono or stereo camera from target views, or import / export a calibration");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  if (calibrate_tool::online_requested(o)) {
    const std::string out = o.get_string("out");
    tool.check_io(io_plan(o, {out, calibrate_tool::online_report_path(out)}));
    return calibrate_tool::run_online(tool);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = app::utc_now_iso8601();
  const std::string out = o.get_string("out");
  const std::string stem = fs::path(out).replace_extension("").string();
  const bool from_images = o.get_string("import.format").empty() && o.get_string("calibration").empty();
  std::vector<std::string> outputs{out, o.get_string("export.opencv_yaml"), o.get_string("export.ros_left"),
                                   o.get_string("export.ros_right"), o.get_string("export.kalibr")};
  if (from_images && !out.empty()) outputs.push_back(stem + ".report.png"), outputs.push_back(stem + ".coverage.png");
  app::IoPlan plan = io_plan(o, outputs);
  if (from_images && !out.empty()) plan.outputs.push_back(stem + ".coverage.right.png");
  tool.check_io(plan);
  check_writable(o, outputs);

  Calibrated c;
  if (!o.get_string("import.format").empty()) {
    c.calibration = import_calibration(o);
    c.inputs = split(o.get_string("import.from"));
  } else if (!o.get_string("calibration").empty()) {
    const std::string path = o.get_string("calibration");
    c.calibration = calib::calibration_from_json(io::read_json_file(path), path);
    c.inputs = {path};
  } else {
    c = calibrate(tool);
  }
  json prov = app::provenance(tool, o.output_options_json(), o.options_hash(), c.inputs, started,
                              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const auto& cal = c.calibration;
  json summary{{"rms_px", cal.rms_px}, {"views", cal.views.size()}, {"fx_left", cal.left.fx}};
  if (cal.stereo())
    summary.update({{"epipolar_mean_px", cal.epipolar_mean_px}, {"baseline_m", cal.baseline_m()}, {"fx_right", cal.right->fx}});
  int used = 0;
  for (const auto& v : cal.views) used += v.used;
  summary["views_used"] = used;
  auto exports = render_exports(cal, o);
  for (const auto& [path, text] : exports) io::write_text_atomic(path, text), summary["exports"].push_back(path);
  if (!out.empty()) {
    json j = calib::calibration_to_json(cal);
    j["provenance"] = prov;
    if (from_images) summary["images"] = write_images(c, stem, o, prov);
    io::write_json_atomic(out, j);  // last: its presence marks a finished run
    summary["out"] = out;
  }
  std::cout << summary.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main(kTool, [&] { return run(argc, argv); });
}
