#include "eval/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "eval/html_doc.hpp"
#include "viz/svg_plot.hpp"

namespace noctua::eval {
namespace {

using nlohmann::json;

const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;max-width:1200px;color:#222}"
    "h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #aaa;margin-top:1.6em}"
    "table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}"
    "th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}"
    "td:first-child,th:first-child{text-align:left}"
    "pre{background:#f6f6f6;padding:0.5em;font-size:0.8em;max-height:24em;overflow:auto}"
    ".missing{color:#a33;font-style:italic}figure{display:inline-block;margin:0.3em}"
    "figcaption{font-size:0.8em;text-align:center}svg{max-width:100%;height:auto}";

std::string missing_note(const RunReport& r, const std::string& id) {
  const auto it = r.missing.find(id);
  return it == r.missing.end() ? std::string() : html_missing(it->second);
}

std::string figure(const ReportImage& img, int width) {
  return "<figure>" + html_png(img.png, img.caption, width) + "<figcaption>" + html_escape(img.caption) +
         "</figcaption></figure>\n";
}

std::string config_section(const RunReport& r) {
  std::string s;
  if (!r.run.is_null()) s += "<h3>run.json</h3>\n" + html_pre(r.run.dump(2));
  for (const auto& [stage, options] : r.stage_options)
    // Collapsed: a stage's options run to pages, the reader opens the one of interest.
    s += "<details><summary>" + html_escape(stage) + " options</summary>\n" + html_pre(options.dump(2)) +
         "</details>\n";
  return s;
}

std::string timings_section(const RunReport& r) {
  if (r.timings.empty()) return "";
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : r.timings) {
    double median_total = std::nan("");
    for (const auto& [name, s] : t.per_frame_ms)
      if (name == "total") median_total = s.median;
    const double fps = frames_per_second(t.frames, t.wall_seconds, median_total);
    const bool wall = std::isfinite(t.wall_seconds) && t.wall_seconds > 0;
    for (size_t k = 0; k < std::max<size_t>(t.per_frame_ms.size(), 1); ++k) {
      std::vector<std::string> row{k ? "" : t.stage, k ? "" : std::to_string(t.frames),
                                   k ? "" : (wall ? format_number(t.wall_seconds, 2) : "-"),
                                   k ? "" : format_number(fps, 1)};
      if (k < t.per_frame_ms.size()) {
        const auto& [name, s] = t.per_frame_ms[k];
        row.insert(row.end(), {name, format_number(s.median, 1), format_number(s.p95, 1)});
      }
      rows.push_back(row);
    }
  }
  return html_table({"stage", "frames", "wall s", "frames/s", "timing", "median ms/frame", "p95 ms/frame"}, rows) +
         "<p>frames/s: frames over the stage's wall time in run.json (threads included) when known, "
         "else 1000 / median per-frame total.</p>\n";
}

std::string density_section(const RunReport& r) {
  viz::LinePlot p{"Disparity density per frame", "frame index", "valid pixels [%]", {}, {}};
  for (const auto& [label, values] : r.density) {
    viz::PlotSeries s{label, {}, false, values.size() < 2};
    for (size_t i = 0; i < values.size(); ++i) s.points.emplace_back(double(i), values[i].value);
    p.series.push_back(s);
  }
  bool any = false;
  for (const auto& s : p.series) any = any || !s.points.empty();
  return any ? inline_svg(viz::render_svg(p, 760, 360)) : "";
}

std::string ranges_section(const RunReport& r) {
  viz::LinePlot p{"Range histogram (normalised by frame count)", "range [m]", "pixels per frame per bin", {}, {}};
  std::vector<std::vector<std::string>> rows;
  for (const auto& [label, h] : r.histograms) {
    if (h.frames == 0) continue;
    viz::PlotSeries s{label, {}, false, false};
    const auto pf = h.per_frame();
    const double w = (h.bins.max_m - h.bins.min_m) / h.bins.bins;
    // Steps (both bin edges at the bin's value) so the curve reads as a histogram.
    for (int i = 0; i < h.bins.bins; ++i) {
      s.points.emplace_back(h.bins.min_m + i * w, pf[i]);
      s.points.emplace_back(h.bins.min_m + (i + 1) * w, pf[i]);
    }
    p.series.push_back(s);
    std::int64_t inside = 0;
    for (auto c : h.counts) inside += c;
    rows.push_back({label, std::to_string(h.frames), format_number(double(inside) / h.frames, 0),
                    format_number(double(h.outside) / h.frames, 0)});
  }
  if (p.series.empty()) return "";
  const auto& b = r.histograms.front().second.bins;
  return inline_svg(viz::render_svg(p, 760, 360)) +
         html_table({"series", "frames", "pixels/frame in " + format_number(b.min_m, 0) + ".." +
                                             format_number(b.max_m, 0) + " m",
                     "pixels/frame outside"},
                    rows);
}

std::string accuracy_section(const RunReport& r) {
  std::string s;
  if (r.accuracy && r.accuracy->n_total > 0) {
    const RangeAccuracy& a = *r.accuracy;
    viz::PlotSeries emp{"measured RMS dz", {}, false, true}, theo{"dz = z^2 dp / (f B)", {}, true, false};
    std::vector<std::vector<std::string>> rows;
    for (int i = 0; i < a.bins.bins; ++i) {
      if (a.n[i] == 0) continue;
      emp.points.emplace_back(a.bins.centre(i), a.empirical_dz(i));
      theo.points.emplace_back(a.bins.centre(i), a.theoretical_dz(i));
      rows.push_back({format_number(a.bins.centre(i), 1), std::to_string(a.n[i]), format_number(a.empirical_dz(i), 3),
                      format_number(a.theoretical_dz(i), 3)});
    }
    viz::LinePlot p{"Range accuracy: measured vs theoretical", "ground-truth range [m]", "depth error [m]",
                    {emp, theo}, {}};
    s += "<p>dp = " + format_number(a.disparity_rms_px(), 3) + " px (RMS disparity error over " +
         std::to_string(a.n_total) + " pixels), f = " + format_number(a.focal_px, 1) + " px, B = " +
         format_number(a.baseline_m, 3) + " m.</p>\n" + inline_svg(viz::render_svg(p, 760, 400)) +
         html_table({"range [m]", "pixels", "measured RMS dz [m]", "theoretical dz [m]"}, rows);
  }
  if (r.evaluation.is_object() && r.evaluation.contains("aggregate")) {
    const std::vector<std::string> keys{"bad_1.0", "bad_2.0", "bad_4.0", "invalid", "totbad_2.0", "avgerr",
                                        "rms",     "d1_all",  "density"};
    auto cell = [](const json& m, const std::string& k) {
      return m.contains(k) && m[k].is_number() ? format_number(m[k].get<double>(), 3) : std::string("-");
    };
    std::vector<std::string> header{"frame"};
    header.insert(header.end(), keys.begin(), keys.end());
    std::vector<std::vector<std::string>> rows;
    auto add = [&](const std::string& name, const json& m) {
      std::vector<std::string> row{name};
      for (const auto& k : keys) row.push_back(cell(m, k));
      rows.push_back(row);
    };
    const json& agg = r.evaluation["aggregate"];
    add("mean (" + std::to_string(agg.value("n_frames", 0)) + " frames)", agg);
    if (r.evaluation.contains("frames"))
      for (const auto& f : r.evaluation["frames"])
        if (f.contains("metrics")) add(f.value("id", std::string()), f["metrics"]);
    s += "<h3>Accuracy (region " + html_escape(r.evaluation.value("region", std::string("?"))) +
         "; rates in %, errors in px)</h3>\n" + html_table(header, rows);
  }
  return s;
}

std::string filters_section(const RunReport& r) {
  if (r.filters.empty()) return "";
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : r.filters) {
    const double share = f.valid_in ? 100.0 * double(f.removed) / double(f.valid_in) : std::nan("");
    rows.push_back({f.filter, std::to_string(f.frames), std::to_string(f.valid_in), std::to_string(f.removed),
                    format_number(share, 2), std::to_string(f.added)});
  }
  return html_table({"filter", "frames", "valid in", "removed", "removed % of valid in", "added"}, rows);
}

