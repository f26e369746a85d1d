#include "core/option_set.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace noctua {
namespace {

using nlohmann::json;

// A small set like a tool's: an area with dotted keys, every type, ranges, choices
// and an option that does not affect output.
OptionSet make_set() {
  OptionSet s;
  OptionSpec window;
  window.key = "sgbm.blockSize";
  window.type = OptionType::kInt;
  window.default_value = 5;
  window.min = 1;
  window.max = 51;
  s.declare(window);

  OptionSpec p1;
  p1.key = "sgbm.P1";
  p1.type = OptionType::kInt;
  p1.default_value = 200;
  p1.min = 0;
  s.declare(p1);

  OptionSpec mode;
  mode.key = "sgbm.mode";
  mode.type = OptionType::kString;
  mode.default_value = "3way";
  mode.choices = {"sgbm", "3way", "hh", "hh4"};
  s.declare(mode);

  OptionSpec scale;
  scale.key = "scale";
  scale.type = OptionType::kDouble;
  scale.default_value = 1;  // an integer default for a number option is accepted
  scale.min = 0.1;
  scale.max = 10;
  s.declare(scale);

  OptionSpec verbose;
  verbose.key = "verbose";
  verbose.type = OptionType::kBool;
  verbose.default_value = false;
  verbose.affects_output = false;
  s.declare(verbose);

  OptionSpec out;
  out.key = "output.dir";
  out.type = OptionType::kString;
  out.default_value = "out";
  out.affects_output = false;
  s.declare(out);
  return s;
}

// Runs fn, expects a noctua::Error of `code`, returns its message.
template <class F>
std::string error_message(F&& fn, ExitCode code = ExitCode::kUsage) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(code)) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no noctua::Error thrown";
  return "";
}

bool any_contains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(text) != std::string::npos; });
}

TEST(OptionSet, DefaultsAreTheDeclaredValues) {
  OptionSet s = make_set();
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 5);
  EXPECT_EQ(s.get_string("sgbm.mode"), "3way");
  EXPECT_DOUBLE_EQ(s.get_double("scale"), 1.0);
  EXPECT_TRUE(s.value("scale").is_number_float());
  EXPECT_FALSE(s.get_bool("verbose"));
  EXPECT_TRUE(s.is_default("sgbm.blockSize"));
  EXPECT_EQ(s.keys().size(), 6u);
  ASSERT_NE(s.find("sgbm.P1"), nullptr);
  EXPECT_EQ(s.find("sgbm.p2"), nullptr);
}

TEST(OptionSet, DeclareRejectsDuplicatesAndWrongDefaults) {
  OptionSet s = make_set();
  OptionSpec dup;
  dup.key = "scale";
  dup.type = OptionType::kDouble;
  dup.default_value = 2.0;
  EXPECT_THROW(s.declare(dup), std::logic_error);
  OptionSpec wrong;
  wrong.key = "other";
  wrong.type = OptionType::kInt;
  wrong.default_value = "five";
  EXPECT_THROW(s.declare(wrong), std::logic_error);
}

TEST(OptionSet, PrecedenceDefaultsThenConfigThenFlags) {
  OptionSet s = make_set();
  s.apply_json(json{{"sgbm", {{"blockSize", 7}, {"P1", 300}}}, {"scale", 2.5}}, "config.json");
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 7);
  EXPECT_EQ(s.get_int("sgbm.P1"), 300);
  EXPECT_FALSE(s.is_default("sgbm.blockSize"));
  EXPECT_EQ(s.get_string("sgbm.mode"), "3way");  // untouched by the config: default

  // --set and flags come after the config and win over it.
  s.apply_assignment("sgbm.blockSize=11", "--set");
  s.apply_text("scale", "0.5", "--scale");
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 11);
  EXPECT_DOUBLE_EQ(s.get_double("scale"), 0.5);
  EXPECT_EQ(s.get_int("sgbm.P1"), 300);  // from the config, not overridden
}

