// `noctua-grid query` as a user runs it: a tiny terrain map directory written
// with the io helpers (the contract of lib/grid/terrain_layers.hpp), a path
// file, the JSON on stdout and in --out, and one-line errors for bad paths and
// maps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cli_helpers.hpp"
#include "core/sha256.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// 20 x 10 cells of 0.1 m from (1, -0.5): ground with step 0.02 m; a rock (class 2,
// step 0.35 m) at column 8, row 5; a ditch cell (class 3, step 0.5 m) at column
// 15, row 1; NaN step at column 3, row 5 (unknown). negative_step: NaN (no
// evidence) unless `negative` says otherwise.
std::string write_map(const TempDir& dir, cv::Mat negative = cv::Mat(10, 20, CV_32F, cv::Scalar(kNaN)),
                      cv::Mat step = cv::Mat(), cv::Mat classes = cv::Mat()) {
  const std::string m = dir / "terrain";
  if (step.empty()) {
    step = cv::Mat(10, 20, CV_32F, cv::Scalar(0.02f)), classes = cv::Mat(10, 20, CV_8U, cv::Scalar(1));
    step.at<float>(5, 8) = 0.35f, classes.at<uint8_t>(5, 8) = 2;
    step.at<float>(1, 15) = 0.5f, classes.at<uint8_t>(1, 15) = 3;
    step.at<float>(5, 3) = kNaN, classes.at<uint8_t>(5, 3) = 0;
  }
  io::write_image(m + "/step_height.exr", step);
  io::write_image(m + "/negative_step.exr", negative);
  io::write_image(m + "/classes.png", classes);
  io::write_json_atomic(m + "/map.json", {{"kind", "terrain_map"},
                                          {"window", {{"x0", 1.0}, {"y0", -0.5}, {"resolution_m", 0.1},
                                                      {"cols", 20}, {"rows", 10}}}});
  return m;
}

TEST(cli_test_grid_query, StepHeightAndWorstClassAlongAPath) {
  TempDir dir;
  const std::string map = write_map(dir);
  // Along row 5 (y = 0.05) from x = 1.05 to 2.55: over the NaN cell and the rock.
  write_file(dir / "path.json", R"({"points": [[1.05, 0.05], [2.55, 0.05]]})");
  RunResult r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "path.json", "--out", dir / "q.json"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const json j = r.json();
  EXPECT_NEAR(j["max_step_height_m"].get<double>(), 0.35, 1e-6);
  EXPECT_EQ(j["max_step_at"]["col"], 8);
  EXPECT_EQ(j["max_step_at"]["row"], 5);
  EXPECT_NEAR(j["max_step_at"]["x"].get<double>(), 1.85, 1e-9);
  EXPECT_EQ(j["worst_class"], "positive_obstacle");
  EXPECT_EQ(j["class_cells"]["unknown"], 1);
  EXPECT_EQ(j["cells"].size(), 16u);
  EXPECT_NEAR(j["length_m"].get<double>(), 1.5, 1e-9);
  const json saved = io::read_json_file(dir / "q.json");
  EXPECT_EQ(saved["worst_class"], "positive_obstacle");
  EXPECT_TRUE(saved.contains("provenance"));
  // A wide footprint along row 2 reaches the ditch at row 1: negative beats positive.
  write_file(dir / "wide.json", R"({"points": [[1.05, -0.25], [2.85, -0.25]], "footprint_m": 0.2})");
  r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "wide.json"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["worst_class"], "negative_obstacle");
  EXPECT_EQ(r.json()["worst_at"]["col"], 15);
  // --out is never overwritten silently.
  r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "path.json", "--out", dir / "q.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exists; use --overwrite"), std::string::npos) << r.err;
}

