#pragma once
// Synthetic stereo pairs with exact ground truth, and matcher construction through
// the registry the tools use.
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "expect_error.hpp"
#include "core/option_set.hpp"
#include "stereo/matcher.hpp"

namespace noctua::test {

struct StereoPair {
  cv::Mat left, right;
};

// Random texture (fixed seed), slightly smoothed so that StereoBM's texture
// threshold passes, and its right view for a constant disparity d:
// right(x) = left(x + d), so every left pixel has disparity d.
inline StereoPair shifted_texture(int rows, int cols, int d, uint64_t seed = 12345) {
  cv::Mat base(rows, cols + d, CV_8UC1);
  cv::theRNG().state = seed;
  cv::randu(base, 0, 256);
  cv::GaussianBlur(base, base, cv::Size(3, 3), 0.8);
  return {base.colRange(0, cols).clone(), base.colRange(d, cols + d).clone()};
}

// Options of every registered matcher at their defaults.
inline OptionSet all_matcher_options() {
  OptionSet set;
  for (const auto& m : stereo::matcher_registry()) m.declare(set);
  return set;
}

inline std::unique_ptr<stereo::Matcher> make_matcher(const std::string& name, const OptionSet& set) {
  const stereo::MatcherInfo* info = stereo::find_matcher(name);
  if (!info) {
    ADD_FAILURE() << "no matcher " << name;
    return nullptr;
  }
  return info->create(set);
}

// Same type, size and bits (NaN equals NaN of the same bits).
inline ::testing::AssertionResult bit_identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size())
    return ::testing::AssertionFailure() << "type/size differ";
  const size_t row = a.cols * a.elemSize();
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return ::testing::AssertionFailure() << "row " << y << " differs";
  return ::testing::AssertionSuccess();
}

}  // namespace noctua::test