TEST(OptionSet, NestedAndDottedKeysAreEquivalent) {
  OptionSet nested = make_set(), dotted = make_set();
  nested.apply_json(json{{"sgbm", {{"blockSize", 9}, {"mode", "hh"}}}}, "nested.json");
  dotted.apply_json(json{{"sgbm.blockSize", 9}, {"sgbm.mode", "hh"}}, "dotted.json");
  EXPECT_EQ(nested.get_int("sgbm.blockSize"), 9);
  EXPECT_EQ(nested.get_string("sgbm.mode"), "hh");
  EXPECT_EQ(nested.effective_json(), dotted.effective_json());
  EXPECT_EQ(nested.options_hash(), dotted.options_hash());
}

TEST(OptionSet, UnknownConfigKeySuggestsTheNearestName) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_json(json{{"sgbm", {{"blokSize", 7}}}}, "cfg.json"); });
  EXPECT_NE(m.find("cfg.json"), std::string::npos) << m;
  EXPECT_NE(m.find("sgbm.blokSize"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean sgbm.blockSize"), std::string::npos) << m;

  // Nothing close: no suggestion, still a usage error.
  m = error_message([&] { s.apply_json(json{{"completely_unrelated_name", 1}}, "cfg.json"); });
  EXPECT_NE(m.find("unknown option"), std::string::npos) << m;
  EXPECT_EQ(m.find("did you mean"), std::string::npos) << m;
}

TEST(OptionSet, UnknownSetKeySuggestsTheNearestName) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_assignment("sgbm.PP1=3", "--set"); });
  EXPECT_NE(m.find("--set"), std::string::npos) << m;
  EXPECT_NE(m.find("sgbm.PP1 = 3"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean sgbm.P1"), std::string::npos) << m;

  m = error_message([&] { s.apply_text("verbos", "true", "--verbos"); });
  EXPECT_NE(m.find("did you mean verbose"), std::string::npos) << m;
}

TEST(OptionSet, ConfigTypeMismatchNamesKeyAndValue) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_json(json{{"sgbm", {{"blockSize", "seven"}}}}, "cfg.json"); });
  EXPECT_NE(m.find("cfg.json"), std::string::npos) << m;
  EXPECT_NE(m.find("sgbm.blockSize = seven"), std::string::npos) << m;
  EXPECT_NE(m.find("expected int"), std::string::npos) << m;

  m = error_message([&] { s.apply_json(json{{"sgbm.mode", 3}}, "cfg.json"); });
  EXPECT_NE(m.find("sgbm.mode = 3"), std::string::npos) << m;
  EXPECT_NE(m.find("expected string"), std::string::npos) << m;
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 5);  // the failed assignment left it alone
}

TEST(OptionSet, TextTypeMismatchNamesKeyAndValue) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_text("scale", "fast", "--scale"); });
  EXPECT_NE(m.find("scale = fast"), std::string::npos) << m;
  EXPECT_NE(m.find("expected number"), std::string::npos) << m;

  m = error_message([&] { s.apply_assignment("verbose=maybe", "--set"); });
  EXPECT_NE(m.find("verbose = maybe"), std::string::npos) << m;
  EXPECT_NE(m.find("expected bool"), std::string::npos) << m;
  EXPECT_DOUBLE_EQ(s.get_double("scale"), 1.0);
  EXPECT_FALSE(s.get_bool("verbose"));
}

TEST(OptionSet, AssignmentNeedsKeyEqualsValue) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_assignment("sgbm.blockSize", "--set"); });
  EXPECT_NE(m.find("key=value"), std::string::npos) << m;
  error_message([&] { s.apply_assignment("=3", "--set"); });
  // A value may itself contain '='.
  s.apply_assignment("output.dir=a=b", "--set");
  EXPECT_EQ(s.get_string("output.dir"), "a=b");
}

