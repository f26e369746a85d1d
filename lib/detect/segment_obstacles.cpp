#include "detect/segment_obstacles.hpp"

#include "core/error.hpp"

namespace noctua::detect {

namespace {

bool same(const FoveationOptions& a, const FoveationOptions& b) {
  return a.rings == b.rings && a.sectors == b.sectors && a.fovea_radius_px == b.fovea_radius_px &&
         a.fovea_grid == b.fovea_grid && a.centre_x == b.centre_x && a.centre_y == b.centre_y &&
         a.min_valid_fraction == b.min_valid_fraction;
}

}  // namespace

std::vector<std::string> SegmentObstaclesOptions::violations() const {
  std::vector<std::string> v = fovea.violations("fovea.");
  for (const std::string& s : affinity.violations("affinity.")) v.push_back(s);
  for (const std::string& s : segment.violations("segment.")) v.push_back(s);
  for (const std::string& s : region.violations("region.")) v.push_back(s);
  return v;
}

std::vector<ObstacleObservation> segment_obstacles(const cv::Mat& image, const cv::Mat& disparity,
                                                   const stereo::StereoGeometry& geometry,
                                                   const SegmentObstaclesOptions& o, SegmentScratch& s) {
  std::vector<std::string> bad = o.violations();
  for (const std::string& v : geometry.violations()) bad.push_back("geometry." + v);
  throw_violations("detect", bad);
  if (!s.foveation || s.foveation->image_size() != image.size() || !same(s.foveation->options(), o.fovea))
    s.foveation = std::make_unique<Foveation>(image.size(), o.fovea);
  const Foveation& fov = *s.foveation;
  fov.foveate(image, disparity, s.nodes);
  edge_weights(s.nodes, fov.edges(), o.affinity, s.weights);
  segment_nodes(fov, s.nodes, s.weights, o.affinity, o.segment, s.segmentation_scratch, s.segmentation);
  return region_obstacles(fov, s.nodes, s.segmentation, disparity, geometry, o.region, s.region_scratch,
                          &s.summaries);
}

}  // namespace noctua::detect
