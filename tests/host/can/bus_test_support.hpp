#pragma once
// Helpers for transport tests: open with ASSERT-friendly errors, wait on poll_fd() with a bound.

#include <poll.h>
#include <time.h>

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "laprob/can/transport.hpp"

namespace laprob::can::test {

/// Upper bound for any single wait; a healthy bus answers in microseconds.
inline constexpr int kWaitMs = 2000;

inline std::int64_t now_realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

inline std::int64_t now_monotonic_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

/// Opens `spec` or fails the test with open()'s message.
inline std::unique_ptr<Transport> open_or_fail(const std::string& spec, const OpenOptions& options = {}) {
  OpenResult r = open(spec, options);
  EXPECT_TRUE(r.transport != nullptr) << r.error;
  return std::move(r.transport);
}

/// Receives the next frame or event, polling poll_fd() for up to `timeout_ms`; kWouldBlock on timeout.
inline RxStatus receive_within(Transport& bus, Received& out, int timeout_ms = kWaitMs) {
  const std::int64_t deadline = now_monotonic_ms() + timeout_ms;
  for (;;) {
    const RxStatus status = bus.receive(out);
    if (status != RxStatus::kWouldBlock) {
      return status;
    }
    const std::int64_t left = deadline - now_monotonic_ms();
    if (left <= 0) {
      return RxStatus::kWouldBlock;
    }
    pollfd p{bus.poll_fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }
}

/// Receives the next frame (skipping nothing: an event fails the test).
inline ::testing::AssertionResult next_frame(Transport& bus, Frame& out, int timeout_ms = kWaitMs) {
  Received rx;
  const RxStatus status = receive_within(bus, rx, timeout_ms);
  if (status == RxStatus::kFrame) {
    out = rx.frame;
    return ::testing::AssertionSuccess();
  }
  if (status == RxStatus::kEvent) {
    return ::testing::AssertionFailure() << bus.spec() << ": event " << describe(rx.event)
                                         << " instead of a frame";
  }
  return ::testing::AssertionFailure() << bus.spec() << ": no frame within " << timeout_ms << " ms";
}

/// Receives the next event, skipping frames.
inline ::testing::AssertionResult next_event(Transport& bus, Event& out, int timeout_ms = kWaitMs) {
  const std::int64_t deadline = now_monotonic_ms() + timeout_ms;
  for (;;) {
    const std::int64_t left = deadline - now_monotonic_ms();
    Received rx;
    const RxStatus status = receive_within(bus, rx, left > 0 ? static_cast<int>(left) : 0);
    if (status == RxStatus::kEvent) {
      out = rx.event;
      return ::testing::AssertionSuccess();
    }
    if (status == RxStatus::kWouldBlock) {
      return ::testing::AssertionFailure() << bus.spec() << ": no event within " << timeout_ms << " ms";
    }
  }
}

/// Nothing is pending right now (call after a witness endpoint saw a later frame).
inline ::testing::AssertionResult nothing_pending(Transport& bus) {
  Received rx;
  const RxStatus status = bus.receive(rx);
  if (status == RxStatus::kWouldBlock) {
    return ::testing::AssertionSuccess();
  }
  if (status == RxStatus::kFrame) {
    return ::testing::AssertionFailure() << bus.spec() << ": unexpected frame id 0x" << std::hex
                                         << rx.frame.id;
  }
  return ::testing::AssertionFailure() << bus.spec() << ": unexpected event " << describe(rx.event);
}

/// Receives frames until one with id `sentinel_id` arrives; returns those before it.
inline std::vector<Frame> frames_until(Transport& bus, std::uint32_t sentinel_id) {
  std::vector<Frame> got;
  for (;;) {
    Frame f;
    const ::testing::AssertionResult r = next_frame(bus, f);
    EXPECT_TRUE(r);
    if (!r || f.id == sentinel_id) {
      return got;
    }
    got.push_back(f);
  }
}

}  // namespace laprob::can::test
