// Tool configs (--config FILE): app::Tool::parse reads the file with
// io::read_json_file and applies it with OptionSet::apply_json, then validates
// and prints the effective configuration (--print-config, which stops before any
// log file is opened: a fuzzed "log-json" must not create files). The options are
// the shared run options plus noctua-rig's analysis options (real declarations of
// every type and range kind) and a few of each kind besides.
#include <fcntl.h>
#include <unistd.h>

#include "app/tool.hpp"
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "rig/rig_analysis.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // --print-config writes the configuration to stdout; libFuzzer reports on stderr.
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) dup2(null, STDOUT_FILENO);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".json");
  app::Tool tool("noctua-fuzz", "config fuzz target");
  OptionSet& o = tool.options();
  rig::AnalysisOptions::declare(o);
  tool.io_option("input", "An input path");
  o.declare({"max_disparity", OptionType::kInt, 128, "px", "Disparity levels", 1.0, 4096.0});
  o.declare({"sad5.window", OptionType::kString, "5x5", "", "Window"});
  o.declare({"matcher", OptionType::kString, "sgm", "", "Matcher", {}, {}, {"sgm", "sad5", "opencv-bm"}});
  o.declare({"blob.min_area", OptionType::kDouble, 10.0, "px", "Blob area", 0.0, {}});
  o.declare({"dry_run", OptionType::kBool, false, "", "Dry run"});
  std::string arg0 = "noctua-fuzz", arg1 = "--config", arg3 = "--print-config";
  std::string arg2 = path;
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), arg3.data(), nullptr};
  try {
    tool.parse(4, argv);
    rig::AnalysisOptions::load(o).violations();
  } catch (const Error&) {
  }
  return 0;
}