std::string maps_section(const RunReport& r) {
  std::string s;
  for (const auto& m : r.maps) s += figure(m, 360);
  return s;
}

std::string detections_section(const RunReport& r) {
  if (r.tracks.empty()) return "";
  std::map<int, std::vector<const TrackPoint*>> by_id;
  for (const auto& t : r.tracks) by_id[t.track_id].push_back(&t);
  viz::LinePlot ids{"Track ids over frames", "frame index", "track id", {}, {}};
  viz::LinePlot dist{"Track distance over frames", "frame index", "range [m]", {}, {}};
  std::vector<std::vector<std::string>> rows;
  for (const auto& [id, pts] : by_id) {
    viz::PlotSeries a{"track " + std::to_string(id), {}, false, true}, d{"track " + std::to_string(id), {}, false,
                                                                          pts.size() < 2};
    double lo = INFINITY;
    for (const auto* p : pts) {
      a.points.emplace_back(p->frame_index, id);
      if (std::isfinite(p->range_m)) d.points.emplace_back(p->frame_index, p->range_m), lo = std::min(lo, p->range_m);
    }
    ids.series.push_back(a);
    dist.series.push_back(d);
    rows.push_back({std::to_string(id), std::to_string(pts.front()->frame_index),
                    std::to_string(pts.back()->frame_index), std::to_string(pts.size()), format_number(lo, 2)});
  }
  // The legend lists every series: beyond a dozen tracks it would cover the plot.
  if (by_id.size() > 12)
    for (auto* p : {&ids, &dist})
      for (auto& s : p->series) s.label.clear();
  return "<p>" + std::to_string(r.detect_frames) + " frames, " + std::to_string(by_id.size()) + " tracks.</p>\n" +
         inline_svg(viz::render_svg(ids, 760, 320)) + inline_svg(viz::render_svg(dist, 760, 360)) +
         html_table({"track", "first frame", "last frame", "frames", "nearest [m]"}, rows);
}

