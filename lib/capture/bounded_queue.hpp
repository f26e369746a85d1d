#pragma once
// The queue between acquisition and disk. Acquisition must never wait for the
// disk, so a full queue refuses the new item (the caller counts it as dropped)
// instead of blocking; consumers block until an item arrives or the queue closes.
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace noctua::capture {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity) {}

  // False (and the item is not taken) when full or closed.
  bool try_push(T item) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(item));
      high_water_ = std::max(high_water_, items_.size());
    }
    ready_.notify_one();
    return true;
  }
  // The oldest item; nullopt once the queue is closed and empty.
  std::optional<T> pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }
  // No more pushes; consumers drain what is queued, then pop() returns nullopt.
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }
  // Closes and takes out what is queued (oldest first), so the caller can account for it.
  std::deque<T> discard() {
    std::deque<T> taken;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
      taken.swap(items_);
    }
    ready_.notify_all();
    return taken;
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  size_t high_water() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return high_water_;
  }
  size_t capacity() const { return capacity_; }

 private:
  size_t capacity_, high_water_ = 0;
  bool closed_ = false;
  std::deque<T> items_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
};

}  // namespace noctua::capture
