// scripts/pipeline.sh (issue 10) on a 4-frame noctua-synth lwir-road sequence with
// configs/pipelines/lwir.json: every stage's outputs and run.json; a second run
// recomputes nothing (the per-frame sidecars keep their "started"); other map options
// rebuild the map and nothing else; a stage that
// fails (a broken config in the preset) ends in one line naming the stage, its
// command and its log, and the earlier stages' outputs stay; shards; usage errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <thread>

#include "cli_helpers.hpp"

namespace noctua::cli_test {
namespace {

constexpr int kFrames = 4;
const std::string kRoot = NOCTUA_SOURCE_DIR;

class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The script runs the tools of this build tree.
    setenv("NOCTUA_BIN", NOCTUA_TOOLS_DIR, 1);
    dir_ = new TempDir;
    const RunResult r = run({tool_path("noctua-synth"), kRoot + "/datasets/synth/lwir-road.json", "--out", *dir_ / "synth",
                             "--frames", std::to_string(kFrames), "--progress", "never"},
                            "/dev/null", 900);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    first_ = pipeline({kRoot + "/configs/pipelines/lwir.json", *dir_ / "synth/lwir", *dir_ / "run"});
  }
  static void TearDownTestSuite() { delete dir_; }

  static RunResult pipeline(std::vector<std::string> args) {
    args.insert(args.begin(), kRoot + "/scripts/pipeline.sh");
    return run(args, "/dev/null", 900);
  }
  static std::vector<std::string> ids() {
    std::vector<std::string> v;
    for (const auto& f : read_json(*dir_ / "synth/lwir/manifest.json")["frames"]) v.push_back(f["id"]);
    return v;
  }
  // provenance.started of every per-frame sidecar and map of the run.
  static std::map<std::string, std::string> started(const std::string& run) {
    std::map<std::string, std::string> s;
    for (const auto& id : ids())
      for (const std::string& f : {"disp/" + id + ".exr.json", "filt/" + id + ".exr.json", "detect/" + id + ".json"})
        s[f] = read_json(run + "/" + f)["provenance"]["started"];
    for (const char* f : {"grid/map.json", "grid/terrain/map.json"}) s[f] = read_json(run + "/" + f)["provenance"]["started"];
    return s;
  }
  static const nlohmann::json* stage(const nlohmann::json& run, const std::string& name, const std::string& step = "") {
    for (const auto& s : run["stages"])
      if (s["name"] == name && s["step"] == step) return &s;
    return nullptr;
  }
  // stderr lines that are not per-stage progress ("[k/6] ...").
  static std::vector<std::string> messages(const RunResult& r) {
    std::vector<std::string> v;
    for (const auto& l : r.err_lines())
      if (l.rfind("[", 0) != 0) v.push_back(l);
    return v;
  }
  static TempDir* dir_;
  static RunResult first_;
};
TempDir* Pipeline::dir_ = nullptr;
RunResult Pipeline::first_;

