#include "stereo/census.hpp"

#include <algorithm>
#include <stdexcept>

namespace noctua::stereo {
namespace {

template <class T>
void census_rows(const cv::Mat& img, int width, int height, CensusImage& out) {
  const int rows = img.rows, cols = img.cols, rx = width / 2, ry = height / 2;
  // Column indices with the border replicated, so that the inner loop never branches.
  std::vector<int> xs(cols + 2 * rx);
  for (int i = 0; i < cols + 2 * rx; ++i) xs[i] = std::clamp(i - rx, 0, cols - 1);
  std::vector<T> padded(cols + 2 * rx);
  for (int y = 0; y < rows; ++y) {
    const T* centre = img.ptr<T>(y);
    uint64_t* code = out.codes.data() + static_cast<size_t>(y) * cols;
    std::fill(code, code + cols, uint64_t{0});
    for (int dy = -ry; dy <= ry; ++dy) {
      const T* src = img.ptr<T>(std::clamp(y + dy, 0, rows - 1));
      for (int i = 0; i < cols + 2 * rx; ++i) padded[i] = src[xs[i]];
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const T* nb = padded.data() + rx + dx;
        // One bit plane at a time: a loop over x the compiler vectorises.
        for (int x = 0; x < cols; ++x) code[x] = (code[x] << 1) | uint64_t(nb[x] < centre[x]);
      }
    }
  }
}

}  // namespace

CensusImage census_transform(const cv::Mat& image, int width, int height) {
  if (image.channels() != 1) throw std::invalid_argument("census_transform: needs one channel");
  if (width < 1 || height < 1 || width % 2 == 0 || height % 2 == 0 || width > 9 || height > 7)
    throw std::invalid_argument("census_transform: window must be odd, at most 9x7");
  CensusImage out;
  out.rows = image.rows;
  out.cols = image.cols;
  out.codes.assign(static_cast<size_t>(image.rows) * image.cols, 0);
  if (image.empty()) return out;
  switch (image.depth()) {
    case CV_8U: census_rows<uint8_t>(image, width, height, out); break;
    case CV_16U: census_rows<uint16_t>(image, width, height, out); break;
    case CV_32F: census_rows<float>(image, width, height, out); break;
    default: throw std::invalid_argument("census_transform: needs CV_8U, CV_16U or CV_32F");
  }
  return out;
}

}  // namespace noctua::stereo
