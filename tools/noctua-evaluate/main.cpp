// noctua-evaluate: score disparities against ground truth (Middlebury and KITTI
// metrics), per frame and aggregated, with error maps and baseline regression.
#include <cstdio>
#include <functional>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <opencv2/imgproc.hpp>

#include "app/log.hpp"
#include "app/tool.hpp"
#include "core/parallel.hpp"
#include "core/version.hpp"
#include "eval/disparity_metrics.hpp"
#include "eval/error_map.hpp"
#include "eval/gt_level.hpp"
#include "eval/regression.hpp"
#include "eval/removal_scores.hpp"
#include "io/atomic_file.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"
#include "run_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

std::vector<std::string> tolerance_specs(const OptionSet& o) {
  std::vector<std::string> specs;
  std::stringstream ss(o.get_string("tolerance"));
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) specs.push_back(t);
  return specs;
}

void declare(app::Tool& tool) {
  tool.io_option("estimate", "Estimated disparity (encoding from its sidecar)");
  tool.io_option("gt", "Ground-truth disparity");
  tool.io_option("mask", "Evaluation mask image (pixels equal to mask_value are scored)");
  tool.io_option("manifest", "Ground-truth manifest (e.g. ../shared/datasets/manifest.json)");
  tool.io_option("estimates", "Directory of estimates named <id>.exr|.pfm|.png (with --manifest)");
  tool.io_option("output", "Write the JSON report here instead of stdout");
  tool.io_option("error-maps", "Directory for one error-map PNG per frame");
  tool.io_option("baseline", "Baseline report JSON: exit 1 when a metric is worse beyond its tolerance");
  tool.io_option("run", "Run directory (docs/pipeline.md layout) that --report describes");
  tool.io_option("report", "Write the run's self-contained HTML report here (needs --run)");
  tool.positionals({"estimate", "gt"}, "ESTIMATE GT");
  auto opt = [&](OptionSpec s) { tool.options().declare(std::move(s)); };
  opt({"gt_encoding", OptionType::kString, "", "",
       "Ground-truth encoding: float, kitti16 or png:DIVISOR (default: its sidecar, the manifest, or float files)"});
  opt({"mask_value", OptionType::kInt, 255, "", "Mask value that marks evaluated pixels (Middlebury masks: 255)", 0.0, 65535.0});
  opt({"mask_rule", OptionType::kString, "equals", "",
       "Which mask pixels are scored: equal to mask_value, or any nonzero (e.g. a KITTI disp_noc image as mask)",
       std::nullopt, std::nullopt, {"equals", "nonzero"}});
  opt({"region", OptionType::kString, "nonocc", "",
       "Manifest mask scored for the aggregate (frames without it use GT > 0)", std::nullopt, std::nullopt,
       {"nonocc", "all", "disc"}});
  opt({"bad_threshold", OptionType::kDouble, 2.0, "px", "Error shown as bad in error maps", 0.0, 1000.0});
  opt({"removals", OptionType::kBool, false, "",
       "Also score what noctua-filter removed (<estimate>.removed.png/.removed.exr beside each estimate)"});
  opt({"gt_reduce", OptionType::kString, "strict", "",
       "Estimate of a coarser level than the ground truth (sidecars' camera.level): 2x2 blocks of GT per level, "
       "disparity halved; strict: a block with any invalid pixel is invalid; mean: mean of its valid pixels; "
       "off: sizes must match", std::nullopt, std::nullopt, {"strict", "mean", "off"}});
  opt({"estimate_level", OptionType::kInt, -1, "",
       "Pyramid level of the estimates (-1: their sidecar's camera.level, 0 without one)", -1.0, 16.0});
  opt({"label", OptionType::kString, "", "", "Name prefixed to the summary rows of the stderr table (e.g. the matcher)"});
  opt({"tolerance", OptionType::kString, "", "",
       "Comma-separated METRIC=VALUE regression tolerances (default: every shared metric, 0)"});
  opt({"report_range_min_m", OptionType::kDouble, 0.0, "m", "Report: nearest range of the range histograms", 0.0, 1e6});
  opt({"report_range_max_m", OptionType::kDouble, 80.0, "m", "Report: farthest range of the range histograms", 0.0, 1e6});
  opt({"report_range_bins", OptionType::kInt, 40, "", "Report: bins of the range histograms and accuracy plot", 1.0, 10000.0});
  opt({"report_worst_frames", OptionType::kInt, 4, "", "Report: thumbnails of this many worst frames (by bad_<bad_threshold>)",
       0.0, 1000.0});
  tool.validator([](const OptionSet& o) {
    std::vector<std::string> v;
    auto check = [&](const std::function<void()>& f) {
      try {
        f();
      } catch (const Error& e) {
        v.push_back(e.what());
      }
    };
    if (!o.get_string("gt_encoding").empty())
      check([&] { io::DisparityEncoding::parse(o.get_string("gt_encoding"), "gt_encoding"); });
    check([&] { eval::parse_tolerances(tolerance_specs(o)); });
    if (o.get_double("report_range_max_m") <= o.get_double("report_range_min_m"))
      v.push_back("report_range_max_m = " + std::to_string(o.get_double("report_range_max_m")) +
                  ": must be > report_range_min_m");
    return v;
  });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    bool pair = !o.get_string("estimate").empty() || !o.get_string("gt").empty();
    bool manifest = !o.get_string("manifest").empty();
    const bool report = !o.get_string("report").empty();
    // A report alone describes the run directory (its eval/report.json when there is one).
    if (pair == manifest && !(report && !pair))
      v.push_back("give either ESTIMATE GT or --manifest with --estimates");
    if (report && o.get_string("run").empty()) v.push_back("report = " + o.get_string("report") + ": needs --run OUTDIR");
    if (!report && !o.get_string("run").empty()) v.push_back("run = " + o.get_string("run") + ": only used with --report");
    if (report && !o.get_string("run").empty() && !std::filesystem::is_directory(o.get_string("run")))
      v.push_back("run = " + o.get_string("run") + ": not a directory");
    if (pair && (o.get_string("estimate").empty() || o.get_string("gt").empty()))
      v.push_back("ESTIMATE and GT go together");
    if (manifest && o.get_string("estimates").empty()) v.push_back("estimates = \"\": --manifest needs --estimates DIR");
    if (!o.get_string("tolerance").empty() && o.get_string("baseline").empty())
      v.push_back("tolerance = " + o.get_string("tolerance") + ": needs --baseline");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-evaluate disp/aloe.exr aloeGT.png --gt_encoding png:1 --error-maps err/\n"
      "  noctua-evaluate --manifest ../shared/datasets/manifest.json --estimates disp/ --output report.json\n"
      "  noctua-evaluate --manifest m.json --estimates disp/ --baseline tests/baselines/sgbm.json "
      "--tolerance totbad_2.0=0.1\n"
      "  noctua-evaluate --manifest m.json --estimates run/filt --output run/eval/report.json "
      "--run run --report run/eval/report.html\n"
      "  noctua-evaluate --run run --report report.html   (a run without ground truth)\n");
}

