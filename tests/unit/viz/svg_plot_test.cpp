// The SVG line plot: tick choice, data-to-pixel mapping, escaping, skipped series.
#include "viz/svg_plot.hpp"

#include <gtest/gtest.h>

namespace noctua::viz {
namespace {

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(SvgPlot, NiceTicksCoverTheRangeInOneTwoFiveSteps) {
  EXPECT_EQ(nice_ticks(0, 9.3, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(1.2, 18.9, 8), (std::vector<double>{0, 5, 10, 15, 20}));
  EXPECT_EQ(nice_ticks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));  // bounds on the grid: no extra tick
  std::vector<double> small = nice_ticks(0.0012, 0.0041, 6);  // raw step 0.00048 -> 0.0005
  ASSERT_EQ(small.size(), 8u);
  EXPECT_NEAR(small.front(), 0.001, 1e-15);
  EXPECT_NEAR(small.back(), 0.0045, 1e-15);
}

TEST(SvgPlot, DataCornersMapToThePlotBox) {
  LinePlot plot;
  plot.title = "t";
  plot.series.push_back({"a", {{0, 0}, {10, 10}}, false});
  std::string svg = render_svg(plot, 760, 480);
  // Margins 70 left, 170 right, 40 top, 55 bottom; ticks 0..10 on both axes.
  EXPECT_NE(svg.find("points=\"70.00,425.00 590.00,40.00\""), std::string::npos) << svg;
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
}

TEST(SvgPlot, EscapesTextLeavesOutEmptySeriesAndDrawsLines) {
  LinePlot plot;
  plot.title = "dz <= 0.5 m & more";
  plot.series.push_back({"with points", {{1, 1}, {2, 4}, {3, 9}}, true});
  plot.series.push_back({"empty", {}, false});
  plot.lines.push_back({"limit", 5});
  std::string svg = render_svg(plot);
  EXPECT_NE(svg.find("dz &lt;= 0.5 m &amp; more"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 1u);
  EXPECT_EQ(count(svg, "stroke-dasharray=\"6 4\""), 2u);  // the dashed series and its legend entry
  EXPECT_EQ(svg.find(">empty<"), std::string::npos);
  EXPECT_NE(svg.find(">limit<"), std::string::npos);
}

TEST(SvgPlot, MarkersAreADotPerPoint) {
  LinePlot plot;
  plot.series.push_back({"measured", {{1, 1}, {2, 4}, {3, 9}}, false, true});
  plot.series.push_back({"model", {{0, 0}, {3, 9}}, false});
  std::string svg = render_svg(plot);
  EXPECT_EQ(count(svg, "<circle"), 3u);
  EXPECT_EQ(count(svg, "<polyline"), 1u);
  EXPECT_NE(svg.find(">measured<"), std::string::npos);
}

}  // namespace
}  // namespace noctua::viz
