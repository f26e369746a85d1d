#pragma once
// Self-contained SVG line and scatter plots for reports and must-show figures
// (error vs range against a theoretical curve, histograms as steps): axes with
// "nice" ticks (1, 2, 5 x 10^k), labels, a legend, no external assets.
#include <limits>
#include <string>
#include <vector>

namespace noctua::viz {

struct PlotSeries {
  std::string name;              // legend text ("" = not in the legend)
  std::vector<double> x, y;      // same length; non-finite pairs are skipped (a line breaks there)
  enum class Style { line, points, steps } style = Style::line;
  std::string colour = "";       // CSS colour; "" = the palette's next
};

struct PlotSpec {
  std::string title, x_label, y_label;
  int width = 640, height = 400;  // pixels
  // Axis ranges; NaN = from the data (padded to the enclosing ticks).
  static constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();
  double x_min = kAuto, x_max = kAuto, y_min = kAuto, y_max = kAuto;
};

// The plot as an <svg> document. Throws std::invalid_argument when a series'
// x and y differ in length or the size is not in [100, 10000] pixels.
std::string svg_plot(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// Tick positions covering [lo, hi] with about `target` steps of 1, 2 or 5 x 10^k.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace noctua::viz
