#pragma once
// Events waiting for receive(): a fixed ring, no allocation on the hot path.

#include <array>
#include <cstddef>

#include "laprob/can/event.hpp"

namespace laprob::can::detail {

class EventQueue {
 public:
  static constexpr std::size_t kCapacity = 32;

  /// Queues an event; when full, the oldest is overwritten (the newest state matters most).
  void push(const Event& event) {
    if (size_ == kCapacity) {
      head_ = (head_ + 1) % kCapacity;
      --size_;
    }
    ring_[(head_ + size_) % kCapacity] = event;
    ++size_;
  }
  bool pop(Event& out) {
    if (size_ == 0) {
      return false;
    }
    out = ring_[head_];
    head_ = (head_ + 1) % kCapacity;
    --size_;
    return true;
  }
  bool empty() const { return size_ == 0; }

 private:
  std::array<Event, kCapacity> ring_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace laprob::can::detail