std::string worst_section(const RunReport& r) {
  std::string s;
  for (const auto& w : r.worst) {
    s += "<div><h3>" + html_escape(w.frame) + ": " + html_escape(r.worst_metric) + " = " +
         format_number(w.score, 2) + " %</h3>\n";
    if (!w.estimate.png.empty()) s += figure(w.estimate, 400);
    if (!w.error_map.png.empty()) s += figure(w.error_map, 400);
    s += "</div>\n";
  }
  return s;
}

}  // namespace

const std::vector<std::string>& report_section_ids() {
  static const std::vector<std::string> ids{"config", "timings", "density", "ranges",    "accuracy",
                                            "filters", "maps",   "detections", "worst"};
  return ids;
}

std::string render_run_report(const RunReport& r) {
  const std::vector<std::pair<std::string, std::string>> titles{
      {"config", "Configuration"},        {"timings", "Stage timings"},
      {"density", "Disparity density"},   {"ranges", "Range histograms"},
      {"accuracy", "Accuracy"},           {"filters", "Filter removal statistics"},
      {"maps", "Map previews"},           {"detections", "Detection tracks"},
      {"worst", "Worst frames"}};
  const std::map<std::string, std::string> body{
      {"config", config_section(r)},     {"timings", timings_section(r)},   {"density", density_section(r)},
      {"ranges", ranges_section(r)},     {"accuracy", accuracy_section(r)}, {"filters", filters_section(r)},
      {"maps", maps_section(r)},         {"detections", detections_section(r)}, {"worst", worst_section(r)}};
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                    html_escape(r.title) + "</title>\n<style>" + kStyle + "</style></head>\n<body>\n<h1>" +
                    html_escape(r.title) + "</h1>\n<nav>";
  for (const auto& [id, title] : titles) out += "<a href=\"#" + id + "\">" + html_escape(title) + "</a> ";
  out += "</nav>\n";
  for (const auto& [id, title] : titles) {
    const std::string& b = body.at(id);
    std::string note = missing_note(r, id);
    // A section with nothing to show always says so, even when the caller gave no reason.
    if (b.empty() && note.empty()) note = html_missing("no data");
    out += "<section id=\"" + id + "\">\n<h2>" + html_escape(title) + "</h2>\n" + note + b + "</section>\n";
  }
  return out + "</body></html>\n";
}

}  // namespace noctua::eval
