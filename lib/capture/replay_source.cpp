#include "capture/replay_source.hpp"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>
#include <time.h>

#include "core/error.hpp"
#include "io/image_io.hpp"
#include "io/manifest.hpp"
#include "io/sidecar.hpp"

namespace noctua::capture {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The device clock every replay source of the process shares (the first
// start()), so that the two sides of a replayed pair carry equal timestamps.
int64_t replay_epoch_ns() {
  static const int64_t epoch = realtime_ns();
  return epoch;
}

struct Item {
  std::string path;
  int64_t offset_ns;  // recorded time since the first frame
};

class ReplaySource : public CameraSource {
 public:
  explicit ReplaySource(const CameraConfig& c) : config_(c) {
    std::string manifest = c.sequence;
    if (fs::is_directory(manifest)) manifest = (fs::path(manifest) / "manifest.json").string();
    io::Sequence seq = io::read_manifest(manifest);
    if (seq.frames.empty()) throw_usage("", c.sequence, "frames", "[]", "the replayed sequence has no frames");
    double period_ns = 1e9 / c.frame_rate_hz.value_or(30.0);
    std::optional<int64_t> t0;
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      const io::Frame& f = seq.frames[i];
      const std::string& path = c.role == "left" ? f.left : f.right;
      int64_t t = std::llround(i * period_ns);
      auto sidecar = io::read_sidecar(path);
      if (sidecar && sidecar->contains("device_ns")) t = sidecar->at("device_ns").get<int64_t>();
      else if (f.t) t = std::llround(*f.t * 1e9);
      if (!t0) t0 = t;
      if (!items_.empty() && t - *t0 < items_.back().offset_ns)
        throw_usage("", manifest, "frames[" + std::to_string(i) + "]", f.id, "frame times go backwards");
      items_.push_back({path, t - *t0});
    }
    description_ = "replay:" + manifest + " (" + c.role + ", " + std::to_string(items_.size()) + " frames)";
  }

  std::string describe() const override { return description_; }
  void start() override {
    start_ = Clock::now();
    epoch_ns_ = replay_epoch_ns();
  }
  std::optional<RawFrame> next(std::chrono::milliseconds timeout) override {
    if (next_ >= items_.size()) {
      std::this_thread::sleep_for(timeout);  // behaves like a camera with nothing to send
      return std::nullopt;
    }
    const Item& item = items_[next_];
    // Re-timed: at speed s the recording plays s times faster.
    int64_t due_ns = config_.speed > 0 ? std::llround(item.offset_ns / config_.speed) : 0;
    auto due = start_ + std::chrono::nanoseconds(due_ns);
    if (due > Clock::now() + timeout) {
      std::this_thread::sleep_for(timeout);
      return std::nullopt;
    }
    std::this_thread::sleep_until(due);
    RawFrame f;
    f.camera = config_.name;
    f.frame_id = next_;
    // The recorded spacing, compressed by the speed (kept as recorded at speed 0).
    f.device_ns = epoch_ns_ + (config_.speed > 0 ? due_ns : item.offset_ns);
    f.host_ns = realtime_ns();
    f.image = io::read_image(item.path);
    f.bit_depth = f.image.depth() == CV_16U ? 16 : 8;
    f.pixel_format = f.image.channels() == 3 ? "RGB8" : f.image.depth() == CV_16U ? "Mono16" : "Mono8";
    if (auto s = io::read_sidecar(item.path)) {
      // What the original camera reported travels with the frame.
      if (s->contains("bit_depth")) f.bit_depth = s->at("bit_depth").get<int>();
      if (s->contains("pixel_format")) f.pixel_format = s->at("pixel_format").get<std::string>();
      if (s->contains("exposure_us")) f.exposure_us = s->at("exposure_us").get<double>();
      if (s->contains("gain_db")) f.gain_db = s->at("gain_db").get<double>();
      if (s->contains("temperature_c")) f.temperature_c = s->at("temperature_c").get<double>();
    }
    ++next_;
    return f;
  }
  void stop() override {}
  SourceStats stats() const override {
    SourceStats s;  // a file never loses frames
    s.delivered = next_;
    return s;
  }
  bool exhausted() const override { return next_ >= items_.size(); }
  nlohmann::json applied_settings() const override {
    return {{"sequence", config_.sequence}, {"role", config_.role}, {"speed", config_.speed},
            {"frames", items_.size()}};
  }

 private:
  CameraConfig config_;
  std::vector<Item> items_;
  std::string description_;
  std::atomic<size_t> next_{0};  // read by stats() from the status thread
  Clock::time_point start_;
  int64_t epoch_ns_ = 0;
};

}  // namespace

std::unique_ptr<CameraSource> open_replay_source(const CameraConfig& config) {
  return std::make_unique<ReplaySource>(config);
}

}  // namespace noctua::capture