TEST(OptionSet, TextValuesParseAsTheirType) {
  OptionSet s = make_set();
  s.apply_text("verbose", "yes", "--verbose");
  EXPECT_TRUE(s.get_bool("verbose"));
  s.apply_text("verbose", "off", "--verbose");
  EXPECT_FALSE(s.get_bool("verbose"));
  s.apply_text("sgbm.P1", "-4", "--set");
  EXPECT_EQ(s.get_int("sgbm.P1"), -4);
  EXPECT_THROW(s.apply_text("sgbm.P1", "4x", "--set"), Error);
  EXPECT_THROW(s.apply_text("sgbm.P1", "3.0", "--set"), Error);  // text "3.0" is not an int
  EXPECT_THROW(s.apply_text("scale", "", "--set"), Error);
  s.apply_text("scale", "3", "--set");
  EXPECT_TRUE(s.value("scale").is_number_float());
  EXPECT_DOUBLE_EQ(s.get_double("scale"), 3.0);
}

TEST(OptionSet, IntAcceptsIntegralJsonNumbersOnly) {
  OptionSet s = make_set();
  s.apply_json(json::parse(R"({"sgbm": {"blockSize": 3.0}})"), "cfg.json");
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 3);
  EXPECT_TRUE(s.value("sgbm.blockSize").is_number_integer());
  std::string m = error_message([&] { s.apply_json(json::parse(R"({"sgbm": {"blockSize": 3.5}})"), "cfg.json"); });
  EXPECT_NE(m.find("sgbm.blockSize = 3.5"), std::string::npos) << m;
  EXPECT_EQ(s.get_int("sgbm.blockSize"), 3);
  EXPECT_THROW(s.apply_json(json{{"sgbm.blockSize", true}}, "cfg.json"), Error);
}

TEST(OptionSet, ViolationsListsEveryRangeAndChoiceViolation) {
  OptionSet s = make_set();
  EXPECT_TRUE(s.violations().empty());
  // Violations are checked after all sources are applied, so setting them succeeds.
  s.apply_assignment("sgbm.blockSize=99", "--set");
  s.apply_assignment("sgbm.mode=fast", "--set");
  s.apply_assignment("sgbm.P1=-1", "--set");
  s.apply_assignment("scale=0.05", "--set");
  const std::vector<std::string> v = s.violations();
  EXPECT_EQ(v.size(), 4u);
  EXPECT_TRUE(any_contains(v, "sgbm.blockSize = 99")) << testing::PrintToString(v);
  EXPECT_TRUE(any_contains(v, "sgbm.mode = fast")) << testing::PrintToString(v);
  EXPECT_TRUE(any_contains(v, "one of sgbm|3way|hh|hh4")) << testing::PrintToString(v);
  EXPECT_TRUE(any_contains(v, "sgbm.P1 = -1")) << testing::PrintToString(v);
  EXPECT_TRUE(any_contains(v, "scale = 0.05")) << testing::PrintToString(v);
}

TEST(OptionSet, BoundsAreInclusive) {
  OptionSet s = make_set();
  s.apply_assignment("sgbm.blockSize=1", "--set");
  s.apply_assignment("scale=10", "--set");
  EXPECT_TRUE(s.violations().empty()) << testing::PrintToString(s.violations());
  s.apply_assignment("sgbm.blockSize=52", "--set");
  ASSERT_EQ(s.violations().size(), 1u);
  EXPECT_NE(s.violations()[0].find("sgbm.blockSize = 52"), std::string::npos);
}

TEST(OptionSet, OptionsHashFollowsOutputOptionsOnly) {
  OptionSet s = make_set();
  const std::string h0 = s.options_hash();
  EXPECT_EQ(h0.size(), 64u);

  s.apply_text("verbose", "true", "--verbose");
  s.apply_assignment("output.dir=/elsewhere", "--set");
  EXPECT_EQ(s.options_hash(), h0) << "affects_output=false options changed the hash";
  EXPECT_FALSE(s.output_options_json().contains("verbose"));
  EXPECT_FALSE(s.output_options_json().contains("output"));

  s.apply_assignment("sgbm.P1=201", "--set");
  const std::string h1 = s.options_hash();
  EXPECT_NE(h1, h0);
  s.apply_assignment("sgbm.P1=200", "--set");
  EXPECT_EQ(s.options_hash(), h0) << "same values, same hash";

  s.apply_assignment("scale=1.5", "--set");
  EXPECT_NE(s.options_hash(), h0);

  // The filter narrows the hash to some keys.
  auto only_sgbm = [](const std::string& k) { return k.rfind("sgbm.", 0) == 0; };
  const std::string hs = s.options_hash(only_sgbm);
  s.apply_assignment("scale=2.5", "--set");
  EXPECT_EQ(s.options_hash(only_sgbm), hs);
  s.apply_assignment("sgbm.mode=hh", "--set");
  EXPECT_NE(s.options_hash(only_sgbm), hs);
}

