#pragma once
// The affinity graph on the foveated nodes (VISTA): edge weights between
// neighbouring nodes and terminal links that bias near nodes towards the source
// (foreground) and far ones towards the sink (background).
//
// Edge weight of neighbours i, j over the features d in {intensity, disparity}:
//   w_ij = sum_d alpha_d exp(-(max(|m_d(i) - m_d(j)|, mu_d) - mu_d)^2 / (2 sigma_d^2))
// mu_d is a dead band: differences up to mu_d count as equal (sensor noise,
// shading across a surface); beyond it the weight falls off with sigma_d.
// When i or j has no disparity the disparity term drops out and the intensity
// term is scaled by (alpha_I + alpha_D) / alpha_I: a missing measurement neither
// cuts the link (which would make every unmatched patch an island) nor makes it
// stronger than a measured one; the weight keeps the range [0, alpha_I + alpha_D]
// and rests on intensity alone. With alpha_I = 0 such an edge gets 0.
//
// Terminal links, for the nodes of one region being split (mincut_segmentation
// recomputes them per region), from each node's disparity residual r_i:
//  - plane_reference on: r_i = d_i - (a u_i + b v_i + c), (u_i, v_i) the node's
//    pixel centroid, the plane fitted robustly to the region's node disparities
//    (iteratively reweighted least squares, Tukey's biweight at 4.685 robust
//    spreads, from the constant plane at the reference quantile). Disparity is
//    linear in (u, v) on any plane, so the ground under a low-flying or driving
//    camera (a disparity gradient from the horizon down) is one plane and an
//    obstacle standing on it is what is nearer than the plane at its pixels;
//    against a constant, the nearer ground would lean foreground instead.
//  - off: r_i = d_i.
// The reference m is the reference_quantile quantile (lower element) of the
// residuals, the spread s = max(1.4826 MAD, min_spread_px) with the MAD about
// their median. Node i with disparity gets the contrast z_i = (r_i - m) / s and
//   t_i = clamp(2 z_i / contrast_full - 1, -1, 1),
//   source capacity = terminal_weight (alpha_I + alpha_D) max(t_i, 0),
//   sink capacity   = terminal_weight (alpha_I + alpha_D) max(-t_i, 0),
// so nodes at or beyond the reference (far) pull fully to the background, nodes
// contrast_full spreads nearer fully to the foreground, neutral half-way. The
// background needs its own pull: with links only for the near nodes, putting
// every node on the source side would cost nothing.
// Why relative to the distribution: in the VISTA setting the background fills
// most of the view, so a low quantile is the background's residual and an
// obstacle is what stands out from it towards the camera. A quantile below the
// median, not the median, so that a region holding a near and a farther object
// (the first cut takes every near node) can still be split when the farther one
// is the smaller part (down to reference_quantile of the nodes): with the
// median the larger object would be the reference and the smaller, farther one
// could never lean to the source. An absolute disparity would need
// retuning for every rig and speed. The robust spread makes the bias scale-free
// (a near obstacle on a deep scene and on a shallow one lean alike), and
// min_spread_px keeps matcher noise on a flat background from being amplified
// into contrast. Nodes without disparity get no terminal link (no evidence):
// their side is decided by their edges.
#include <utility>
#include <vector>

#include "core/option_binding.hpp"
#include "detect/foveation.hpp"

namespace noctua::detect {

// Declared under "affinity.".
struct AffinityOptions {
  double intensity_alpha = 1;    // weight of the intensity term
  double intensity_mu = 6;       // dead band, input intensity units
  double intensity_sigma = 12;   // fall-off beyond the dead band, intensity units
  double disparity_alpha = 2;    // weight of the disparity term
  double disparity_mu = 0.5;     // dead band, px
  double disparity_sigma = 1;    // fall-off beyond the dead band, px
  double terminal_weight = 1;    // terminal capacity at full contrast, in units of alpha_I + alpha_D
  double contrast_full = 3;      // contrast (in robust spreads) at which a terminal link saturates
  double min_spread_px = 0.5;    // floor of the robust disparity spread, px
  double reference_quantile = 0.25;  // quantile of the region's residuals taken as the far reference
  bool plane_reference = true;       // residuals about the region's robust disparity plane (off: about 0)

  template <class V>
  void visit(V& v) {
    v("intensity_alpha", intensity_alpha, Meta("Weight of the median-intensity term").range(0, 1e6));
    v("intensity_mu", intensity_mu, Meta("Intensity differences up to this count as equal").range(0, 1e6));
    v("intensity_sigma", intensity_sigma, Meta("Intensity fall-off beyond the dead band").range(1e-6, 1e6));
    v("disparity_alpha", disparity_alpha, Meta("Weight of the median-disparity term").range(0, 1e6));
    v("disparity_mu", disparity_mu, Meta("Disparity differences up to this count as equal").in("px").range(0, 1e4));
    v("disparity_sigma", disparity_sigma, Meta("Disparity fall-off beyond the dead band").in("px").range(1e-6, 1e4));
    v("terminal_weight", terminal_weight,
      Meta("Terminal capacity at full contrast, in units of the largest edge weight").range(0, 1e6));
    v("contrast_full", contrast_full, Meta("Disparity contrast (robust spreads) at which terminal links saturate").range(1e-3, 1e3));
    v("min_spread_px", min_spread_px, Meta("Floor of the robust disparity spread for the terminal links").in("px").range(1e-3, 1e4));
    v("reference_quantile", reference_quantile,
      Meta("Quantile of the region's node disparity residuals that terminal links take as the far reference").range(0, 0.5));
    v("plane_reference", plane_reference,
      Meta("Terminal links from disparity residuals about the region's robust plane (off: the disparities themselves)"));
  }
  // Every violation "<prefix><key> = <value>: <why>": the ranges above and
  // intensity_alpha + disparity_alpha > 0.
  std::vector<std::string> violations(const std::string& prefix = "affinity.") const;
};

// w_ij for every edge of `edges` into `weights` (resized; caller-owned).
void edge_weights(const FoveatedNodes& nodes, const std::vector<std::pair<int, int>>& edges,
                  const AffinityOptions& options, std::vector<double>& weights);

// Reused buffers of terminal_links.
struct TerminalScratch {
  std::vector<int> index;       // members with a disparity (positions in members)
  std::vector<float> residual;  // their residuals
  std::vector<float> values;    // quantile work buffer
};

// Terminal capacities of the nodes `members` (indices into nodes; `centres` the
// nodes' pixel centroids, Foveation::centroids), written to source[k], sink[k]
// for members[k].
void terminal_links(const FoveatedNodes& nodes, const std::vector<cv::Point2f>& centres, const std::vector<int>& members,
                    const AffinityOptions& options, std::vector<double>& source, std::vector<double>& sink,
                    TerminalScratch& scratch);

}  // namespace noctua::detect
