#include "detect/disparity_validity.hpp"

namespace noctua::detect {

cv::Mat valid_disparity_mask(const cv::Mat& disparity) {
  CV_Assert(disparity.type() == CV_32FC1);
  cv::Mat mask(disparity.size(), CV_8UC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < disparity.cols; ++x) m[x] = valid_disparity(d[x], disparity.cols) ? 255 : 0;
  }
  return mask;
}

}  // namespace noctua::detect
