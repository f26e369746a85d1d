#include "capture/frame_pool.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace noctua::capture {
namespace {

TEST(FramePool, ReusesABufferOnceEveryHolderReleasedIt) {
  FramePool pool(4);
  cv::Mat a = pool.acquire(48, 64, CV_16UC1);
  const uchar* data = a.data;
  a.release();
  cv::Mat b = pool.acquire(48, 64, CV_16UC1);
  EXPECT_EQ(b.data, data);
  EXPECT_EQ(pool.size(), 1u);
}

TEST(FramePool, NeverHandsOutABufferSomeoneStillHolds) {
  FramePool pool(4);
  cv::Mat a = pool.acquire(48, 64, CV_8UC1);
  cv::Mat copy = a;  // e.g. the writer queue
  a.release();
  cv::Mat b = pool.acquire(48, 64, CV_8UC1);
  EXPECT_NE(b.data, copy.data);
  EXPECT_EQ(pool.size(), 2u);
}

TEST(FramePool, ReleaseOnAnotherThreadFreesTheBufferForReuse) {
  FramePool pool(2);
  cv::Mat a = pool.acquire(10, 10, CV_8UC1);
  const uchar* data = a.data;
  std::thread([m = std::move(a)]() mutable { m.release(); }).join();
  EXPECT_EQ(pool.acquire(10, 10, CV_8UC1).data, data);
}

TEST(FramePool, OtherSizesGetTheirOwnBuffersAndTheCapacityHolds) {
  FramePool pool(2);
  cv::Mat a = pool.acquire(10, 10, CV_8UC1);
  cv::Mat b = pool.acquire(10, 10, CV_8UC1);
  cv::Mat c = pool.acquire(10, 10, CV_8UC1);  // beyond capacity: fresh, not pooled
  EXPECT_EQ(pool.size(), 2u);
  a.release();
  cv::Mat d = pool.acquire(20, 20, CV_16UC1);  // a format change replaces the free buffer
  EXPECT_EQ(d.rows, 20);
  EXPECT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(pool.size(), 2u);
  d.release();
  EXPECT_EQ(pool.acquire(20, 20, CV_16UC1).cols, 20);
}

}  // namespace
}  // namespace noctua::capture
