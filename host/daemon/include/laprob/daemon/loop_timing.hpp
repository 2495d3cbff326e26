#pragma once
/// @file Period and compute-time statistics of the real-time loop: per window (for
/// lcmt_loop_stats) and since start (for the exit summary). Fixed-size storage, no allocation
/// after construction.
#include <array>
#include <cstdint>
#include <vector>

namespace laprob::daemon {

/// Statistics of one window or of the whole run.
struct PeriodStats {
  std::uint64_t cycles = 0;
  double mean_s = 0.0, std_s = 0.0, min_s = 0.0, max_s = 0.0, p99_s = 0.0;
  double compute_mean_s = 0.0, compute_max_s = 0.0;
};

/// The loop's timing recorder.
class LoopTiming {
 public:
  /// `window` cycles per window; `period_s` the nominal period.
  LoopTiming(std::size_t window, double period_s);
  /// One cycle: woke at `wake_ns` for deadline `deadline_ns`, work done at `end_ns`. A cycle whose
  /// work ends after the next deadline is an overrun. True when a window has just completed.
  bool record(std::int64_t wake_ns, std::int64_t deadline_ns, std::int64_t end_ns);
  /// The last completed window.
  const PeriodStats& window() const { return window_stats_; }
  /// Since start (p99 from a 1 us histogram up to 20 ms).
  PeriodStats total() const;
  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t cycles() const { return cycles_; }
  double period_s() const { return period_s_; }

 private:
  std::size_t window_size_;
  double period_s_;
  std::vector<double> periods_;   // this window
  std::vector<double> computes_;  // this window
  PeriodStats window_stats_;
  std::int64_t last_wake_ns_ = 0;
  bool have_last_ = false;
  std::uint64_t overruns_ = 0;
  std::uint64_t cycles_ = 0;
  // Totals.
  static constexpr std::size_t kBins = 20000;  // 1 us bins
  std::vector<std::uint32_t> histogram_;
  std::uint64_t total_n_ = 0;
  double total_sum_ = 0.0, total_sum2_ = 0.0, total_min_ = 1e9, total_max_ = 0.0;
  double total_compute_sum_ = 0.0, total_compute_max_ = 0.0;
};

}  // namespace laprob::daemon