struct Item {
  io::Frame frame;
  std::string estimate;
  std::string family;
};

struct Scored {
  json entry;  // {"id", "family", "estimate", "gt", "region", "metrics", "regions", "removals"}
  eval::FrameMetrics primary;
  std::map<std::string, eval::RemovalCounts> removals;  // by filter name
  eval::RemovalCounts remaining;                         // what the filters kept
  bool ok = false;
  std::string error;
  ExitCode code = ExitCode::kRuntime;
};

cv::Mat read_mask(const std::string& path, int value, bool nonzero, const cv::Size& size) {
  cv::Mat m = io::read_image(path);
  if (m.channels() != 1) throw_usage("", path, "", "", "a mask must have one channel");
  if (m.size() != size)
    throw_usage("", path, "", "", "mask size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                      " differs from the ground truth");
  cv::Mat m32;
  m.convertTo(m32, CV_32F);
  cv::Mat out = nonzero ? (m32 != 0.0f) : (m32 == static_cast<float>(value));
  return out;
}

std::string find_estimate(const std::string& dir, const std::string& id) {
  for (const char* ext : {".exr", ".pfm", ".png", ".tif"}) {
    std::string p = (fs::path(dir) / (id + ext)).string();
    if (io::file_exists(p)) return p;
  }
  throw_runtime("", (fs::path(dir) / id).string() + ".exr", "no estimate for frame " + id);
}

// The pyramid level in a file's sidecar (camera.level); `given` >= 0 overrides it.
int sidecar_level(const std::string& file, int given) {
  if (given >= 0) return given;
  const auto side = io::read_sidecar(file);
  if (!side || !side->contains("camera") || !(*side)["camera"].contains("level")) return 0;
  return io::checked_level((*side)["camera"]["level"], io::sidecar_path(file), "camera.level");
}

Scored score(const Item& it, const OptionSet& o) {
  Scored s;
  const io::Frame& f = it.frame;
  std::optional<io::DisparityEncoding> gt_enc;
  if (!o.get_string("gt_encoding").empty())
    gt_enc = io::DisparityEncoding::parse(o.get_string("gt_encoding"), "gt_encoding");
  else if (!f.gt_encoding.is_null())
    gt_enc = io::DisparityEncoding::from_json(f.gt_encoding, f.gt);
  cv::Mat gt = io::read_disparity(f.gt, gt_enc);
  const cv::Size full_size = gt.size();
  cv::Mat est = io::read_disparity(it.estimate);
  // A level-L estimate is scored on ground truth reduced to level L (only when
  // the sizes differ: ground truth already at that level has no level in a
  // bare file's missing sidecar).
  const int levels = o.get_string("gt_reduce") == "off" || est.size() == gt.size()
                         ? 0
                         : sidecar_level(it.estimate, o.get_int("estimate_level")) - sidecar_level(f.gt, -1);
  if (levels > 0) gt = eval::reduce_ground_truth(gt, levels, o.get_string("gt_reduce"));
  if (est.size() != gt.size())
    throw_usage("", it.estimate, "", "",
                "size " + std::to_string(est.cols) + "x" + std::to_string(est.rows) + " differs from ground truth " +
                    f.gt + " (" + std::to_string(gt.cols) + "x" + std::to_string(gt.rows) + ")");
  eval::MetricsOptions mo;
  std::string region = o.get_string("region");
  int mask_value = o.get_int("mask_value");
  cv::Mat primary_mask;
  std::string used = "gt>0";
  s.entry = {{"id", f.id}, {"family", it.family}, {"estimate", it.estimate}, {"gt", f.gt}};
  if (levels > 0) s.entry["gt_reduced"] = {{"levels", levels}, {"rule", o.get_string("gt_reduce")}};
  json regions = json::object();
  for (const auto& [name, path] : f.masks) {
    cv::Mat mask = read_mask(path, mask_value, o.get_string("mask_rule") == "nonzero", full_size);
    if (levels > 0) mask = eval::reduce_mask(mask, levels);
    regions[name] = eval::compute_metrics(est, gt, mask, mo);
    if (name == region) primary_mask = mask, used = name;
  }
  s.primary = eval::compute_metrics(est, gt, primary_mask, mo);
  s.entry["region"] = used;
  s.entry["metrics"] = s.primary;
  if (o.get_bool("removals")) {
    const std::string base = (fs::path(it.estimate).parent_path() / fs::path(it.estimate).stem()).string();
    const std::string lpath = base + ".removed.png", vpath = base + ".removed.exr";
    if (!io::file_exists(lpath)) throw_usage("", lpath, "removals", "true", "no removal labels beside the estimate");
    const json lside = io::read_sidecar(lpath).value_or(json::object());
    if (!lside.contains("labels") || !lside["labels"].is_object())
      throw_usage("", io::sidecar_path(lpath), "labels", "missing", "needs the filter name of each label");
    const auto counts = eval::score_removals(io::read_image(lpath), io::read_image(vpath), gt, primary_mask,
                                             o.get_double("bad_threshold"));
    for (const auto& [k, name] : lside["labels"].items()) {
      const auto c = counts.find(std::stoi(k));
      s.removals[name.get<std::string>()] = c == counts.end() ? eval::RemovalCounts{} : c->second;
    }
    s.remaining = eval::classify_remaining(est, gt, primary_mask, o.get_double("bad_threshold"));
    s.entry["removals"] = s.removals;
    s.entry["remaining"] = s.remaining;
  }
  if (!regions.empty()) s.entry["regions"] = regions;
  if (!o.get_string("error-maps").empty()) {
    std::string out = (fs::path(o.get_string("error-maps")) / (f.id + ".png")).string();
    cv::Mat map = eval::render_error_map(est, gt, primary_mask, o.get_double("bad_threshold"));
    cv::cvtColor(map, map, cv::COLOR_BGR2RGB);
    io::write_image(out, map);
    io::write_sidecar(out, {{"kind", "error_map"}, {"frame", f.id}, {"estimate", it.estimate}, {"gt", f.gt},
                            {"region", used}, {"bad_threshold_px", o.get_double("bad_threshold")}});
  }
  s.ok = true;
  return s;
}

void print_table(const std::vector<Scored>& rows, const json& report, const std::string& label) {
  const json& agg = report["aggregate"];
  auto num = [](const json& m, const char* k) {
    return m.contains(k) && m[k].is_number() ? m[k].get<double>() : std::nan("");
  };
  std::fprintf(stderr, "%-32s %8s %8s %8s %8s %8s %8s %8s %8s\n", "frame", "bad-1", "bad-2", "bad-4", "invalid",
               "totbad-2", "avgerr", "D1-all", "density");
  auto line = [&](const std::string& id, const json& m) {
    std::fprintf(stderr, "%-32s %8.2f %8.2f %8.2f %8.2f %8.2f %8.3f %8.2f %8.2f\n", id.c_str(), num(m, "bad_1.0"),
                 num(m, "bad_2.0"), num(m, "bad_4.0"), num(m, "invalid"), num(m, "totbad_2.0"), num(m, "avgerr"),
                 num(m, "d1_all"), num(m, "density"));
  };
  for (const auto& r : rows)
    if (r.ok) line(r.entry["id"].get<std::string>(), r.entry["metrics"]);
  const std::string prefix = label.empty() ? "" : label + " ";
  if (report.contains("by_family"))
    for (auto& [family, a] : report["by_family"].items())
      line(prefix + family + " (" + std::to_string(a.value("n_frames", 0)) + ")", a);
  line(prefix + "mean (" + std::to_string(agg.value("n_frames", 0)) + " frames)", agg);
}

// An earlier output of noctua-evaluate that this run replaces: a report or an error
// map (by its sidecar), a JSON report, or the sidecar of one of them.
bool earlier_output(const std::string& path) {
  try {
    const auto side = io::read_sidecar(path);
    if (side && (side->value("kind", "") == "run_report" || side->value("kind", "") == "error_map")) return true;
    if (fs::path(path).extension() != ".json" || !io::file_exists(path)) return false;
    const json j = io::read_json_file(path);
    return j.value("tool", "") == "noctua-evaluate" || earlier_output(path.substr(0, path.size() - 5));
  } catch (const Error&) {
    return false;
  }
}

// --run: every file of the run directory is an input of the report, except the
// earlier outputs this run replaces.
void add_run_inputs(const OptionSet& o, app::IoPlan& plan) {
  const std::string run = o.get_string("run");
  if (run.empty()) return;
  plan.inputs.push_back(run);
  std::error_code ec;
  std::set<std::string> replaced;
  for (const auto& out : plan.outputs)
    for (const std::string& f : {out, io::sidecar_path(out)})
      if (earlier_output(f)) replaced.insert(fs::weakly_canonical(f, ec).string());
  for (auto it = fs::recursive_directory_iterator(run, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec) && !replaced.count(fs::weakly_canonical(it->path(), ec).string()))
      plan.inputs.push_back(it->path().string());
}

app::IoPlan report_plan(const OptionSet& o) {
  app::IoPlan plan;
  if (!o.get_string("report").empty()) plan.outputs.push_back(o.get_string("report"));
  add_run_inputs(o, plan);
  return plan;
}

// Every file the scoring reads (the estimates found as score() will find them)
// and writes, for Tool::check_io.
app::IoPlan evaluation_plan(const OptionSet& o, const std::vector<Item>& items, const std::vector<size_t>& selected) {
  app::IoPlan plan;
  for (const char* key : {"manifest", "estimates", "baseline"})
    if (!o.get_string(key).empty()) plan.inputs.push_back(o.get_string(key));
  for (const Item& it : items) {
    plan.inputs.push_back(it.frame.gt);
    for (const auto& [name, path] : it.frame.masks) plan.inputs.push_back(path);
    const std::string base = it.estimate.empty()
                                 ? (fs::path(o.get_string("estimates")) / it.frame.id).string()
                                 : (fs::path(it.estimate).parent_path() / fs::path(it.estimate).stem()).string();
    if (!it.estimate.empty()) plan.inputs.push_back(it.estimate);
    else
      for (const char* ext : {".exr", ".pfm", ".png", ".tif"}) plan.inputs.push_back(base + ext);
    if (o.get_bool("removals")) plan.inputs.push_back(base + ".removed.png"), plan.inputs.push_back(base + ".removed.exr");
  }
  for (const char* key : {"output", "report"})
    if (!o.get_string(key).empty()) plan.outputs.push_back(o.get_string(key));
  if (const std::string maps = o.get_string("error-maps"); !maps.empty()) {
    plan.output_dirs.push_back(maps);
    for (size_t i : selected) plan.outputs.push_back((fs::path(maps) / (items[i].frame.id + ".png")).string());
  }
  add_run_inputs(o, plan);
  return plan;
}

// The HTML report of --run, with `evaluation` (this invocation's scores, or null).
int write_report(app::Tool& tool, const json& evaluation) {
  const OptionSet& o = tool.options();
  evaluate::ReportSettings s;
  s.bins = {o.get_double("report_range_min_m"), o.get_double("report_range_max_m"), o.get_int("report_range_bins")};
  s.worst_frames = o.get_int("report_worst_frames");
  s.bad_threshold = o.get_double("bad_threshold");
  const eval::RunReport r = evaluate::gather_run_report(o.get_string("run"), evaluation, s);
  io::write_text_atomic(o.get_string("report"), eval::render_run_report(r));
  io::write_sidecar(o.get_string("report"), {{"kind", "run_report"}, {"run", o.get_string("run")},
                                             {"sections", eval::report_section_ids()}, {"missing", r.missing},
                                             {"tool", tool.name()}, {"version", kVersion}, {"git", kGitRevision},
                                             {"options", o.output_options_json()}});
  tool.log().info("report " + o.get_string("report"));
  return 0;
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-evaluate", "Score disparity maps against ground truth");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  if (o.get_string("manifest").empty() && o.get_string("estimate").empty()) {
    tool.check_io(report_plan(o));
    return write_report(tool, json());
  }

  // A missing baseline fails before any work, and is never created implicitly.
  if (!o.get_string("baseline").empty() && !io::file_exists(o.get_string("baseline")))
    throw Error(ExitCode::kRuntime, "noctua-evaluate: " + o.get_string("baseline") +
                                        ": baseline missing (write one with --output from a trusted run)");
  std::vector<Item> items;
  if (!o.get_string("manifest").empty()) {
    json raw = io::read_json_file(o.get_string("manifest"));
    io::Sequence seq = io::read_manifest(o.get_string("manifest"));
    const json& list = raw.contains("frames") ? raw["frames"] : raw["pairs"];
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      if (seq.frames[i].gt.empty())
        throw_usage("noctua-evaluate", o.get_string("manifest"), "gt", seq.frames[i].id, "frame has no ground truth");
      items.push_back({seq.frames[i], "", list[i].value("family", std::string())});
    }
  } else {
    io::Frame f;
    f.id = fs::path(o.get_string("estimate")).stem().string();
    f.gt = o.get_string("gt");
    if (!o.get_string("mask").empty()) f.masks[o.get_string("region")] = o.get_string("mask");
    items.push_back({f, o.get_string("estimate"), ""});
  }
  app::Shard shard = tool.shard();
  std::vector<size_t> selected;
  for (size_t i = 0; i < items.size(); ++i)
    if (shard.selects(i)) selected.push_back(i);
  tool.check_io(evaluation_plan(o, items, selected));

  std::vector<Scored> rows(selected.size());
  run_with_threads(tool.threads(), [&] {
    parallel_for_each_index(selected.size(), [&](size_t k) {
      Item it = items[selected[k]];
      try {
        if (it.estimate.empty()) it.estimate = find_estimate(o.get_string("estimates"), it.frame.id);
        rows[k] = score(it, o);
      } catch (const Error& e) {
        rows[k].entry = {{"id", it.frame.id}};
        rows[k].error = e.what();
        rows[k].code = e.code();
      } catch (const std::exception& e) {
        rows[k].entry = {{"id", it.frame.id}};
        rows[k].error = e.what();
      }
    });
  });

  // One pair behaves like one command: its error is the tool's error.
  if (rows.size() == 1 && !rows[0].ok) throw Error(rows[0].code, rows[0].error);
  std::vector<eval::FrameMetrics> ok;
  json frames = json::array(), failed = json::array();
  std::map<std::string, std::vector<eval::FrameMetrics>> by_family;
  for (const auto& r : rows) {
    if (!r.ok) {
      failed.push_back({{"id", r.entry["id"]}, {"error", r.error}});
      tool.log().error("frame " + r.entry["id"].get<std::string>() + ": " + r.error);
      continue;
    }
    ok.push_back(r.primary);
    frames.push_back(r.entry);
    if (!r.entry["family"].get<std::string>().empty()) by_family[r.entry["family"]].push_back(r.primary);
  }
  if (ok.empty()) throw Error(ExitCode::kRuntime, "noctua-evaluate: no frame could be scored");
  json report{{"tool", tool.name()}, {"version", kVersion}, {"git", kGitRevision},
              {"options", o.output_options_json()}, {"region", o.get_string("region")},
              {"frames", frames}, {"failed", failed}, {"aggregate", eval::aggregate(ok)}};
  if (by_family.size() > 1)
    for (const auto& [fam, list] : by_family) report["by_family"][fam] = eval::aggregate(list);
  print_table(rows, report, o.get_string("label"));
  if (o.get_bool("removals")) {
    // Shares are of what the chain's input held: the remaining plus every filter's removals.
    std::map<std::string, eval::RemovalCounts> total;
    eval::RemovalCounts kept, input;
    auto add = [](eval::RemovalCounts& t, const eval::RemovalCounts& c) {
      t.removed += c.removed, t.scored += c.scored, t.wrong += c.wrong, t.right += c.right, t.behind += c.behind;
    };
    for (const auto& r : rows) {
      if (!r.ok) continue;
      add(kept, r.remaining), add(input, r.remaining);
      for (const auto& [name, c] : r.removals) add(total[name], c), add(input, c);
    }
    auto share = [](std::int64_t part, std::int64_t all) { return all ? 100.0 * double(part) / double(all) : 0.0; };
    json rj = json::object();
    std::fprintf(stderr, "%-16s %10s %10s %10s %10s %10s %12s %12s\n", "filter", "removed", "scored", "wrong",
                 "right", "precision", "behind_rm%", "right_rm%");
    for (const auto& [name, c] : total) {
      rj[name] = c;
      rj[name]["behind_removed_percent"] = share(c.behind, input.behind);
      rj[name]["right_removed_percent"] = share(c.right, input.right);
      std::fprintf(stderr, "%-16s %10lld %10lld %10lld %10lld %9.1f%% %11.1f%% %11.1f%%\n", name.c_str(),
                   (long long)c.removed, (long long)c.scored, (long long)c.wrong, (long long)c.right,
                   c.precision(), share(c.behind, input.behind), share(c.right, input.right));
    }
    report["removals"] = rj;
    report["removals_input"] = input;  // valid estimates with GT before the chain
    report["removals_kept"] = kept;
  }

  int code = failed.empty() ? 0 : static_cast<int>(ExitCode::kSomeFramesFailed);
  if (!o.get_string("baseline").empty()) {
    const std::string& base = o.get_string("baseline");
    auto result = eval::check_regression(report, io::read_json_file(base), eval::parse_tolerances(tolerance_specs(o)), base);
    for (const auto& l : result.lines) tool.log().info("regression: " + l);
    report["regression"] = {{"baseline", base}, {"passed", result.passed}, {"failures", result.failures}};
    if (!result.passed) {
      for (const auto& f : result.failures) tool.log().error("regression: " + f);
      code = static_cast<int>(ExitCode::kRuntime);
    }
  }
  if (o.get_string("output").empty()) std::cout << report.dump(2) << "\n";
  else io::write_json_atomic(o.get_string("output"), report);
  if (!o.get_string("report").empty()) write_report(tool, report);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-evaluate", [&] { return run(argc, argv); });
}
