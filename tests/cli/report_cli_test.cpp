// noctua-evaluate --report on a small real run (issue 10): noctua-synth lwir-road
// (4 frames) -> noctua-disparity (configs/lwir-jpl.json) -> noctua-filter
// (configs/lwir-jpl-filter.json) -> noctua-grid occupancy -> noctua-detect
// (configs/uav-vista-detect.json), laid
// out as scripts/pipeline.sh does (docs/pipeline.md), scored and reported by one
// noctua-evaluate call. The page is then loaded in headless Debian chromium:
// no console message, every image decoded, no resource fetched, every section
// in the DOM; the screenshot goes to build/figures/report-screenshot.png.
// Without chromium the browser test skips and says why.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include "cli_helpers.hpp"
#include "io/atomic_file.hpp"

namespace noctua::cli_test {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kSections{"config", "timings", "density", "ranges", "accuracy",
                                         "filters", "maps", "detections", "worst"};

// chromium on PATH (Debian's package name, or the upstream one), "" when absent.
std::string find_chromium() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string dir; std::getline(ss, dir, ':');)
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path p = fs::path(dir) / name;
      if (fs::exists(p)) return p.string();
    }
  return "";
}

class ReportOnLwirRoad : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string root = NOCTUA_SOURCE_DIR, run = *dir_ / "run";
    auto step = [](const std::vector<std::string>& argv) {
      const RunResult r = run_in(argv);
      ASSERT_EQ(r.exit_code, 0) << r.describe();
    };
    step({tool_path("noctua-synth"), root + "/datasets/synth/lwir-road.json", "--out", *dir_ / "synth", "--frames",
          "4", "--progress", "never"});
    const std::string manifest = *dir_ / "synth/lwir/manifest.json";
    step({tool_path("noctua-disparity"), "--config", root + "/configs/lwir-jpl.json", "--manifest", manifest, "--out",
          run + "/disp", "--progress", "never"});
    step({tool_path("noctua-filter"), "--config", root + "/configs/lwir-jpl-filter.json", "--input", run + "/disp",
          "--manifest", manifest, "--out", run + "/filt", "--progress", "never"});
    step({tool_path("noctua-grid"), "occupancy", "--manifest", manifest, "--input", run + "/filt", "--out",
          run + "/grid", "--progress", "never"});
    // The VISTA preset's segmentation finds lwir-road's obstacles (the defaults track none here).
    step({tool_path("noctua-detect"), "--config", root + "/configs/uav-vista-detect.json", "--input", run + "/filt", "--manifest", manifest, "--out", run + "/detect",
          "--progress", "never"});
    // run.json as scripts/pipeline.sh writes it (a subset: the report reads stage names and seconds).
    write_file(run + "/run.json",
               R"({"preset": "configs/pipelines/test.json", "sequence": ")" + manifest + R"(", "shard": null, )" +
                   R"("stages": [{"name": "disparity", "seconds": 2.0, "frames": 4, "exit_code": 0}]})");
    step({tool_path("noctua-evaluate"), "--manifest", manifest, "--estimates", run + "/filt", "--output",
          run + "/eval/report.json", "--run", run, "--report", run + "/eval/report.html"});
    html_ = new std::string(read_file(run + "/eval/report.html"));
  }
  static void TearDownTestSuite() {
    delete html_;
    delete dir_;
  }
  // Rendering 640x512 frames on a loaded machine takes longer than run_tool's default.
  static RunResult run_in(const std::vector<std::string>& argv) { return run(argv, "/dev/null", 900); }

  static TempDir* dir_;
  static std::string* html_;
};
TempDir* ReportOnLwirRoad::dir_ = nullptr;
std::string* ReportOnLwirRoad::html_ = nullptr;

TEST_F(ReportOnLwirRoad, PageHasEveryPartAndIsSelfContained) {
  const std::string& html = *html_;
  for (const auto& id : kSections) EXPECT_TRUE(contains(html, "<section id=\"" + id + "\">")) << id;
  EXPECT_FALSE(contains(html, "http://"));
  EXPECT_FALSE(contains(html, "https://"));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(src\s*=\s*"(?!data:))")));
  // What this run has: timings of four stages, density and range plots, accuracy
  // with the dz curve, filter statistics, the costmap, worst-frame thumbnails.
  for (const char* needle : {"<td>disparity</td>", "<td>filter</td>", "<td>grid</td>", "<td>detect</td>",
                             "Disparity density per frame", "Range histogram", "dz = z^2 dp / (f B)",
                             "<td>streamer</td>", "grid/costmap.png", "000000 error map", "run.json",
                             "<td>2.0</td>"})  // disparity: 4 frames over run.json's 2.0 s
    EXPECT_TRUE(contains(html, needle)) << needle;
  // Tracks of the obstacles over the 4 frames (plots and table).
  for (const char* needle : {"Track ids over frames", "Track distance over frames", "<td>1</td><td>0</td><td>3</td>"})
    EXPECT_TRUE(contains(html, needle)) << needle;
  const nlohmann::json side = read_json(*dir_ / "run/eval/report.html.json");
  EXPECT_EQ(side["kind"], "run_report");
}