TEST(OptionSet, EffectiveJsonRoundTripsThroughApplyJson) {
  OptionSet s = make_set();
  s.apply_assignment("sgbm.blockSize=13", "--set");
  s.apply_assignment("sgbm.mode=hh4", "--set");
  s.apply_assignment("scale=2", "--set");
  s.apply_assignment("verbose=true", "--set");
  s.apply_assignment("output.dir=results", "--set");
  const json printed = s.effective_json();
  EXPECT_EQ(printed["sgbm"]["blockSize"], 13);
  EXPECT_EQ(printed["output"]["dir"], "results");

  // --print-config > file, then --config file: same values, same hash.
  OptionSet t = make_set();
  t.apply_json(json::parse(printed.dump(2)), "printed.json");
  for (const auto& k : s.keys()) EXPECT_EQ(t.value(k), s.value(k)) << k;
  EXPECT_TRUE(t.value("scale").is_number_float());
  EXPECT_EQ(t.effective_json(), printed);
  EXPECT_EQ(t.options_hash(), s.options_hash());
}

TEST(OptionSet, ApplyJsonRejectsNonObjects) {
  OptionSet s = make_set();
  EXPECT_THROW(s.apply_json(json::array({1, 2}), "cfg.json"), Error);
  EXPECT_THROW(s.apply_json(json(3), "cfg.json"), Error);
}

TEST(OptionSet, DescribeShowsUnitDefaultRangeAndChoices) {
  OptionSet s;
  OptionSpec w;
  w.key = "window";
  w.type = OptionType::kInt;
  w.default_value = 5;
  w.unit = "px";
  w.help = "Window size";
  w.min = 1;
  w.max = 51;
  s.declare(w);
  EXPECT_EQ(s.describe(*s.find("window")), "Window size [px] (default: 5; range [1, 51])");
  OptionSet m = make_set();
  EXPECT_NE(m.describe(*m.find("sgbm.mode")).find("one of sgbm|3way|hh|hh4"), std::string::npos);
}

// get_int narrows to int: a value that does not fit must be refused, not wrapped
// (4294967296 used to run as 0), whether it comes as text, JSON or 1e300.
TEST(OptionSet, IntOutsideIntIsRefusedNotWrapped) {
  OptionSet s = make_set();
  for (const std::string text : {"4294967296", "2147483648", "-2147483649", "99999999999999999999"}) {
    std::string m = error_message([&] { s.apply_text("sgbm.P1", text, "cli"); });
    EXPECT_NE(m.find("sgbm.P1 = " + text), std::string::npos) << m;
  }
  for (const json& v : {json(4294967312ULL), json(18446744073709551615ULL), json(-4294967296LL), json(1e300)}) {
    std::string m = error_message([&] { s.apply_json(json{{"sgbm", {{"P1", v}}}}, "config.json"); });
    EXPECT_NE(m.find("config.json: sgbm.P1 = "), std::string::npos) << m;
  }
  EXPECT_EQ(s.get_int("sgbm.P1"), 200);
  s.apply_text("sgbm.P1", "2147483647", "cli");
  EXPECT_EQ(s.get_int("sgbm.P1"), 2147483647);
}

