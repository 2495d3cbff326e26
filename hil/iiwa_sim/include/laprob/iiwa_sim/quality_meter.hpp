#pragma once
/// @file
/// Connection quality from the client's answer timing: the share of answer slots (one per
/// receiveMultiplier monitoring messages) answered in time over the last `window` slots.
/// An answer is in time when it arrives no later than the next slot's first message is sent.

#include <array>
#include <cstddef>
#include <cstdint>

#include "laprob/fri/messages.hpp"

namespace laprob::iiwa_sim {

/// Thresholds on the share of answers in time (proposals; the robot controller's are not public).
struct QualityConfig {
  int window = 100;         ///< slots considered (<= 1024); 100 ms at 1 ms
  double excellent = 0.98;  ///< share for EXCELLENT
  double good = 0.90;       ///< share for GOOD (commanding needs GOOD)
  double fair = 0.70;       ///< share for FAIR; below: POOR
};

/// Sliding window of slot outcomes.
class QualityMeter {
 public:
  /// Capacity of the window.
  static constexpr std::size_t kMaxWindow = 1024;
  /// Starts with every slot missed (POOR).
  explicit QualityMeter(const QualityConfig& config) : config_(config) { reset(); }
  /// Forgets everything: all slots missed.
  void reset() noexcept;
  /// Records one slot.
  void record(bool in_time) noexcept;
  /// Share of the window in time.
  double share() const noexcept;
  /// Quality of the share.
  fri::ConnectionQuality quality() const noexcept;

 private:
  std::size_t window() const noexcept;
  QualityConfig config_;
  std::array<bool, kMaxWindow> slots_{};
  std::size_t next_ = 0;
  std::size_t in_time_ = 0;
};

}  // namespace laprob::iiwa_sim
