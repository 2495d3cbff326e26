#pragma once
/// @file Paces a fixed-step simulation against CLOCK_MONOTONIC with absolute-time
/// clock_nanosleep: each wake-up runs as many ticks as the wall clock demands (so simulated time
/// never drifts), counts wake-ups that came late, and skips ahead after a stall too long to replay.

#include <cstdint>

namespace laprob::wrist_node {

/// Pacer settings.
struct PacerConfig {
  std::int64_t tick_ns = 100000;      ///< one tick (10 kHz)
  std::uint32_t ticks_per_wake = 1;   ///< ticks per wake-up when on time (1 = wake every tick)
  /// A stall longer than this is not replayed tick by tick: the ticks are skipped (counted).
  std::int64_t max_catch_up_ns = 100000000;
};

/// Pacer counters.
struct PacerStats {
  std::uint64_t wakeups = 0;          ///< wake-ups
  std::uint64_t overruns = 0;         ///< wake-ups that found more ticks due than ticks_per_wake
  std::uint64_t skipped_ticks = 0;    ///< ticks not run because of a stall beyond max_catch_up_ns
  std::int64_t max_late_ns = 0;       ///< largest lateness of a wake-up behind its deadline
  std::uint64_t late_over_1ms = 0;    ///< wake-ups more than 1 ms late
};

/// The pacer. start() fixes time zero; wait() sleeps until the next deadline and returns how many
/// ticks to run now; the caller runs them and calls done(n).
class RealtimePacer {
 public:
  explicit RealtimePacer(const PacerConfig& config) : config_(config) {}

  /// Time zero is now.
  void start();
  /// Sleeps (absolute, CLOCK_MONOTONIC) until the next batch is due; returns the number of ticks
  /// due now (0 if the sleep was interrupted by a signal before the deadline).
  std::uint32_t wait();
  /// Marks `n` ticks as run.
  void done(std::uint32_t n) { ticks_run_ += n; }

  /// CLOCK_REALTIME at the end of tick `index` (for receive-timestamp delivery).
  std::int64_t realtime_of_tick(std::uint64_t index) const;
  /// Ticks accounted for (run or skipped) since start().
  std::uint64_t ticks() const { return ticks_run_; }
  const PacerStats& stats() const { return stats_; }

 private:
  PacerConfig config_;
  PacerStats stats_;
  std::int64_t t0_monotonic_ns_ = 0;
  std::int64_t t0_realtime_ns_ = 0;
  std::uint64_t ticks_run_ = 0;
};

}  // namespace laprob::wrist_node
