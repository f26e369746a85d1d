#pragma once
// Rank transform (Zabih & Woodfill 1994), an alternative match cost transform to
// census: each pixel becomes the number of pixels in its window that are strictly
// darker than it. Like census it depends only on the order of intensities, so it is
// unaffected by any monotonic change of gain or offset between the two cameras;
// unlike census it keeps one count instead of a bit string, so it is matched with
// SAD on the counts.
//
// Window: width x height, both odd, width in [1, 9], height in [1, 7] (up to 9x7,
// 62 neighbours), centred on the pixel; the centre is not counted.
// Result: CV_8UC1 counts in [0, width * height - 1], same size as the input.
// Borders: window pixels outside the image take the value of the nearest edge pixel
// (BORDER_REPLICATE, as the prefilters' boxes). A replicated copy of the centre is
// never darker than the centre, so counts near the border are biased low; matchers
// should treat the outer (width / 2) columns and (height / 2) rows as less reliable.
// Any image of at least 1x1 is valid (no reads outside it). Deterministic and
// single-threaded (a 640x512 frame with a 9x7 window is ~20 M comparisons).
#include <opencv2/core.hpp>

namespace noctua::stereo {

inline constexpr int kMaxRankWidth = 9;
inline constexpr int kMaxRankHeight = 7;

// `img`: CV_8UC1 or CV_16UC1. Throws a usage Error ("rank: width = 4: must be odd,
// in [1, 9]") for an even or out-of-range window, and for another input type or an
// empty image. A matcher that exposes the window as options validates them itself.
cv::Mat rank_transform(const cv::Mat& img, int width, int height);

}  // namespace noctua::stereo
