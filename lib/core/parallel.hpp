#pragma once
// Thread control. Every parallel loop in Noctua splits its range into fixed chunks
// that do not depend on the thread count, and each chunk writes only its own
// outputs, so results are byte-identical for 1 and N threads.
#include <cstddef>
#include <functional>

namespace noctua {

// Runs fn inside a TBB arena limited to `threads` workers (0 = all cores).
// OpenCV's own parallel loops are pinned to one thread for the duration: some of
// them (StereoSGBM 3-way) split work by cv::getNumThreads(), which would make
// results depend on the thread count.
void run_with_threads(int threads, const std::function<void()>& fn);

// Calls fn(i) for i in [0, n) in parallel, one task per index (frames, stripes).
// Nested calls are isolated (see parallel.cpp), so a thread_local buffer used
// around a nested call stays this task's until it returns.
void parallel_for_each_index(size_t n, const std::function<void(size_t)>& fn);

// The number of threads of the calling TBB arena, and the calling thread's slot in
// it, in [0, thread_slots()): for per-thread buffers merged deterministically later.
size_t thread_slots();
size_t thread_slot();

}  // namespace noctua
