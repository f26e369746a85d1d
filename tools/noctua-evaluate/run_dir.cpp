#include "run_dir.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "app/reproducible.hpp"
#include "core/error.hpp"
#include "eval/disparity_metrics.hpp"
#include "eval/error_map.hpp"
#include "eval/gt_level.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/input_file.hpp"
#include "io/json_file.hpp"
#include "io/sidecar.hpp"
#include "viz/colorize.hpp"

namespace noctua::evaluate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Sidecars (<file>.json) of the files in `dir` whose "kind" is `kind` (any kind when
// empty), sorted by name: frame order, since ids sort in sequence order.
std::vector<std::pair<std::string, json>> sidecars(const fs::path& dir, const std::string& kind) {
  std::vector<std::pair<std::string, json>> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") {
      // Names go into the report's JSON, which holds UTF-8 only (as every tool refuses).
      io::check_utf8_name(e.path().string(), dir.string(), "input");
      names.push_back(e.path().string());
    }
  std::sort(names.begin(), names.end());
  for (const auto& n : names) {
    json j;
    try {
      j = io::read_json_file(n);
    } catch (const Error&) {
      continue;  // a sidecar being written by a running stage, or a foreign file
    }
    if (!j.is_object() || !j.contains("provenance")) continue;
    if (!kind.empty() && j.value("kind", std::string()) != kind) continue;
    out.emplace_back(n, j);
  }
  return out;
}

// The file a sidecar describes: its path without ".json" (map.json and
// detect/<id>.json are their own sidecars and describe themselves).
std::string described_file(const std::string& sidecar) { return sidecar.substr(0, sidecar.size() - 5); }

// Valid disparities: finite (NaN fails every comparison, +-inf exceeds the largest float).
cv::Mat finite_mask(const cv::Mat& d) {
  cv::Mat a = cv::abs(d);
  return a <= std::numeric_limits<float>::max();
}

double number(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::optional<eval::RangeCamera> camera_of(const json& side) {
  if (!side.contains("camera") || !side["camera"].is_object()) return std::nullopt;
  const json& c = side["camera"];
  eval::RangeCamera cam{number(c, "fx"), number(c, "baseline_m"), c.value("doffs", 0.0)};
  if (!(cam.focal_px > 0) || !(cam.baseline_m > 0)) return std::nullopt;
  return cam;
}

// Per-frame timings of a stage from per-frame records: "total" from
// provenance.seconds (when the record has one) and every number of `timings`.
void add_timings(eval::StageTimings& t, const std::vector<json>& records) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> ms;
  for (const auto& r : records) {
    if (r.contains("provenance") && r["provenance"].contains("seconds")) {
      if (!ms.count("total")) order.push_back("total");
      ms["total"].push_back(1000.0 * number(r["provenance"], "seconds"));
    }
    if (!r.contains("timings") || !r["timings"].is_object()) continue;
    for (const auto& [k, v] : r["timings"].items()) {
      if (!v.is_number()) continue;
      if (!ms.count(k)) order.push_back(k);
      ms[k].push_back(v.get<double>());
    }
  }
  for (const auto& k : order) t.per_frame_ms.emplace_back(k, eval::summarize_timings(ms[k]));
}

double wall_seconds(const json& run, const std::string& stage) {
  if (!run.is_object() || !run.contains("stages") || !run["stages"].is_array()) return std::nan("");
  for (const auto& s : run["stages"])
    if (s.value("name", std::string()) == stage) return number(s, "seconds");
  return std::nan("");
}

std::vector<std::uint8_t> png_bytes(const cv::Mat& rgb, const std::string& name) {
  std::vector<std::uint8_t> out;
  io::encode_png(rgb, 6, out, name);
  return out;
}

cv::Mat thumbnail(const cv::Mat& img, int width) {
  if (img.cols <= width) return img;
  cv::Mat out;
  cv::resize(img, out, cv::Size(width, std::max(1, img.rows * width / img.cols)), 0, 0, cv::INTER_AREA);
  return out;
}

// Level of a disparity file from its sidecar's camera.level (0 without one).
int file_level(const std::string& file) {
  const auto side = io::read_sidecar(file);
  if (!side || !side->contains("camera") || !(*side)["camera"].is_object()) return 0;
  const json& camera = (*side)["camera"];
  return camera.contains("level") ? io::checked_level(camera["level"], io::sidecar_path(file), "camera.level") : 0;
}

