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
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) fn(i);
                    },
                    tbb::simple_partitioner());
}

}  // namespace noctua
