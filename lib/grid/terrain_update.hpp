#pragma once
// One frame's map update as noctua-grid terrain runs it: the terrain insertion
// (terrain_map) and, when a left image is given, the sparse-vegetation step
// (vegetation_pixels labels, vegetation_counts accumulation). The two read the
// same disparity and write disjoint state, so they run as two concurrent tasks:
// the vegetation step fills the second core while the terrain map accumulates
// its points serially. Each step is deterministic on its own, so the results are
// those of running them one after the other, for any thread count.
#include <opencv2/core.hpp>

#include "core/rigid.hpp"
#include "grid/terrain_map.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"

namespace noctua::grid {

// The vegetation step's inputs and caller-owned state (reused across frames).
struct VegetationStep {
  cv::Mat left;             // rectified left image (empty: no vegetation step)
  double full_scale = 255;  // its white level
  VegetationPixelOptions options;
  cv::Mat* texture = nullptr;  // label_vegetation_pixels's buffers
  cv::Mat* labels = nullptr;
  VegetationCounts* counts = nullptr;  // accumulated into
};

struct TerrainUpdateTimes {
  double terrain_ms = 0, vegetation_ms = 0;  // each step's own wall time (they overlap)
};

// map.insert_disparity(disparity, camera, world_from_camera, ground_z, t_s) and,
// when veg.left is not empty, the vegetation step on the same frame. Uses the
// calling TBB arena's threads. Throws what the steps throw (a usage Error for bad
// inputs; the vegetation step also when its buffers or counts are missing).
TerrainFrameStats update_terrain_frame(TerrainMap& map, const cv::Mat& disparity, const stereo::StereoGeometry& camera,
                                       const Rigid& world_from_camera, double ground_z, double t_s,
                                       const VegetationStep& veg, TerrainUpdateTimes* times = nullptr);

}  // namespace noctua::grid
