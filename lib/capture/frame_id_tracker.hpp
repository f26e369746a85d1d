#pragma once
// Frame-counter bookkeeping for a camera stream: unwraps the device's block ids
// into one increasing 64-bit counter and counts the frames the device made but the
// host never received (gaps), without being fooled by the ways real streams
// misorder ids:
//  - GigE Vision 1.x block ids are 16-bit, run 1..65535 and skip 0 on wrap
//    (the Aravis fake camera starts at 65401, so it wraps within seconds);
//  - a broken frame can be handed out late, after newer frames (Aravis completes a
//    frame whose trailer was lost only when its retention time runs out: seen 15
//    frames late on loopback), so a gap is only counted once it is `window` frames
//    old and the late frame did not turn up;
//  - Aravis's timed-out buffers carry id 0 ("unknown"); the caller reports such a
//    broken frame with broken_without_id() and counts it as incomplete, so the
//    next expiring gap is taken to be it rather than counted as missed too.
//    (Id 0 is otherwise ignored: USB3 Vision counts from 0.)
// Devices with 64-bit ids (GigE Vision 2 extended ids, USB3 Vision) are recognised
// by an id above 65535 and then compared without wrapping.
#include <cstdint>
#include <optional>
#include <set>

namespace noctua::capture {

class FrameIdTracker {
 public:
  // `window`: how many frames a skipped id may still arrive late.
  explicit FrameIdTracker(uint64_t window = 64) : window_(window) {}

  // Records a frame (complete or broken) with the device id `raw`; returns its
  // unwrapped id, or nullopt for id 0, a duplicate or an id too old to place.
  std::optional<uint64_t> observe(uint64_t raw);
  // A broken frame whose id is unknown.
  void broken_without_id() { ++anonymous_; }
  // Frames confirmed missing: skipped and older than the window.
  uint64_t missed() const { return missed_; }
  // End of stream: every skipped id still pending counts as missed.
  void finish();

 private:
  // Forward distance from the newest raw id to `raw`, or a negative one for an older id.
  int64_t distance(uint64_t raw) const;
  void expire();
  // A skipped id that never arrived: an anonymous broken frame, else missed.
  void count_gap();

  uint64_t window_;
  bool started_ = false;
  bool wide_ = false;  // 64-bit ids seen: no 16-bit wrap
  uint64_t newest_raw_ = 0, newest_ = 0;
  std::set<uint64_t> pending_;  // skipped unwrapped ids that may still arrive late
  uint64_t missed_ = 0;
  uint64_t anonymous_ = 0;  // frames seen with id 0, not yet matched to a gap
};

}  // namespace noctua::capture
