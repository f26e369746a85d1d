#pragma once
// Ground truth at a coarser pyramid level, so that an estimate of level L (a
// half-size map per level, disparity in that level's pixels) can be scored
// against level-0 ground truth: each 2^k x 2^k block of the ground truth becomes
// one pixel (k = L_estimate - L_gt), its disparity divided by 2^k. Odd trailing
// rows/columns are dropped, as the pyramid's own 2 x 2 reduction does, so the
// result is floor(W / 2^k) x floor(H / 2^k).
//  - rule strict: a block with any pixel without ground truth (NaN, inf or <= 0)
//    has none; otherwise the mean of its disparities. A block that straddles a
//    depth edge then gets a value between the two sides (what a matcher at that
//    level sees there too).
//  - rule mean:   the mean of the block's valid disparities; none when it has
//    no valid pixel.
// Masks are reduced alongside (reduce_mask): a block is evaluated only when all
// its pixels are.
#include <opencv2/core.hpp>
#include <string>

namespace noctua::eval {

// gt: CV_32FC1; levels >= 0 (0 returns a copy); rule "strict" or "mean".
// Throws a usage Error for another rule or a negative level count.
cv::Mat reduce_ground_truth(const cv::Mat& gt, int levels, const std::string& rule);

// mask: CV_8UC1 nonzero = evaluated; returns 255 where all pixels of a block are.
cv::Mat reduce_mask(const cv::Mat& mask, int levels);

}  // namespace noctua::eval
