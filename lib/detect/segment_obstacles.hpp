#pragma once
// The VISTA segmentation chain in one call: foveation -> affinity graph ->
// recursive min s-t cut -> region obstacles (foveation.hpp, affinity.hpp,
// mincut_segmentation.hpp, region_obstacles.hpp hold the details).
//
// Option keys (noctua-detect's --set keys and JSON config keys):
//   fovea.rings, fovea.sectors, fovea.fovea_radius_px, fovea.fovea_grid,
//   fovea.centre_x, fovea.centre_y, fovea.min_valid_fraction,
//   affinity.intensity_alpha, affinity.intensity_mu, affinity.intensity_sigma,
//   affinity.disparity_alpha, affinity.disparity_mu, affinity.disparity_sigma,
//   affinity.terminal_weight, affinity.contrast_full, affinity.min_spread_px,
//   affinity.reference_quantile, affinity.plane_reference,
//   segment.max_regions, segment.min_region_nodes, segment.max_cut_cost,
//   region.max_boundary_var_px2, region.min_boundary_nodes,
//   region.max_region_fraction, region.min_contrast_px, region.sigma_d_px,
//   region.missing_outside_far.
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "detect/affinity.hpp"
#include "detect/foveation.hpp"
#include "detect/mincut_segmentation.hpp"
#include "detect/obstacle_observation.hpp"
#include "detect/region_obstacles.hpp"
#include "stereo/range.hpp"

namespace noctua::detect {

struct SegmentObstaclesOptions {
  FoveationOptions fovea;
  AffinityOptions affinity;
  SegmentationOptions segment;
  RegionOptions region;

  // Visits every field with its full dotted key ("fovea.rings", ...), so that
  // declare_options(set, "", SegmentObstaclesOptions{}) declares them all.
  template <class V>
  void visit(V& v) {
    auto prefixed = [&v](const char* prefix) {
      return [&v, prefix](const std::string& name, auto& field, const Meta& m) { v(prefix + name, field, m); };
    };
    auto f = prefixed("fovea."), a = prefixed("affinity."), s = prefixed("segment."), r = prefixed("region.");
    fovea.visit(f);
    affinity.visit(a);
    segment.visit(s);
    region.visit(r);
  }
  // Every violation of the four groups, each "<group>.<key> = <value>: <why>".
  std::vector<std::string> violations() const;
};

// Per-frame buffers, caller-owned and reused across frames: the foveation
// geometry is rebuilt only when the image size or the fovea options change.
struct SegmentScratch {
  std::unique_ptr<Foveation> foveation;
  FoveatedNodes nodes;
  std::vector<double> weights;
  SegmentationScratch segmentation_scratch;
  Segmentation segmentation;
  RegionScratch region_scratch;
  std::vector<RegionSummary> summaries;  // every region's statistics and verdict of the last frame
};

// Obstacles of one frame: `image` (one channel CV_8U, CV_16U or CV_32F, the
// rectified left image) and its `disparity` (CV_32FC1, NaN = none, same size)
// with the camera `geometry`. After the call, scratch.segmentation and
// scratch.summaries describe the frame's regions. Throws a usage Error listing
// every violation of options / geometry, or naming a wrong input.
std::vector<ObstacleObservation> segment_obstacles(const cv::Mat& image, const cv::Mat& disparity,
                                                   const stereo::StereoGeometry& geometry,
                                                   const SegmentObstaclesOptions& options, SegmentScratch& scratch);

}  // namespace noctua::detect
