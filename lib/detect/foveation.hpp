#pragma once
// Foveation (VISTA): the rectified image and its disparity reduced to the nodes
// of a log-polar grid around a heading point, each node holding the median
// intensity and the median valid disparity of its pixels.
//
// Geometry. Centre c = the image centre ((w-1)/2, (h-1)/2) or the heading point
// (centre_x, centre_y) when both are >= 0. Pixel p at radius r = |p - c|:
//  - r <  fovea_radius_px: the fovea, a uniform square grid of fovea_grid x
//    fovea_grid cells over the disc's bounding square (cell edge
//    2 fovea_radius_px / fovea_grid), clipped to the disc. A grid, not one disc
//    node, so that an obstacle straight ahead (the case that matters most for
//    collision) still spans several nodes and can be cut from its surroundings;
//    log-polar sectors would degenerate to slivers of a pixel there.
//  - r >= fovea_radius_px: ring i = floor(rings ln(r / R0) / ln(Rmax / R0)),
//    R0 = fovea_radius_px, Rmax = the distance from c to the farthest pixel
//    (plus half a pixel), so the rings cover the whole image with ring widths
//    growing in proportion to r; sector j = floor(sectors (atan2(y, x) + pi) /
//    2 pi) (mod sectors).
// Nodes are numbered ring-major, ring * sectors + sector, then the fovea cells
// row-major after them. Nodes outside the image have no pixels (inactive).
//
// Neighbours (the affinity graph's edges, each once with i < j): (ring, sector)
// with (ring + 1, sector) and with (ring, sector + 1 mod sectors) (sectors wrap
// around); fovea cells with their right and lower cells; and each fovea cell
// with every ring-0 node one of its pixels touches (4-neighbourhood). Edges
// between inactive nodes are left out.
//
// Per frame (foveate): median intensity of the node's pixels and, when at least
// min_valid_fraction of them have a valid disparity (disparity_validity.hpp), the median of those
// (NaN otherwise). Medians of an even count take the lower middle element.
// The pixel -> node map, each node's pixel list and the per-chunk buffers are
// built once per geometry (Foveation), so a frame allocates nothing.
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "core/option_binding.hpp"

namespace noctua::detect {

// Declared under "fovea.".
struct FoveationOptions {
  int rings = 16;                  // log-polar rings outside the fovea
  int sectors = 32;                // sectors per ring
  double fovea_radius_px = 40;     // radius of the uniform fovea, pixels
  int fovea_grid = 4;              // fovea cells per side of its bounding square
  double centre_x = -1;            // heading point column, pixels (< 0: image centre)
  double centre_y = -1;            // heading point row, pixels (< 0: image centre)
  double min_valid_fraction = 0.2; // share of a node's pixels with disparity for a node disparity

  template <class V>
  void visit(V& v) {
    v("rings", rings, Meta("Log-polar rings outside the fovea").range(1, 256));
    v("sectors", sectors, Meta("Sectors per log-polar ring (wrapping around)").range(3, 1024));
    v("fovea_radius_px", fovea_radius_px, Meta("Radius of the uniform fovea around the centre").in("px").range(1, 1e5));
    v("fovea_grid", fovea_grid, Meta("Fovea cells per side of its bounding square").range(1, 64));
    v("centre_x", centre_x, Meta("Heading point column (negative: image centre)").in("px").range(-1, 1e5));
    v("centre_y", centre_y, Meta("Heading point row (negative: image centre)").in("px").range(-1, 1e5));
    v("min_valid_fraction", min_valid_fraction,
      Meta("A node has a disparity when at least this share of its pixels have one").range(0, 1));
  }
  // Every violation "<prefix><key> = <value>: <why>" (the ranges above; the
  // centre inside the image is checked by Foveation, which knows the size).
  std::vector<std::string> violations(const std::string& prefix = "fovea.") const;
};

// Per-frame node features, caller-owned and reused across frames.
struct FoveatedNodes {
  std::vector<float> intensity;  // median intensity, input units (NaN: inactive node)
  std::vector<double> intensity_sum;  // sum of the pixels' intensities (region means)
  std::vector<float> disparity;  // median valid disparity, px (NaN: none)
  std::vector<int> valid;        // pixels with a valid disparity (disparity_validity.hpp)
};

class Foveation {
 public:
  // Throws a usage Error ("fovea: <key> = <value>: <why>") for bad options, an
  // empty size, or a heading point outside the image.
  Foveation(cv::Size image_size, const FoveationOptions& options);

  const FoveationOptions& options() const { return opt_; }
  cv::Size image_size() const { return size_; }
  cv::Point2d centre() const { return centre_; }
  int nodes() const { return int(count_.size()); }
  int log_polar_nodes() const { return opt_.rings * opt_.sectors; }
  // Pixels of node n (0 for inactive nodes).
  int pixel_count(int n) const { return count_[size_t(n)]; }
  // Row-major pixel indices (v * width + u) of node n, ascending.
  const int* pixels(int n) const { return order_.data() + start_[size_t(n)]; }
  // The node of every pixel (CV_32SC1, image size).
  const cv::Mat& node_map() const { return map_; }
  // Pixel centroid of every node (NaN for inactive nodes).
  const std::vector<cv::Point2f>& centroids() const { return centroid_; }
  // Neighbour pairs (i < j), sorted.
  const std::vector<std::pair<int, int>>& edges() const { return edges_; }

  // Fills `out` from `image` (one channel CV_8U, CV_16U or CV_32F) and
  // `disparity` (CV_32FC1, NaN = none), both of the geometry's size. Parallel
  // over fixed chunks of nodes (results do not depend on the thread count).
  // Uses the object's gather buffers: one call at a time per object (one
  // Foveation per concurrently processed stream).
  void foveate(const cv::Mat& image, const cv::Mat& disparity, FoveatedNodes& out) const;

 private:
  FoveationOptions opt_;
  cv::Size size_;
  cv::Point2d centre_;
  cv::Mat map_;
  std::vector<int> count_, start_, order_;
  std::vector<cv::Point2f> centroid_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<std::pair<int, int>> chunks_;  // [first, last) node ranges, fixed
  // Per-chunk gather buffers sized to the chunk's largest node: no allocation
  // per frame (mutable: foveate is logically const, each chunk owns its buffer).
  mutable std::vector<std::vector<float>> gather_;
};

}  // namespace noctua::detect
