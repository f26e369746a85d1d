#pragma once
// The disparities lib/detect trusts; every place in lib/detect (and
// noctua-detect) that reads a disparity pixel goes through valid_disparity.
//
// Valid: 0 <= d <= width, in pixels of the image's own level (so NaN and +-inf
// are invalid too). d = x_left - x_right of two columns of one rectified row can
// be neither negative nor wider than the image; a value outside (-3, 1e30) is a
// matcher or codec fault, and read as data it would be the nearest obstacle
// ever seen, or hide one. Where depth is needed, d + doffs > 0 is required as
// well (depth Z = fx B / (d + doffs)).
#include <opencv2/core.hpp>

namespace noctua::detect {

// NaN fails both comparisons.
inline bool valid_disparity(float d, int width) { return d >= 0.f && d <= float(width); }

// CV_8UC1, 255 where valid_disparity(d, disparity.cols); `disparity` CV_32FC1.
cv::Mat valid_disparity_mask(const cv::Mat& disparity);

}  // namespace noctua::detect
