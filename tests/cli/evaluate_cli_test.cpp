// noctua-evaluate as a user runs it: metrics of synthetic estimates with known
// errors, baseline regression exit codes, usage errors, error maps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "cli_helpers.hpp"
#include "io/disparity_codec.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

constexpr int kCols = 40, kRows = 30, kPixels = kCols * kRows;

RunResult evaluate(const std::vector<std::string>& args) { return run_tool("noctua-evaluate", args); }

// A smooth ground truth, 5..9 px.
cv::Mat ground_truth() {
  cv::Mat gt(kRows, kCols, CV_32FC1);
  for (int y = 0; y < kRows; ++y)
    for (int x = 0; x < kCols; ++x) gt.at<float>(y, x) = 5.0f + 0.1f * x + 0.01f * y;
  return gt;
}

// gt with `n_bad` pixels off by +3 px (bad at 0.5, 1 and 2 px, not at 4 px) and
// `n_invalid` further pixels without an estimate (NaN). Pixels are taken in raster
// order with a stride so that they are spread over the image.
cv::Mat estimate_with_errors(int n_bad, int n_invalid) {
  cv::Mat est = ground_truth();
  int k = 0;
  for (int i = 0; i < n_bad; ++i, k += 7) est.at<float>(k / kCols, k % kCols) += 3.0f;
  for (int i = 0; i < n_invalid; ++i, k += 7) est.at<float>(k / kCols, k % kCols) = std::numeric_limits<float>::quiet_NaN();
  return est;
}

class cli_test_evaluate : public ::testing::Test {
 protected:
  TempDir dir;
  std::string gt_path() {
    std::string p = dir / "gt/scene.exr";
    if (!exists(p)) {
      write_file(p, "");  // creates the directory
      io::write_disparity(p, ground_truth(), io::DisparityEncoding::float_exr());
    }
    return p;
  }
  // <dir>/<sub>/scene.exr: every estimate has the id "scene", like the GT.
  std::string estimate(const std::string& sub, int n_bad, int n_invalid) {
    std::string p = dir / (sub + "/scene.exr");
    write_file(p, "");
    io::write_disparity(p, estimate_with_errors(n_bad, n_invalid), io::DisparityEncoding::float_exr());
    return p;
  }
};

TEST_F(cli_test_evaluate, PerfectEstimateScoresZeroErrorsAndFullDensity) {
  std::string gt = gt_path();
  std::string est = estimate("perfect", 0, 0);
  RunResult r = evaluate({est, gt});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json report = r.json();
  ASSERT_EQ(report["frames"].size(), 1u) << r.out;
  for (const json& m : {report["frames"][0]["metrics"], report["aggregate"]}) {
    EXPECT_EQ(m["bad_2.0"], 0.0) << m.dump();
    EXPECT_EQ(m["density"], 100.0) << m.dump();
    EXPECT_EQ(m["invalid"], 0.0) << m.dump();
    EXPECT_EQ(m["avgerr"], 0.0) << m.dump();
  }
  EXPECT_EQ(report["frames"][0]["metrics"]["n_evaluated"], kPixels);
  EXPECT_EQ(report["tool"], "noctua-evaluate");
  EXPECT_EQ(report["failed"], json::array());
}

TEST_F(cli_test_evaluate, KnownErrorsGiveTheExpectedCounts) {
  const int n_bad = 30, n_invalid = 20, n_valid = kPixels - n_invalid;
  RunResult r = evaluate({estimate("errors", n_bad, n_invalid), gt_path()});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json m = r.json()["frames"][0]["metrics"];
  EXPECT_EQ(m["n_evaluated"], kPixels) << m.dump(2);
  EXPECT_EQ(m["n_valid"], n_valid);
  EXPECT_EQ(m["n_bad_2.0"], n_bad);
  EXPECT_EQ(m["n_bad_0.5"], n_bad);
  EXPECT_EQ(m["n_bad_4.0"], 0);
  EXPECT_NEAR(m["bad_2.0"].get<double>(), 100.0 * n_bad / n_valid, 1e-9);
  EXPECT_NEAR(m["totbad_2.0"].get<double>(), 100.0 * (n_bad + n_invalid) / kPixels, 1e-9);
  EXPECT_NEAR(m["invalid"].get<double>(), 100.0 * n_invalid / kPixels, 1e-9);
  EXPECT_NEAR(m["density"].get<double>(), 100.0 * n_valid / kPixels, 1e-9);
  EXPECT_NEAR(m["avgerr"].get<double>(), 3.0 * n_bad / n_valid, 1e-5);
}

TEST_F(cli_test_evaluate, MissingBaselineIsAnErrorAndIsNotCreated) {
  std::string base = dir / "no/baseline.json";
  RunResult r = evaluate({estimate("e", 0, 0), gt_path(), "--baseline", base});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  EXPECT_LT(r.exit_code, 4) << r.describe();
  expect_one_line_naming(r, {base});
  EXPECT_FALSE(exists(base)) << "a missing baseline must never be created";
}

