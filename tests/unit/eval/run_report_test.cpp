#include "eval/run_report.hpp"

#include <gtest/gtest.h>

#include <regex>

namespace noctua::eval {
namespace {

using nlohmann::json;

RunReport full_report() {
  RunReport r;
  r.title = "run <one> & \"two\"";
  r.run = {{"preset", "configs/pipelines/lwir.json"}, {"sequence", "http://example.org/seq"}};
  r.stage_options = {{"disparity", {{"matcher", "sgm"}, {"note", "</pre><script>x</script>"}}}};
  StageTimings t{"disparity", 3, 0.5, {{"total", summarize_timings({10, 20, 30})}, {"read_ms", summarize_timings({1, 2, 3})}}};
  r.timings = {t};
  r.density = {{"raw (disp/)", {{"000000", 50}, {"000001", 60}, {"000002", 55}}}};
  RangeHistogram h = make_range_histogram({0, 10, 10});
  add_frame(h, cv::Mat(4, 4, CV_32F, cv::Scalar(10.0f)), {100.0, 0.5, 0.0});
  r.histograms = {{"raw (disp/)", h}};
  RangeAccuracy a = make_range_accuracy({0, 10, 10});
  cv::Mat gt(2, 2, CV_32F, cv::Scalar(10.0f));
  add_frame(a, cv::Mat(gt + 0.5f), gt, {100.0, 0.5, 0.0});
  r.accuracy = a;
  r.evaluation = {{"region", "nonocc"},
                  {"aggregate", {{"n_frames", 1}, {"bad_2.0", 12.5}, {"density", 80.0}}},
                  {"frames", {{{"id", "<f0>"}, {"metrics", {{"bad_2.0", 12.5}}}}}}};
  r.filters = {{"blob", 1000, 100, 0, 3}};
  r.maps = {{"grid/costmap.png", {0x89, 'P', 'N', 'G'}}};
  r.tracks = {{0, 1, 20.0}, {1, 1, 19.0}, {1, 2, std::nan("")}};
  r.detect_frames = 2;
  r.worst_metric = "bad_2.0";
  r.worst = {{"<f0>", 12.5, {"est", {1, 2, 3}}, {"err", {4, 5, 6}}}};
  return r;
}

TEST(RunReport, EverySectionIsPresentOnce) {
  const std::string html = render_run_report(full_report());
  for (const auto& id : report_section_ids()) {
    const std::string tag = "<section id=\"" + id + "\">";
    const size_t at = html.find(tag);
    ASSERT_NE(at, std::string::npos) << id;
    EXPECT_EQ(html.find(tag, at + 1), std::string::npos) << id;
  }
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(RunReport, IsSelfContained) {
  const std::string html = render_run_report(full_report());
  // No external reference: the only text that could name one (run.json's
  // sequence) is escaped into a <pre>, never into an attribute.
  const std::regex ref(R"((src|href)\s*=\s*"(?!data:|#)[^"]*")", std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, ref));
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("xmlns=\"http"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  // Images are inline.
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw==\""), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
}

TEST(RunReport, EscapesEveryText) {
  const std::string html = render_run_report(full_report());
  EXPECT_NE(html.find("<title>run &lt;one&gt; &amp; &quot;two&quot;</title>"), std::string::npos);
  EXPECT_NE(html.find("&lt;/pre&gt;&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("&lt;f0&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<f0>"), std::string::npos);
}

TEST(RunReport, ShowsTheNumbers) {
  const std::string html = render_run_report(full_report());
  EXPECT_NE(html.find("<td>6.0</td>"), std::string::npos);      // 3 frames / 0.5 s
  EXPECT_NE(html.find("<td>20.0</td><td>30.0</td>"), std::string::npos);  // median, p95 of total
  EXPECT_NE(html.find("<td>10.00</td>"), std::string::npos);    // blob: 100 of 1000 removed
  EXPECT_NE(html.find("dp = 0.500 px"), std::string::npos);
  EXPECT_NE(html.find("<td>12.500</td>"), std::string::npos);   // accuracy table
  EXPECT_NE(html.find("2 frames, 2 tracks."), std::string::npos);
}

TEST(RunReport, EmptySectionsSayWhy) {
  RunReport r;
  r.title = "empty";
  r.missing["maps"] = "No grid/map.json (grid stage not run).";
  const std::string html = render_run_report(r);
  EXPECT_NE(html.find("<p class=\"missing\">No grid/map.json (grid stage not run).</p>"), std::string::npos);
  size_t n = 0;
  for (size_t at = html.find("class=\"missing\""); at != std::string::npos; at = html.find("class=\"missing\"", at + 1))
    ++n;
  EXPECT_EQ(n, report_section_ids().size());
}

TEST(RunReport, EqualInputsGiveEqualBytes) {
  EXPECT_EQ(render_run_report(full_report()), render_run_report(full_report()));
}

}  // namespace
}  // namespace noctua::eval
