#include "eval/regression.hpp"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace noctua::eval {
namespace {

using nlohmann::json;

json doc(double bad2, double density, double frame_a_bad2 = 1.0) {
  return json{{"aggregate", {{"bad_2.0", bad2}, {"density", density}, {"n_frames", 2}}},
              {"frames",
               {{{"id", "a"}, {"metrics", {{"bad_2.0", frame_a_bad2}, {"density", density}}}},
                {{"id", "b"}, {"metrics", {{"bad_2.0", 2.0}, {"density", density}}}}}}};
}

bool any_contains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(text) != std::string::npos; });
}

TEST(Regression, ParseTolerances) {
  const std::vector<Tolerance> t = parse_tolerances({"bad_2.0=0.1", "density=2"});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].metric, "bad_2.0");
  EXPECT_DOUBLE_EQ(t[0].value, 0.1);
  EXPECT_EQ(t[1].metric, "density");
  EXPECT_DOUBLE_EQ(t[1].value, 2.0);
  EXPECT_TRUE(parse_tolerances({}).empty());
}

TEST(Regression, ParseTolerancesRejectsBadSpecs) {
  for (const char* spec : {"bad_2.0", "=0.1", "bad_2.0=", "bad_2.0=abc", "bad_2.0=-1",
                           "bad_2.0=inf", "bad_2.0 = 1", "bad_2.0=0.1x"}) {
    try {
      parse_tolerances({spec});
      ADD_FAILURE() << "accepted " << spec;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage) << spec;
      EXPECT_NE(std::string(e.what()).find("tolerance"), std::string::npos) << e.what();
    }
  }
  try {
    parse_tolerances({"d1_all=1", "d1_all=2"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tolerance.d1_all = 2"), std::string::npos) << e.what();
  }
}

TEST(Regression, EqualAndBetterPass) {
  const auto tol = parse_tolerances({"bad_2.0=0", "density=0"});
  EXPECT_TRUE(check_regression(doc(5.0, 80.0), doc(5.0, 80.0), tol, "base").passed);
  // Lower bad and higher density are both improvements.
  const RegressionResult r = check_regression(doc(3.0, 90.0), doc(5.0, 80.0), tol, "base");
  EXPECT_TRUE(r.passed);
  EXPECT_TRUE(r.failures.empty());
  EXPECT_TRUE(any_contains(r.lines, "bad_2.0: current 3, baseline 5 (-2, tolerance 0"));
}

TEST(Regression, WorseFailsOnlyBeyondTolerance) {
  const json base = doc(5.0, 80.0);
  EXPECT_TRUE(check_regression(doc(5.1, 80.0), base, parse_tolerances({"bad_2.0=0.2"}), "b")
                  .passed);
  const RegressionResult r =
      check_regression(doc(5.3, 80.0), base, parse_tolerances({"bad_2.0=0.2"}), "b");
  EXPECT_FALSE(r.passed);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures[0].find("WORSE"), std::string::npos) << r.failures[0];

  // density is higher-better: a drop beyond tolerance fails, a rise never does.
  EXPECT_FALSE(
      check_regression(doc(5.0, 78.0), base, parse_tolerances({"density=1"}), "b").passed);
  EXPECT_TRUE(
      check_regression(doc(5.0, 79.5), base, parse_tolerances({"density=1"}), "b").passed);
  EXPECT_TRUE(
      check_regression(doc(5.0, 99.0), base, parse_tolerances({"density=0"}), "b").passed);
}

TEST(Regression, MissingMetricFails) {
  const json base = doc(5.0, 80.0);
  RegressionResult r = check_regression(doc(5.0, 80.0), base, parse_tolerances({"d1_all=1"}),
                                        "configs/baselines/x.json");
  EXPECT_FALSE(r.passed);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures[0].find("d1_all: missing from the baseline 'configs/baselines/x.json'"),
            std::string::npos)
      << r.failures[0];

  json cur = doc(5.0, 80.0);
  cur["aggregate"].erase("bad_2.0");
  r = check_regression(cur, base, parse_tolerances({"bad_2.0=1"}), "b");
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(any_contains(r.failures, "missing from the current run"));
}

TEST(Regression, NullValueFails) {
  json cur = doc(5.0, 80.0);
  cur["aggregate"]["bad_2.0"] = nullptr;
  const RegressionResult r =
      check_regression(cur, doc(5.0, 80.0), parse_tolerances({"bad_2.0=100"}), "b");
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(any_contains(r.failures, "not a number in the current run"));
}

TEST(Regression, WithoutTolerancesChecksAllCommonMetricsExactly) {
  json cur = doc(5.0, 80.0);
  cur["aggregate"]["n_frames"] = 3;           // counts are not checked
  cur["aggregate"]["only_current"] = 1.0;     // noted, not checked
  RegressionResult r = check_regression(cur, doc(5.0, 80.0), {}, "b");
  EXPECT_TRUE(r.passed) << (r.failures.empty() ? "" : r.failures[0]);
  EXPECT_TRUE(any_contains(r.lines, "n_frames is a count"));
  EXPECT_TRUE(any_contains(r.lines, "only_current is in the current run"));

  r = check_regression(doc(5.0000001, 80.0), doc(5.0, 80.0), {}, "b");
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(any_contains(r.failures, "bad_2.0"));

  const json empty_agg = {{"aggregate", json::object()}};
  EXPECT_FALSE(check_regression(empty_agg, empty_agg, {}, "b").passed);
}

TEST(Regression, FramesMustMatchAndWorseFramesAreListed) {
  const auto tol = parse_tolerances({"bad_2.0=0.5"});
  // Aggregate within tolerance, frame "a" much worse: listed, not failed.
  RegressionResult r = check_regression(doc(5.0, 80.0, 9.0), doc(5.0, 80.0, 1.0), tol, "b");
  EXPECT_TRUE(r.passed);
  EXPECT_TRUE(any_contains(r.lines, "frame a: bad_2.0 9 vs 1"));
  EXPECT_FALSE(any_contains(r.lines, "frame b:"));

  json cur = doc(5.0, 80.0);
  cur["frames"].erase(1);
  r = check_regression(cur, doc(5.0, 80.0), tol, "b");
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(any_contains(r.failures, "frame b: in the baseline 'b' but not in the current run"));
}

TEST(Regression, MalformedDocumentsThrow) {
  const auto tol = parse_tolerances({"bad_2.0=0"});
  EXPECT_THROW(check_regression(json::array(), doc(1, 1), tol, "b"), Error);
  EXPECT_THROW(check_regression(doc(1, 1), json{{"frames", json::array()}}, tol, "b"), Error);
  json dup = doc(1, 1);
  dup["frames"][1]["id"] = "a";
  EXPECT_THROW(check_regression(doc(1, 1), dup, tol, "b"), Error);
  json noid = doc(1, 1);
  noid["frames"][0].erase("id");
  try {
    check_regression(noid, doc(1, 1), tol, "b");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kRuntime);
    EXPECT_NE(std::string(e.what()).find("frames[0]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace noctua::eval
