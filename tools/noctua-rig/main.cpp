// noctua-rig: stereo rig design. From a rig description (one or more pairs) it
// prints field of view, range fields, depth discretisation, range accuracy over
// depth, where a depth-accuracy requirement holds, how the pairs of a multifocal
// rig hand over, and stopping distance over speed and slope against each pair's
// detection range; with --out it writes the same as JSON plus two SVG plots.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "app/log.hpp"
#include "app/provenance.hpp"
#include "app/tool.hpp"
#include "io/atomic_file.hpp"
#include "io/json_file.hpp"
#include "rig/rig_analysis.hpp"
#include "rig/rig_plots.hpp"
#include "rig/rig_tables.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace noctua;

namespace {

constexpr const char* kReport = "rig.json";
constexpr const char* kAccuracyPlot = "range_accuracy.svg";
constexpr const char* kStoppingPlot = "stopping_distance.svg";

void declare(app::Tool& tool) {
  tool.io_option("rig", "Rig description JSON: pairs with focal, baseline, disparity window (docs/noctua-rig.md)");
  tool.io_option("out", "Directory for rig.json, range_accuracy.svg and stopping_distance.svg (none: tables only)");
  tool.positionals({"rig"}, "RIG");
  rig::AnalysisOptions::declare(tool.options());
  tool.validator([](const OptionSet& o) { return rig::AnalysisOptions::load(o).violations(); });
  tool.requirement([](const OptionSet& o) {
    std::vector<std::string> v;
    if (o.get_string("rig").empty())
      v.push_back("rig = \"\": give a rig description (e.g. configs/rig-multifocal.json)");
    // One report, no frames: nothing to resume, and skipping silently would hide a stale report.
    if (o.get_bool("resume"))
      v.push_back("resume = true: noctua-rig writes one report; pass --overwrite to replace it");
    return v;
  });
  tool.epilog(
      "\nExamples:\n"
      "  noctua-rig configs/rig-multifocal.json\n"
      "  noctua-rig configs/rig-multifocal.json --out runs/rig --set accuracy.max_dz_m=0.2\n"
      "  noctua-rig rig.json --stopping.friction 0.5 --stopping.slopes_deg=-6,0,6 --out design/ --overwrite\n");
}

int run(int argc, char** argv) {
  app::Tool tool("noctua-rig", "Stereo rig design: range accuracy, range fields, stopping distance");
  declare(tool);
  if (auto code = tool.parse(argc, argv)) return *code;
  const OptionSet& o = tool.options();
  const std::string started = app::utc_now_iso8601();
  const auto t0 = std::chrono::steady_clock::now();

  const std::string rig_path = o.get_string("rig");
  const std::string out = o.get_string("out");
  std::vector<std::string> outputs;
  for (const char* name : {kReport, kAccuracyPlot, kStoppingPlot})
    if (!out.empty()) outputs.push_back((fs::path(out) / name).string());
  // Checked before any work so that a refused run changes nothing.
  tool.check_io({{rig_path}, {}, outputs, out.empty() ? std::vector<std::string>{} : std::vector<std::string>{out}, {}});
  if (!tool.overwrite())
    for (const auto& p : outputs)
      if (io::file_exists(p))
        throw Error(ExitCode::kUsage, tool.name() + ": " + p + ": output exists (pass --overwrite to replace it)");

  rig::RigDescription description = rig::parse_rig(io::read_json_file(rig_path), rig_path);
  rig::RigAnalysis analysis = rig::analyse(description, rig::AnalysisOptions::load(o));
  std::cout << rig::format_tables(analysis);
  if (out.empty()) return 0;

  io::write_text_atomic(outputs[1], rig::range_accuracy_svg(analysis));
  io::write_text_atomic(outputs[2], rig::stopping_distance_svg(analysis));
  json report = rig::to_json(analysis);
  report["kind"] = "rig_design";
  report["plots"] = {kAccuracyPlot, kStoppingPlot};
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report["provenance"] =
      app::provenance(tool, o.output_options_json(), o.options_hash(), {rig_path}, started, seconds);
  // The report goes last: its presence says the plots beside it are complete.
  io::write_json_atomic(outputs[0], report);
  tool.log().info("wrote " + outputs[0] + ", " + outputs[1] + ", " + outputs[2]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return app::guarded_main("noctua-rig", [&] { return run(argc, argv); });
}
