#pragma once
// Sparse vegetation vs solid obstacles, per map cell (LS3). Reads the terrain
// layers and the accumulated vegetation counts and relabels the obstacle cells
// of layers.classes:
//
//   A cell whose class is positive_obstacle or sparse_vegetation becomes
//   sparse_vegetation when, over the obstacle cells (either class) of the
//   (2 window_cells + 1)^2 square centred on it,
//     (1) the labelled points number at least min_points,
//     (2) discontinuities / points >= min_ratio, and
//     (3) its height above the ground, elevation minus the lowest finite
//         elevation of the (2 ground_radius_cells + 1)^2 square, is at most
//         max_height_m (unknown elevation: no relabelling);
//   otherwise it becomes positive_obstacle. Other classes are left alone.
//
// Why: nearly every pixel on a stem or twig is beside a depth jump, while a
// rock, log or trunk has jumps only along its silhouette, so the share of
// discontinuity pixels separates them; summing over the obstacle cells around a
// cell (not its ground cells, whose points would dilute both) gives a stable
// share from few frames. The height cap keeps tall things solid whatever their
// texture (a tree line, a fence seen edge on). Cells without enough points stay
// solid: unseen vegetation is not assumed passable.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "grid/terrain_layers.hpp"
#include "grid/vegetation_counts.hpp"

namespace noctua::grid {

// Declared under "vegetation." by the tools, beside VegetationPixelOptions.
struct VegetationClassOptions {
  int window_cells = 2;       // half side of the square the counts are summed over, cells
  int min_points = 30;        // labelled points needed in that square
  double min_ratio = 0.3;     // share of discontinuity points for vegetation
  double max_height_m = 1.5;  // vegetation is at most this tall, metres
  int ground_radius_cells = 6;  // half side of the square the ground height is taken from, cells

  template <class V>
  void visit(V& v) {
    v("window_cells", window_cells, Meta("Half side of the square of cells the counts are summed over").range(0, 50));
    v("min_points", min_points, Meta("Labelled points needed in that square to call vegetation").min(1));
    v("min_ratio", min_ratio, Meta("Share of discontinuity points at or above which an obstacle is vegetation").range(0, 1));
    v("max_height_m", max_height_m, Meta("Tallest obstacle that can be vegetation (height above the ground)").in("m").min(0));
    v("ground_radius_cells", ground_radius_cells,
      Meta("Half side of the square whose lowest elevation is the ground under a cell").range(0, 200));
  }
  // Every violation as "<prefix><key> = <value>: <why>" (empty when valid).
  std::vector<std::string> violations(const std::string& prefix = "vegetation.") const;
};

struct VegetationSummary {
  size_t obstacle_cells = 0;    // cells considered (positive_obstacle or sparse_vegetation on input)
  size_t vegetation_cells = 0;  // of which now sparse_vegetation
};

// Working buffers of classify_vegetation, owned by the caller and reused from
// one map update to the next (a 26 x 12 m map at 0.05 m needs about 2 MB; fresh
// pages cost ~10 us each on the target VM).
struct VegetationScratch {
  cv::Mat input_classes;        // CV_8U copy of the classes before relabelling
  cv::Mat points_sat, disc_sat;  // CV_64F (rows + 1) x (cols + 1) summed-area tables
};

// Relabels layers.classes as above. counts.window must equal layers.window;
// layers.elevation and layers.classes must be rows x cols (CV_32F, CV_8U).
// Throws a usage Error otherwise or for invalid options.
VegetationSummary classify_vegetation(const VegetationCounts& counts, const VegetationClassOptions& options,
                                      TerrainLayers& layers, VegetationScratch& scratch);

}  // namespace noctua::grid