// Ground truth at the estimate's level (2x2 strict reduction per level, as the evaluation does).
cv::Mat gt_like(const std::string& gt_path, const std::string& est_path, const cv::Size& est_size) {
  cv::Mat gt = io::read_disparity(gt_path);
  const int levels = file_level(est_path) - file_level(gt_path);
  if (gt.size() != est_size && levels > 0) gt = eval::reduce_ground_truth(gt, levels, "strict");
  return gt;
}

void gather_disparities(eval::RunReport& r, const fs::path& run_dir, const ReportSettings& s) {
  const std::vector<std::pair<std::string, std::string>> series{{"disp", "disparity"}, {"filt", "filter"}};
  for (const auto& [dir, stage] : series) {
    const auto sides = sidecars(run_dir / dir, "disparity");
    if (sides.empty()) {
      r.missing[stage == "disparity" ? "density" : "filters"] +=
          "No " + dir + "/ disparities (" + stage + " stage not run). ";
      continue;
    }
    std::vector<json> records;
    std::vector<eval::FrameValue> density;
    eval::RangeHistogram h = eval::make_range_histogram(s.bins);
    std::map<std::string, eval::FilterTotals> totals;
    std::vector<std::string> filter_order;
    int no_camera = 0;
    for (const auto& [path, side] : sides) {
      records.push_back(side);
      const std::string file = described_file(path);
      cv::Mat d;
      try {
        d = io::read_disparity(file);
      } catch (const Error& e) {
        r.missing["density"] += std::string(e.what()) + ". ";
        continue;
      }
      density.push_back({side["frame"].value("id", fs::path(file).stem().string()),
                         100.0 * double(cv::countNonZero(finite_mask(d))) / double(d.total())});
      if (auto cam = camera_of(side)) eval::add_frame(h, d, *cam);
      else ++no_camera;
      if (side.contains("filters") && side["filters"].is_array())
        for (const auto& f : side["filters"]) {
          const std::string name = f.value("filter", std::string("?"));
          if (!totals.count(name)) filter_order.push_back(name), totals[name].filter = name;
          auto& t = totals[name];
          t.valid_in += f.value("valid_in", std::int64_t(0)), t.removed += f.value("removed", std::int64_t(0));
          t.added += f.value("added", std::int64_t(0)), ++t.frames;
        }
    }
    if (no_camera)
      r.missing["ranges"] += std::to_string(no_camera) + " " + dir + "/ frames without a camera model (no range). ";
    eval::StageTimings t{stage, sides.size(), wall_seconds(r.run, stage), {}};
    add_timings(t, records);
    r.timings.push_back(t);
    r.stage_options.emplace_back(stage, sides.front().second["provenance"].value("options", json::object()));
    r.density.emplace_back(dir == "disp" ? "raw (disp/)" : "filtered (filt/)", density);
    r.histograms.emplace_back(dir == "disp" ? "raw (disp/)" : "filtered (filt/)", h);
    for (const auto& n : filter_order) r.filters.push_back(totals[n]);
  }
}

void gather_single_record_stage(eval::RunReport& r, const std::string& stage, const std::vector<json>& records) {
  eval::StageTimings t{stage, records.size(), wall_seconds(r.run, stage), {}};
  add_timings(t, records);
  r.timings.push_back(t);
  r.stage_options.emplace_back(stage, records.front()["provenance"].value("options", json::object()));
}

