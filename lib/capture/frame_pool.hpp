#pragma once
// Reusable image buffers for a camera backend. Every frame a camera delivers is
// copied into a cv::Mat that travels on (pairing, the writer queue) and is
// released by another thread; allocating a fresh Mat per frame would page-fault
// its whole size on every frame (~10 us per 4 KiB page on the target VMs, about
// 1.6 ms for a 640x512 Mono16 frame). The pool hands out a Mat nobody else holds
// any more (its reference count is back to the pool's own), so after warm-up the
// pixels land in memory that is already mapped.
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

namespace noctua::capture {

class FramePool {
 public:
  // Keeps at most `capacity` buffers; beyond that (a writer queue holding more
  // frames than that) images are allocated fresh and dropped after use.
  explicit FramePool(size_t capacity = 16) : capacity_(capacity) {}

  // A rows x cols Mat of `type` whose previous contents are undefined. Only the
  // thread that owns the pool calls this; others may hold and release the Mats.
  cv::Mat acquire(int rows, int cols, int type);
  size_t size() const { return mats_.size(); }

 private:
  size_t capacity_;
  std::vector<cv::Mat> mats_;
};

}  // namespace noctua::capture
