// Connection quality over a sliding window of answer slots.

#include "laprob/iiwa_sim/quality_meter.hpp"

#include <algorithm>

namespace laprob::iiwa_sim {

std::size_t QualityMeter::window() const noexcept {
  return std::clamp<std::size_t>(static_cast<std::size_t>(std::max(config_.window, 1)), 1,
                                 kMaxWindow);
}

void QualityMeter::reset() noexcept {
  slots_.fill(false);
  next_ = 0;
  in_time_ = 0;
}

void QualityMeter::record(bool in_time) noexcept {
  const std::size_t n = window();
  if (slots_[next_]) {
    --in_time_;
  }
  slots_[next_] = in_time;
  if (in_time) {
    ++in_time_;
  }
  next_ = (next_ + 1) % n;
}

double QualityMeter::share() const noexcept {
  return static_cast<double>(in_time_) / static_cast<double>(window());
}

fri::ConnectionQuality QualityMeter::quality() const noexcept {
  const double s = share();
  if (s >= config_.excellent) {
    return fri::ConnectionQuality::kExcellent;
  }
  if (s >= config_.good) {
    return fri::ConnectionQuality::kGood;
  }
  if (s >= config_.fair) {
    return fri::ConnectionQuality::kFair;
  }
  return fri::ConnectionQuality::kPoor;
}

}  // namespace laprob::iiwa_sim
