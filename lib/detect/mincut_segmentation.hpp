#pragma once
// Recursive minimum s-t cut bipartition of the foveated nodes (VISTA), solved by
// Boykov-Kolmogorov max-flow (libmaxflow's maxflow::Graph).
//
// Start: one region of all active nodes (nodes with pixels). Step: take the
// unfinished region with the most nodes (ties: the lower id), build its graph
// (its nodes, the affinity edges between them with capacity w_ij both ways, the
// terminal links of affinity.hpp computed from this region's disparities) and
// cut it. Each connected part of the source side (near) becomes a new region,
// largest first, as long as max_regions allows and the part has at least
// min_region_nodes nodes; the other parts go back to the sink side, which keeps
// the id. Parts, not the whole side, because the first cut takes every near
// thing at once, and two obstacles apart in the image are two obstacles (a
// region holding both could not be split later when the farther is the smaller).
// The split is refused, and the region finished, when
//  - a side has fewer than min_region_nodes nodes or no part is kept (this
//    includes a cut that leaves one side empty: nothing stands out), or
//  - the normalised cut cost exceeds max_cut_cost: the affinity weight of the
//    cut edges over the smaller side's volume (sum over its nodes of the weights
//    of their edges within the region), in [0, 1]. A cut along a real depth edge
//    crosses weak edges only; one through a smooth surface crosses strong ones,
//    so the ratio separates them independently of the region's size.
// It stops when there are max_regions regions or every region is finished.
// Ties of the max-flow go to the sink (background). The sink side is kept
// whole, so a background region may consist of several parts.
//
// Deterministic and serial: the node graph is small (hundreds to a few thousand
// nodes); the parallel part of the chain is foveation.
#include <memory>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "detect/affinity.hpp"
#include "detect/foveation.hpp"

namespace maxflow {
template <typename captype, typename tcaptype, typename flowtype>
class Graph;
}

namespace noctua::detect {

// Declared under "segment.".
struct SegmentationOptions {
  int max_regions = 8;        // at most this many regions
  int min_region_nodes = 4;   // a split leaving a side with fewer nodes is refused
  double max_cut_cost = 0.2;  // a split with a higher normalised cut cost is refused

  template <class V>
  void visit(V& v) {
    v("max_regions", max_regions, Meta("Stop splitting at this many regions").range(1, 1024));
    v("min_region_nodes", min_region_nodes, Meta("Smallest region, in foveation nodes").range(1, 1e6));
    v("max_cut_cost", max_cut_cost,
      Meta("Largest normalised cut cost (cut weight over the smaller side's volume) of an accepted split").range(0, 1));
  }
  // Every violation "<prefix><key> = <value>: <why>" (the ranges above).
  std::vector<std::string> violations(const std::string& prefix = "segment.") const;
};

struct Segmentation {
  std::vector<int> label;          // per node: region id in [0, regions), -1 for inactive nodes
  int regions = 0;
  std::vector<double> split_costs;  // normalised cut cost of each accepted split (of the kept parts), in order
};

// Reused buffers (the max-flow graph is allocated once per geometry).
struct SegmentationScratch {
  SegmentationScratch();
  ~SegmentationScratch();
  using FlowGraph = maxflow::Graph<double, double, double>;
  std::unique_ptr<FlowGraph> graph;
  int graph_nodes = 0, graph_edges = 0;
  std::vector<int> members, local;
  std::vector<double> source, sink, degree;
  TerminalScratch terminal;
  std::vector<char> side, finished;
  std::vector<int> component, stack, order, new_id;
  std::vector<std::pair<int, int>> parts;
  std::vector<int> adj_start, adj;  // CSR of the foveation's edges (edge index per incidence)
};

// Segments the nodes of `fov` with the features `nodes` and the edge weights
// `weights` (edge_weights over fov.edges()) into `out` (caller-owned, reused).
// Throws a usage Error listing violations of `options`.
void segment_nodes(const Foveation& fov, const FoveatedNodes& nodes, const std::vector<double>& weights,
                   const AffinityOptions& affinity, const SegmentationOptions& options,
                   SegmentationScratch& scratch, Segmentation& out);

}  // namespace noctua::detect