TEST_F(Pipeline, EveryStageWritesItsOutputsAndRunJson) {
  ASSERT_EQ(first_.exit_code, 0) << first_.describe();
  const std::string run = *dir_ / "run";
  for (const auto& id : ids()) {
    for (const std::string& f : {"disp/" + id + ".exr", "filt/" + id + ".exr", "filt/" + id + ".removed.exr",
                                "detect/" + id + ".overlay.png", "eval/errors/" + id + ".png"}) {
      EXPECT_TRUE(exists(run + "/" + f)) << f;
      EXPECT_TRUE(exists(run + "/" + f + ".json")) << f << " sidecar";
    }
    EXPECT_TRUE(exists(run + "/detect/" + id + ".json")) << id;  // its own sidecar
  }
  for (const char* f : {"grid/map.json", "grid/costmap.png", "grid/costmap.yaml", "grid/occupancy.exr",
                              "grid/terrain/map.json", "grid/terrain/classes.png", "grid/terrain/elevation.exr",
                              "eval/report.json", "eval/disparity.json"})
    EXPECT_TRUE(exists(run + "/" + f)) << f;
  // The sequence is rendered rectified: no rect/, and run.json says why.
  EXPECT_FALSE(exists(run + "/rect/manifest.json"));
  const nlohmann::json j = read_json(run + "/run.json");
  EXPECT_EQ(j["shard"], "0/1");
  EXPECT_EQ(j["rectified_input"], true);
  EXPECT_TRUE(contains(j["preset"].get<std::string>(), "configs/pipelines/lwir.json"));
  EXPECT_TRUE(contains(j["sequence"].get<std::string>(), "synth/lwir/manifest.json"));
  const auto* rect = stage(j, "rectify");
  ASSERT_NE(rect, nullptr);
  EXPECT_TRUE(contains((*rect)["skipped"].get<std::string>(), "already rectified"));
  const std::vector<std::pair<std::string, std::string>> ran = {
      {"disparity", ""}, {"filter", ""}, {"grid", "occupancy"}, {"grid", "terrain"},
      {"detect", ""},    {"evaluate", "disparity"}, {"evaluate", "filter"}};
  for (const auto& [name, step] : ran) {
    const auto* s = stage(j, name, step);
    ASSERT_NE(s, nullptr) << name << " " << step;
    EXPECT_EQ((*s)["exit_code"], 0) << name;
    EXPECT_EQ((*s)["frames"], kFrames) << name << " " << step;
    EXPECT_TRUE((*s)["command"].is_array() && (*s)["command"].size() > 3) << name;
    EXPECT_TRUE(contains((*s)["command"][0].get<std::string>(), "noctua-")) << name;
    // Per-frame stages resume; the maps and the tracker are rebuilt after new filtered frames (all, in a first run).
    const bool whole = name == "grid" || name == "detect";
    EXPECT_TRUE(contains((*s)["command"].dump(), whole ? "\"--overwrite\"" : "\"--resume\"")) << name;
    EXPECT_TRUE((*s)["started"].is_string() && (*s)["seconds"].is_number()) << name;
    EXPECT_TRUE(exists((*s)["log"].get<std::string>())) << name;
  }
  // The HTML report of the whole run, last.
  const auto* report = stage(j, "evaluate", "report");
  ASSERT_NE(report, nullptr);
  EXPECT_EQ((*report)["exit_code"], 0) << *report;
  EXPECT_TRUE(exists(run + "/eval/report.html"));
  EXPECT_EQ(j["stages"].size(), ran.size() + 2);
  // Progress per stage on stderr.
  EXPECT_TRUE(contains(first_.err, "[2/6] disparity: 4 frames, ")) << first_.err;
  EXPECT_TRUE(contains(first_.err, "[3/6] filter: 4 frames, ")) << first_.err;
  EXPECT_TRUE(contains(first_.err, "[1/6] rectify: skipped (sequence already rectified")) << first_.err;
}

TEST_F(Pipeline, SecondRunResumesEveryStage) {
  ASSERT_EQ(first_.exit_code, 0) << first_.describe();
  const std::string run = *dir_ / "run";
  const auto before = started(run);
  // Sidecar times have one-second resolution: a frame redone now would get a new one.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const RunResult again = pipeline({kRoot + "/configs/pipelines/lwir.json", *dir_ / "synth/lwir", run});
  ASSERT_EQ(again.exit_code, 0) << again.describe();
  EXPECT_EQ(started(run), before);
  const nlohmann::json j = read_json(run + "/run.json");
  for (const char* name : {"disparity", "filter", "detect"}) EXPECT_EQ((*stage(j, name))["resumed"], kFrames) << name;
  for (const char* step : {"occupancy", "terrain"}) {
    EXPECT_EQ((*stage(j, "grid", step))["resumed"], "all") << step;
    EXPECT_EQ((*stage(j, "grid", step))["frames"], kFrames) << step;
  }
  EXPECT_TRUE(contains(again.err, "[3/6] filter: 4 frames (4 resumed), ")) << again.err;
}

TEST_F(Pipeline, ChangedMapOptionsRebuildTheMapOnly) {
  ASSERT_EQ(first_.exit_code, 0) << first_.describe();
  const std::string run = *dir_ / "run";
  // The preset with another band for the occupancy map (its tool config in the test's directory).
  nlohmann::json occupancy = read_json(kRoot + "/configs/pipelines/lwir-occupancy.json");
  occupancy["projection"]["z_min"] = 0.4;
  write_file(*dir_ / "occupancy-0.4.json", occupancy.dump());
  nlohmann::json preset = read_json(kRoot + "/configs/pipelines/lwir.json");
  for (const char* k : {"disparity", "filter", "detect"}) preset[k] = kRoot + "/configs/pipelines/" + preset[k].get<std::string>();
  preset["grid"]["occupancy"] = "occupancy-0.4.json";
  write_file(*dir_ / "lwir-0.4.json", preset.dump());
  const auto before = started(run);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const RunResult r = pipeline({*dir_ / "lwir-0.4.json", *dir_ / "synth/lwir", run});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const auto after = started(run);
  for (const auto& [file, t] : before)
    if (file == "grid/map.json")
      EXPECT_NE(after.at(file), t) << file;  // rebuilt: noctua-grid refuses a stale map under --resume alone
    else
      EXPECT_EQ(after.at(file), t) << file;
  EXPECT_EQ(read_json(run + "/grid/map.json")["provenance"]["options"]["projection"]["z_min"], 0.4);
  // Back to the bundled preset (the other tests share this run): the map is rebuilt again.
  const RunResult back = pipeline({kRoot + "/configs/pipelines/lwir.json", *dir_ / "synth/lwir", run});
  ASSERT_EQ(back.exit_code, 0) << back.describe();
  EXPECT_EQ(read_json(run + "/grid/map.json")["provenance"]["options"]["projection"]["z_min"], 0.3);
}

