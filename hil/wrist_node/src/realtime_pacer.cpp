#include "laprob/wrist_node/realtime_pacer.hpp"

#include <time.h>

#include <cerrno>

namespace laprob::wrist_node {

namespace {

std::int64_t now_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

}  // namespace

void RealtimePacer::start() {
  t0_monotonic_ns_ = now_ns(CLOCK_MONOTONIC);
  t0_realtime_ns_ = now_ns(CLOCK_REALTIME);
  ticks_run_ = 0;
  stats_ = PacerStats{};
}

std::int64_t RealtimePacer::realtime_of_tick(std::uint64_t index) const {
  return t0_realtime_ns_ + static_cast<std::int64_t>(index + 1) * config_.tick_ns;
}

std::uint32_t RealtimePacer::wait() {
  const std::uint32_t batch = config_.ticks_per_wake > 0 ? config_.ticks_per_wake : 1;
  // The deadline of the next batch: the end of its last tick.
  const std::int64_t deadline =
      t0_monotonic_ns_ + static_cast<std::int64_t>(ticks_run_ + batch) * config_.tick_ns;
  const timespec ts = to_timespec(deadline);
  const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  const std::int64_t now = now_ns(CLOCK_MONOTONIC);
  if (rc == EINTR && now < deadline) return 0;
  ++stats_.wakeups;
  const std::int64_t late = now - deadline;
  if (late > stats_.max_late_ns) stats_.max_late_ns = late;
  if (late > 1000000) ++stats_.late_over_1ms;
  auto due = static_cast<std::uint64_t>((now - t0_monotonic_ns_) / config_.tick_ns);
  std::uint64_t n = due > ticks_run_ ? due - ticks_run_ : 0;
  if (n > batch) ++stats_.overruns;
  const auto max_n = static_cast<std::uint64_t>(config_.max_catch_up_ns / config_.tick_ns);
  if (n > max_n) {
    stats_.skipped_ticks += n - batch;
    ticks_run_ += n - batch;  // jump: those ticks never run
    n = batch;
  }
  return static_cast<std::uint32_t>(n);
}

}  // namespace laprob::wrist_node
