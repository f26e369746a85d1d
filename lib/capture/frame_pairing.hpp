#pragma once
// Stereo pairing by timestamp. Frames of the two cameras of a pair arrive in
// time order per camera but interleaved arbitrarily between them (separate
// threads, separate links). A left and a right frame pair only when their
// timestamps differ by at most the tolerance AND each is the other's nearest
// frame: with one frame of look-ahead on each side, a frame is never paired with
// a neighbour of its true partner. Everything else is counted as unpaired.
#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "capture/raw_frame.hpp"

namespace noctua::capture {

enum class Side { kLeft = 0, kRight = 1 };

struct PairingStats {
  uint64_t paired = 0;
  uint64_t unpaired_left = 0, unpaired_right = 0;  // no partner within tolerance
  uint64_t overflow = 0;  // dropped because the other camera fell silent (pending buffer full)
  double max_skew_ms = 0;  // largest |t_left - t_right| of a formed pair
  nlohmann::json to_json() const;
};

// A frame the pairer gave up on, for the capture log (no pixels kept).
struct UnpairedFrame {
  Side side;
  std::string camera;
  uint64_t frame_id = 0;
  int64_t device_ns = 0, host_ns = 0;
  bool overflow = false;  // the other camera fell silent (else: no partner within tolerance)
};

class FramePairer {
 public:
  // `use_host_clock`: pair by host_ns instead of device_ns. `max_pending`:
  // frames kept per side while the other side is silent.
  FramePairer(double tolerance_ms, bool use_host_clock, size_t max_pending = 32);

  // Adds a frame; returns the pairs it completed, oldest first.
  std::vector<std::pair<RawFrame, RawFrame>> push(Side side, RawFrame frame);
  // End of acquisition: pairs what can still pair without look-ahead; the rest is unpaired.
  std::vector<std::pair<RawFrame, RawFrame>> flush();

  const PairingStats& stats() const { return stats_; }
  // The frames counted as unpaired or overflow since the last call, oldest first.
  std::vector<UnpairedFrame> take_unpaired() { return std::exchange(unpaired_, {}); }

 private:
  int64_t time(const RawFrame& f) const { return host_ ? f.host_ns : f.device_ns; }
  // Decides the fronts while enough is known; `final_pass` decides without look-ahead.
  void match(std::vector<std::pair<RawFrame, RawFrame>>& out, bool final_pass);
  void drop_front(int side);
  void note_unpaired(int side, const RawFrame& f, bool overflow);

  int64_t tolerance_ns_;
  bool host_;
  size_t max_pending_;
  std::deque<RawFrame> pending_[2];
  PairingStats stats_;
  std::vector<UnpairedFrame> unpaired_;
};

}  // namespace noctua::capture
