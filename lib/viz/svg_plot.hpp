#pragma once
// A minimal line plot rendered as a self-contained SVG document (no scripts, no
// external fonts or styles): linear axes with 1-2-5 ticks, one coloured
// polyline (or a dot per point) per series, labelled horizontal reference
// lines, a legend.
// Deterministic text (fixed number formatting), so equal plots are equal bytes.
#include <string>
#include <utility>
#include <vector>

namespace noctua::viz {

struct PlotSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (x, y) in data units, drawn in order
  bool dashed = false;
  bool markers = false;  // a dot per point instead of a line (measurements)
};

struct PlotLine {
  std::string label;  // written at the right end of the line
  double y = 0;       // a horizontal line at this data value
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;  // empty series are left out (also from the legend)
  std::vector<PlotLine> lines;
};

// Ascending tick values k * step (step = 1, 2 or 5 x 10^n) covering [lo, hi] with
// about `target` intervals; the first tick <= lo and the last >= hi. lo < hi.
std::vector<double> nice_ticks(double lo, double hi, int target);

// The x axis spans the data; the y axis spans the data, the lines and 0.
std::string render_svg(const LinePlot& plot, int width_px = 760, int height_px = 480);

}  // namespace noctua::viz
