#include "capture/frame_pairing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace noctua::capture {
namespace {

constexpr int64_t kMs = 1000000;

RawFrame frame(const std::string& camera, uint64_t id, int64_t t_ns) {
  RawFrame f;
  f.camera = camera;
  f.frame_id = id;
  f.device_ns = t_ns;
  f.host_ns = t_ns + 5 * kMs;
  return f;
}

struct Event {
  Side side;
  RawFrame f;
};

// Feeds the events in order and collects (left id, right id) of the pairs.
std::vector<std::pair<uint64_t, uint64_t>> run(FramePairer& p, const std::vector<Event>& events) {
  std::vector<std::pair<uint64_t, uint64_t>> ids;
  auto take = [&](const std::vector<std::pair<RawFrame, RawFrame>>& pairs) {
    for (const auto& [l, r] : pairs) {
      EXPECT_EQ(l.camera, "L");
      EXPECT_EQ(r.camera, "R");
      ids.emplace_back(l.frame_id, r.frame_id);
    }
  };
  for (const auto& e : events) take(p.push(e.side, e.f));
  take(p.flush());
  return ids;
}

// Two 30 Hz streams, right offset by `skew`, delivered in a shuffled
// interleaving that keeps each camera's own order (separate threads).
std::vector<Event> streams(int n, int64_t skew_ns, uint32_t seed, const std::vector<int>& drop_left = {},
                           const std::vector<int>& drop_right = {}) {
  const int64_t period = 33333333;
  std::vector<Event> left, right, out;
  for (int i = 0; i < n; ++i) {
    if (std::find(drop_left.begin(), drop_left.end(), i) == drop_left.end())
      left.push_back({Side::kLeft, frame("L", i, i * period)});
    if (std::find(drop_right.begin(), drop_right.end(), i) == drop_right.end())
      right.push_back({Side::kRight, frame("R", i, i * period + skew_ns)});
  }
  std::mt19937 rng(seed);
  size_t a = 0, b = 0;
  while (a < left.size() || b < right.size()) {
    // Either side may run up to a few frames ahead of the other.
    bool take_left = b >= right.size() || (a < left.size() && rng() % 2 == 0);
    out.push_back(take_left ? left[a++] : right[b++]);
  }
  return out;
}

TEST(FramePairing, PairsEveryFrameOfTwoSynchronisedStreamsInAnyInterleaving) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    FramePairer p(2.0, false);
    auto ids = run(p, streams(100, 700000, seed));
    ASSERT_EQ(ids.size(), 100u) << "seed " << seed;
    for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], std::make_pair(uint64_t(i), uint64_t(i)));
    EXPECT_EQ(p.stats().paired, 100u);
    EXPECT_EQ(p.stats().unpaired_left + p.stats().unpaired_right + p.stats().overflow, 0u);
    EXPECT_NEAR(p.stats().max_skew_ms, 0.7, 1e-9);
  }
}

TEST(FramePairing, DroppedFramesLeaveTheirPartnerUnpairedNeverMispaired) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    FramePairer p(5.0, false);
    auto ids = run(p, streams(60, -1 * kMs, seed, {3, 4, 30}, {10, 31, 59}));
    for (const auto& [l, r] : ids) EXPECT_EQ(l, r) << "seed " << seed;
    EXPECT_EQ(ids.size(), 60u - 6u);
    EXPECT_EQ(p.stats().unpaired_left, 3u);   // partners of right 10, 31, 59
    EXPECT_EQ(p.stats().unpaired_right, 3u);  // partners of left 3, 4, 30
  }
}

TEST(FramePairing, SkewBeyondToleranceNeverPairs) {
  FramePairer p(2.0, false);
  auto ids = run(p, streams(30, 3 * kMs, 7));
  EXPECT_TRUE(ids.empty());
  EXPECT_EQ(p.stats().unpaired_left, 30u);
  EXPECT_EQ(p.stats().unpaired_right, 30u);
}

