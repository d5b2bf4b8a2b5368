#pragma once
// A FIFO of fixed capacity over storage allocated once at construction, so that the virtual
// buses do not allocate per frame (the firmware-side code they serve is checked for allocation).

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace visforce::hal::posix {

template <class T>
class FixedRing {
 public:
  explicit FixedRing(std::size_t capacity) : buf_(capacity == 0 ? 1 : capacity) {}
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == buf_.size(); }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return buf_.size(); }
  /// Appends; returns false (and drops `v`) when full.
  bool push_back(const T& v) {
    if (full()) return false;
    buf_[(head_ + size_) % buf_.size()] = v;
    ++size_;
    return true;
  }
  T& front() { return buf_[head_]; }
  const T& front() const { return buf_[head_]; }
  void pop_front() {
    if (size_ == 0) throw std::logic_error("FixedRing::pop_front on an empty ring");
    head_ = (head_ + 1) % buf_.size();
    --size_;
  }
  void clear() {
    head_ = 0;
    size_ = 0;
  }

 private:
  std::vector<T> buf_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace visforce::hal::posix
