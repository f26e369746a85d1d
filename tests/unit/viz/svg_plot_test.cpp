// SVG plots: nice ticks, series drawn (lines break at NaN, points outside the
// axes left out, steps), text escaped, bad input refused.
#include "viz/svg_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace noctua::viz {
namespace {

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(svg_plot, NiceTicksAreOneTwoFiveTimesAPowerOfTen) {
  EXPECT_EQ(nice_ticks(0, 10), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const auto t = nice_ticks(0.03, 0.97);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_NEAR(t[1], 0.2, 1e-12);
  EXPECT_NEAR(t.back(), 1.0, 1e-12);
  const auto big = nice_ticks(-3700, 12100);
  EXPECT_NEAR(big[1] - big[0], 5000, 1e-9);
  EXPECT_LE(big.front(), -3700);
  EXPECT_GE(big.back(), 12100);
}

TEST(svg_plot, LinesBreakAtNaNAndPointsOutsideTheAxesAreLeftOut) {
  PlotSpec spec;
  spec.title = "error vs range";
  spec.x_label = "range [m]";
  spec.y_label = "error [m]";
  spec.y_max = 1.0;
  PlotSeries line{"2 dz", {1, 2, 3, NAN, 5, 6}, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}};
  PlotSeries pts{"track <error>", {1, 2, 3}, {0.05, 2.0, 0.15}, PlotSeries::Style::points};
  const std::string svg = svg_plot(spec, {line, pts});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 2u);  // 1-3 and 5-6
  EXPECT_EQ(count(svg, "<circle"), 2u);    // y = 2.0 is above y_max
  EXPECT_NE(svg.find("track &lt;error&gt;"), std::string::npos);
  EXPECT_NE(svg.find(">error vs range<"), std::string::npos);
  EXPECT_NE(svg.find(">range [m]<"), std::string::npos);
}

TEST(svg_plot, StepsHaveTwoVerticesPerValueAfterTheFirst) {
  PlotSeries s{"hist", {0, 1, 2}, {3, 1, 2}, PlotSeries::Style::steps};
  const std::string svg = svg_plot(PlotSpec{}, {s});
  const size_t at = svg.find("points=\"");
  ASSERT_NE(at, std::string::npos);
  const std::string pts = svg.substr(at + 8, svg.find('"', at + 8) - at - 8);
  EXPECT_EQ(count(pts, ","), 5u);
}

TEST(svg_plot, BadInputIsRefused) {
  EXPECT_THROW(svg_plot(PlotSpec{}, {PlotSeries{"a", {1, 2}, {1}}}), std::invalid_argument);
  PlotSpec tiny;
  tiny.width = 10;
  EXPECT_THROW(svg_plot(tiny, {}), std::invalid_argument);
  // No data at all still gives a valid, empty plot.
  EXPECT_NE(svg_plot(PlotSpec{}, {}).find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace noctua::viz
