// Link events, latency histogram.

#include "laprob/fri/link_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace laprob::fri {

const char* to_string(LinkEvent event) noexcept {
  static constexpr const char* kNames[] = {
      "link_up",          "session_changed", "commanding_started", "commanding_stopped",
      "quality_below_good", "quality_recovered", "timeout",         "link_restored",
      "sequence_gap",     "out_of_order",    "decode_error",       "foreign_sender",
      "safety_stop",      "safety_cleared",  "guard_limited",      "guard_refused",
      "stale_skipped",    "send_failed",
  };
  static_assert(std::size(kNames) == kLinkEventCount, "one name per LinkEvent");
  const auto i = static_cast<std::size_t>(event);
  return i < std::size(kNames) ? kNames[i] : "?";
}

void LatencyHistogram::record(std::int64_t latency_ns) noexcept {
  const std::int64_t v = std::max<std::int64_t>(latency_ns, 0);
  const auto bin = static_cast<std::size_t>(v / kBinNs);
  ++bins_[std::min(bin, kBins)];
  if (count_ == 0 || v < min_ns_) {
    min_ns_ = v;
  }
  max_ns_ = std::max(max_ns_, v);
  sum_ns_ += static_cast<double>(v);
  ++count_;
}

double LatencyHistogram::mean_ns() const noexcept {
  return count_ != 0 ? sum_ns_ / static_cast<double>(count_) : 0.0;
}

std::int64_t LatencyHistogram::quantile_ns(double q) const noexcept {
  if (count_ == 0) {
    return 0;
  }
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      if (i == kBins) {
        return max_ns_;
      }
      return std::min(static_cast<std::int64_t>(i + 1) * kBinNs, max_ns_);
    }
  }
  return max_ns_;
}

double LatencyHistogram::share_at_most(std::int64_t limit_ns) const noexcept {
  if (count_ == 0) {
    return 0.0;
  }
  std::uint64_t seen = 0;
  const auto last = static_cast<std::size_t>(std::max<std::int64_t>(limit_ns, 0) / kBinNs);
  for (std::size_t i = 0; i < std::min(last, kBins); ++i) {
    seen += bins_[i];
  }
  return static_cast<double>(seen) / static_cast<double>(count_);
}

void LatencyHistogram::clear() noexcept { *this = LatencyHistogram{}; }

}  // namespace laprob::fri
