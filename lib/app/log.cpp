#include "app/log.hpp"

#include <sys/stat.h>

#include <chrono>
#include <ctime>
#include <fstream>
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

namespace {

// A log this tool may append to: absent, empty, or a regular file whose first
// line is an event of a noctua tool's JSON log (an object with "tool" and "time").
void check_json_log(const std::string& tool, const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  if (!S_ISREG(st.st_mode))
    throw_usage(tool, path, "", "", "--log-json: not a regular file (the JSON log is a file it appends to)");
  if (st.st_size == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::string first;
  char c;
  while (first.size() < 65536 && in.get(c) && c != '\n') first.push_back(c);
  const auto j = nlohmann::json::parse(first, nullptr, false);
  if (!j.is_object() || !j.contains("tool") || !j.contains("time"))
    throw_usage(tool, path, "", "", "--log-json: exists and is not a JSON-lines log of a noctua tool: refusing to append to it");
}

}  // namespace

void Logger::configure(const std::string& tool, const std::string& level, const std::string& json_path) {
  tool_ = tool;
  level_ = level == "error" ? LogLevel::kError
         : level == "warn"  ? LogLevel::kWarn
         : level == "debug" ? LogLevel::kDebug
                            : LogLevel::kInfo;
  json_path_ = json_path;
  if (!json_path.empty()) check_json_log(tool, json_path);
}

void Logger::open_json() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (json_path_.empty() || json_.is_open()) return;
  check_json_log(tool_, json_path_);  // again: the file may have changed since configure()
  json_.open(json_path_, std::ios::app);
  if (!json_) throw_usage(tool_, json_path_, "log-json", json_path_, "cannot open for appending");
}

void Logger::write(LogLevel l, const std::string& m) {
  static const char* names[] = {"error", "warn", "info", "debug"};
  if (l > level_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  std::cerr << tool_ << ": " << (l == LogLevel::kInfo ? "" : std::string(names[int(l)]) + ": ") << m << "\n";
}

void Logger::event(nlohmann::json e) {
  open_json();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!json_.is_open()) return;
  e["tool"] = tool_;
  e["time"] = utc_now_iso8601();
  json_ << e.dump() << "\n";
  json_.flush();
}

}  // namespace noctua::app
