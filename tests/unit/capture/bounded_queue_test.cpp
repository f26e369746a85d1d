#include "capture/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <vector>

namespace noctua::capture {
namespace {

TEST(BoundedQueue, AFullQueueRefusesInsteadOfBlocking) {
  BoundedQueue<int> q(3);
  EXPECT_TRUE(q.try_push(1));
  EXPECT_TRUE(q.try_push(2));
  EXPECT_TRUE(q.try_push(3));
  EXPECT_FALSE(q.try_push(4));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(*q.pop(), 1);
  EXPECT_TRUE(q.try_push(5));
  EXPECT_EQ(q.high_water(), 3u);
}

TEST(BoundedQueue, CloseDrainsWhatIsQueuedThenEnds) {
  BoundedQueue<int> q(8);
  q.try_push(1);
  q.try_push(2);
  q.close();
  EXPECT_FALSE(q.try_push(3));
  EXPECT_EQ(*q.pop(), 1);
  EXPECT_EQ(*q.pop(), 2);
  EXPECT_FALSE(q.pop().has_value());
}

TEST(BoundedQueue, DiscardEmptiesAndWakesConsumers) {
  BoundedQueue<int> q(8);
  std::thread consumer([&] {
    while (q.pop()) {
    }
  });
  q.try_push(1);
  EXPECT_LE(q.discard().size(), 1u);
  consumer.join();  // returns: the queue is closed
  EXPECT_EQ(q.size(), 0u);
}

TEST(BoundedQueue, EveryItemReachesExactlyOneOfSeveralConsumers) {
  BoundedQueue<int> q(16);
  std::vector<std::vector<int>> got(3);
  std::vector<std::thread> consumers;
  for (int c = 0; c < 3; ++c)
    consumers.emplace_back([&, c] {
      while (auto v = q.pop()) got[c].push_back(*v);
    });
  int pushed = 0, refused = 0;
  for (int i = 0; i < 2000; ++i) (q.try_push(i) ? pushed : refused)++;
  q.close();
  for (auto& t : consumers) t.join();
  std::vector<int> all;
  for (auto& g : got) all.insert(all.end(), g.begin(), g.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(static_cast<int>(all.size()), pushed);
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());  // no duplicates
  EXPECT_EQ(pushed + refused, 2000);
}

}  // namespace
}  // namespace noctua::capture
