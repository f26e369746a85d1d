#pragma once
// Sparse vegetation, per image (LS3): which pixels of a frame look like thin
// structures. Thin stems and twigs are textured (they stand out from what is
// behind them) and almost every pixel on them is next to a depth jump, while a
// rock or a log has jumps only along its silhouette. This step labels each
// pixel; vegetation_counts projects the labels into the map and
// vegetation_classifier decides per cell.
//
// Pure functions on images; outputs are caller-owned and reused across frames
// (cv::Mat::create keeps a buffer of the right size).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "stereo/range.hpp"

namespace noctua::grid {

// Options of the pixel step, declared under "vegetation." by the tools.
struct VegetationPixelOptions {
  // The correlation window the texture is summed over (sad5's 11x7 by default,
  // so "textured" means "the matcher had something to match here").
  int window_width = 11, window_height = 7;
  // Mean |I(x+1, y) - I(x, y)| over the window, in grey levels of an 8-bit
  // image (other depths are scaled by 255 / full scale), at or above which a
  // pixel is textured.
  double min_texture = 2.0;
  // A valid pixel p is a discontinuity pixel when it is textured and some valid
  // pixel q within jump_radius_px (square neighbourhood) is farther by at least
  // min_jump of p's disparity: (d_p - d_q) >= min_jump d_p, i.e. q is at least
  // 1 / (1 - min_jump) times as far. Only the near side is marked, so the
  // points land on the thin structure, not on the ground behind it.
  double min_jump = 0.05;
  int jump_radius_px = 2;
  // A matcher leaves thin stems and the ground just behind them without
  // disparity (the window straddles two depths; the left-right check fails), so
  // an invalid neighbour whose texture is at least invalid_min_texture (8-bit
  // levels) counts as a jump too: the matcher rejected a pixel it had texture
  // to match. Untextured holes (sky, blank walls) do not count. On nir-trail
  // this lifts the vegetation F1 with configs/nir-ls3.json (its 9x7 version)
  // from 0.14 to 0.84 (half rig) and changes nothing on ground-truth disparity (no textured holes).
  bool invalid_is_jump = true;
  double invalid_min_texture = 6.0;
  // Only pixels whose depth Z is at most this are labelled (the texture and the
  // jumps of distant pixels say little: a stem is sub-pixel there).
  double max_range_m = 8.0;

  template <class V>
  void visit(V& v) {
    v("window_width", window_width, Meta("Width of the texture window (the correlation window)").in("px").range(1, 99));
    v("window_height", window_height, Meta("Height of the texture window").in("px").range(1, 99));
    v("min_texture", min_texture,
      Meta("Mean horizontal grey-level difference over the window (8-bit levels) for a textured pixel").min(0));
    v("min_jump", min_jump,
      Meta("Relative disparity drop to a neighbour, (d_p - d_q) / d_p, that makes p a discontinuity pixel")
          .range(0, 1));
    v("invalid_is_jump", invalid_is_jump,
      Meta("Count a textured neighbour without disparity as a jump (what matchers leave at thin stems)"));
    v("invalid_min_texture", invalid_min_texture,
      Meta("Texture (8-bit levels) an invalid neighbour needs to count as a jump").min(0));
    v("jump_radius_px", jump_radius_px, Meta("Neighbourhood radius of the discontinuity test").in("px").range(1, 16));
    v("max_range_m", max_range_m, Meta("Farthest depth whose pixels are labelled and counted").in("m").min(0));
  }
  // Every violation as "<prefix><key> = <value>: <why>" (empty when valid):
  // finite values, min_jump in (0, 1), max_range_m > 0, window sides odd.
  std::vector<std::string> violations(const std::string& prefix = "vegetation.") const;
};

// Label of each pixel (CV_8U). Every label but `none` is a valid disparity
// with depth in (0, max_range_m].
enum class PixelLabel : uint8_t {
  none = 0,           // no disparity, or beyond the range
  point = 1,          // valid, untextured
  textured = 2,       // valid, textured, no jump
  discontinuity = 3,  // valid, textured, near side of a jump
};

// Texture measure: per pixel the mean of |I(x+1, y) - I(x, y)| over the window
// centred on it (clipped at the borders; the last column's difference is 0),
// times 255 / full_scale. `image` is one channel CV_8U, CV_16U or CV_32F;
// full_scale is its white level (255, 1023 for 10-bit data in 16 bits, 1.0).
// Running sums: O(1) per pixel whatever the window. Output CV_32F, same size.
void texture_measure(const cv::Mat& image, double full_scale, int window_width, int window_height,
                     cv::Mat& texture);

// Labels (CV_8U PixelLabel) from the rectified left image and its disparity
// (CV_32F, NaN invalid; same size). `texture` receives texture_measure's
// output (a reusable buffer). Throws a usage Error for mismatched sizes or
// types, invalid geometry or invalid options.
void label_vegetation_pixels(const cv::Mat& left, double full_scale, const cv::Mat& disparity,
                             const stereo::StereoGeometry& geometry, const VegetationPixelOptions& options,
                             cv::Mat& texture, cv::Mat& labels);

}  // namespace noctua::grid
