#pragma once
// Human log lines on stderr ("noctua-disparity: warn: ...") filtered by
// --log-level, and, with --log-json FILE, one JSON object per event appended to
// FILE (frames, stage timings, errors) for machines. Thread-safe.
//
// The JSON log is only ever created or appended to: configure() refuses (usage
// Error naming the file) a path that is not a regular file, or an existing
// non-empty file that is not a JSON-lines log of a noctua tool (a manifest, an
// image). It is opened by open_json(), after the tool has checked that it is
// none of its inputs and outputs (Tool::check_io), or at the first event.
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace noctua::app {

enum class LogLevel { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

class Logger {
 public:
  void configure(const std::string& tool, const std::string& level, const std::string& json_path);
  // Opens the JSON log for appending (no-op without one, or when open).
  void open_json();
  void error(const std::string& m) { write(LogLevel::kError, m); }
  void warn(const std::string& m) { write(LogLevel::kWarn, m); }
  void info(const std::string& m) { write(LogLevel::kInfo, m); }
  void debug(const std::string& m) { write(LogLevel::kDebug, m); }
  // Adds "tool", "time" (UTC ISO 8601) and writes one line to the JSON log, if any.
  void event(nlohmann::json e);
  bool enabled(LogLevel l) const { return l <= level_; }

 private:
  void write(LogLevel l, const std::string& m);
  std::string tool_;
  LogLevel level_ = LogLevel::kInfo;
  std::string json_path_;
  std::ofstream json_;
  std::mutex mutex_;
};

std::string utc_now_iso8601();

}  // namespace noctua::app
