#include "stereo/census.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/parallel.hpp"

namespace noctua::stereo {
namespace {

constexpr int kRowBlock = 16;  // rows per parallel task

template <class T>
inline __attribute__((always_inline)) void census_rows(const cv::Mat& img, int width, int height, int y0, int y1, CensusImage& out) {
  const int rows = img.rows, cols = img.cols, rx = width / 2, ry = height / 2;
  const int nbits = width * height - 1;
  // Each source row with its border replicated, so that the inner loop never branches.
  std::vector<T> padded(cols + 2 * rx);
  // The code is built in 8 byte planes (byte j holds code bits 8j .. 8j + 7): a
  // loop over x on bytes vectorises 8 times wider than one on 64-bit codes.
  std::vector<uint8_t> planes(8 * static_cast<size_t>(cols));
  for (int y = y0; y < y1; ++y) {
    const T* centre = img.ptr<T>(y);
    std::fill(planes.begin(), planes.end(), uint8_t{0});
    int bit = nbits;  // code bit of the next neighbour, plus one
    for (int dy = -ry; dy <= ry; ++dy) {
      const T* src = img.ptr<T>(std::clamp(y + dy, 0, rows - 1));
      std::fill(padded.begin(), padded.begin() + rx, src[0]);
      std::copy(src, src + cols, padded.begin() + rx);
      std::fill(padded.begin() + rx + cols, padded.end(), src[cols - 1]);
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dx == 0 && dy == 0) continue;
        --bit;
        const T* nb = padded.data() + rx + dx;
        uint8_t* plane = planes.data() + static_cast<size_t>(bit >> 3) * cols;
        const int shift = bit & 7;
        for (int x = 0; x < cols; ++x) plane[x] |= static_cast<uint8_t>((nb[x] < centre[x]) << shift);
      }
    }
    uint64_t* code = out.codes.data() + static_cast<size_t>(y) * cols;
    for (int x = 0; x < cols; ++x) {
      uint64_t c = 0;
      for (int j = 0; j < 8; ++j) c |= uint64_t(planes[static_cast<size_t>(j) * cols + x]) << (8 * j);
      code[x] = c;
    }
  }
}

// Built for AVX2 and for the baseline ISA, picked at load time: the loops over x
// vectorise twice as wide with AVX2, and both builds compute the same codes.
__attribute__((target_clones("avx2", "default"))) void census_block(const cv::Mat& image, int width,
                                                                    int height, int y0, int y1,
                                                                    CensusImage& out) {
  switch (image.depth()) {
    case CV_8U: return census_rows<uint8_t>(image, width, height, y0, y1, out);
    case CV_16U: return census_rows<uint16_t>(image, width, height, y0, y1, out);
    default: return census_rows<float>(image, width, height, y0, y1, out);
  }
}

}  // namespace

void census_transform(const cv::Mat& image, int width, int height, CensusImage& out) {
  if (image.channels() != 1) throw std::invalid_argument("census_transform: needs one channel");
  if (width < 1 || height < 1 || width % 2 == 0 || height % 2 == 0 || width > 9 || height > 7)
    throw std::invalid_argument("census_transform: window must be odd, at most 9x7");
  const int depth = image.depth();
  if (!image.empty() && depth != CV_8U && depth != CV_16U && depth != CV_32F)
    throw std::invalid_argument("census_transform: needs CV_8U, CV_16U or CV_32F");
  out.rows = image.rows;
  out.cols = image.cols;
  out.codes.resize(static_cast<size_t>(image.rows) * image.cols);  // every code is written below
  parallel_for_each_index((image.rows + kRowBlock - 1) / kRowBlock, [&](size_t b) {
    const int y0 = int(b) * kRowBlock, y1 = std::min(image.rows, y0 + kRowBlock);
    census_block(image, width, height, y0, y1, out);
  });
}

CensusImage census_transform(const cv::Mat& image, int width, int height) {
  CensusImage out;
  census_transform(image, width, height, out);
  return out;
}

}  // namespace noctua::stereo