TEST(FramePairing, TakesTheNearestFrameWhenTwoAreWithinTolerance) {
  // A tolerance wider than half the frame gap: right 1 (t = 10 ms) is within
  // tolerance of both left 0 (0 ms) and left 1 (12 ms) but belongs to left 1.
  FramePairer p(15.0, false);
  std::vector<Event> ev = {{Side::kLeft, frame("L", 0, 0)},
                           {Side::kRight, frame("R", 1, 10 * kMs)},
                           {Side::kLeft, frame("L", 1, 12 * kMs)},
                           {Side::kRight, frame("R", 2, 40 * kMs)},
                           {Side::kLeft, frame("L", 2, 41 * kMs)}};
  auto ids = run(p, ev);
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[0], std::make_pair(uint64_t(1), uint64_t(1)));
  EXPECT_EQ(ids[1], std::make_pair(uint64_t(2), uint64_t(2)));
  EXPECT_EQ(p.stats().unpaired_left, 1u);
}

TEST(FramePairing, WaitsForLookAheadBeforeDeciding) {
  FramePairer p(15.0, false);
  EXPECT_TRUE(p.push(Side::kLeft, frame("L", 0, 0)).empty());
  // Right is later than left: a later left frame could still be closer to it.
  EXPECT_TRUE(p.push(Side::kRight, frame("R", 0, 10 * kMs)).empty());
  auto out = p.push(Side::kLeft, frame("L", 1, 30 * kMs));  // farther: left 0 wins
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].first.frame_id, 0u);
}

TEST(FramePairing, HostClockPairsByArrival) {
  FramePairer p(2.0, true);
  RawFrame l = frame("L", 0, 0), r = frame("R", 0, 999 * kMs);  // device clocks unrelated
  r.host_ns = l.host_ns + kMs;
  p.push(Side::kLeft, l);
  p.push(Side::kRight, r);
  EXPECT_EQ(p.flush().size(), 1u);
}

TEST(FramePairing, ASilentCameraOverflowsThePendingBufferInsteadOfGrowingIt) {
  FramePairer p(2.0, false, 8);
  p.push(Side::kRight, frame("R", 0, 0));
  for (int i = 0; i < 50; ++i) p.push(Side::kLeft, frame("L", i, i * 33 * kMs - 1000 * kMs));
  EXPECT_EQ(p.stats().paired, 0u);
  EXPECT_GT(p.stats().unpaired_left + p.stats().overflow, 40u);
}

TEST(FramePairing, EveryFrameCountedAsUnpairedIsHandedOutOnce) {
  FramePairer p(2.0, false, 4);
  // Right is silent for 10 left frames (overflow), then left frame 12 lacks a partner.
  for (int i = 0; i < 10; ++i) p.push(Side::kLeft, frame("L", i, i * 33 * kMs));
  for (int i = 10; i < 15; ++i) {
    if (i != 12) p.push(Side::kLeft, frame("L", i, i * 33 * kMs));
    p.push(Side::kRight, frame("R", i, i * 33 * kMs + (i == 12 ? 10 * kMs : 0)));
  }
  p.flush();
  std::vector<UnpairedFrame> got = p.take_unpaired();
  const PairingStats& s = p.stats();
  ASSERT_EQ(got.size(), s.unpaired_left + s.unpaired_right + s.overflow);
  size_t overflow = 0;
  for (const UnpairedFrame& u : got) {
    overflow += u.overflow;
    EXPECT_EQ(u.camera, u.side == Side::kLeft ? "L" : "R");
    EXPECT_EQ(u.device_ns, int64_t(u.frame_id) * 33 * kMs + (u.side == Side::kRight && u.frame_id == 12 ? 10 * kMs : 0));
  }
  EXPECT_EQ(overflow, s.overflow);
  EXPECT_GT(s.overflow, 0u);
  EXPECT_TRUE(p.take_unpaired().empty());
}

TEST(FramePairing, ADeviceClockResetStartsOverInsteadOfMispairing) {
  FramePairer p(2.0, false);
  p.push(Side::kLeft, frame("L", 0, 100 * kMs));
  p.push(Side::kLeft, frame("L", 1, 133 * kMs));
  // The left camera restarts its clock: what was pending cannot pair any more.
  EXPECT_TRUE(p.push(Side::kLeft, frame("L", 2, 0)).empty());
  EXPECT_EQ(p.stats().unpaired_left, 2u);
  auto out = p.push(Side::kRight, frame("R", 0, 0));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].first.frame_id, 2u);
}

}  // namespace
}  // namespace noctua::capture
