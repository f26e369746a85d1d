#pragma once
// Stereo matchers behind one interface and an explicit registry (no static
// self-registration, which static linking drops). Each entry declares its own
// options under its prefix ("sgbm.", "bm.") and builds a matcher from them.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_set.hpp"

namespace noctua::stereo {

// Disparities searched, in pixels of the input images: d in [min, max].
struct DisparityRange {
  int min = 0;
  int max = 64;
};

// A matcher's full output: the disparity and, where the matcher computes one, a
// per-pixel confidence in [0, 1] (CV_32FC1, NaN where disparity is invalid).
struct MatchResult {
  cv::Mat disparity;
  cv::Mat confidence;  // empty when the matcher has none
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  // left, right: rectified, same size, one channel, CV_8U (CV_16U where the matcher
  // says so). Writes the left-view disparity (CV_32FC1, NaN where there is none)
  // and, where the matcher has one, the confidence into `out` (with_confidence
  // false lets a matcher skip it; without one out.confidence is empty). Like OpenCV's compute(), it reuses out's
  // buffers when they already have the size and type: a batch of equal-sized
  // frames then allocates once, which matters because a fresh image-sized buffer
  // costs milliseconds of page faults on virtual machines. Views of out's maps
  // kept by the caller are overwritten by the next call: clone what must survive.
  virtual void compute(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range, MatchResult& out,
                       bool with_confidence) const = 0;

  cv::Mat match(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range) const {
    MatchResult r;
    compute(left, right, range, r, false);
    return r.disparity;
  }
  MatchResult match_with_confidence(const cv::Mat& left, const cv::Mat& right, const DisparityRange& range) const {
    MatchResult r;
    compute(left, right, range, r, true);
    return r;
  }
};

struct MatcherInfo {
  std::string name;         // --matcher NAME
  std::string description;  // one line for --list-matchers
  std::string prefix;       // option prefix, e.g. "sgbm."
  bool accepts_16bit = false;
  void (*declare)(OptionSet& options);
  // Cross-option constraints beyond ranges/choices ("sgbm.P2 = 100: must be > sgbm.P1").
  std::vector<std::string> (*violations)(const OptionSet& options);
  // Validates its options (usage Error listing every violation) and builds the matcher.
  std::unique_ptr<Matcher> (*create)(const OptionSet& options);
};

const std::vector<MatcherInfo>& matcher_registry();
const MatcherInfo* find_matcher(const std::string& name);
std::vector<std::string> matcher_names();

}  // namespace noctua::stereo
