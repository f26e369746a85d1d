#pragma once
// Explicit intensity conversions before matching. Colour becomes grey (ITU-R 601
// luma; images are RGB as read). 16-bit data (thermal cores deliver 14 bits) is
// never truncated silently: matchers that need 8 bits get it through one of the
// documented mappings below.
#include <opencv2/core.hpp>
#include <string>

#include "core/option_binding.hpp"

namespace noctua::stereo {

struct InputConversion {
  // shift:      v / 2^(bits - 8), rounded and saturated (bits = significant bits of the sensor)
  // range:      (v - low) / (high - low) * 255, saturated — fixed, same for every frame
  // minmax:     per frame: image min -> 0, max -> 255 (left and right each)
  // percentile: per frame: percentile_low -> 0, percentile_high -> 255
  // luma:    Rec.601 luma of the decoded RGB (cv::cvtColor)
  // decoder: the file decoder's own grey conversion, as cv::imread(IMREAD_GRAYSCALE)
  //          (reproduces OpenCV-based baselines; only 8-bit colour files differ)
  std::string gray = "luma";
  std::string to8bit = "shift";
  int bits = 16;
  double low = 0, high = 65535;
  double percentile_low = 1, percentile_high = 99;

  template <class V>
  void visit(V& v) {
    v("gray", gray, Meta("Colour to grey conversion").one_of({"luma", "decoder"}));
    v("to8bit", to8bit, Meta("16-bit to 8-bit mapping for 8-bit matchers").one_of({"shift", "range", "minmax", "percentile"}));
    v("bits", bits, Meta("Significant bits of 16-bit input (shift mapping; 14 for most LWIR cores)").in("bit").range(8, 16));
    v("low", low, Meta("Intensity mapped to 0 (range mapping)").in("DN").range(0, 65535));
    v("high", high, Meta("Intensity mapped to 255 (range mapping)").in("DN").range(0, 65535));
    v("percentile_low", percentile_low, Meta("Percentile mapped to 0 (percentile mapping)").in("%").range(0, 100));
    v("percentile_high", percentile_high, Meta("Percentile mapped to 255 (percentile mapping)").in("%").range(0, 100));
  }
  std::vector<std::string> violations(const std::string& prefix) const;
};

// One channel of the same depth (RGB/RGBA -> luma, grey unchanged). Float input throws.
cv::Mat to_gray(const cv::Mat& image, const std::string& source);
// 8-bit grey from 8- or 16-bit grey with the chosen mapping (8-bit passes through).
cv::Mat to_8bit(const cv::Mat& gray, const InputConversion& conv);

}  // namespace noctua::stereo
