#include "online.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "app/provenance.hpp"
#include "calib/calibration_json.hpp"
#include "calib/decalibration.hpp"
#include "core/parallel.hpp"
#include "core/sha256.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace noctua::calibrate_tool {

namespace {

const char* kTool = "noctua-calibrate";

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

cv::Mat gray_of(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_RGBA2GRAY : cv::COLOR_RGB2GRAY);
  return g;
}

// The rectification rectified inputs were made with: the first left image's sidecar's
// (noctua-rectify writes rectification.level0) when there is one, else the
// calibration's own. One rectification serves the whole sequence.
calib::Rectification input_rectification(const io::Frame& f, const calib::Calibration& c) {
  calib::Rectification r = c.rect;
  auto side = io::read_sidecar(f.left);
  if (!side || !side->contains("rectification")) return r;
  const std::string src = io::sidecar_path(f.left);
  if (side->contains("camera") && (*side)["camera"].is_object() && (*side)["camera"].contains("level") &&
      io::checked_level((*side)["camera"]["level"], src, "camera.level") != 0)
    throw_usage(kTool, src, "camera.level", (*side)["camera"]["level"].dump(),
                "online re-calibration needs level-0 rectified images (noctua-rectify --level 0)");
  const json& l0 = (*side)["rectification"].value("level0", json());
  if (!l0.is_object()) throw_usage(kTool, src, "rectification.level0", l0.dump(), "expected an object");
  r.R1 = cv::Matx33d(calib::matrix_from_json(l0.value("R1", json()), 3, 3, src, "rectification.level0.R1"));
  r.R2 = cv::Matx33d(calib::matrix_from_json(l0.value("R2", json()), 3, 3, src, "rectification.level0.R2"));
  r.P1 = cv::Matx34d(calib::matrix_from_json(l0.value("P1", json()), 3, 4, src, "rectification.level0.P1"));
  r.P2 = cv::Matx34d(calib::matrix_from_json(l0.value("P2", json()), 3, 4, src, "rectification.level0.P2"));
  auto side_px = [&](const char* key) {  // checked before narrowing, as the importers do
    if (!l0.contains(key)) return 0;
    const json& v = l0[key];
    if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > int64_t(io::kMaxCameraSide))
      throw_usage(kTool, src, std::string("rectification.level0.") + key, v.dump(),
                  "expected a whole number of pixels in [1, 32768]");
    return static_cast<int>(v.get<int64_t>());
  };
  r.size = cv::Size(side_px("width"), side_px("height"));
  return r;
}

}  // namespace

void declare_online(app::Tool& tool) {
  tool.options().declare({"online.input", OptionType::kString, std::string("off"), "",
                          "Online re-calibration over a sequence of raw or rectified pairs (--manifest or globs, "
                          "with --calibration); off: calibrate from target views",
                          std::nullopt, std::nullopt, {"off", "raw", "rectified"}, true, "online re-calibration"});
  declare_options(tool.options(), "online.", calib::DecalibrationOptions{}, "online re-calibration");
  declare_options(tool.options(), "online.fit.", calib::RotationFitOptions{}, "online re-calibration");
  declare_options(tool.options(), "residual.", calib::ResidualOptions{}, "online re-calibration");
}

bool online_requested(const OptionSet& o) { return o.get_string("online.input") != "off"; }

std::string online_report_path(const std::string& out) {
  return fs::path(out).replace_extension("").string() + ".online.json";
}