TEST(OptionSet, CheckValueAppliesTheDeclaredRangeToOutsideValues) {
  const OptionSet s = make_set();
  s.check_value("sgbm.blockSize", json(51), "manifest.json: frame 7");
  std::string m = error_message([&] { s.check_value("sgbm.blockSize", json(52), "manifest.json: frame 7"); });
  EXPECT_EQ(m, "manifest.json: frame 7: sgbm.blockSize = 52: must be in [1, 51]");
  m = error_message([&] { s.check_value("sgbm.blockSize", json(4294967312ULL), "m.json"); });
  EXPECT_NE(m.find("sgbm.blockSize = 4294967312: must be in [1, 51]"), std::string::npos) << m;
  m = error_message([&] { s.check_value("sgbm.P1", json(4294967312ULL), "m.json"); });
  EXPECT_NE(m.find("must be in [0, 2147483647]"), std::string::npos) << m;
  m = error_message([&] { s.check_value("sgbm.blockSize", json("x"), "m.json"); });
  EXPECT_NE(m.find("expected int"), std::string::npos) << m;
  m = error_message([&] { s.check_value("scale", json(11.5), "m.json"); });
  EXPECT_NE(m.find("scale = 11.5: must be in [0.1, 10.0]"), std::string::npos) << m;
}

TEST(OptionSet, NonUtf8StringsAreRefusedAndShownEscaped) {
  OptionSet s = make_set();
  std::string m = error_message([&] { s.apply_text("output.dir", "runs/caf\xE9", "cli"); });
  EXPECT_NE(m.find("output.dir = runs/caf\\xE9: not valid UTF-8"), std::string::npos) << m;
  s.apply_text("output.dir", "runs/caf\xC3\xA9", "cli");  // valid UTF-8 passes untouched
  EXPECT_EQ(s.get_string("output.dir"), "runs/caf\xC3\xA9");
}

TEST(OptionSet, LongValuesAreCutInMessages) {
  OptionSet s = make_set();
  const std::string huge(100000, '7');
  std::string m = error_message([&] { s.apply_text("sgbm.P1", huge, "cli"); });
  EXPECT_LT(m.size(), 400u);
  EXPECT_NE(m.find("... (100000 bytes)"), std::string::npos) << m;
}

TEST(NearestName, FindsTyposAndRejectsUnrelatedWords) {
  const std::vector<std::string> keys = {"sgbm.blockSize", "sgbm.P1", "sgbm.P2", "bm.blockSize",
                                         "threads", "overwrite"};
  EXPECT_EQ(nearest_name("threds", keys), "threads");
  EXPECT_EQ(nearest_name("overwirte", keys), "overwrite");
  EXPECT_EQ(nearest_name("sgbm.blocksize", keys), "sgbm.blockSize");  // case-insensitive
  EXPECT_EQ(nearest_name("sgbm.P3", keys), "sgbm.P1");                // first of equals
  // The area prefix left out: the suffix matches.
  EXPECT_EQ(nearest_name("blokSize", keys), "sgbm.blockSize");
  EXPECT_EQ(nearest_name("xyzzy_plugh", keys), "");
  EXPECT_EQ(nearest_name("threads", {}), "");
  EXPECT_EQ(nearest_name("threads", keys), "threads");
}

TEST(FlattenJson, NestedBecomesDottedAndBack) {
  const json nested = json::parse(R"({"a": {"b": 1, "c": {"d": "x"}}, "e": [1, 2], "f": null})");
  const json flat = flatten_json(nested);
  EXPECT_EQ(flat, json::parse(R"({"a.b": 1, "a.c.d": "x", "e": [1, 2], "f": null})"));
  EXPECT_EQ(unflatten_json(flat), nested);
  // Already flat input stays flat; mixed input is normalized.
  EXPECT_EQ(flatten_json(flat), flat);
  EXPECT_EQ(flatten_json(json::parse(R"({"a.b": 1, "a": {"c": {"d": "x"}}})")),
            json::parse(R"({"a.b": 1, "a.c.d": "x"})"));
  EXPECT_EQ(unflatten_json(json::parse(R"({"x.y.z": 2, "x.w": 3})")),
            json::parse(R"({"x": {"y": {"z": 2}, "w": 3}})"));
}

}  // namespace
}  // namespace noctua
