#pragma once
// The disparity stage as one pure function: grey pair -> per pyramid level
// (block-average pyramid, then the enabled pre-filters) -> matcher -> disparity and
// confidence. The tool around it only reads, calls this, and writes.
//
// Ranges and units: min/max disparity are given in L0 (input) pixels. At level L
// the matcher searches floor(min / 2^L) .. ceil(max / 2^L) level pixels. Results
// are in level pixels unless `units_l0` is set, in which case they are multiplied
// by 2^L (still on the level-L grid); the caller records which in the sidecar.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "stereo/input_conversion.hpp"
#include "stereo/matcher.hpp"
#include "stereo/prefilter.hpp"

namespace noctua::stereo {

struct StageOptions {
  std::vector<int> levels{0};  // pyramid levels to compute, each in [0, 3]
  bool units_l0 = false;       // report disparities in L0 pixels instead of level pixels
  bool confidence = true;      // also the matcher's confidence (false: skipped, e.g. sad5 saves ~18 %)
};

struct LevelOutput {
  int level = 0;
  DisparityRange range;  // searched, in level pixels
  cv::Mat disparity;     // CV_32FC1, NaN invalid
  cv::Mat confidence;    // CV_32FC1, or empty when the matcher has none or it was not asked for
};

// `left`, `right`: one channel, CV_8U or CV_16U, same size. 16-bit input is mapped
// to 8 bits with `conv` only when the matcher does not accept 16-bit data.
// `out` gets one entry per stage level; its maps are reused when their size and
// type fit (a caller that keeps `out` across frames saves the page faults of new
// image-sized buffers every frame), so views of the previous call's maps change.
void compute_disparity_levels(const cv::Mat& left, const cv::Mat& right, const Matcher& matcher,
                              const MatcherInfo& info, const DisparityRange& range_l0,
                              const InputConversion& conv, const PrefilterOptions& prefilter,
                              const StageOptions& stage, std::vector<LevelOutput>& out);

// Level-L search range for an L0 range (see above).
DisparityRange level_range(const DisparityRange& l0, int level);

// "1,2" -> {1, 2}; each in [0, 3], no duplicates; throws a usage Error naming `key`.
std::vector<int> parse_levels(const std::string& text, const std::string& key);

}  // namespace noctua::stereo
