#include "stereo/disparity_stage.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "stereo/pyramid.hpp"

namespace noctua::stereo {

DisparityRange level_range(const DisparityRange& l0, int level) {
  const double s = level_scale(level);
  return {static_cast<int>(std::floor(l0.min / s)), static_cast<int>(std::ceil(l0.max / s))};
}

std::vector<int> parse_levels(const std::string& text, const std::string& key) {
  std::vector<int> out;
  std::set<int> seen;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 0 || v > 3)
      throw_usage("", "", key, text, "expected comma-separated pyramid levels in [0, 3], e.g. 1,2");
    if (!seen.insert(static_cast<int>(v)).second) throw_usage("", "", key, text, "level listed twice");
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw_usage("", "", key, text, "at least one level is needed");
  return out;
}

void compute_disparity_levels(const cv::Mat& left, const cv::Mat& right, const Matcher& matcher,
                              const MatcherInfo& info, const DisparityRange& range_l0,
                              const InputConversion& conv, const PrefilterOptions& prefilter,
                              const StageOptions& stage, std::vector<LevelOutput>& out) {
  cv::Mat l = left, r = right;
  if (!info.accepts_16bit) l = to_8bit(l, conv), r = to_8bit(r, conv);
  out.resize(stage.levels.size());
  MatchResult m;
  for (size_t i = 0; i < stage.levels.size(); ++i) {
    LevelOutput& o = out[i];
    o.level = stage.levels[i];
    o.range = level_range(range_l0, o.level);
    cv::Mat ll = apply_prefilters(pyramid_level(l, o.level), prefilter);
    cv::Mat rl = apply_prefilters(pyramid_level(r, o.level), prefilter);
    m.disparity = o.disparity;  // the matcher writes into these when they fit
    m.confidence = o.confidence;
    matcher.compute(ll, rl, o.range, m, stage.confidence);
    o.disparity = m.disparity;
    o.confidence = m.confidence;
    if (stage.units_l0 && o.level > 0) o.disparity *= level_scale(o.level);  // NaN stays NaN
  }
}

}  // namespace noctua::stereo
