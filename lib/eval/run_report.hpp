#pragma once
// The HTML report of one pipeline run (noctua-evaluate --report, run layout in
// docs/pipeline.md): one self-contained page (inline SVG plots from lib/viz,
// PNG images as data: URIs, inline CSS, no script, no external resource) with
// one <section id="..."> per part:
//   config      run.json and each stage's effective options (sidecar provenance)
//   timings     per stage: frames, median / p95 per-frame times, frames per second
//   density     disparity density per frame (plot), per series (raw, filtered)
//   ranges      range histograms in pixels per frame (normalised by frame count)
//   accuracy    empirical RMS depth error vs dz = z^2 dp / (f B), and the
//               noctua-evaluate accuracy table (aggregate and per frame)
//   filters     removal statistics summed over the filt/ sidecars
//   maps        grid previews (costmap, elevation, classes)
//   detections  track ids over frames and track distance over frames
//   worst       thumbnails of the frames with the highest bad-pixel score
// A part without data says why in the page (RunReport::missing) instead of
// being left out, so a reader sees what the run did not produce.
// Pure: data in, HTML string out; equal inputs give equal bytes.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/range_stats.hpp"
#include "eval/timing_summary.hpp"

namespace noctua::eval {

struct ReportImage {
  std::string caption;
  std::vector<std::uint8_t> png;  // PNG file bytes
};

struct StageTimings {
  std::string stage;          // "disparity", "filter", ...
  std::size_t frames = 0;     // frames with a sidecar
  double wall_seconds = 0;    // the stage's run time from run.json; <= 0 or NaN: unknown
  // Per-frame milliseconds by timing name ("total" from provenance.seconds, then
  // the sidecar's "timings" keys such as "read_ms"), in display order.
  std::vector<std::pair<std::string, TimingSummary>> per_frame_ms;
};

struct FrameValue {
  std::string frame;  // frame id
  double value = 0;
};

struct TrackPoint {
  int frame_index = 0;  // position of the frame in the detect/ sequence
  int track_id = 0;
  double range_m = 0;   // NaN when the track has no range
};

struct WorstFrame {
  std::string frame;
  double score = 0;   // the ranking metric's value (percent)
  ReportImage estimate, error_map;
};

struct FilterTotals {
  std::string filter;
  std::int64_t valid_in = 0, removed = 0, added = 0;
  std::int64_t frames = 0;
};

struct RunReport {
  std::string title;
  nlohmann::json run;  // run.json, null when there is none
  std::vector<std::pair<std::string, nlohmann::json>> stage_options;  // stage -> provenance.options
  std::vector<StageTimings> timings;
  std::vector<std::pair<std::string, std::vector<FrameValue>>> density;  // series -> density % per frame
  std::vector<std::pair<std::string, RangeHistogram>> histograms;        // series -> histogram
  std::optional<RangeAccuracy> accuracy;
  nlohmann::json evaluation;  // a noctua-evaluate report ({"aggregate", "frames"}), null when none
  std::vector<FilterTotals> filters;
  std::vector<ReportImage> maps;
  std::vector<TrackPoint> tracks;
  int detect_frames = 0;
  std::string worst_metric;  // the metric the worst frames are ranked by ("bad_2.0")
  std::vector<WorstFrame> worst;
  std::map<std::string, std::string> missing;  // section id -> why it has no (or partial) data
};

// The section ids above, in page order.
const std::vector<std::string>& report_section_ids();

std::string render_run_report(const RunReport& report);

}  // namespace noctua::eval
