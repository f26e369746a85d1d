#include "capture/replay_source.hpp"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <optional>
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

// Replays at speed 0 (no waiting) advance in step: a source releases a frame
// only when no other such source is still behind it in recorded time. Without
// this, one file would race ahead of the other and the pairer would see one
// camera silent for dozens of frames, which a live rig never does.
class LockStep {
 public:
  static LockStep& instance() {
    static LockStep l;
    return l;
  }
  size_t join(int64_t first_offset_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    next_.push_back(first_offset_ns);
    return next_.size() - 1;
  }
  // Waits (up to `timeout`) until every other source's next frame is not earlier.
  bool wait_turn(size_t slot, int64_t offset_ns, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return turned_.wait_for(lock, timeout, [&] {
      for (size_t i = 0; i < next_.size(); ++i)
        if (i != slot && next_[i] < offset_ns) return false;
      return true;
    });
  }
  // The source's next frame is at `offset_ns` (kDone when it has no more).
  void advance(size_t slot, int64_t offset_ns) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      next_[slot] = offset_ns;
    }
    turned_.notify_all();
  }
  static constexpr int64_t kDone = std::numeric_limits<int64_t>::max();

 private:
  std::mutex mutex_;
  std::condition_variable turned_;
  std::vector<int64_t> next_;
};

struct Item {
  std::string path;
  int64_t device_ns, host_ns;  // recorded stamps since the recording's first frame (either side)
};

// Recorded stamps of frame i on one side: the sidecar's device_ns/host_ns, else
// the frame's "t", else i frame periods (a hand-made sequence without sidecars).
struct Stamps {
  int64_t device_ns, host_ns;
};
Stamps recorded_stamps(const io::Frame& f, size_t i, const std::string& path, double period_ns) {
  int64_t t = f.t ? std::llround(*f.t * 1e9) : std::llround(i * period_ns);
  Stamps s{t, t};
  if (auto sidecar = io::read_sidecar(path)) {
    if (sidecar->contains("device_ns")) s.device_ns = sidecar->at("device_ns").get<int64_t>();
    s.host_ns = sidecar->contains("host_ns") ? sidecar->at("host_ns").get<int64_t>() : s.device_ns;
  }
  return s;
}

// What the original camera reported (a capture sidecar), onto the replayed frame.
// A recording is user data: a value of the wrong type or range is a usage error
// naming the sidecar, not a library exception.
void read_camera_report(const nlohmann::json& s, const std::string& sidecar, RawFrame& f) {
  auto number = [&](const char* key, double lo, double hi) -> std::optional<double> {
    if (!s.contains(key) || s.at(key).is_null()) return std::nullopt;
    const nlohmann::json& v = s.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi)
      throw_usage("", sidecar, key, v.dump(), "expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v.get<double>();
  };
  if (s.contains("frame_id")) {
    if (!s.at("frame_id").is_number_unsigned())
      throw_usage("", sidecar, "frame_id", s.at("frame_id").dump(), "expected a whole number >= 0");
    f.frame_id = s.at("frame_id").get<uint64_t>();
  }
  if (auto v = number("bit_depth", 1, 16)) {
    if (*v != std::floor(*v)) throw_usage("", sidecar, "bit_depth", s.at("bit_depth").dump(), "expected a whole number");
    f.bit_depth = static_cast<int>(*v);
  }
  if (s.contains("pixel_format")) {
    if (!s.at("pixel_format").is_string())
      throw_usage("", sidecar, "pixel_format", s.at("pixel_format").dump(), "expected a string");
    f.pixel_format = s.at("pixel_format").get<std::string>();
  }
  if (auto v = number("exposure_us", 0, 1e9)) f.exposure_us = *v;
  if (auto v = number("gain_db", -1e3, 1e3)) f.gain_db = *v;
  if (auto v = number("temperature_c", -273.15, 1e4)) f.temperature_c = *v;
}

