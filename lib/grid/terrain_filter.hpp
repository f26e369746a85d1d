#pragma once
// Age-weighted separable running-sum filter of a terrain map's cell elevations.
//
// Each known cell (finite elevation e) gets the weight
//   w = min(count, count_cap) / count_cap * 0.5^(age / age_half_life_s)
// (age_weighting on: cells with many points and recent observations dominate,
// so a few far, old or sparse cells do not pull a well-observed neighbourhood;
// off: w = 1, a plain mean). Unknown cells have w = 0. The filtered elevation of
// a known cell is sum(w e) / sum(w) over the (2 radius + 1)^2 window around it;
// unknown cells stay unknown (the filter never fills holes: a gap is what the
// negative-obstacle step looks for). Both sums are box sums computed as running
// sums along rows, then along columns (separable: O(1) per cell for any radius),
// in double, so the result equals the direct weighted mean up to rounding.
// radius 0 copies the elevations.
#include <opencv2/core.hpp>

namespace noctua::grid {

struct TerrainFilterOptions {
  int radius = 1;                // window half-width in cells (0 = off)
  bool age_weighting = true;     // weights from count and age (off: 1)
  double age_half_life_s = 2.0;  // a cell's weight halves with this age
  double count_cap = 20;         // points at which the count weight saturates
};

// Reused work buffers of the filter.
struct TerrainFilterScratch {
  cv::Mat w, we, row_w, row_we;
};

// elevation, count, age: CV_32FC1 of one size (NaN elevation = unknown; age in
// seconds). Writes `filtered` (CV_32FC1, same size; reallocated only when the
// size changes). Rows run in parallel (fixed chunks: same result for any threads).
void age_weighted_filter(const cv::Mat& elevation, const cv::Mat& count, const cv::Mat& age,
                         const TerrainFilterOptions& options, cv::Mat& filtered, TerrainFilterScratch& scratch);

}  // namespace noctua::grid