TEST_F(Pipeline, FailingStageNamesItsCommandAndLogAndKeepsEarlierOutputs) {
  ASSERT_EQ(first_.exit_code, 0) << first_.describe();
  // A preset whose filter config has a misspelt key: disparity runs, filter fails.
  write_file(*dir_ / "broken-filter.json", R"({"chain": "streamer", "streamer": {"support_pixels": 6}})");
  write_file(*dir_ / "broken.json", R"({"disparity": ")" + kRoot + R"(/configs/lwir-jpl.json", "filter": "broken-filter.json"})");
  const std::string run = *dir_ / "run-broken";
  const RunResult r = pipeline({*dir_ / "broken.json", *dir_ / "synth/lwir", run});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  const auto lines = messages(r);
  ASSERT_EQ(lines.size(), 1u) << r.describe();
  EXPECT_TRUE(contains(lines[0], "stage filter failed (exit 2)")) << lines[0];
  EXPECT_TRUE(contains(lines[0], "noctua-filter --config " + dir_->path() + "/broken-filter.json")) << lines[0];
  EXPECT_TRUE(contains(lines[0], "log: " + run + "/logs/filter.log")) << lines[0];
  EXPECT_TRUE(contains(read_file(run + "/logs/filter.log"), "support_pixels"));
  for (const auto& id : ids()) EXPECT_TRUE(exists(run + "/disp/" + id + ".exr.json")) << id;
  const nlohmann::json j = read_json(run + "/run.json");
  EXPECT_EQ((*stage(j, "disparity"))["exit_code"], 0);
  EXPECT_EQ((*stage(j, "filter"))["exit_code"], 2);
  EXPECT_EQ(stage(j, "detect"), nullptr);
}

TEST_F(Pipeline, ShardRunsStatelessStagesOnItsFramesOnly) {
  ASSERT_EQ(first_.exit_code, 0) << first_.describe();
  const std::string run = *dir_ / "run-shard";
  const RunResult r = pipeline({kRoot + "/configs/pipelines/lwir.json", *dir_ / "synth/lwir", run, "--shard", "1/2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const auto v = ids();
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(exists(run + "/disp/" + v[i] + ".exr.json"), i % 2 == 1) << v[i];
    EXPECT_EQ(exists(run + "/filt/" + v[i] + ".exr.json"), i % 2 == 1) << v[i];
  }
  // Mapping, tracking and scoring need the whole sequence.
  EXPECT_FALSE(exists(run + "/grid/map.json"));
  EXPECT_FALSE(exists(run + "/detect"));
  EXPECT_FALSE(exists(run + "/eval/report.json"));
  const nlohmann::json j = read_json(run + "/run.shard-1-of-2.json");
  EXPECT_EQ(j["shard"], "1/2");
  EXPECT_EQ((*stage(j, "disparity"))["frames"], 2);
  for (const auto& [name, step] : std::vector<std::pair<std::string, std::string>>{
           {"grid", "occupancy"}, {"detect", ""}, {"evaluate", ""}})
    EXPECT_TRUE((*stage(j, name, step))["skipped"].is_string()) << name;
  EXPECT_TRUE(contains(r.err, "grid and evaluate need the whole sequence")) << r.err;
}

TEST_F(Pipeline, UsageErrorsAreOneLine) {
  const std::string preset = kRoot + "/configs/pipelines/lwir.json", seq = *dir_ / "synth/lwir", out = *dir_ / "run-usage";
  RunResult r = pipeline({preset, seq, out, "--shard", "2/2"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"--shard = 2/2"});
  r = pipeline({preset, seq, out, "--stages", "disparity,fliter"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"--stages", "fliter"});
  write_file(*dir_ / "typo.json", R"({"disparty": "x.json"})");
  r = pipeline({*dir_ / "typo.json", seq, out});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"typo.json", "disparty"});
  write_file(*dir_ / "missing.json", R"({"filter": "nowhere.json"})");
  r = pipeline({*dir_ / "missing.json", seq, out});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"missing.json", "filter", "nowhere.json"});
  r = pipeline({preset, *dir_ / "no-such-sequence", out});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"no-such-sequence"});
  EXPECT_FALSE(exists(out + "/run.json"));
}

}  // namespace
}  // namespace noctua::cli_test
