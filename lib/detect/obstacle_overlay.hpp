#pragma once
// Drawing of the VISTA chain's result on an RGB overlay: the segmentation (each
// region tinted, obstacle regions strongly, rejected ones faintly) and the
// obstacles with their track ids (collision obstacles red, hypotheses yellow,
// young tracks grey).
#include <opencv2/core.hpp>

#include <vector>

#include "detect/foveation.hpp"
#include "detect/obstacle_observation.hpp"
#include "detect/obstacle_tracker.hpp"
#include "detect/region_obstacles.hpp"

namespace noctua::detect {

// Region per pixel from the per-node labels (-1 where no region): `label[n]` is
// node n's region in `fov`. `out` is resized to the image (CV_32SC1).
void rasterize_regions(const Foveation& fov, const std::vector<int>& label, cv::Mat& out);

// Tints `rgb` (CV_8UC3, the size of `pixel_region`) by region.
void draw_regions(cv::Mat& rgb, const cv::Mat& pixel_region, const std::vector<RegionSummary>& regions);

// The image ellipse of each observation with the id of the track it updated or
// started (`observation_track[i]`, -1: none) and that track's state.
void draw_obstacles(cv::Mat& rgb, const std::vector<ObstacleObservation>& observations,
                    const std::vector<int>& observation_track, const std::vector<Track>& tracks);

}  // namespace noctua::detect