TEST_F(ReportOnLwirRoad, ReportAloneReadsTheRunsEvaluation) {
  // Without --manifest the report uses eval/report.json (equal bytes: same inputs).
  const RunResult r = run_tool("noctua-evaluate", {"--run", *dir_ / "run", "--report", *dir_ / "again.html"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(read_file(*dir_ / "again.html"), *html_);
}

TEST_F(ReportOnLwirRoad, UsageErrorsNameTheKey) {
  RunResult r = run_tool("noctua-evaluate", {"--report", *dir_ / "x.html"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_TRUE(contains(r.err, "needs --run")) << r.err;
  r = run_tool("noctua-evaluate", {"--run", *dir_ / "nope", "--report", *dir_ / "x.html"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_TRUE(contains(r.err, "not a directory")) << r.err;
  EXPECT_FALSE(exists(*dir_ / "x.html"));
}

TEST_F(ReportOnLwirRoad, LoadsInHeadlessChromium) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "SKIPPED: chromium is not installed (scripts/install-deps.sh installs it)";
  const std::string page = *dir_ / "run/eval/report.html";
  // A copy with a checking script (the report itself has none): after load it logs
  // how many images there are and how many failed to decode, how many resources
  // the page fetched (data: URIs are not fetches) and how many sections the DOM has.
  std::string probe = *html_;
  const std::string script =
      "<script>window.addEventListener('load',()=>{const i=[...document.images];"
      "console.log('NOCTUA-CHECK images='+i.length+' broken='+i.filter(x=>!(x.complete&&x.naturalWidth>0)).length+"
      "' resources='+performance.getEntriesByType('resource').length+"
      "' sections='+document.querySelectorAll('section[id]').length);});</script>";
  probe.insert(probe.rfind("</body>"), script);
  write_file(*dir_ / "run/eval/probe.html", probe);
  // Root (CI) needs --no-sandbox; its own profile directory keeps parallel runs apart.
  const std::vector<std::string> common{chromium, "--headless", "--no-sandbox", "--disable-gpu",
                                        "--enable-logging=stderr", "--user-data-dir=" + (*dir_ / "profile")};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = common;
    argv.insert(argv.end(), extra.begin(), extra.end());
    // Its renderer, GPU and utility processes sum to well over our tools' cap.
    return run(argv, "/dev/null", 300, 4096);
  };
  auto console = [](const RunResult& r) {
    std::vector<std::string> lines;
    for (const auto& l : r.err_lines())
      if (contains(l, ":CONSOLE")) lines.push_back(l);
    return lines;
  };

  const RunResult p = with({"--dump-dom", "file://" + *dir_ / "run/eval/probe.html"});
  ASSERT_EQ(p.exit_code, 0) << p.describe();
  const auto p_console = console(p);
  ASSERT_EQ(p_console.size(), 1u) << p.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(p_console[0], m, std::regex(R"(images=(\d+) broken=(\d+) resources=(\d+) sections=(\d+))")))
      << p_console[0];
  EXPECT_GE(std::stoi(m[1]), 4) << "costmap and worst-frame thumbnails";
  EXPECT_EQ(std::stoi(m[2]), 0) << "images that did not load";
  EXPECT_EQ(std::stoi(m[3]), 0) << "fetched resources";
  EXPECT_EQ(std::stoi(m[4]), int(kSections.size()));

  // The report itself: no console message at all, and the sections in the DOM.
  const RunResult d = with({"--dump-dom", "file://" + page});
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  EXPECT_TRUE(console(d).empty()) << d.err;
  for (const auto& id : kSections) EXPECT_TRUE(contains(d.out, "<section id=\"" + id + "\">")) << id;

  const std::string shot = std::string(NOCTUA_BINARY_DIR) + "/figures/report-screenshot.png";
  fs::create_directories(fs::path(shot).parent_path());
  const RunResult s = with({"--screenshot=" + shot, "--window-size=1280,2400", "--hide-scrollbars", "file://" + page});
  ASSERT_EQ(s.exit_code, 0) << s.describe();
  EXPECT_TRUE(console(s).empty()) << s.err;
  ASSERT_TRUE(exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u) << "a blank page is a few kB";
  std::printf("screenshot: %s\n", shot.c_str());
}

}  // namespace
}  // namespace noctua::cli_test
