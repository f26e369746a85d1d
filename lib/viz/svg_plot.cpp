#include "viz/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace noctua::viz {
namespace {

// Colour-blind-safe palette (Okabe-Ito), in order of use.
const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// Shortest of %g that shows the tick step's precision.
std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-9) v = 0;
  char buf[32];
  const int decimals = std::max(0, int(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4))
    std::snprintf(buf, sizeof buf, "%.3g", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 6), v);
  return buf;
}

struct Range {
  double lo, hi;
};

Range data_range(const std::vector<PlotSeries>& series, bool x) {
  Range r{INFINITY, -INFINITY};
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        const double v = x ? s.x[i] : s.y[i];
        r.lo = std::min(r.lo, v), r.hi = std::max(r.hi, v);
      }
  if (!(r.lo <= r.hi)) r = {0, 1};
  if (r.hi - r.lo < 1e-12 * std::max(1.0, std::abs(r.hi))) r.lo -= 0.5, r.hi += 0.5;  // one value: a unit span
  return r;
}

// The axis range: given limits where finite, else the data's padded to ticks.
Range axis(double lo, double hi, Range data) {
  const std::vector<double> t = nice_ticks(data.lo, data.hi);
  return {std::isfinite(lo) ? lo : t.front(), std::isfinite(hi) ? hi : t.back()};
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo, hi};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::floor(lo / step) * step; v < hi + step * 0.999; v += step) t.push_back(v);
  return t;
}

std::string svg_plot(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  if (spec.width < 100 || spec.width > 10000 || spec.height < 100 || spec.height > 10000)
    throw std::invalid_argument("svg_plot: size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                " outside [100, 10000] pixels");
  for (const auto& s : series)
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("svg_plot: series '" + s.name + "' has " + std::to_string(s.x.size()) + " x and " +
                                  std::to_string(s.y.size()) + " y values");
  const Range xr = axis(spec.x_min, spec.x_max, data_range(series, true));
  const Range yr = axis(spec.y_min, spec.y_max, data_range(series, false));
  // Plot area inside margins for the ticks, labels and title.
  const double L = 70, R = spec.width - 20.0, T = spec.title.empty() ? 20 : 40, B = spec.height - 50.0;
  auto px = [&](double x) { return L + (x - xr.lo) / (xr.hi - xr.lo) * (R - L); };
  auto py = [&](double y) { return B - (y - yr.lo) / (yr.hi - yr.lo) * (B - T); };
  auto inside = [&](double x, double y) { return x >= xr.lo && x <= xr.hi && y >= yr.lo && y <= yr.hi; };

  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << spec.width << "\" height=\"" << spec.height
    << "\" viewBox=\"0 0 " << spec.width << ' ' << spec.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!spec.title.empty())
    o << "<text x=\"" << spec.width / 2.0 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">" << escape(spec.title)
      << "</text>\n";
  // Grid and ticks.
  const std::vector<double> xt = nice_ticks(xr.lo, xr.hi), yt = nice_ticks(yr.lo, yr.hi);
  for (double t : xt) {
    if (t < xr.lo - 1e-12 || t > xr.hi + 1e-12) continue;
    o << "<line x1=\"" << px(t) << "\" y1=\"" << T << "\" x2=\"" << px(t) << "\" y2=\"" << B
      << "\" stroke=\"#ddd\"/><text x=\"" << px(t) << "\" y=\"" << B + 16 << "\" text-anchor=\"middle\">"
      << tick_label(t, xt.size() > 1 ? xt[1] - xt[0] : 1) << "</text>\n";
  }
  for (double t : yt) {
    if (t < yr.lo - 1e-12 || t > yr.hi + 1e-12) continue;
    o << "<line x1=\"" << L << "\" y1=\"" << py(t) << "\" x2=\"" << R << "\" y2=\"" << py(t)
      << "\" stroke=\"#ddd\"/><text x=\"" << L - 6 << "\" y=\"" << py(t) + 4 << "\" text-anchor=\"end\">"
      << tick_label(t, yt.size() > 1 ? yt[1] - yt[0] : 1) << "</text>\n";
  }
  o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << R - L << "\" height=\"" << B - T
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  o << "<text x=\"" << (L + R) / 2 << "\" y=\"" << spec.height - 12 << "\" text-anchor=\"middle\">"
    << escape(spec.x_label) << "</text>\n";
  o << "<text transform=\"translate(16," << (T + B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escape(spec.y_label) << "</text>\n";
  // Series, clipped to the plot area.
  o << "<defs><clipPath id=\"area\"><rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << R - L << "\" height=\""
    << B - T << "\"/></clipPath></defs>\n<g clip-path=\"url(#area)\">\n";
  size_t next = 0;
  std::vector<std::pair<std::string, std::string>> legend;
  for (const auto& s : series) {
    const std::string colour = s.colour.empty() ? kPalette[next++ % (sizeof kPalette / sizeof *kPalette)] : s.colour;
    if (!s.name.empty()) legend.push_back({s.name, colour});
    if (s.style == PlotSeries::Style::points) {
      for (size_t i = 0; i < s.x.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && inside(s.x[i], s.y[i]))
          o << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"2.5\" fill=\"" << colour << "\"/>\n";
      continue;
    }
    // Lines (and steps) break at non-finite pairs.
    std::string pts;
    auto flush = [&] {
      if (!pts.empty()) o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"" << pts << "\"/>\n";
      pts.clear();
    };
    char buf[64];
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      if (s.style == PlotSeries::Style::steps && !pts.empty()) {
        std::snprintf(buf, sizeof buf, "%.1f,%.1f ", px(s.x[i]), py(s.y[i - 1]));
        pts += buf;
      }
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", px(s.x[i]), py(s.y[i]));
      pts += buf;
    }
    flush();
  }
  o << "</g>\n";
  for (size_t i = 0; i < legend.size(); ++i) {
    const double y = T + 14 + 16.0 * double(i);
    o << "<line x1=\"" << R - 150 << "\" y1=\"" << y - 4 << "\" x2=\"" << R - 130 << "\" y2=\"" << y - 4 << "\" stroke=\""
      << legend[i].second << "\" stroke-width=\"3\"/><text x=\"" << R - 125 << "\" y=\"" << y << "\">"
      << escape(legend[i].first) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace noctua::viz