void gather_grid(eval::RunReport& r, const fs::path& run_dir) {
  const fs::path grid = run_dir / "grid";
  std::vector<fs::path> dirs{grid};
  std::error_code ec;
  if (fs::is_directory(grid, ec))
    for (const auto& e : fs::directory_iterator(grid))
      if (e.is_directory()) {
        io::check_utf8_name(e.path().string(), grid.string(), "input");
        dirs.push_back(e.path());
      }
  std::sort(dirs.begin() + 1, dirs.end());
  bool any_map = false;
  for (const auto& dir : dirs) {
    const fs::path map = dir / "map.json";
    if (!fs::exists(map, ec)) continue;
    any_map = true;
    const json m = io::read_json_file(map.string());
    // Per-frame records: map.json's "frames" entries carry the *_ms update times.
    std::vector<json> records;
    if (m.contains("frames") && m["frames"].is_array())
      for (const auto& f : m["frames"]) {
        json timings = json::object();
        for (const auto& [k, v] : f.items())
          if (k.size() > 3 && k.compare(k.size() - 3, 3, "_ms") == 0 && v.is_number()) timings[k] = v;
        records.push_back({{"timings", timings}});
      }
    const std::string name = dir == grid ? "grid" : "grid/" + dir.filename().string();
    eval::StageTimings t{name, records.size(), wall_seconds(r.run, "grid"), {}};
    add_timings(t, records);
    // One map integrates every frame in one run: its provenance time is the stage's wall time.
    if (!(t.wall_seconds > 0) && m.contains("provenance")) t.wall_seconds = number(m["provenance"], "seconds");
    if (m.contains("provenance") && std::isfinite(number(m["provenance"], "seconds")))
      t.per_frame_ms.insert(t.per_frame_ms.begin(),
                            {"whole map (one run)", eval::summarize_timings({1000.0 * number(m["provenance"], "seconds")})});
    r.timings.push_back(t);
    if (m.contains("provenance")) r.stage_options.emplace_back(name, m["provenance"].value("options", json::object()));
    for (const char* preview : {"costmap.png", "elevation.png", "classes.preview.png"}) {
      const fs::path p = dir / preview;
      if (!fs::exists(p, ec)) continue;
      r.maps.push_back({name + "/" + preview, png_bytes(thumbnail(io::read_image(p.string()), 720), p.string())});
    }
  }
  if (!any_map) r.missing["maps"] = "No grid/map.json (grid stage not run).";
  else if (r.maps.empty()) r.missing["maps"] = "The grid has no costmap.png, elevation.png or classes.preview.png.";
}

void gather_detect(eval::RunReport& r, const fs::path& run_dir) {
  const auto sides = sidecars(run_dir / "detect", "detection");
  if (sides.empty()) {
    r.missing["detections"] = "No detect/*.json (detect stage not run).";
    return;
  }
  std::vector<json> records;
  for (size_t i = 0; i < sides.size(); ++i) {
    const json& d = sides[i].second;
    records.push_back(d);
    if (!d.contains("tracks") || !d["tracks"].is_array()) continue;
    for (const auto& t : d["tracks"])
      if (t.contains("id") && t["id"].is_number_integer())
        r.tracks.push_back({int(i), t["id"].get<int>(), number(t, "range_m")});
  }
  r.detect_frames = int(sides.size());
  if (r.tracks.empty())
    r.missing["detections"] = "No tracks in the " + std::to_string(sides.size()) + " detect/ frames.";
  gather_single_record_stage(r, "detect", records);
}

// A path of eval/report.json: scripts/pipeline.sh runs noctua-evaluate from the run
// directory, so a relative one is relative to it (also when this report runs elsewhere).
std::string in_run(const fs::path& run_dir, const std::string& p) {
  std::error_code ec;
  if (fs::path(p).is_absolute() || fs::exists(p, ec)) return p;
  return (run_dir / p).string();
}

