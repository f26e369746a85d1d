#include <gtest/gtest.h>

#include "stereo/disparity_stage.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

// Without confidence the stage returns the same disparity and no confidence map;
// with it, the matcher's map (sad5 has one).
TEST(DisparityStage, ConfidenceOnlyWhenAskedForDisparityUnchanged) {
  const auto p = test::shifted_texture(64, 96, 6);
  const OptionSet set = test::all_matcher_options();
  const MatcherInfo& info = *find_matcher("sad5");
  const auto matcher = info.create(set);
  StageOptions stage;
  stage.levels = {0, 1};
  std::vector<LevelOutput> with, without;
  compute_disparity_levels(p.left, p.right, *matcher, info, {0, 16}, InputConversion{}, PrefilterOptions{}, stage, with);
  stage.confidence = false;
  compute_disparity_levels(p.left, p.right, *matcher, info, {0, 16}, InputConversion{}, PrefilterOptions{}, stage,
                           without);
  ASSERT_EQ(with.size(), 2u);
  ASSERT_EQ(without.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(with[k].confidence.type(), CV_32FC1);
    EXPECT_EQ(with[k].confidence.size(), with[k].disparity.size());
    EXPECT_TRUE(without[k].confidence.empty());
    EXPECT_TRUE(test::bit_identical(with[k].disparity, without[k].disparity)) << "level " << with[k].level;
  }
  // The outputs are reused: asking again with confidence on fills it again.
  stage.confidence = true;
  compute_disparity_levels(p.left, p.right, *matcher, info, {0, 16}, InputConversion{}, PrefilterOptions{}, stage,
                           without);
  EXPECT_TRUE(test::bit_identical(with[0].confidence, without[0].confidence));
}

}  // namespace
}  // namespace noctua::stereo
