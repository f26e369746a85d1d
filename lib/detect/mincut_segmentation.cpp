#include "detect/mincut_segmentation.hpp"

#include <maxflow/graph.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace noctua::detect {

namespace {

// libmaxflow's default on an allocation failure is exit(1): report it instead.
void flow_error(const char* what) { throw_runtime("segment", "", std::string("max-flow: ") + what); }

}  // namespace

SegmentationScratch::SegmentationScratch() = default;
SegmentationScratch::~SegmentationScratch() = default;

std::vector<std::string> SegmentationOptions::violations(const std::string& p) const {
  return range_violations(*this, p);
}

void segment_nodes(const Foveation& fov, const FoveatedNodes& nodes, const std::vector<double>& weights,
                   const AffinityOptions& affinity, const SegmentationOptions& o, SegmentationScratch& s,
                   Segmentation& out) {
  throw_violations("segment", o.violations());
  const auto& edges = fov.edges();
  const int n_nodes = fov.nodes();
  if (weights.size() != edges.size() || int(nodes.disparity.size()) != n_nodes)
    throw_usage("segment", "", "weights", std::to_string(weights.size()), "must hold one weight per foveation edge");
  if (!s.graph || s.graph_nodes != n_nodes || s.graph_edges != int(edges.size())) {
    s.graph = std::make_unique<SegmentationScratch::FlowGraph>(n_nodes, int(edges.size()), flow_error);
    s.graph_nodes = n_nodes, s.graph_edges = int(edges.size());
  }
  // Incidence lists (edge indices), rebuilt per call: a few thousand entries.
  s.adj_start.assign(size_t(n_nodes) + 1, 0);
  for (const auto& e : edges) ++s.adj_start[size_t(e.first) + 1], ++s.adj_start[size_t(e.second) + 1];
  for (int n = 0; n < n_nodes; ++n) s.adj_start[size_t(n) + 1] += s.adj_start[size_t(n)];
  s.adj.resize(edges.size() * 2);
  {
    std::vector<int>& fill = s.local;  // borrowed as the fill cursor
    fill.assign(s.adj_start.begin(), s.adj_start.end() - 1);
    for (size_t e = 0; e < edges.size(); ++e) {
      s.adj[size_t(fill[size_t(edges[e].first)]++)] = int(e);
      s.adj[size_t(fill[size_t(edges[e].second)]++)] = int(e);
    }
  }

  out.label.assign(size_t(n_nodes), -1);
  out.split_costs.clear();
  out.regions = 0;
  bool any = false;
  for (int n = 0; n < n_nodes; ++n)
    if (fov.pixel_count(n) > 0) out.label[size_t(n)] = 0, any = true;
  if (!any) return;
  out.regions = 1;
  s.finished.assign(1, 0);
  s.local.assign(size_t(n_nodes), -1);
  std::vector<int> sizes(1, 0);
  for (int n = 0; n < n_nodes; ++n) sizes[0] += out.label[size_t(n)] == 0;

  while (out.regions < o.max_regions) {
    int r = -1;
    for (int k = 0; k < out.regions; ++k)
      if (!s.finished[size_t(k)] && (r < 0 || sizes[size_t(k)] > sizes[size_t(r)])) r = k;
    if (r < 0) break;
    s.finished[size_t(r)] = 1;  // cleared again below when the split is accepted
    if (sizes[size_t(r)] < 2 * o.min_region_nodes) continue;

    s.members.clear();
    for (int n = 0; n < n_nodes; ++n)
      if (out.label[size_t(n)] == r) s.local[size_t(n)] = int(s.members.size()), s.members.push_back(n);
    const int m = int(s.members.size());
    terminal_links(nodes, fov.centroids(), s.members, affinity, s.source, s.sink, s.terminal);

    auto& g = *s.graph;
    g.reset();
    g.add_node(m);
    s.degree.assign(size_t(m), 0.0);
    for (int k = 0; k < m; ++k) {
      g.add_tweights(k, s.source[size_t(k)], s.sink[size_t(k)]);
      const int n = s.members[size_t(k)];
      for (int a = s.adj_start[size_t(n)]; a < s.adj_start[size_t(n) + 1]; ++a) {
        const auto& e = edges[size_t(s.adj[size_t(a)])];
        const int other = e.first == n ? e.second : e.first;
        if (out.label[size_t(other)] != r) continue;
        s.degree[size_t(k)] += weights[size_t(s.adj[size_t(a)])];
        if (other > n) g.add_edge(k, s.local[size_t(other)], weights[size_t(s.adj[size_t(a)])], weights[size_t(s.adj[size_t(a)])]);
      }
    }
    g.maxflow();
    s.side.assign(size_t(m), 0);
    int n_source = 0;
    for (int k = 0; k < m; ++k) {
      s.side[size_t(k)] = g.what_segment(k, SegmentationScratch::FlowGraph::SINK) == SegmentationScratch::FlowGraph::SOURCE;
      n_source += s.side[size_t(k)];
    }
    if (n_source < o.min_region_nodes || m - n_source < o.min_region_nodes) continue;

    // The source side's connected parts (edges within the region), found in
    // ascending node order; each kept part becomes a region.
    auto for_neighbours = [&](int k, auto&& fn) {
      const int n = s.members[size_t(k)];
      for (int a = s.adj_start[size_t(n)]; a < s.adj_start[size_t(n) + 1]; ++a) {
        const auto& e = edges[size_t(s.adj[size_t(a)])];
        const int other = e.first == n ? e.second : e.first;
        if (out.label[size_t(other)] == r) fn(s.local[size_t(other)], weights[size_t(s.adj[size_t(a)])]);
      }
    };
    s.component.assign(size_t(m), -1);
    s.parts.clear();  // (size, first local index) per part
    for (int k0 = 0; k0 < m; ++k0) {
      if (!s.side[size_t(k0)] || s.component[size_t(k0)] >= 0) continue;
      const int id = int(s.parts.size());
      int count = 0;
      s.stack.assign(1, k0);
      s.component[size_t(k0)] = id;
      while (!s.stack.empty()) {
        const int k = s.stack.back();
        s.stack.pop_back();
        ++count;
        for_neighbours(k, [&](int q, double) {
          if (s.side[size_t(q)] && s.component[size_t(q)] < 0) s.component[size_t(q)] = id, s.stack.push_back(q);
        });
      }
      s.parts.emplace_back(count, k0);
    }
    // Largest parts first (ties: the first found), as many as max_regions
    // allows; smaller or surplus parts go back to the sink side.
    s.order.resize(s.parts.size());
    for (size_t p = 0; p < s.parts.size(); ++p) s.order[p] = int(p);
    std::stable_sort(s.order.begin(), s.order.end(), [&](int a, int b) { return s.parts[size_t(a)].first > s.parts[size_t(b)].first; });
    s.new_id.assign(s.parts.size(), -1);
    int next = out.regions;
    for (int p : s.order)
      if (s.parts[size_t(p)].first >= o.min_region_nodes && next < o.max_regions) s.new_id[size_t(p)] = next++;
    n_source = 0;
    for (int k = 0; k < m; ++k) {
      if (s.side[size_t(k)] && s.new_id[size_t(s.component[size_t(k)])] < 0) s.side[size_t(k)] = 0;
      n_source += s.side[size_t(k)];
    }
    if (n_source == 0 || m - n_source < o.min_region_nodes) continue;

    double cut = 0, vol_source = 0, vol_sink = 0;
    for (int k = 0; k < m; ++k) {
      (s.side[size_t(k)] ? vol_source : vol_sink) += s.degree[size_t(k)];
      for_neighbours(k, [&](int q, double w) {
        if (q > k && s.side[size_t(q)] != s.side[size_t(k)]) cut += w;
      });
    }
    const double vol = std::min(vol_source, vol_sink);
    const double cost = vol > 0 ? cut / vol : std::numeric_limits<double>::infinity();
    if (!(cost <= o.max_cut_cost)) continue;

    sizes[size_t(r)] = m - n_source;
    s.finished[size_t(r)] = 0;
    for (int id = out.regions; id < next; ++id) sizes.push_back(0), s.finished.push_back(0);
    for (int k = 0; k < m; ++k)
      if (s.side[size_t(k)]) {
        const int id = s.new_id[size_t(s.component[size_t(k)])];
        out.label[size_t(s.members[size_t(k)])] = id;
        ++sizes[size_t(id)];
      }
    out.regions = next;
    out.split_costs.push_back(cost);
  }
}

}  // namespace noctua::detect
