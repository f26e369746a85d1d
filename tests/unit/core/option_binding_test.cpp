#include "core/option_binding.hpp"

#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace noctua {
namespace {

using nlohmann::json;

struct BlobOptions {
  int min_area = 12;          // px
  double threshold = 0.25;    // fraction
  bool fill_holes = true;
  std::string shape = "disc";
  int log_every = 100;        // frames; does not change output

  template <class V>
  void visit(V& v) {
    v("min_area", min_area, Meta("Smallest blob kept").in("px").range(1, 1000));
    v("threshold", threshold, Meta("Detection threshold").range(0, 1));
    v("fill_holes", fill_holes, Meta("Fill holes inside blobs"));
    v("shape", shape, Meta("Structuring element").one_of({"disc", "square"}));
    v("log_every", log_every, Meta("Log progress every N frames").min(1).no_hash());
  }
};

TEST(OptionBinding, DeclaresEveryFieldWithItsMemberInitializerAsDefault) {
  OptionSet s;
  declare_options(s, "blob.", BlobOptions{}, "blob");
  ASSERT_EQ(s.keys(), (std::vector<std::string>{"blob.min_area", "blob.threshold", "blob.fill_holes",
                                                "blob.shape", "blob.log_every"}));
  EXPECT_EQ(s.value("blob.min_area"), json(12));
  EXPECT_EQ(s.value("blob.threshold"), json(0.25));
  EXPECT_EQ(s.value("blob.fill_holes"), json(true));
  EXPECT_EQ(s.value("blob.shape"), json("disc"));

  const OptionSpec* area = s.find("blob.min_area");
  ASSERT_NE(area, nullptr);
  EXPECT_EQ(area->type, OptionType::kInt);
  EXPECT_EQ(area->unit, "px");
  EXPECT_EQ(area->group, "blob");
  EXPECT_EQ(area->help, "Smallest blob kept");
  ASSERT_TRUE(area->min && area->max);
  EXPECT_EQ(*area->min, 1);
  EXPECT_EQ(*area->max, 1000);
  EXPECT_EQ(s.find("blob.threshold")->type, OptionType::kDouble);
  EXPECT_EQ(s.find("blob.fill_holes")->type, OptionType::kBool);
  EXPECT_EQ(s.find("blob.shape")->type, OptionType::kString);
  EXPECT_EQ(s.find("blob.shape")->choices, (std::vector<std::string>{"disc", "square"}));
  EXPECT_TRUE(s.find("blob.min_area")->affects_output);
  EXPECT_FALSE(s.find("blob.log_every")->affects_output);
}

TEST(OptionBinding, DefaultsFollowTheStructPassedIn) {
  BlobOptions custom;
  custom.min_area = 40;
  OptionSet s;
  declare_options(s, "b.", custom);
  EXPECT_EQ(s.get_int("b.min_area"), 40);
  EXPECT_EQ(load_options<BlobOptions>(s, "b.").min_area, 40);
}

TEST(OptionBinding, LoadReadsBackAppliedValues) {
  OptionSet s;
  declare_options(s, "blob.", BlobOptions{});
  const BlobOptions d = load_options<BlobOptions>(s, "blob.");
  EXPECT_EQ(d.min_area, 12);
  EXPECT_DOUBLE_EQ(d.threshold, 0.25);
  EXPECT_TRUE(d.fill_holes);
  EXPECT_EQ(d.shape, "disc");

  s.apply_json(json{{"blob", {{"min_area", 30}, {"shape", "square"}}}}, "cfg.json");
  s.apply_assignment("blob.threshold=0.5", "--set");
  s.apply_assignment("blob.fill_holes=false", "--set");
  const BlobOptions o = load_options<BlobOptions>(s, "blob.");
  EXPECT_EQ(o.min_area, 30);
  EXPECT_DOUBLE_EQ(o.threshold, 0.5);
  EXPECT_FALSE(o.fill_holes);
  EXPECT_EQ(o.shape, "square");
  EXPECT_EQ(o.log_every, 100);
}

TEST(OptionBinding, RangesAndHashComeFromMeta) {
  OptionSet s;
  declare_options(s, "blob.", BlobOptions{});
  const std::string h = s.options_hash();
  s.apply_assignment("blob.log_every=5", "--set");
  EXPECT_EQ(s.options_hash(), h);
  s.apply_assignment("blob.min_area=0", "--set");
  s.apply_assignment("blob.shape=star", "--set");
  ASSERT_EQ(s.violations().size(), 2u);
  EXPECT_NE(s.violations()[0].find("blob.min_area = 0"), std::string::npos);
  EXPECT_NE(s.violations()[1].find("blob.shape = star"), std::string::npos);
}

TEST(OptionBinding, TwoPrefixesDoNotCollideButOnePrefixTwiceDoes) {
  OptionSet s;
  declare_options(s, "left.", BlobOptions{});
  declare_options(s, "right.", BlobOptions{});
  s.apply_assignment("right.min_area=99", "--set");
  EXPECT_EQ(load_options<BlobOptions>(s, "left.").min_area, 12);
  EXPECT_EQ(load_options<BlobOptions>(s, "right.").min_area, 99);
  EXPECT_THROW(declare_options(s, "left.", BlobOptions{}), std::logic_error);
}

}  // namespace
}  // namespace noctua
