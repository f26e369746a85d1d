#include "stereo/matcher.hpp"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

TEST(MatcherRegistry, ListsBothOpenCvMatchers) {
  const auto names = matcher_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "opencv-bm"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "opencv-sgbm"), names.end());
  EXPECT_EQ(names.size(), matcher_registry().size());
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "duplicate names";
  EXPECT_EQ(find_matcher("no-such-matcher"), nullptr);
  ASSERT_NE(find_matcher("opencv-sgbm"), nullptr);
  EXPECT_EQ(find_matcher("opencv-sgbm")->prefix, "sgbm.");
  EXPECT_EQ(find_matcher("opencv-bm")->prefix, "bm.");
}

TEST(MatcherRegistry, EachEntryDeclaresOnlyUnderItsPrefixAndBuildsFromDefaults) {
  for (const auto& info : matcher_registry()) {
    SCOPED_TRACE(info.name);
    EXPECT_FALSE(info.description.empty());
    ASSERT_NE(info.declare, nullptr);
    ASSERT_NE(info.create, nullptr);
    OptionSet set;
    info.declare(set);
    ASSERT_FALSE(set.keys().empty());
    for (const auto& k : set.keys()) EXPECT_EQ(k.rfind(info.prefix, 0), 0u) << k;
    EXPECT_TRUE(set.violations().empty());
    EXPECT_NE(info.create(set), nullptr);
  }
}

TEST(MatcherRegistry, AllEntriesShareOneOptionSet) {
  OptionSet set;
  for (const auto& info : matcher_registry()) info.declare(set);  // no duplicate keys
  for (const auto& info : matcher_registry()) EXPECT_NE(info.create(set), nullptr) << info.name;
}

TEST(MatcherRegistry, OptionsOfOneMatcherDoNotChangeTheOthersHash) {
  OptionSet set = test::all_matcher_options();
  auto only = [](const std::string& prefix) {
    return [prefix](const std::string& k) { return k.rfind(prefix, 0) == 0; };
  };
  const std::string bm = set.options_hash(only("bm.")), sgbm = set.options_hash(only("sgbm."));
  set.apply_assignment("sgbm.P1=100", "--set");
  EXPECT_EQ(set.options_hash(only("bm.")), bm);
  EXPECT_NE(set.options_hash(only("sgbm.")), sgbm);
}

}  // namespace
}  // namespace noctua::stereo