void gather_evaluation(eval::RunReport& r, const fs::path& run_dir, const ReportSettings& s) {
  const json& frames = r.evaluation["frames"];
  r.worst_metric = "bad_" + eval::threshold_key(s.bad_threshold);
  eval::RangeAccuracy acc = eval::make_range_accuracy(s.bins);
  std::vector<std::pair<double, const json*>> ranked;
  for (const auto& f : frames) {
    if (!f.contains("estimate") || !f.contains("gt")) continue;
    const double score = f.contains("metrics") ? number(f["metrics"], r.worst_metric.c_str()) : std::nan("");
    if (std::isfinite(score)) ranked.emplace_back(score, &f);
    try {
      const std::string est_path = in_run(run_dir, f["estimate"]), gt_path = in_run(run_dir, f["gt"]);
      const cv::Mat est = io::read_disparity(est_path);
      const cv::Mat gt = gt_like(gt_path, est_path, est.size());
      const auto side = io::read_sidecar(est_path);
      const auto cam = side ? camera_of(*side) : std::nullopt;
      if (!cam) {
        r.missing["accuracy"] += est_path + ": no camera model. ";
        continue;
      }
      if (gt.size() != est.size()) {
        r.missing["accuracy"] += est_path + ": size differs from the ground truth. ";
        continue;
      }
      eval::add_frame(acc, est, gt, *cam);
    } catch (const Error& e) {
      r.missing["accuracy"] += std::string(e.what()) + ". ";
    }
  }
  if (acc.n_total > 0) r.accuracy = acc;
  // Highest score first; ties by frame id so the choice is deterministic.
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : (*a.second)["id"] < (*b.second)["id"];
  });
  for (size_t k = 0; k < ranked.size() && int(k) < s.worst_frames; ++k) {
    const json& f = *ranked[k].second;
    eval::WorstFrame w{f.value("id", std::string()), ranked[k].first, {}, {}};
    try {
      const std::string est_path = in_run(run_dir, f["estimate"]);
      const cv::Mat est = io::read_disparity(est_path);
      double lo = 0, hi = 0;
      cv::minMaxIdx(est, &lo, &hi, nullptr, nullptr, finite_mask(est));
      const cv::Mat colour = viz::colorize_with_legend(est, 0, std::max(hi, 1.0), "px");
      w.estimate = {w.frame + " disparity", png_bytes(thumbnail(colour, s.thumbnail_width), est_path)};
      const cv::Mat gt = gt_like(in_run(run_dir, f["gt"]), est_path, est.size());
      if (gt.size() == est.size()) {
        cv::Mat err = eval::render_error_map(est, gt, cv::Mat(), s.bad_threshold);
        cv::cvtColor(err, err, cv::COLOR_BGR2RGB);
        w.error_map = {w.frame + " error map", png_bytes(thumbnail(err, s.thumbnail_width), est_path)};
      }
    } catch (const Error& e) {
      r.missing["worst"] += std::string(e.what()) + ". ";
    }
    r.worst.push_back(w);
  }
}

}  // namespace

eval::RunReport gather_run_report(const std::string& run_dir_s, const json& evaluation, const ReportSettings& s) {
  const fs::path run_dir(run_dir_s);
  eval::RunReport r;
  r.title = "Noctua run " + run_dir_s;
  const fs::path run_json = run_dir / "run.json";
  std::error_code ec;
  if (fs::exists(run_json, ec)) {
    r.run = io::read_json_file(run_json.string());
    // Reproducible mode (SOURCE_DATE_EPOCH): run.json's stage entries hold clock times,
    // durations, log paths and how the run was split (--shard, --threads, which runner),
    // so a local run and a fan-out of the same sequence would write different reports.
    // Only what names the run stays; the stages' options still come from the sidecars.
    if (app::reproducible() && r.run.is_object())
      for (const char* k : {"stages", "shard"}) r.run.erase(k);
    if (r.run.contains("preset") && r.run["preset"].is_string() && r.run.contains("sequence") &&
        r.run["sequence"].is_string())
      r.title = "Noctua run: " + r.run["preset"].get<std::string>() + " on " + r.run["sequence"].get<std::string>();
  } else {
    r.missing["config"] = "No run.json in " + run_dir_s + ": stage options from the sidecars only.";
  }
  const auto rect = sidecars(run_dir / "rect" / "left", "");
  if (!rect.empty()) {
    std::vector<json> records;
    for (const auto& [p, j] : rect) records.push_back(j);
    gather_single_record_stage(r, "rectify", records);
  }
  gather_disparities(r, run_dir, s);
  gather_grid(r, run_dir);
  gather_detect(r, run_dir);
  if (r.timings.empty()) r.missing["timings"] = "No stage outputs with sidecars in " + run_dir_s + ".";
  r.evaluation = evaluation;
  const fs::path report = run_dir / "eval" / "report.json";
  if (r.evaluation.is_null() && fs::exists(report, ec)) r.evaluation = io::read_json_file(report.string());
  if (r.evaluation.is_object() && r.evaluation.contains("frames") && r.evaluation["frames"].is_array()) {
    gather_evaluation(r, run_dir, s);
  } else {
    const std::string why = "No evaluation (no ground truth, or eval/report.json missing).";
    r.missing["accuracy"] = why;
    r.missing["worst"] = why;
  }
  return r;
}

}  // namespace noctua::evaluate