int run_online(app::Tool& tool) {
  const OptionSet& o = tool.options();
  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = app::utc_now_iso8601();
  const std::string out = o.get_string("out"), cal_path = o.get_string("calibration");
  const std::string report_path = online_report_path(out);
  for (const auto& p : {out, report_path})
    if (io::file_exists(p) && !o.get_bool("overwrite")) throw_usage(kTool, p, "", "", "exists (use --overwrite to replace it)");
  const calib::Calibration cal = calib::calibration_from_json(io::read_json_file(cal_path), cal_path);
  if (!cal.stereo()) throw_usage(kTool, cal_path, "cameras.right", "missing", "online re-calibration needs a stereo calibration");
  const io::Sequence seq = !o.get_string("manifest").empty() ? io::read_manifest(o.get_string("manifest"))
                                                             : io::sequence_from_globs(o.get_string("left"), o.get_string("right"));
  if (seq.frames.empty()) throw_usage(kTool, seq.source, "frames", "[]", "no pairs to monitor");
  const bool rectified = o.get_string("online.input") == "rectified";
  const calib::PairGeometry geometry = rectified ? calib::PairGeometry::rectified_with(cal, input_rectification(seq.frames[0], cal))
                                                 : calib::PairGeometry::raw(cal);
  const cv::Size expected = rectified ? geometry.rect.size : cal.left.size;
  const auto residual = load_options<calib::ResidualOptions>(o, "residual.");

  // Matching does not depend on the calibration: every frame's matches are found in
  // parallel, then the monitor (which does) runs through them in order.
  const size_t n = seq.frames.size();
  std::vector<std::vector<calib::FeatureMatch>> matches(n);
  run_with_threads(tool.threads(), [&] {
    parallel_for_each_index(n, [&](size_t i) {
      const io::Frame& f = seq.frames[i];
      cv::Mat g[2];
      for (int k = 0; k < 2; ++k) {
        const std::string& path = k ? f.right : f.left;
        g[k] = gray_of(io::read_image(path));
        if (g[k].size() != expected)
          throw_usage(kTool, path, "size", size_text(g[k].size()),
                      "the " + std::string(rectified ? "rectification" : "calibration") + " of " + cal_path + " is for " +
                          size_text(expected) + " images");
        g[k] = calib::prepare_for_features(g[k], residual);
      }
      matches[i] = calib::match_features(g[0], g[1], residual);
    });
  });
  calib::DecalibrationMonitor monitor(geometry, load_options<calib::DecalibrationOptions>(o, "online."), residual,
                                      load_options<calib::RotationFitOptions>(o, "online.fit."));
  json frames = json::array();
  for (size_t i = 0; i < n; ++i) {
    const auto& f = monitor.process_matches(matches[i]);
    json j = calib::frame_report_json(f);
    j["id"] = seq.frames[i].id;
    if (!f.note.empty()) tool.log().info(seq.frames[i].id + ": " + f.note);
    frames.push_back(j);
  }
  json events = json::array();
  for (const auto& e : monitor.events()) {
    json j = calib::event_json(e);
    j["detected_id"] = seq.frames[e.detected_frame].id;
    j["recalibrated_id"] = seq.frames[e.recalibrated_frame].id;
    events.push_back(j);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::string> inputs{cal_path};
  for (const auto& f : seq.frames) inputs.push_back(f.left), inputs.push_back(f.right);
  json prov = app::provenance(tool, o.output_options_json(), o.options_hash(), inputs, started, seconds);
  const std::string final_state = monitor.decalibrated() ? "decalibrated" : monitor.events().empty() ? "ok" : "recalibrated";
  json summary{{"frames", n}, {"recalibrations", monitor.events().size()}, {"final_state", final_state},
               {"ms_per_frame", 1000 * seconds / n}, {"out", out}, {"report", report_path}};
  json report{{"kind", "noctua-online-calibration-report"}, {"input", o.get_string("online.input")},
              {"calibration", {{"path", cal_path}, {"sha256", sha256_file(cal_path)}}},
              {"frames", frames}, {"events", events}, {"summary", summary}, {"provenance", prov}};
  json cj = calib::calibration_to_json(monitor.calibration());
  cj["recalibration"] = {{"from", {{"path", cal_path}, {"sha256", sha256_file(cal_path)}}},
                         {"input", o.get_string("online.input")}, {"final_state", final_state}, {"events", events},
                         {"note", "intrinsics, quality and views are the input calibration's; R, T, E, F and the "
                                  "rectification are re-estimated"}};
  cj["provenance"] = prov;
  io::write_json_atomic(report_path, report);
  io::write_json_atomic(out, cj);  // last: its presence marks a finished run
  std::cout << summary.dump(2) << "\n";
  return 0;
}

}  // namespace noctua::calibrate_tool