class ReplaySource : public CameraSource {
 public:
  explicit ReplaySource(const CameraConfig& c) : config_(c) {
    std::string manifest = c.sequence;
    if (fs::is_directory(manifest)) manifest = (fs::path(manifest) / "manifest.json").string();
    io::Sequence seq = io::read_manifest(manifest);
    if (seq.frames.empty()) throw_usage("", c.sequence, "frames", "[]", "the replayed sequence has no frames");
    const double period_ns = 1e9 / c.frame_rate_hz.value_or(30.0);
    // The recording paired on this clock; replay is timed by it so that the
    // same frames meet again in the pairer.
    host_clock_ = seq.rig.is_object() && seq.rig.value("clock", "") == "host";
    // One origin for both sides: the recording's earliest first stamp. Each
    // side measured from its own first frame would add the first pair's skew
    // to every later pair (about half of a 1 ms-tolerance recording lost).
    const Stamps first_left = recorded_stamps(seq.frames[0], 0, seq.frames[0].left, period_ns);
    const Stamps first_right = recorded_stamps(seq.frames[0], 0, seq.frames[0].right, period_ns);
    const Stamps origin{std::min(first_left.device_ns, first_right.device_ns),
                        std::min(first_left.host_ns, first_right.host_ns)};
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      const io::Frame& f = seq.frames[i];
      const std::string& path = c.role == "left" ? f.left : f.right;
      const Stamps s = recorded_stamps(f, i, path, period_ns);
      Item item{path, s.device_ns - origin.device_ns, s.host_ns - origin.host_ns};
      if (!items_.empty() && offset(item) < offset(items_.back()))
        throw_usage("", manifest, "frames[" + std::to_string(i) + "]", f.id, "frame times go backwards");
      items_.push_back(std::move(item));
    }
    description_ = "replay:" + manifest + " (" + c.role + ", " + std::to_string(items_.size()) + " frames)";
    // Joined on opening, before any source starts, so none runs ahead unseen.
    if (c.speed == 0) lockstep_slot_ = LockStep::instance().join(offset(items_.front()));
  }
  ~ReplaySource() override { stop(); }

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
    if (lockstep_slot_ && !LockStep::instance().wait_turn(*lockstep_slot_, offset(item), timeout))
      return std::nullopt;
    // Re-timed: at speed s the recording plays s times faster.
    int64_t due_ns = config_.speed > 0 ? std::llround(offset(item) / config_.speed) : 0;
    auto due = start_ + std::chrono::nanoseconds(due_ns);
    if (due > Clock::now() + timeout) {
      std::this_thread::sleep_for(timeout);
      return std::nullopt;
    }
    std::this_thread::sleep_until(due);
    RawFrame f;
    f.camera = config_.name;
    f.frame_id = next_;
    // The recorded stamps, on both clocks and at every speed (the speed changes
    // only when frames are released): whichever clock the replaying rig pairs
    // by, its pairer sees the recorded skews and pairs the recorded pairs.
    f.device_ns = epoch_ns_ + item.device_ns;
    f.host_ns = epoch_ns_ + item.host_ns;
    f.image = io::read_image(item.path);
    f.bit_depth = f.image.depth() == CV_16U ? 16 : 8;
    f.pixel_format = f.image.channels() == 3 ? "RGB8" : f.image.depth() == CV_16U ? "Mono16" : "Mono8";
    if (auto s = io::read_sidecar(item.path)) read_camera_report(*s, io::sidecar_path(item.path), f);
    ++next_;
    if (lockstep_slot_)
      LockStep::instance().advance(*lockstep_slot_, next_ < items_.size() ? offset(items_[next_]) : LockStep::kDone);
    return f;
  }
  void stop() override {
    // A stopped source holds no other back.
    if (lockstep_slot_) LockStep::instance().advance(*lockstep_slot_, LockStep::kDone);
  }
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
  // Time of an item on the clock the recording paired by.
  int64_t offset(const Item& i) const { return host_clock_ ? i.host_ns : i.device_ns; }

  CameraConfig config_;
  bool host_clock_ = false;
  std::vector<Item> items_;
  std::string description_;
  std::atomic<size_t> next_{0};  // read by stats() from the status thread
  Clock::time_point start_;
  int64_t epoch_ns_ = 0;
  std::optional<size_t> lockstep_slot_;  // speed 0 only
};

}  // namespace

std::unique_ptr<CameraSource> open_replay_source(const CameraConfig& config) {
  return std::make_unique<ReplaySource>(config);
}

}  // namespace noctua::capture
