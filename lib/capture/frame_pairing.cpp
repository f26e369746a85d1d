#include "capture/frame_pairing.hpp"

#include <cmath>
#include <cstdlib>

namespace noctua::capture {

nlohmann::json PairingStats::to_json() const {
  return {{"paired", paired},
          {"unpaired_left", unpaired_left},
          {"unpaired_right", unpaired_right},
          {"overflow", overflow},
          {"max_skew_ms", max_skew_ms}};
}

FramePairer::FramePairer(double tolerance_ms, bool use_host_clock, size_t max_pending)
    : tolerance_ns_(std::llround(tolerance_ms * 1e6)), host_(use_host_clock), max_pending_(max_pending) {}

void FramePairer::note_unpaired(int side, const RawFrame& f, bool overflow) {
  unpaired_.push_back({static_cast<Side>(side), f.camera, f.frame_id, f.device_ns, f.host_ns, overflow});
}

void FramePairer::drop_front(int side) {
  note_unpaired(side, pending_[side].front(), false);
  pending_[side].pop_front();
  (side == 0 ? stats_.unpaired_left : stats_.unpaired_right)++;
}

std::vector<std::pair<RawFrame, RawFrame>> FramePairer::push(Side side, RawFrame frame) {
  int s = static_cast<int>(side);
  std::vector<std::pair<RawFrame, RawFrame>> out;
  // A frame older than its predecessor (a device clock reset) would break the
  // time order the matching relies on: decide what is pending first.
  if (!pending_[s].empty() && time(frame) < time(pending_[s].back())) {
    out = flush();
  }
  pending_[s].push_back(std::move(frame));
  if (pending_[s].size() > max_pending_) {
    note_unpaired(s, pending_[s].front(), true);
    pending_[s].pop_front();
    stats_.overflow++;
  }
  match(out, false);
  return out;
}

std::vector<std::pair<RawFrame, RawFrame>> FramePairer::flush() {
  std::vector<std::pair<RawFrame, RawFrame>> out;
  match(out, true);
  for (int s = 0; s < 2; ++s)
    while (!pending_[s].empty()) drop_front(s);
  return out;
}

void FramePairer::match(std::vector<std::pair<RawFrame, RawFrame>>& out, bool final_pass) {
  auto& L = pending_[0];
  auto& R = pending_[1];
  while (!L.empty() && !R.empty()) {
    int64_t a = time(L.front()), b = time(R.front());
    // The earlier front has no partner: every frame of the other side is later still.
    if (a + tolerance_ns_ < b) { drop_front(0); continue; }
    if (b + tolerance_ns_ < a) { drop_front(1); continue; }
    int64_t gap = std::llabs(a - b);
    // A later frame on either side closer to the other front takes precedence;
    // without that frame yet, wait (except at the end).
    if (L.size() < 2 || R.size() < 2) {
      if (!final_pass) {
        // The side that is missing look-ahead may still deliver a closer frame
        // only if it could be nearer than the current gap.
        bool left_may_improve = L.size() < 2 && a < b;
        bool right_may_improve = R.size() < 2 && b < a;
        if (left_may_improve || right_may_improve) return;
      }
    }
    if (L.size() >= 2 && std::llabs(time(L[1]) - b) < gap) { drop_front(0); continue; }
    if (R.size() >= 2 && std::llabs(time(R[1]) - a) < gap) { drop_front(1); continue; }
    stats_.paired++;
    stats_.max_skew_ms = std::max(stats_.max_skew_ms, gap * 1e-6);
    out.emplace_back(std::move(L.front()), std::move(R.front()));
    L.pop_front();
    R.pop_front();
  }
}

}  // namespace noctua::capture