TEST(cli_test_grid_query, ADitchReportsItsDropAndIsTheWorstClass) {
  // A 0.45 m ditch across row 5 as noctua-grid terrain maps it: the lips (columns
  // 9 and 13) are observed with a 1.7 cm step to their neighbours; the camera
  // never saw the bottom (columns 10-12: unknown elevation, negative_obstacle,
  // drop bound 0.45 m); the far lip also holds the far wall's points, so the
  // terrain classes it positive (positive wins in classes.png), drop bound 0.45 m.
  TempDir dir;
  cv::Mat step(10, 20, CV_32F, cv::Scalar(0.005f)), classes(10, 20, CV_8U, cv::Scalar(1));
  cv::Mat negative(10, 20, CV_32F, cv::Scalar(kNaN));
  step.col(9).setTo(0.017f), step.col(13).setTo(0.017f);
  step.colRange(10, 13).setTo(kNaN), classes.colRange(10, 13).setTo(3), negative.colRange(10, 13).setTo(0.45f);
  classes.col(13).setTo(2), negative.col(13).setTo(0.45f);
  const std::string map = write_map(dir, negative, step, classes);
  const std::vector<std::string> layers{"map.json", "step_height.exr", "negative_step.exr", "classes.png"};
  std::vector<std::string> before;
  for (const auto& f : layers) before.push_back(sha256_file(map + "/" + f));
  // Across the ditch along row 5 (y = 0.05), x = 1.55 .. 2.75.
  write_file(dir / "across.json", R"({"points": [[1.55, 0.05], [2.75, 0.05]]})");
  RunResult r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "across.json"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json j = r.json();
  EXPECT_NEAR(j["max_step_height_m"].get<double>(), 0.017, 1e-6);  // the lips: all an observed step can say
  EXPECT_NEAR(j["max_step_down_m"].get<double>(), 0.45, 1e-6);
  EXPECT_EQ(j["max_step_down_at"]["col"], 10);
  EXPECT_NEAR(j["max_step_m"].get<double>(), 0.45, 1e-6);
  EXPECT_EQ(j["worst_class"], "negative_obstacle");
  EXPECT_EQ(j["class_cells"]["negative_obstacle"], 4);  // the bottom and the far lip
  EXPECT_EQ(j["class_cells"]["positive_obstacle"], 0);
  // Along the far lip only: classes.png says positive, the drop makes it negative.
  write_file(dir / "lip.json", R"({"points": [[2.35, -0.45], [2.35, 0.45]]})");
  r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "lip.json"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  j = r.json();
  EXPECT_EQ(j["worst_class"], "negative_obstacle");
  EXPECT_EQ(j["worst_at"]["col"], 13);
  EXPECT_NEAR(j["max_step_m"].get<double>(), 0.45, 1e-6);
  for (size_t k = 0; k < layers.size(); ++k) EXPECT_EQ(sha256_file(map + "/" + layers[k]), before[k]) << layers[k];
  // A map without negative_step.exr cannot say where the ditches are: an error, not a quiet answer.
  std::remove((map + "/negative_step.exr").c_str());
  r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "across.json"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"negative_step.exr", "layer missing"});
}

TEST(cli_test_grid_query, BadPathsAndMapsAreOneLineErrors) {
  TempDir dir;
  const std::string map = write_map(dir);
  auto fails = [&](const std::string& path_text, const std::string& expect) {
    write_file(dir / "bad.json", path_text);
    const RunResult r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "bad.json"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  };
  fails(R"({"points": []})", "bad.json: points = []: empty path");
  fails(R"({"points": [[1.5, 0], [9, 0]]})", "points[1] = [9, 0]: outside the map");
  fails(R"({"points": [[1.5, 0], ["a", 0]]})", "points[1]");
  fails(R"([[1.5, 0]], "footprint_m": 1)", "bad.json");  // not JSON
  // A map whose layer does not match its window names the file.
  io::write_image(map + "/classes.png", cv::Mat(10, 19, CV_8U, cv::Scalar(1)));
  write_file(dir / "ok.json", "[[1.5, 0]]");
  const RunResult r = run_tool("noctua-grid", {"query", "--map", map, "--path", dir / "ok.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("classes.png: size = 19x10"), std::string::npos) << r.err;
  const RunResult none = run_tool("noctua-grid", {"query", "--map", dir / "nowhere", "--path", dir / "ok.json"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no map.json"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace noctua::cli_test
