#include "core/parallel.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <opencv2/core.hpp>

namespace noctua {

void run_with_threads(int threads, const std::function<void()>& fn) {
  cv::setNumThreads(1);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute(fn);
}

void parallel_for_each_index(size_t n, const std::function<void(size_t)>& fn) {
  // Isolated: a thread that waits for this loop runs only this loop's tasks, never
  // an outer loop's (another frame of a batch). Without it, a frame could start on
  // a thread that is inside another frame's nested loop and reuse that thread's
  // per-thread scratch buffers (the thread_local ones) while they are in use.
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t i = r.begin(); i != r.end(); ++i) fn(i);
                      },
                      tbb::simple_partitioner());
  });
}

size_t thread_slots() { return size_t(tbb::this_task_arena::max_concurrency()); }

size_t thread_slot() { return size_t(tbb::this_task_arena::current_thread_index()); }

}  // namespace noctua
