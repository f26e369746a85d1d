// SOURCE_DATE_EPOCH parsing and stamps of the reproducible mode (app/reproducible.hpp).
#include "app/reproducible.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace noctua::app {
namespace {

TEST(reproducible, UnsetOrEmptyIsTheNormalMode) {
  EXPECT_FALSE(parse_source_date_epoch(nullptr).has_value());
  EXPECT_FALSE(parse_source_date_epoch("").has_value());
}

TEST(reproducible, ParsesDecimalSeconds) {
  EXPECT_EQ(parse_source_date_epoch("0"), 0);
  EXPECT_EQ(parse_source_date_epoch("1700000000"), 1700000000LL);
  EXPECT_EQ(parse_source_date_epoch("253402300799"), 253402300799LL);  // 9999-12-31T23:59:59Z
}

TEST(reproducible, RejectsWhatIsNotSecondsNamingTheVariableAndValue) {
  for (const char* bad : {"-1", "1.5", "12a", " 12", "1e9", "253402300800", "99999999999999999999999"}) {
    try {
      parse_source_date_epoch(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(std::string("SOURCE_DATE_EPOCH = ") + bad), std::string::npos) << e.what();
    }
  }
}

TEST(reproducible, Iso8601Utc) {
  EXPECT_EQ(iso8601_utc(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(iso8601_utc(1700000000), "2023-11-14T22:13:20Z");
  EXPECT_EQ(iso8601_utc(253402300799LL), "9999-12-31T23:59:59Z");
}

// The test binary runs without SOURCE_DATE_EPOCH (ctest does not set it), so the
// process-wide mode is the normal one: measured values are kept.
TEST(reproducible, NormalModeKeepsMeasuredValues) {
  if (std::getenv("SOURCE_DATE_EPOCH")) GTEST_SKIP() << "SOURCE_DATE_EPOCH is set in this environment";
  EXPECT_FALSE(reproducible());
  nlohmann::json j = nlohmann::json::object();
  put_measured(j, "seconds", 1.5);
  EXPECT_EQ(j.value("seconds", 0.0), 1.5);
  EXPECT_EQ(started_stamp("2026-01-01T00:00:00Z"), "2026-01-01T00:00:00Z");
}

}  // namespace
}  // namespace noctua::app
