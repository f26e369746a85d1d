#include "detect/affinity.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace noctua::detect {

namespace {

std::string violation(const std::string& key, double v, const std::string& why) {
  std::ostringstream s;
  s << key << " = " << v << ": " << why;
  return s.str();
}

double term(double a, double b, double alpha, double mu, double sigma) {
  const double e = std::max(std::abs(a - b), mu) - mu;
  return alpha * std::exp(-e * e / (2 * sigma * sigma));
}

float lower_median(std::vector<float>& v) {
  auto mid = v.begin() + (v.size() - 1) / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

std::vector<std::string> AffinityOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  auto in = [&](const char* key, double x, double lo, double hi) {
    if (!(x >= lo && x <= hi)) {
      std::ostringstream w;
      w << "must be in [" << lo << ", " << hi << "]";
      v.push_back(violation(p + key, x, w.str()));
    }
  };
  in("intensity_alpha", intensity_alpha, 0, 1e6);
  in("intensity_mu", intensity_mu, 0, 1e6);
  in("intensity_sigma", intensity_sigma, 1e-6, 1e6);
  in("disparity_alpha", disparity_alpha, 0, 1e6);
  in("disparity_mu", disparity_mu, 0, 1e4);
  in("disparity_sigma", disparity_sigma, 1e-6, 1e4);
  in("terminal_weight", terminal_weight, 0, 1e6);
  in("contrast_full", contrast_full, 1e-3, 1e3);
  in("min_spread_px", min_spread_px, 1e-3, 1e4);
  in("reference_quantile", reference_quantile, 0, 0.5);
  if (!(intensity_alpha + disparity_alpha > 0))
    v.push_back(violation(p + "disparity_alpha", disparity_alpha, "intensity_alpha + disparity_alpha must be > 0"));
  return v;
}

void edge_weights(const FoveatedNodes& nodes, const std::vector<std::pair<int, int>>& edges,
                  const AffinityOptions& o, std::vector<double>& w) {
  w.resize(edges.size());
  const double total = o.intensity_alpha + o.disparity_alpha;
  for (size_t e = 0; e < edges.size(); ++e) {
    const size_t i = size_t(edges[e].first), j = size_t(edges[e].second);
    const double wi = term(nodes.intensity[i], nodes.intensity[j], o.intensity_alpha, o.intensity_mu, o.intensity_sigma);
    const float di = nodes.disparity[i], dj = nodes.disparity[j];
    if (std::isfinite(di) && std::isfinite(dj))
      w[e] = wi + term(di, dj, o.disparity_alpha, o.disparity_mu, o.disparity_sigma);
    else
      w[e] = o.intensity_alpha > 0 ? wi * total / o.intensity_alpha : 0.0;
  }
}

void terminal_links(const FoveatedNodes& nodes, const std::vector<int>& members, const AffinityOptions& o,
                    std::vector<double>& source, std::vector<double>& sink, std::vector<float>& scratch) {
  source.assign(members.size(), 0.0);
  sink.assign(members.size(), 0.0);
  scratch.clear();
  for (int n : members)
    if (std::isfinite(nodes.disparity[size_t(n)])) scratch.push_back(nodes.disparity[size_t(n)]);
  if (scratch.empty()) return;
  auto at = scratch.begin() + ptrdiff_t(o.reference_quantile * double(scratch.size() - 1));
  std::nth_element(scratch.begin(), at, scratch.end());
  const float ref = *at;
  const float med = lower_median(scratch);
  for (float& d : scratch) d = std::abs(d - med);
  const double spread = std::max(1.4826 * double(lower_median(scratch)), o.min_spread_px);
  const double cap = o.terminal_weight * (o.intensity_alpha + o.disparity_alpha);
  for (size_t k = 0; k < members.size(); ++k) {
    const float d = nodes.disparity[size_t(members[k])];
    if (!std::isfinite(d)) continue;
    const double t = std::clamp(2 * (d - ref) / spread / o.contrast_full - 1, -1.0, 1.0);
    source[k] = cap * std::max(t, 0.0);
    sink[k] = cap * std::max(-t, 0.0);
  }
}

}  // namespace noctua::detect
