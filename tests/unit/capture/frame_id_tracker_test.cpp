#include "capture/frame_id_tracker.hpp"

#include <gtest/gtest.h>

namespace noctua::capture {
namespace {

TEST(FrameIdTracker, ConsecutiveIdsMissNothing) {
  FrameIdTracker t;
  for (uint64_t id = 100; id < 200; ++id) EXPECT_EQ(t.observe(id), id);
  t.finish();
  EXPECT_EQ(t.missed(), 0u);
}

TEST(FrameIdTracker, SixteenBitWrapSkipsZeroAndKeepsCounting) {
  // GigE Vision 1.x: ... 65534, 65535, 1, 2 (0 is not a block id).
  FrameIdTracker t;
  EXPECT_EQ(t.observe(65534), 65534u);
  EXPECT_EQ(t.observe(65535), 65535u);
  EXPECT_EQ(t.observe(1), 65536u);
  EXPECT_EQ(t.observe(2), 65537u);
  t.finish();
  EXPECT_EQ(t.missed(), 0u);
}

TEST(FrameIdTracker, GapAcrossTheWrapIsCounted) {
  FrameIdTracker t(4);
  t.observe(65533);
  EXPECT_EQ(t.observe(2), 65537u);  // 65534, 65535 and 1 never came
  for (uint64_t id = 3; id < 20; ++id) t.observe(id);
  EXPECT_EQ(t.missed(), 3u);
}

TEST(FrameIdTracker, LateFrameIsNotMissed) {
  // A broken frame handed out after newer ones (its trailer was lost).
  FrameIdTracker t(64);
  t.observe(10);
  t.observe(12);
  t.observe(13);
  EXPECT_EQ(t.observe(11), 11u);
  t.finish();
  EXPECT_EQ(t.missed(), 0u);
}

TEST(FrameIdTracker, GapOlderThanTheWindowIsMissed) {
  FrameIdTracker t(8);
  t.observe(10);
  t.observe(12);
  for (uint64_t id = 13; id <= 19; ++id) t.observe(id);
  EXPECT_EQ(t.missed(), 0u);  // 11 is 8 frames behind 19: it may still come
  t.observe(20);
  EXPECT_EQ(t.missed(), 1u);
  EXPECT_EQ(t.observe(11), std::nullopt);  // too late: already counted, not placed again
  EXPECT_EQ(t.missed(), 1u);
}

TEST(FrameIdTracker, FinishCountsPendingGaps) {
  FrameIdTracker t;
  t.observe(1);
  t.observe(5);
  EXPECT_EQ(t.missed(), 0u);
  t.finish();
  EXPECT_EQ(t.missed(), 3u);
}

TEST(FrameIdTracker, DuplicateIdsAreIgnored) {
  FrameIdTracker t;
  EXPECT_EQ(t.observe(7), 7u);
  EXPECT_EQ(t.observe(7), std::nullopt);
  EXPECT_EQ(t.observe(6), std::nullopt);  // older, but never skipped
  EXPECT_EQ(t.observe(8), 8u);
  t.finish();
  EXPECT_EQ(t.missed(), 0u);
}

TEST(FrameIdTracker, ABrokenFrameWithoutIdFillsAGapInsteadOfCountingTwice) {
  // 11 came broken with id 0 (counted incomplete by the caller), 12 never came.
  FrameIdTracker t(4);
  t.observe(10);
  EXPECT_EQ(t.observe(0), std::nullopt);
  t.broken_without_id();
  t.observe(13);
  for (uint64_t id = 14; id < 30; ++id) t.observe(id);
  EXPECT_EQ(t.missed(), 1u);
  // An anonymous frame with no gap to fill stays unmatched: nothing is missed.
  FrameIdTracker u;
  u.broken_without_id();
  u.observe(1);
  u.observe(2);
  u.finish();
  EXPECT_EQ(u.missed(), 0u);
}

TEST(FrameIdTracker, WideIdsDoNotWrapAt16Bits) {
  FrameIdTracker t;
  EXPECT_EQ(t.observe(65535), 65535u);
  EXPECT_EQ(t.observe(65536), 65536u);  // a 64-bit counter: no skip of 0, no wrap
  EXPECT_EQ(t.observe(65538), 65538u);
  t.finish();
  EXPECT_EQ(t.missed(), 1u);
}

TEST(FrameIdTracker, HugeGapIsCountedWithoutRememberingEachId) {
  FrameIdTracker t;
  t.observe(1'000'000);
  t.broken_without_id();  // one of them came broken, without an id
  t.observe(3'000'001);
  EXPECT_EQ(t.missed(), 1'999'999u);
}

}  // namespace
}  // namespace noctua::capture
