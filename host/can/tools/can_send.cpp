// laprob_can_send: sends frames given in cansend syntax on a CAN transport.
//
//   laprob_can_send [--wait-peers N] [--wait-ms MS] [--repeat K] [--gap-us US] SPEC FRAME...
//
// FRAME: <id>#<data>, <id>#R[<len>], <id>##<flags><data> (as cansend). --wait-peers (local: only)
// waits up to --wait-ms (default 5000) for N other endpoints on the bus before sending. Exit status:
// 0 all sent, 1 a frame could not be sent, 2 usage or open errors.

#include <poll.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "laprob/can/candump_format.hpp"
#include "laprob/can/local_bus.hpp"
#include "laprob/can/transport.hpp"

namespace {

std::int64_t monotonic_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

void sleep_us(long us) {
  timespec ts{us / 1000000, (us % 1000000) * 1000};
  nanosleep(&ts, nullptr);
}

int usage() {
  std::fprintf(stderr,
               "usage: laprob_can_send [--wait-peers N] [--wait-ms MS] [--repeat K] [--gap-us US] "
               "SPEC FRAME...\n  SPEC: %s\n  FRAME: <id>#<data> | <id>#R[<len>] | <id>##<flags><data>\n",
               laprob::can::kSpecHelp);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  long wait_peers = 0;
  long wait_ms = 5000;
  long repeat = 1;
  long gap_us = 0;
  std::string spec;
  std::vector<laprob::can::Frame> frames;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto number = [&](long& out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtol(argv[++i], &end, 10);
      return *end == '\0' && out >= 0;
    };
    if (arg == "--wait-peers") {
      if (!number(wait_peers)) return usage();
    } else if (arg == "--wait-ms") {
      if (!number(wait_ms)) return usage();
    } else if (arg == "--repeat") {
      if (!number(repeat)) return usage();
    } else if (arg == "--gap-us") {
      if (!number(gap_us)) return usage();
    } else if (!arg.empty() && arg[0] == '-') {
      return usage();
    } else if (spec.empty()) {
      spec = arg;
    } else {
      const std::optional<laprob::can::Frame> frame = laprob::can::parse_frame(arg);
      if (!frame) {
        std::fprintf(stderr, "laprob_can_send: bad frame '%s'\n", arg.c_str());
        return 2;
      }
      frames.push_back(*frame);
    }
  }
  if (spec.empty() || frames.empty()) return usage();

  laprob::can::OpenOptions options;
  options.error_mask = 0;
  laprob::can::OpenResult opened = laprob::can::open(spec, options);
  if (!opened) {
    std::fprintf(stderr, "laprob_can_send: %s\n", opened.error.c_str());
    return 2;
  }
  laprob::can::Transport& bus = *opened.transport;
  if (wait_peers > 0) {
    auto* local = dynamic_cast<laprob::can::LocalBusEndpoint*>(&bus);
    if (local == nullptr) {
      std::fprintf(stderr, "laprob_can_send: --wait-peers is for local: buses only\n");
      return 2;
    }
    const std::int64_t deadline = monotonic_ms() + wait_ms;
    while (local->peer_count() < static_cast<std::size_t>(wait_peers)) {
      const std::int64_t left = deadline - monotonic_ms();
      if (left <= 0) {
        std::fprintf(stderr, "laprob_can_send: %s: fewer than %ld peers after %ld ms\n", spec.c_str(),
                     wait_peers, wait_ms);
        return 1;
      }
      pollfd p{bus.poll_fd(), POLLIN, 0};  // wakes when a peer connects (or sends)
      ::poll(&p, 1, static_cast<int>(left));
      laprob::can::Received ignored;
      while (bus.receive(ignored) != laprob::can::RxStatus::kWouldBlock) {
      }
    }
  }
  for (long r = 0; r < repeat; ++r) {
    for (const laprob::can::Frame& frame : frames) {
      laprob::can::TxStatus status = bus.send(frame);
      // A full transmit queue drains within microseconds on a vcan; give it up to 1 s.
      for (int tries = 0; status == laprob::can::TxStatus::kWouldBlock && tries < 1000; ++tries) {
        sleep_us(1000);
        status = bus.send(frame);
      }
      if (status != laprob::can::TxStatus::kSent) {
        std::fprintf(stderr, "laprob_can_send: %s\n", bus.last_error().c_str());
        return 1;
      }
      if (gap_us > 0) sleep_us(gap_us);
    }
  }
  return 0;
}
