#include "latency.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::wrist_client {

double LatencyTracker::grip_for(std::uint64_t index) {
  return static_cast<double>(kTagBaseRaw + static_cast<int>(index % kTagCount)) * kGripStepRad;
}

void LatencyTracker::on_sent(std::uint64_t index, std::int64_t sent_ns) {
  Slot& s = slots_[index % kTagCount];
  s.sent_ns = sent_ns;
  s.open = true;
  ++sent_;
}

void LatencyTracker::on_joint_state(double grip_rad, std::int64_t rx_ns) {
  const long raw = std::lround(grip_rad / kGripStepRad) - kTagBaseRaw;
  if (raw < 0 || raw >= kTagCount) return;
  Slot& s = slots_[static_cast<std::size_t>(raw)];
  if (!s.open) return;
  s.open = false;
  samples_.push_back(rx_ns - s.sent_ns);
}

void LatencyTracker::clear() {
  for (Slot& s : slots_) s.open = false;
}

std::int64_t quantile(std::vector<std::int64_t>& v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q * static_cast<double>(v.size()));
  const std::size_t i = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

}  // namespace laprob::wrist_client
