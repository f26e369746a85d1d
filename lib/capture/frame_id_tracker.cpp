#include "capture/frame_id_tracker.hpp"

#include <algorithm>

namespace noctua::capture {

namespace {
constexpr uint64_t kNarrowIds = 65535;  // 16-bit block ids 1..65535 (0 is invalid)
// A gap this long is counted at once instead of remembering each id: a device
// that skipped this many frames will not deliver any of them late.
constexpr uint64_t kMaxRemembered = 4096;
}  // namespace

int64_t FrameIdTracker::distance(uint64_t raw) const {
  if (wide_) return static_cast<int64_t>(raw - newest_raw_);
  // Modular distance on the ring 1..65535; the nearer direction wins.
  const int64_t forward = static_cast<int64_t>((raw + kNarrowIds - newest_raw_) % kNarrowIds);
  return forward <= static_cast<int64_t>(kNarrowIds / 2) ? forward : forward - static_cast<int64_t>(kNarrowIds);
}

std::optional<uint64_t> FrameIdTracker::observe(uint64_t raw) {
  if (raw == 0) return std::nullopt;
  if (raw > kNarrowIds) wide_ = true;
  if (!started_) {
    started_ = true;
    newest_raw_ = newest_ = raw;
    return newest_;
  }
  const int64_t d = distance(raw);
  if (d == 0) return std::nullopt;
  if (d < 0) {
    const uint64_t back = static_cast<uint64_t>(-d);
    if (back > newest_) return std::nullopt;
    const uint64_t id = newest_ - back;
    // Only a frame we skipped may arrive late; anything else is a duplicate.
    return pending_.erase(id) ? std::optional<uint64_t>(id) : std::nullopt;
  }
  const uint64_t gap = static_cast<uint64_t>(d) - 1;
  if (gap > kMaxRemembered) {
    const uint64_t matched = std::min(gap, anonymous_);
    anonymous_ -= matched;
    missed_ += gap - matched;
  } else {
    for (uint64_t k = 1; k <= gap; ++k) pending_.insert(newest_ + k);
  }
  newest_ += static_cast<uint64_t>(d);
  newest_raw_ = raw;
  expire();
  return newest_;
}

void FrameIdTracker::expire() {
  while (!pending_.empty() && newest_ - *pending_.begin() > window_) {
    pending_.erase(pending_.begin());
    count_gap();
  }
}

void FrameIdTracker::count_gap() {
  if (anonymous_ > 0) --anonymous_;
  else ++missed_;
}

void FrameIdTracker::finish() {
  for (size_t k = pending_.size(); k > 0; --k) count_gap();
  pending_.clear();
}

}  // namespace noctua::capture
