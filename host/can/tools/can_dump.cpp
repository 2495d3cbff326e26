// laprob_can_dump: prints the frames of a CAN transport as candump -L log lines.
//
//   laprob_can_dump [-n COUNT] [-T TIMEOUT_MS] [-f ID:MASK | -f ID~MASK]... [--no-fd]
//                   [--ready-file PATH] <socketcan:IFNAME | local:NAME>
//
// Error events go to stderr as "# <bus> <event>" lines. Exit status: 0 when COUNT frames were printed
// (or on SIGINT/SIGTERM, or at TIMEOUT_MS without -n), 1 when -T expired before COUNT, 2 on errors.

#include <poll.h>
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "laprob/can/candump_format.hpp"
#include "laprob/can/transport.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::int64_t monotonic_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

int usage() {
  std::fprintf(stderr,
               "usage: laprob_can_dump [-n COUNT] [-T TIMEOUT_MS] [-f ID:MASK | -f ID~MASK]... "
               "[--no-fd] [--ready-file PATH] SPEC\n  SPEC: %s\n",
               laprob::can::kSpecHelp);
  return 2;
}

bool parse_filter(const std::string& text, laprob::can::Filter& out) {
  const std::size_t sep = text.find_first_of(":~");
  if (sep == std::string::npos) return false;
  char* end = nullptr;
  const unsigned long id = std::strtoul(text.c_str(), &end, 16);
  if (end != text.c_str() + sep) return false;
  const unsigned long mask = std::strtoul(text.c_str() + sep + 1, &end, 16);
  if (*end != '\0') return false;
  // As candump: an id of more than 3 digits (or > 0x7ff) means a 29-bit filter.
  const bool extended = sep > 3 || id > laprob::can::kSffMask;
  out.id = static_cast<std::uint32_t>(id) | (extended ? laprob::can::kEffFlag : 0U);
  out.mask = static_cast<std::uint32_t>(mask) | laprob::can::kEffFlag | laprob::can::kRtrFlag;
  if (text[sep] == '~') out = out.inverted();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  long count = -1;
  long timeout_ms = -1;
  std::vector<laprob::can::Filter> filters;
  laprob::can::OpenOptions options;
  std::string ready_file;
  std::string spec;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (arg == "-n") {
      const char* v = value();
      if (v == nullptr) return usage();
      count = std::strtol(v, nullptr, 10);
    } else if (arg == "-T") {
      const char* v = value();
      if (v == nullptr) return usage();
      timeout_ms = std::strtol(v, nullptr, 10);
    } else if (arg == "-f") {
      const char* v = value();
      laprob::can::Filter f;
      if (v == nullptr || !parse_filter(v, f)) return usage();
      filters.push_back(f);
    } else if (arg == "--no-fd") {
      options.enable_fd = false;
    } else if (arg == "--ready-file") {
      const char* v = value();
      if (v == nullptr) return usage();
      ready_file = v;
    } else if (!arg.empty() && arg[0] == '-') {
      return usage();
    } else if (spec.empty()) {
      spec = arg;
    } else {
      return usage();
    }
  }
  if (spec.empty()) return usage();
  if (!filters.empty()) options.filters = filters;

  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll() returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  laprob::can::OpenResult opened = laprob::can::open(spec, options);
  if (!opened) {
    std::fprintf(stderr, "laprob_can_dump: %s\n", opened.error.c_str());
    return 2;
  }
  laprob::can::Transport& bus = *opened.transport;
  if (!ready_file.empty()) {
    std::FILE* f = std::fopen(ready_file.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "laprob_can_dump: %s: %s\n", ready_file.c_str(), std::strerror(errno));
      return 2;
    }
    std::fclose(f);
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);

  const std::int64_t deadline = timeout_ms >= 0 ? monotonic_ms() + timeout_ms : -1;
  long printed = 0;
  while (g_stop == 0 && (count < 0 || printed < count)) {
    laprob::can::Received rx;
    const laprob::can::RxStatus status = bus.receive(rx);
    if (status == laprob::can::RxStatus::kFrame) {
      std::puts(laprob::can::format_log_line(rx.timestamp_ns, bus.bus_name(), rx.frame).c_str());
      ++printed;
      continue;
    }
    if (status == laprob::can::RxStatus::kEvent) {
      std::fprintf(stderr, "# %s %s\n", bus.bus_name().c_str(), laprob::can::describe(rx.event).c_str());
      continue;
    }
    int wait_ms = -1;
    if (deadline >= 0) {
      const std::int64_t left = deadline - monotonic_ms();
      if (left <= 0) {
        return count < 0 ? 0 : 1;
      }
      wait_ms = static_cast<int>(left);
    }
    pollfd p{bus.poll_fd(), POLLIN, 0};
    if (::poll(&p, 1, wait_ms) < 0 && errno != EINTR) {
      std::fprintf(stderr, "laprob_can_dump: poll: %s\n", std::strerror(errno));
      return 2;
    }
  }
  return 0;
}
