#pragma once
// Census transform (Zabih & Woodfill 1994) and its Hamming matching cost.
//
// Each pixel becomes a bit string with one bit per neighbour of a width x height
// window (centre excluded), bit = 1 when the neighbour is darker than the centre
// (strictly less). Bits are emitted row by row, left to right, the first
// neighbour ending up in the most significant used bit. A 9x7 window has 62
// neighbours and fits a 64-bit code; outside the image the border is replicated
// (so a replicated neighbour equal to the centre contributes 0).
//
// The transform only compares intensities, so it works on any depth (8U, 16U, 32F)
// and an image whose values fit in 8 bits gives the same codes as 8-bit or 16-bit.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace noctua::stereo {

// Row-major census codes of an image, one 64-bit word per pixel.
struct CensusImage {
  int rows = 0, cols = 0;
  std::vector<uint64_t> codes;
  const uint64_t* row(int y) const { return codes.data() + static_cast<size_t>(y) * cols; }
  uint64_t at(int y, int x) const { return codes[static_cast<size_t>(y) * cols + x]; }
};

// image: one channel, CV_8U, CV_16U or CV_32F. width, height: odd, width <= 9,
// height <= 7 (otherwise std::invalid_argument: callers validate options first).
CensusImage census_transform(const cv::Mat& image, int width, int height);
// The same into `out`, reusing its buffer (no page faults for a batch of frames).
void census_transform(const cv::Mat& image, int width, int height, CensusImage& out);

// Matching cost of two census codes: the number of differing bits.
inline int hamming_cost(uint64_t a, uint64_t b) { return __builtin_popcountll(a ^ b); }

}  // namespace noctua::stereo
