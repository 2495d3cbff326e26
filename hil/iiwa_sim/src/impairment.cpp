// Network impairment and the in-flight queue.

#include "laprob/iiwa_sim/impairment.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace laprob::iiwa_sim {

namespace {
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
}  // namespace

bool Impairment::active() const noexcept {
  return config_.loss_probability > 0.0 || config_.delay_s > 0.0 || config_.jitter_s > 0.0 ||
         config_.reorder_probability > 0.0;
}

bool Impairment::admit(std::int64_t now_ns, std::int64_t* release_ns) noexcept {
  // Always draw the same number of values per datagram: the sequence does not depend on outcomes.
  const double loss = rng_.uniform();
  const double jitter = rng_.uniform();
  const double reorder = rng_.uniform();
  if (loss < config_.loss_probability) {
    return false;
  }
  double delay = config_.delay_s + jitter * config_.jitter_s;
  if (reorder < config_.reorder_probability) {
    delay += config_.reorder_delay_s;
  }
  *release_ns = now_ns + to_ns(delay);
  return true;
}

DelayQueue::DelayQueue(std::size_t slots, std::size_t slot_bytes)
    : slot_bytes_(slot_bytes),
      data_(slots * slot_bytes),
      sizes_(slots, 0),
      release_(slots, 0),
      order_(slots, 0),
      used_flag_(slots, false) {}

bool DelayQueue::push(std::int64_t release_ns, const std::uint8_t* data, std::size_t size) noexcept {
  if (size > slot_bytes_) {
    return false;
  }
  for (std::size_t i = 0; i < sizes_.size(); ++i) {
    if (!used_flag_[i]) {
      std::memcpy(&data_[i * slot_bytes_], data, size);
      sizes_[i] = size;
      release_[i] = release_ns;
      order_[i] = next_order_++;
      used_flag_[i] = true;
      ++used_;
      return true;
    }
  }
  return false;
}

bool DelayQueue::pop_due(std::int64_t now_ns, std::uint8_t* buffer, std::size_t* size,
                         std::int64_t* release_ns) noexcept {
  std::size_t best = sizes_.size();
  for (std::size_t i = 0; i < sizes_.size(); ++i) {
    if (!used_flag_[i] || release_[i] > now_ns) {
      continue;
    }
    if (best == sizes_.size() || release_[i] < release_[best] ||
        (release_[i] == release_[best] && order_[i] < order_[best])) {
      best = i;
    }
  }
  if (best == sizes_.size()) {
    return false;
  }
  std::memcpy(buffer, &data_[best * slot_bytes_], sizes_[best]);
  *size = sizes_[best];
  if (release_ns != nullptr) {
    *release_ns = release_[best];
  }
  used_flag_[best] = false;
  --used_;
  return true;
}

std::int64_t DelayQueue::earliest_release_ns() const noexcept {
  std::int64_t earliest = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 0; i < sizes_.size(); ++i) {
    if (used_flag_[i]) {
      earliest = std::min(earliest, release_[i]);
    }
  }
  return earliest;
}

}  // namespace laprob::iiwa_sim
