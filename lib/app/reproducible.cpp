#include "app/reproducible.hpp"

#include <cstdlib>
#include <ctime>

#include "core/error.hpp"

namespace noctua::app {

std::optional<long long> parse_source_date_epoch(const char* value) {
  if (!value || !*value) return std::nullopt;
  const std::string text = value;
  auto bad = [&] {
    return Error(ExitCode::kUsage, "SOURCE_DATE_EPOCH = " + text +
                                       ": expected seconds since 1970-01-01 UTC (a decimal integer >= 0)");
  };
  long long v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') throw bad();
    // Years past 9999 do not fit the ISO-8601 stamp: refuse them rather than wrap.
    if (v > (253402300799LL - (c - '0')) / 10) throw bad();
    v = v * 10 + (c - '0');
  }
  return v;
}

std::optional<long long> source_date_epoch() {
  // Read once: every output of a run must carry the same stamp, and getenv is
  // not safe against a concurrent setenv.
  static const std::optional<long long> value = parse_source_date_epoch(std::getenv("SOURCE_DATE_EPOCH"));
  return value;
}

std::string iso8601_utc(long long epoch_seconds) {
  std::time_t t = static_cast<std::time_t>(epoch_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string started_stamp(const std::string& clock_now) {
  auto epoch = source_date_epoch();
  return epoch ? iso8601_utc(*epoch) : clock_now;
}

void put_measured(nlohmann::json& j, const std::string& key, nlohmann::json value) {
  if (!reproducible()) j[key] = std::move(value);
}

}  // namespace noctua::app
