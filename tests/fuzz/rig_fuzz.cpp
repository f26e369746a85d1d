// Rig descriptions (lib/rig): what noctua-rig does with --rig: parse_rig, then
// the analysis, its tables, plots and JSON report under the default options.
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/json_file.hpp"
#include "rig/rig_analysis.hpp"
#include "rig/rig_plots.hpp"
#include "rig/rig_tables.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".json");
  try {
    const rig::RigDescription description = rig::parse_rig(io::read_json_file(path), path);
    OptionSet o;
    rig::AnalysisOptions::declare(o);
    const rig::RigAnalysis analysis = rig::analyse(description, rig::AnalysisOptions::load(o));
    rig::format_tables(analysis);
    rig::range_accuracy_svg(analysis);
    rig::stopping_distance_svg(analysis);
    rig::to_json(analysis).dump();
  } catch (const Error&) {
  }
  return 0;
}
