#include "detect/affinity.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace noctua::detect {

namespace {

double term(double a, double b, double alpha, double mu, double sigma) {
  const double e = std::max(std::abs(a - b), mu) - mu;
  return alpha * std::exp(-e * e / (2 * sigma * sigma));
}

constexpr int kPlaneIterations = 6;  // IRLS steps (converged well before on the test frames)
constexpr double kTukey = 4.685;     // biweight cut-off in robust spreads (95% efficiency)

}  // namespace

std::vector<std::string> AffinityOptions::violations(const std::string& p) const {
  std::vector<std::string> v = range_violations(*this, p);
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

void terminal_links(const FoveatedNodes& nodes, const std::vector<cv::Point2f>& centres, const std::vector<int>& members,
                    const AffinityOptions& o, std::vector<double>& source, std::vector<double>& sink,
                    TerminalScratch& s) {
  source.assign(members.size(), 0.0);
  sink.assign(members.size(), 0.0);
  s.index.clear();
  s.residual.clear();
  for (size_t k = 0; k < members.size(); ++k)
    if (std::isfinite(nodes.disparity[size_t(members[k])])) s.index.push_back(int(k)), s.residual.push_back(nodes.disparity[size_t(members[k])]);
  if (s.index.empty()) return;
  const size_t m = s.index.size();
  auto quantile = [&](double q) {
    s.values.assign(s.residual.begin(), s.residual.end());
    auto at = s.values.begin() + ptrdiff_t(q * double(m - 1));
    std::nth_element(s.values.begin(), at, s.values.end());
    return double(*at);
  };
  auto robust_spread = [&] {
    const double med = quantile(0.5);
    for (float& v : s.values) v = std::abs(v - float(med));
    auto mid = s.values.begin() + ptrdiff_t((m - 1) / 2);
    std::nth_element(s.values.begin(), mid, s.values.end());
    return std::max(1.4826 * double(*mid), o.min_spread_px);
  };
  if (o.plane_reference && m >= 3) {
    // IRLS with Tukey's biweight, from the constant plane at the reference
    // quantile: converges to the dominant plane, the nodes standing out of it
    // getting no weight. Coordinates centred and scaled for conditioning.
    cv::Point2d c(0, 0);
    double extent = 1;
    for (int k : s.index) c += cv::Point2d(centres[size_t(members[size_t(k)])]);
    c *= 1.0 / double(m);
    for (int k : s.index) {
      const cv::Point2d p = cv::Point2d(centres[size_t(members[size_t(k)])]) - c;
      extent = std::max(extent, std::max(std::abs(p.x), std::abs(p.y)));
    }
    cv::Vec3d plane(0, 0, quantile(o.reference_quantile));
    for (int it = 0; it < kPlaneIterations; ++it) {
      for (size_t i = 0; i < m; ++i) {
        const cv::Point2d p = (cv::Point2d(centres[size_t(members[size_t(s.index[i])])]) - c) / extent;
        s.residual[i] = nodes.disparity[size_t(members[size_t(s.index[i])])] - float(plane[0] * p.x + plane[1] * p.y + plane[2]);
      }
      const double cut = kTukey * robust_spread();
      cv::Matx33d A = cv::Matx33d::zeros();
      cv::Vec3d b(0, 0, 0);
      for (size_t i = 0; i < m; ++i) {
        const double u = s.residual[i] / cut;
        if (std::abs(u) >= 1) continue;
        const double w = (1 - u * u) * (1 - u * u);
        const cv::Point2d p = (cv::Point2d(centres[size_t(members[size_t(s.index[i])])]) - c) / extent;
        const cv::Vec3d x(p.x, p.y, 1);
        A += w * (x * x.t());
        b += w * nodes.disparity[size_t(members[size_t(s.index[i])])] * x;
      }
      // SVD: a degenerate layout (nodes along one line) gives the least-norm plane.
      cv::Mat sol;
      cv::solve(cv::Mat(A), cv::Mat(b), sol, cv::DECOMP_SVD);
      plane = cv::Vec3d(sol.ptr<double>());
    }
    for (size_t i = 0; i < m; ++i) {
      const cv::Point2d p = (cv::Point2d(centres[size_t(members[size_t(s.index[i])])]) - c) / extent;
      s.residual[i] = nodes.disparity[size_t(members[size_t(s.index[i])])] - float(plane[0] * p.x + plane[1] * p.y + plane[2]);
    }
  }
  const double ref = quantile(o.reference_quantile);
  const double spread = robust_spread();
  const double cap = o.terminal_weight * (o.intensity_alpha + o.disparity_alpha);
  for (size_t i = 0; i < m; ++i) {
    const double t = std::clamp(2 * (s.residual[i] - ref) / spread / o.contrast_full - 1, -1.0, 1.0);
    source[size_t(s.index[i])] = cap * std::max(t, 0.0);
    sink[size_t(s.index[i])] = cap * std::max(-t, 0.0);
  }
}

}  // namespace noctua::detect
