#pragma once
// Image pyramid by exact 2x2 block averaging, level L0 (the input) to L3.
// An LWIR frame of 640x512 at L0 is 320x256 at L1, 160x128 at L2, 80x64 at L3.
//
// Size: each level halves with floor: w_{L+1} = floor(w_L / 2), h likewise. An odd
// last column / row of a level is dropped (not averaged with a border), so every
// output pixel is the mean of exactly four input pixels of the previous level.
//
// Values: level L+1 is the 2x2 mean of level L, so levels compose:
// pyramid_level(pyramid_level(img, 1), 1) == pyramid_level(img, 2), byte for byte.
//   CV_8U, CV_16U: (a + b + c + d + 2) >> 2, i.e. the mean rounded half up, exact
//                  integer arithmetic at every level. Because each level rounds,
//                  L2 / L3 can differ from the once-rounded 4x4 / 8x8 mean by 1 DN.
//   CV_32F:        ((a + b) + (c + d)) * 0.25f in that order.
// Any channel count; each channel is averaged on its own.
//
// Pixel-centre convention (used by io to scale camera models, and by anyone who
// reports positions at a level): level-L pixel x covers L0 pixels
// [x * 2^L, (x + 1) * 2^L), and pixel centres sit at integer coordinates, so
//   x_L = (x_0 + 0.5) / 2^L - 0.5        (likewise cx, cy; fx, fy scale by 1 / 2^L)
// Disparities and other coordinate differences scale by 2^L without the offset:
//   d_0 = d_L * 2^L.
// The sidecar records the level, and says whether disparities are in level-L or L0
// pixels; no image or file in Noctua leaves that implicit.
#include <opencv2/core.hpp>

namespace noctua::stereo {

inline constexpr int kMaxPyramidLevel = 3;

// Level `level` (0..kMaxPyramidLevel) of `img` (CV_8U, CV_16U or CV_32F, any number
// of channels). Level 0 returns `img` itself (no copy). Throws a usage Error for a
// level out of range, another depth, or an image with fewer than 2^level rows or
// columns (its level would be empty).
cv::Mat pyramid_level(const cv::Mat& img, int level);

// 2^level: L0 pixels per level-L pixel along each axis (d_0 = d_L * level_scale(L)).
// level_scale, level_coordinate and l0_coordinate throw a usage Error for a level
// outside 0..kMaxPyramidLevel.
int level_scale(int level);

// L0 coordinate -> level-L coordinate of the same point (convention above).
double level_coordinate(double x0, int level);
// Level-L coordinate -> L0 coordinate (inverse of level_coordinate).
double l0_coordinate(double x_level, int level);

}  // namespace noctua::stereo
