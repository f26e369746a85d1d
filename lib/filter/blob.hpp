#pragma once
// blob: speckle removal. Valid pixels are grouped into 4-connected regions whose
// neighbours differ by at most max_diff_px; regions smaller than min_area_px are
// invalidated (the isolated patches that noise and repeated texture leave). Like
// OpenCV's filterSpeckles, but on float disparity with NaN invalid, any size
// (including empty images), and with a neighbour test that never reads outside
// the image.
#include <opencv2/core.hpp>

#include "core/option_binding.hpp"

namespace noctua::filter {

struct BlobOptions {
  double max_diff_px = 1.0;  // neighbours closer than this belong to one region [px]
  int min_area_px = 600;     // regions with fewer pixels are removed [px]

  template <class V>
  void visit(V& v) {
    v("max_diff_px", max_diff_px, Meta("Largest disparity step between neighbours of one region").in("px").min(0));
    v("min_area_px", min_area_px, Meta("Regions with fewer pixels are removed").in("px").range(1, 1 << 30));
  }
};

// Sets the pixels of small regions to NaN.
void remove_blobs(cv::Mat& disp, const BlobOptions& o);

// The same regions (neighbours within max_diff_px): large = 1 (CV_8UC1) on the
// pixels of regions with at least min_area_px pixels, 0 elsewhere.
void mark_large_regions(const cv::Mat& disp, double max_diff_px, int min_area_px, cv::Mat& large);

}  // namespace noctua::filter
