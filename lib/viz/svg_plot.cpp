#include "viz/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace noctua::viz {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#17becf"};
constexpr int kLeft = 70, kRight = 170, kTop = 40, kBottom = 55;  // margins, px; legend on the right

std::string fmt(const char* format, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string px(double v) { return fmt("%.2f", v); }

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// Tick label with as many decimals as the tick step needs (0.25 -> 2, 5 -> 0).
std::string tick_label(double v, double step) {
  int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  // A single value still needs an axis of some width.
  void widen_if_flat() {
    if (hi > lo) return;
    double half = lo == 0 ? 1.0 : std::abs(lo) * 0.5;
    lo -= half, hi += half;
  }
};

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  double raw = (hi - lo) / std::max(1, target);
  double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double norm = raw / mag;
  double step = (norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10) * mag;
  // The tolerance keeps a bound that is a multiple of step from gaining an extra tick.
  double first = std::floor(lo / step + 1e-9), last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last; ++k) ticks.push_back(k * step);
  return ticks;
}

std::string render_svg(const LinePlot& plot, int width, int height) {
  Range xr, yr;
  yr.add(0);
  for (const auto& s : plot.series)
    for (const auto& [x, y] : s.points) xr.add(x), yr.add(y);
  for (const auto& l : plot.lines) yr.add(l.y);
  if (!std::isfinite(xr.lo)) xr.add(0);  // no data at all: an empty frame
  xr.widen_if_flat();
  yr.widen_if_flat();
  std::vector<double> xt = nice_ticks(xr.lo, xr.hi, 8), yt = nice_ticks(yr.lo, yr.hi, 6);
  double x0 = xt.front(), x1 = xt.back(), y0 = yt.front(), y1 = yt.back();
  double pw = width - kLeft - kRight, ph = height - kTop - kBottom;
  auto sx = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * pw; };
  auto sy = [&](double y) { return kTop + ph - (y - y0) / (y1 - y0) * ph; };

  std::string o = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
       std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<text x=\"" + px(kLeft + pw / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" +
       escape(plot.title) + "</text>\n";
  for (double t : xt) {
    o += "<line x1=\"" + px(sx(t)) + "\" y1=\"" + px(kTop) + "\" x2=\"" + px(sx(t)) + "\" y2=\"" + px(kTop + ph) +
         "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + px(sx(t)) + "\" y=\"" + px(kTop + ph + 16) + "\" text-anchor=\"middle\">" +
         tick_label(t, xt[1] - xt[0]) + "</text>\n";
  }
  for (double t : yt) {
    o += "<line x1=\"" + px(kLeft) + "\" y1=\"" + px(sy(t)) + "\" x2=\"" + px(kLeft + pw) + "\" y2=\"" + px(sy(t)) +
         "\" stroke=\"#e0e0e0\"/>\n";
    o += "<text x=\"" + px(kLeft - 6) + "\" y=\"" + px(sy(t) + 4) + "\" text-anchor=\"end\">" +
         tick_label(t, yt[1] - yt[0]) + "</text>\n";
  }
  o += "<rect x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" + px(pw) + "\" height=\"" + px(ph) +
       "\" fill=\"none\" stroke=\"black\"/>\n";
  o += "<text x=\"" + px(kLeft + pw / 2) + "\" y=\"" + px(height - 14) + "\" text-anchor=\"middle\">" +
       escape(plot.x_label) + "</text>\n";
  o += "<text transform=\"translate(18 " + px(kTop + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
       escape(plot.y_label) + "</text>\n";
  for (const auto& l : plot.lines) {
    o += "<line x1=\"" + px(kLeft) + "\" y1=\"" + px(sy(l.y)) + "\" x2=\"" + px(kLeft + pw) + "\" y2=\"" +
         px(sy(l.y)) + "\" stroke=\"#555555\" stroke-dasharray=\"3 3\"/>\n";
    o += "<text x=\"" + px(kLeft + pw - 4) + "\" y=\"" + px(sy(l.y) - 4) + "\" text-anchor=\"end\" fill=\"#555555\">" +
         escape(l.label) + "</text>\n";
  }
  int entry = 0;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    if (s.points.empty()) continue;
    const char* colour = kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
    std::string dash = s.dashed ? "\" stroke-dasharray=\"6 4" : "";
    if (s.markers) {
      for (const auto& [x, y] : s.points)
        o += "<circle cx=\"" + px(sx(x)) + "\" cy=\"" + px(sy(y)) + "\" r=\"2.5\" fill=\"" + colour + "\"/>\n";
    } else {
      o += "<polyline fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"2" + dash + "\" points=\"";
      for (size_t k = 0; k < s.points.size(); ++k)
        o += (k ? " " : "") + px(sx(s.points[k].first)) + "," + px(sy(s.points[k].second));
      o += "\"/>\n";
    }
    double ly = kTop + 10 + 18 * entry++, lx = kLeft + pw + 12;
    o += "<line x1=\"" + px(lx) + "\" y1=\"" + px(ly) + "\" x2=\"" + px(lx + 24) + "\" y2=\"" + px(ly) +
         "\" stroke=\"" + colour + "\" stroke-width=\"2" + dash + "\"/>\n";
    o += "<text x=\"" + px(lx + 30) + "\" y=\"" + px(ly + 4) + "\">" + escape(s.label) + "</text>\n";
  }
  o += "</svg>\n";
  return o;
}

}  // namespace noctua::viz
