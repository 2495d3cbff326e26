#include "laprob/daemon/loop_timing.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::daemon {

LoopTiming::LoopTiming(std::size_t window, double period_s)
    : window_size_(std::max<std::size_t>(window, 1)), period_s_(period_s), histogram_(kBins + 1, 0) {
  periods_.reserve(window_size_);
  computes_.reserve(window_size_);
}

bool LoopTiming::record(std::int64_t wake_ns, std::int64_t deadline_ns, std::int64_t end_ns) {
  ++cycles_;
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(period_s_ * 1e9));
  if (end_ns > deadline_ns + period_ns) ++overruns_;
  const double compute_s = static_cast<double>(end_ns - wake_ns) * 1e-9;
  total_compute_sum_ += compute_s;
  total_compute_max_ = std::max(total_compute_max_, compute_s);
  computes_.push_back(compute_s);
  if (have_last_) {
    const double p = static_cast<double>(wake_ns - last_wake_ns_) * 1e-9;
    periods_.push_back(p);
    ++total_n_;
    total_sum_ += p;
    total_sum2_ += p * p;
    total_min_ = std::min(total_min_, p);
    total_max_ = std::max(total_max_, p);
    const auto bin = static_cast<std::size_t>(std::clamp(p * 1e6, 0.0, static_cast<double>(kBins)));
    ++histogram_[bin];
  }
  last_wake_ns_ = wake_ns;
  have_last_ = true;
  if (computes_.size() < window_size_) return false;

  PeriodStats w;
  w.cycles = computes_.size();
  if (!periods_.empty()) {
    double sum = 0.0, sum2 = 0.0;
    w.min_s = periods_.front();
    w.max_s = periods_.front();
    for (double p : periods_) {
      sum += p;
      sum2 += p * p;
      w.min_s = std::min(w.min_s, p);
      w.max_s = std::max(w.max_s, p);
    }
    const double n = static_cast<double>(periods_.size());
    w.mean_s = sum / n;
    w.std_s = std::sqrt(std::max(0.0, sum2 / n - w.mean_s * w.mean_s));
    const std::size_t k = std::min(periods_.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * n)) - 1);
    std::nth_element(periods_.begin(), periods_.begin() + static_cast<std::ptrdiff_t>(k), periods_.end());
    w.p99_s = periods_[k];
  }
  double csum = 0.0;
  for (double c : computes_) {
    csum += c;
    w.compute_max_s = std::max(w.compute_max_s, c);
  }
  w.compute_mean_s = csum / static_cast<double>(computes_.size());
  window_stats_ = w;
  periods_.clear();
  computes_.clear();
  return true;
}

PeriodStats LoopTiming::total() const {
  PeriodStats t;
  t.cycles = cycles_;
  if (total_n_ == 0) return t;
  const double n = static_cast<double>(total_n_);
  t.mean_s = total_sum_ / n;
  t.std_s = std::sqrt(std::max(0.0, total_sum2_ / n - t.mean_s * t.mean_s));
  t.min_s = total_min_;
  t.max_s = total_max_;
  const std::uint64_t target = static_cast<std::uint64_t>(std::ceil(0.99 * n));
  std::uint64_t acc = 0;
  for (std::size_t b = 0; b < histogram_.size(); ++b) {
    acc += histogram_[b];
    if (acc >= target) {
      t.p99_s = static_cast<double>(b + 1) * 1e-6;
      break;
    }
  }
  t.compute_mean_s = total_compute_sum_ / static_cast<double>(cycles_);
  t.compute_max_s = total_compute_max_;
  return t;
}

}  // namespace laprob::daemon
