#include "core/parallel.hpp"

#include <atomic>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace noctua {
namespace {

TEST(Parallel, EachIndexRunsExactlyOnce) {
  for (int threads : {1, 2, 0}) {
    std::vector<std::atomic<int>> hits(1000);
    run_with_threads(threads, [&] {
      parallel_for_each_index(hits.size(), [&](size_t i) { hits[i]++; });
    });
    for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i << ", threads " << threads;
  }
}

TEST(Parallel, ZeroItemsCallsNothing) {
  bool called = false;
  run_with_threads(2, [&] { parallel_for_each_index(0, [&](size_t) { called = true; }); });
  EXPECT_FALSE(called);
}

TEST(Parallel, RunWithThreadsRunsTheFunctionAndPropagatesExceptions) {
  int ran = 0;
  run_with_threads(1, [&] { ++ran; });
  EXPECT_EQ(ran, 1);
  EXPECT_THROW(run_with_threads(2, [] { throw std::runtime_error("boom"); }), std::runtime_error);
}

TEST(Parallel, OneThreadMeansOneWorker) {
  std::mutex m;
  std::set<std::thread::id> ids;
  run_with_threads(1, [&] {
    parallel_for_each_index(200, [&](size_t) {
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    });
  });
  EXPECT_EQ(ids.size(), 1u);
}

TEST(Parallel, ThreadSlotsAreBelowTheArenaSize) {
  std::mutex m;
  std::set<size_t> slots;
  size_t n = 0;
  run_with_threads(2, [&] {
    n = thread_slots();
    parallel_for_each_index(200, [&](size_t) {
      std::lock_guard<std::mutex> lock(m);
      slots.insert(thread_slot());
    });
  });
  EXPECT_EQ(n, 2u);
  ASSERT_FALSE(slots.empty());
  EXPECT_LT(*slots.rbegin(), n);
}

TEST(Parallel, OpenCvIsSingleThreadedInside) {
  int inside = -1;
  run_with_threads(2, [&] { inside = cv::getNumThreads(); });
  EXPECT_EQ(inside, 1);
}

}  // namespace
}  // namespace noctua
