#pragma once
// Obstacles from a segmentation (VISTA): per region, boundary statistics, the
// edge-consistency check and the 3D reconstruction of the boundary.
//
// Boundary. Boundary nodes of region R: its nodes with an affinity edge to a node
// of another region. Boundary pixels: pixels of R with a 4-neighbour pixel of
// another region (the image border is not a boundary). The boundary's disparity
// is that of its nodes (their medians): interior disparity is ignored, since on
// textureless interiors stereo matching is least reliable, while a real
// obstacle's outline is where the texture and the matches are; node medians,
// not pixels, because a node on the outline straddles the depth edge and its
// pixels mix both sides.
//   boundary_disparity     = median of the boundary nodes' disparities
//   boundary_disparity_var = their variance (about their mean)
//   boundary_points        = boundary pixels with a finite disparity
//   outside disparity      = median disparity of the nodes of other regions
//                            adjacent to R's boundary nodes (those without a
//                            disparity left out; with missing_outside_far they
//                            count as infinitely far, disparity -doffs)
// Why missing_outside_far: for a matcher with a texture threshold, a node
// without disparity is textureless, under a flying camera mostly sky, and a
// small object seen against the sky has mostly such nodes around it. Left out,
// its few measured neighbours decide, and those are often nodes straddling its
// own outline (left in the background region by their sky intensity) that carry
// its own disparity: it is then never "nearer" than its surroundings.
// A region becomes an obstacle when, in this order (RegionSummary::verdict):
//  - "no_boundary_disparity": fewer than min_boundary_nodes boundary nodes have
//    a disparity, or their median + doffs <= 0 (no finite depth);
//  - "background": it covers more than max_region_fraction of the image;
//  - "not_nearer": boundary_disparity - outside < min_contrast_px (an obstacle
//    stands in front of its surroundings);
//  - "inconsistent_edge": boundary_disparity_var > max_boundary_var_px2 (the
//    edge-consistency check: a region made by matching errors has an outline
//    whose depth scatters);
//  - otherwise "obstacle".
// Reconstruction (camera frame, stereo::StereoGeometry): the image ellipse is
// the moment fit of the boundary pixels (centre = their mean, semi-axis =
// sqrt(2 eigenvalue) of their covariance: exact for points spread evenly along
// an ellipse's outline). Each boundary pixel is back-projected with its node's
// disparity. Ellipsoid: centre = the image ellipse centre back-projected at
// boundary_disparity (the robust depth of the outline); axes = the principal
// axes of the 3D points (columns, descending variance, right-handed); semi-axes
// = the largest |offset| of a point from the centre along each axis.
// centre_cov = sigma_d^2 J J^T with J = dP/dd = -P / (d + doffs) at the centre
// (first-order stereo error: sigma_z = z^2 sigma_d / (f B)).
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "detect/foveation.hpp"
#include "detect/mincut_segmentation.hpp"
#include "detect/obstacle_observation.hpp"
#include "stereo/range.hpp"

namespace noctua::detect {

// Declared under "region.".
struct RegionOptions {
  double max_boundary_var_px2 = 1.0;  // edge-consistency threshold, px^2
  int min_boundary_nodes = 3;         // boundary nodes with a disparity needed
  double max_region_fraction = 0.5;   // regions covering more of the image are background
  double min_contrast_px = 1.0;       // boundary disparity over the surroundings', px
  double sigma_d_px = 0.25;           // 1-sigma disparity error of the stereo error model, px
  bool missing_outside_far = false;   // outside nodes without disparity count as infinitely far

  template <class V>
  void visit(V& v) {
    v("max_boundary_var_px2", max_boundary_var_px2,
      Meta("Edge-consistency check: largest variance of the boundary nodes' disparities").in("px^2").range(0, 1e6));
    v("min_boundary_nodes", min_boundary_nodes, Meta("Boundary nodes with a disparity a region needs").range(1, 1e6));
    v("max_region_fraction", max_region_fraction, Meta("Regions covering more of the image are background").range(0, 1));
    v("min_contrast_px", min_contrast_px,
      Meta("An obstacle's boundary disparity exceeds its surroundings' by at least this").in("px").range(0, 1e4));
    v("sigma_d_px", sigma_d_px, Meta("1-sigma disparity error for the centre covariance").in("px").range(0, 1e3));
    v("missing_outside_far", missing_outside_far,
      Meta("Neighbouring nodes without disparity count as infinitely far in a region's outside disparity"));
  }
  // Every violation "<prefix><key> = <value>: <why>" (the ranges above).
  std::vector<std::string> violations(const std::string& prefix = "region.") const;
};

// Every region's statistics and verdict (for the tool's per-frame output).
struct RegionSummary {
  int region = -1;
  int nodes = 0, pixels = 0, boundary_nodes = 0, boundary_pixels = 0;
  double boundary_disparity = NAN, boundary_disparity_var = NAN, outside_disparity = NAN;
  std::string verdict;  // "obstacle" or the first failed check (see above)
};

struct RegionScratch {
  std::vector<int> pixel_label;                  // region per pixel (row-major)
  std::vector<std::vector<cv::Point>> boundary;  // boundary pixels per region
  std::vector<double> intensity_sum;
  std::vector<int> pixels;
  std::vector<float> values;
  std::vector<cv::Vec3d> points;
};

// Obstacles of `seg` in region order; `summaries` (optional) gets one entry per
// region. `disparity` as given to fov.foveate for `nodes`. Throws a usage
// Error for violations of `options` or `geometry`.
std::vector<ObstacleObservation> region_obstacles(const Foveation& fov, const FoveatedNodes& nodes,
                                                  const Segmentation& seg, const cv::Mat& disparity,
                                                  const stereo::StereoGeometry& geometry,
                                                  const RegionOptions& options, RegionScratch& scratch,
                                                  std::vector<RegionSummary>* summaries = nullptr);

}  // namespace noctua::detect
