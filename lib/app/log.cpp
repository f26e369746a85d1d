#include "app/log.hpp"

#include <chrono>
#include <ctime>
#include <iostream>

#include "core/error.hpp"

namespace noctua::app {

std::string utc_now_iso8601() {
  auto now = std::chrono::system_clock::now();
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void Logger::configure(const std::string& tool, const std::string& level, const std::string& json_path) {
  tool_ = tool;
  level_ = level == "error" ? LogLevel::kError
         : level == "warn"  ? LogLevel::kWarn
         : level == "debug" ? LogLevel::kDebug
                            : LogLevel::kInfo;
  if (!json_path.empty()) {
    json_.open(json_path, std::ios::app);
    if (!json_) throw_usage(tool, json_path, "log-json", json_path, "cannot open for appending");
  }
}

void Logger::write(LogLevel l, const std::string& m) {
  static const char* names[] = {"error", "warn", "info", "debug"};
  if (l > level_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  std::cerr << tool_ << ": " << (l == LogLevel::kInfo ? "" : std::string(names[int(l)]) + ": ") << m << "\n";
}

void Logger::event(nlohmann::json e) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!json_.is_open()) return;
  e["tool"] = tool_;
  e["time"] = utc_now_iso8601();
  json_ << e.dump() << "\n";
  json_.flush();
}

}  // namespace noctua::app
