#include "app/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace noctua::app {

Progress::Progress(const std::string& mode, size_t total, std::string label)
    : total_(total), label_(std::move(label)) {
  tty_ = ::isatty(2);
  enabled_ = total > 0 && (mode == "always" || (mode == "auto" && tty_));
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::tick() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  if (done_ < total_ && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  draw(done_ == total_);
  if (done_ == total_) finished_ = true;
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = secs > 0 ? done_ / secs : 0.0;
  double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  const int width = 30;
  int filled = total_ ? static_cast<int>(width * done_ / total_) : width;
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  std::fprintf(stderr, "%s%s [%s] %zu/%zu %.2f/s ETA %d:%02d%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), done_, total_, rate, int(eta) / 60, int(eta) % 60,
               (final_line || !tty_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace noctua::app
