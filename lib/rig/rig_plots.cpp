#include "rig/rig_plots.hpp"

#include <cstdio>

#include "viz/svg_plot.hpp"

namespace noctua::rig {
using viz::LinePlot;
using viz::PlotSeries;
using viz::render_svg;

namespace {

constexpr int kSamples = 200;  // points per curve: smooth at plot size

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

}  // namespace

std::string range_accuracy_svg(const RigAnalysis& a) {
  LinePlot plot;
  plot.title = "Range accuracy dz = Z^2 dp / (f B)";
  plot.x_label = "depth Z [m]";
  plot.y_label = "depth error dz [m]";
  const Interval sweep{a.options.ranges.min_m, a.options.ranges.max_m};
  for (const auto& p : a.pairs) {
    char label[96];
    std::snprintf(label, sizeof label, "%s (dp %g px)", p.spec.name.c_str(), p.spec.subpixel_px);
    PlotSeries s{label, {}, false};
    if (auto field = intersect(p.range_field, sweep))
      for (int i = 0; i <= kSamples; ++i) {
        double z = field->near_m + field->length_m() * i / kSamples;
        s.points.emplace_back(z, depth_error_m(p.spec, z));
      }
    plot.series.push_back(s);
  }
  const AccuracyRequirement& req = a.options.accuracy;
  char label[64];
  std::snprintf(label, sizeof label, "%g %% of Z", req.max_dz_percent);
  plot.series.push_back({label, {{sweep.near_m, sweep.near_m * req.max_dz_percent / 100},
                                 {sweep.far_m, sweep.far_m * req.max_dz_percent / 100}}, true});
  plot.lines.push_back({"max dz " + metres(req.max_dz_m), req.max_dz_m});
  return render_svg(plot);
}

std::string stopping_distance_svg(const RigAnalysis& a) {
  LinePlot plot;
  plot.title = "Stopping distance vs detection range";
  plot.x_label = "speed v [km/h]";
  plot.y_label = "stopping distance D [m]";
  // Sampled more finely than the table's speeds: the curves are parabolas.
  const double v0 = a.speeds_kmh.front(), v1 = a.speeds_kmh.back();
  for (size_t j = 0; j < a.slopes_deg.size(); ++j) {
    char label[32];
    std::snprintf(label, sizeof label, "slope %g deg", a.slopes_deg[j]);
    PlotSeries s{label, {}, false};
    for (int i = 0; i <= kSamples; ++i) {
      double kmh = v0 + (v1 - v0) * i / kSamples;
      s.points.emplace_back(kmh, a.options.stopping.distance_m(kmh * kMpsPerKmh, a.slopes_rad[j]));
    }
    plot.series.push_back(s);
  }
  for (const auto& p : a.pairs)
    if (p.detection_range_m) plot.lines.push_back({p.spec.name + " detects to " + metres(*p.detection_range_m),
                                                   *p.detection_range_m});
  return render_svg(plot);
}

}  // namespace noctua::rig
