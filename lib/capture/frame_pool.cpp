#include "capture/frame_pool.hpp"

namespace noctua::capture {

namespace {
// Only the pool's own copy refers to the data: every Mat handed out was released.
// The count is read without a lock: other holders only ever decrement it, and
// only this thread creates new references, so 1 stays 1.
bool unshared(const cv::Mat& m) { return m.u != nullptr && CV_XADD(&m.u->refcount, 0) == 1; }
}  // namespace

cv::Mat FramePool::acquire(int rows, int cols, int type) {
  for (auto& m : mats_) {
    if (m.rows == rows && m.cols == cols && m.type() == type && unshared(m)) return m;
  }
  cv::Mat fresh(rows, cols, type);
  if (mats_.size() < capacity_) {
    mats_.push_back(fresh);
  } else {
    // A buffer of another size nobody holds any more makes room (a format change).
    for (auto& m : mats_) {
      if (unshared(m) && (m.rows != rows || m.cols != cols || m.type() != type)) {
        m = fresh;
        break;
      }
    }
  }
  return fresh;
}

}  // namespace noctua::capture
