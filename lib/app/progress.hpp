#pragma once
// A progress bar on stderr with count, rate and ETA. --progress auto draws it
// only when stderr is a terminal; always forces it (one line per update when not a
// terminal); never turns it off. Redraws at most 5 times a second. Thread-safe.
#include <chrono>
#include <mutex>
#include <string>

namespace noctua::app {

class Progress {
 public:
  Progress(const std::string& mode, size_t total, std::string label);
  ~Progress();
  void tick();  // one unit done
  void finish();

 private:
  void draw(bool final_line);
  bool enabled_ = false, tty_ = false, finished_ = false;
  size_t total_, done_ = 0;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace noctua::app