TEST_F(cli_test_evaluate, RegressionAgainstABaselineFailsOnlyWhenWorse) {
  std::string gt = gt_path();
  std::string base = dir / "baseline.json";
  RunResult made = evaluate({estimate("good", 30, 0), gt, "--output", base});
  ASSERT_EQ(made.exit_code, 0) << made.describe();
  ASSERT_TRUE(exists(base));
  EXPECT_TRUE(made.out.empty()) << "--output moves the report off stdout\n" << made.describe();

  RunResult worse = evaluate({estimate("worse", 60, 0), gt, "--baseline", base});
  EXPECT_EQ(worse.exit_code, 1) << worse.describe();
  EXPECT_TRUE(contains(worse.err, "bad_2.0")) << worse.describe();
  EXPECT_EQ(worse.json()["regression"]["passed"], false);

  RunResult better = evaluate({estimate("better", 0, 0), gt, "--baseline", base});
  EXPECT_EQ(better.exit_code, 0) << better.describe();
  EXPECT_EQ(better.json()["regression"]["passed"], true);

  // A tolerance wide enough for the worsening of bad_2.0 (2.5% -> 5%), on that metric only.
  RunResult tolerated = evaluate({dir / "worse/scene.exr", gt, "--baseline", base, "--tolerance", "bad_2.0=5"});
  EXPECT_EQ(tolerated.exit_code, 0) << tolerated.describe();
}

TEST_F(cli_test_evaluate, MalformedToleranceIsAUsageError) {
  std::string gt = gt_path(), est = estimate("e", 0, 0), base = dir / "baseline.json";
  write_file(base, R"({"aggregate": {"bad_2.0": 0.0}, "frames": [{"id": "scene", "metrics": {"bad_2.0": 0.0}}]})");
  for (std::string tol : {"bad_2.0", "bad_2.0=abc", "bad_2.0=-1"}) {
    RunResult r = evaluate({est, gt, "--baseline", base, "--tolerance", tol});
    EXPECT_EQ(r.exit_code, 2) << tol << "\n" << r.describe();
    expect_one_line_naming(r, {"tolerance", tol.substr(tol.find('=') + 1)});
  }
}

TEST_F(cli_test_evaluate, IntegerGroundTruthWithoutEncodingIsAUsageError) {
  cv::Mat gt8;
  ground_truth().convertTo(gt8, CV_8U);
  std::string gt = dir / "gt.png";
  ASSERT_TRUE(cv::imwrite(gt, gt8));
  std::string est = estimate("e", 0, 0);
  RunResult r = evaluate({est, gt});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {gt, "encoding", "unknown"});

  RunResult stated = evaluate({est, gt, "--gt_encoding", "png:1"});
  EXPECT_EQ(stated.exit_code, 0) << stated.describe();
}

TEST_F(cli_test_evaluate, ErrorMapsWritesOnePngPerFrame) {
  std::string gt = gt_path();
  estimate("est", 30, 10);
  write_file(dir / "est/other.exr", "");
  io::write_disparity(dir / "est/other.exr", ground_truth(), io::DisparityEncoding::float_exr());
  json manifest{{"pairs",
                 {{{"id", "scene"}, {"left", "l.png"}, {"right", "r.png"}, {"gt", gt}},
                  {{"id", "other"}, {"left", "l.png"}, {"right", "r.png"}, {"gt", gt}}}}};
  write_file(dir / "manifest.json", manifest.dump());
  RunResult r = evaluate({"--manifest", dir / "manifest.json", "--estimates", dir / "est", "--error-maps",
                          dir / "maps", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["frames"].size(), 2u);
  for (const char* id : {"scene", "other"}) {
    std::string png = dir / (std::string("maps/") + id + ".png");
    cv::Mat map = cv::imread(png, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(map.empty()) << png << " missing or not a PNG";
    EXPECT_EQ(map.cols, kCols) << png;
    EXPECT_GT(map.rows, kRows) << png << ": the image and the legend strip below it";
    EXPECT_TRUE(exists(png + ".json")) << png;
  }
  EXPECT_EQ(list_dir(dir / "maps").size(), 4u);
}

TEST_F(cli_test_evaluate, HelpMentionsEveryConfigKeyWithItsDefault) {
  RunResult help = run_tool("noctua-evaluate", {"--help"});
  ASSERT_EQ(help.exit_code, 0) << help.describe();
  RunResult config = run_tool("noctua-evaluate", {"--print-config"});
  ASSERT_EQ(config.exit_code, 0) << config.describe();
  auto keys = dotted_keys(config.json());
  ASSERT_GT(keys.size(), 10u) << config.out;
  for (const auto& k : keys) {
    std::string entry = help_entry(help.out, k);
    EXPECT_FALSE(entry.empty()) << "--help does not mention --" << k;
    if (!entry.empty()) {
      EXPECT_TRUE(contains(entry, "default:")) << "--help gives no default for --" << k << ":\n" << entry;
    }
  }
}

TEST_F(cli_test_evaluate, VersionNamesToolAndGitRevision) {
  RunResult r = run_tool("noctua-evaluate", {"--version"});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(^noctua-evaluate \d+\.\d+\.\d+ \(git [0-9a-f]{7,40}(-dirty)?\)\n$)")))
      << r.describe();
}

}  // namespace
}  // namespace noctua::cli_test
