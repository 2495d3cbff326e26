// laprob_iiwa_sim: the iiwa 7 R800 FRI simulator in real time over UDP.

#include <signal.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "laprob/daemon/arm_config.hpp"
#include "laprob/daemon/config.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"

namespace {

using laprob::iiwa_sim::Config;
using laprob::iiwa_sim::Simulator;

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

constexpr const char* kHelp = R"(laprob_iiwa_sim: the robot side of KUKA FRI 1.x for an LBR iiwa 7 R800, over UDP.

Sends an FRIMonitoringMessage every send period to the client and runs the FRI session
(MONITORING_WAIT -> MONITORING_READY -> COMMANDING_WAIT -> COMMANDING_ACTIVE), a servo model of
the arm (f_n 20 Hz, zeta 1, 2 ms delay), gravity torques with a payload, and a safety stop on
position / velocity limit violations. Statistics go to stderr.

Usage: laprob_iiwa_sim [options]
  --bind ADDR             own IPv4 address (default 127.0.0.1)
  --port N                own UDP port (default 30201)
  --client ADDR           client's address (default 127.0.0.1)
  --client-port N         client's port (default 30200, the FRI client port)
  --send-period MS        send period, 1..10 ms (default 1)
  --receive-multiplier N  the client answers every N-th message (default 1)
  --loss P                loss probability, both directions (default 0)
  --loss-to-client P      loss of monitoring messages only
  --loss-from-client P    loss of command messages only
  --delay MS              one-way delay, both directions (default 0)
  --jitter MS             plus uniform jitter [0, MS) (default 0)
  --reorder P             share of datagrams held back 1.5 send periods (default 0)
  --seed N                seed of loss / delay / reordering (default 1)
  --payload-kg KG         payload at the flange (default 1.0, COM 0.1 m along flange z)
  --servo-hz HZ           servo natural frequency (default 20)
  --servo-delay-ms MS     servo transport delay (default 2)
  --no-auto-command       do not start commanding by itself when MONITORING_READY
  --seal                  append messageLength / messageChecksum to monitoring messages
  --arm FILE              the arm from a driving-mechanism description (config/arms/*.yaml, issue 9):
                          its joint count (6 or 7), limits and speeds, start at its home_deg; gravity
                          is modelled only for the iiwa 7 R800's DH table (else torques carry the
                          external torque only)
  --daemon-config FILE    the arm of the daemon's configuration: its mechanism: section (as --arm);
                          without one, the iiwa 7 R800 as by default
  --duration S            stop after S seconds (default 0: until SIGINT / SIGTERM)
  --stats-every S         print statistics every S seconds (default 1; 0: only at the end)
  --help                  this text
)";

bool parse_double(const char* text, double* out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0') {
    return false;
  }
  *out = v;
  return true;
}

bool parse_int(const char* text, long lo, long hi, long* out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) {
    return false;
  }
  *out = v;
  return true;
}

void print_stats(const Simulator& sim, double elapsed_s) {
  const auto& st = sim.statistics();
  const auto& s = sim.state();
  const double share = st.answer_slots != 0 ? static_cast<double>(st.answers_in_time) /
                                                  static_cast<double>(st.answer_slots)
                                            : 0.0;
  std::fprintf(stderr,
               "[%8.3f s] %-17s %-9s safety=%s stop=%s sent=%llu answers in time %.4f "
               "(missing %llu, late %llu) latency p50 %.1f us p99 %.1f us max %.1f us "
               "aborts=%llu overruns=%llu\n",
               elapsed_s, laprob::fri::to_string(s.session), laprob::fri::to_string(s.quality),
               laprob::fri::to_string(s.safety), laprob::iiwa_sim::to_string(s.stop_reason),
               static_cast<unsigned long long>(st.monitoring_sent), share,
               static_cast<unsigned long long>(st.answers_missing),
               static_cast<unsigned long long>(st.answers_late),
               static_cast<double>(st.answer_latency.quantile_ns(0.5)) * 1e-3,
               static_cast<double>(st.answer_latency.quantile_ns(0.99)) * 1e-3,
               static_cast<double>(st.answer_latency.max_ns()) * 1e-3,
               static_cast<unsigned long long>(st.commanding_aborts),
               static_cast<unsigned long long>(st.send_overruns));
}

}  // namespace

int main(int argc, char** argv) {
  Config config;
  config.auto_command = true;
  laprob::fri::UdpConfig udp;
  udp.bind_address = "127.0.0.1";
  udp.bind_port = 30201;
  std::string client_address = "127.0.0.1";
  double duration_s = 0.0;
  double stats_every_s = 1.0;
  std::optional<laprob::arms::Description> arm;  // --arm / --daemon-config: else the R800

  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "laprob_iiwa_sim: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto bad = [&](const char* v) {
      std::fprintf(stderr, "laprob_iiwa_sim: bad value for %s: '%s'\n", arg.c_str(), v);
      std::exit(2);
    };
    long n = 0;
    double d = 0.0;
    if (arg == "--help" || arg == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (arg == "--bind") {
      udp.bind_address = value();
    } else if (arg == "--port") {
      const char* v = value();
      if (!parse_int(v, 0, 65535, &n)) bad(v);
      udp.bind_port = static_cast<std::uint16_t>(n);
    } else if (arg == "--client") {
      client_address = value();
    } else if (arg == "--client-port") {
      const char* v = value();
      if (!parse_int(v, 1, 65535, &n)) bad(v);
      config.client.port = static_cast<std::uint16_t>(n);
    } else if (arg == "--send-period") {
      const char* v = value();
      if (!parse_int(v, 1, 10, &n)) bad(v);
      config.send_period_ms = static_cast<int>(n);
    } else if (arg == "--receive-multiplier") {
      const char* v = value();
      if (!parse_int(v, 1, 100, &n)) bad(v);
      config.receive_multiplier = static_cast<int>(n);
    } else if (arg == "--loss" || arg == "--loss-to-client" || arg == "--loss-from-client") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 1.0) bad(v);
      if (arg != "--loss-from-client") config.to_client.loss_probability = d;
      if (arg != "--loss-to-client") config.from_client.loss_probability = d;
    } else if (arg == "--delay") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 1000.0) bad(v);
      config.to_client.delay_s = config.from_client.delay_s = d * 1e-3;
    } else if (arg == "--jitter") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 1000.0) bad(v);
      config.to_client.jitter_s = config.from_client.jitter_s = d * 1e-3;
    } else if (arg == "--reorder") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 1.0) bad(v);
      config.to_client.reorder_probability = config.from_client.reorder_probability = d;
    } else if (arg == "--seed") {
      const char* v = value();
      if (!parse_int(v, 0, 0x7fffffffL, &n)) bad(v);
      config.seed = static_cast<std::uint64_t>(n);
    } else if (arg == "--payload-kg") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 7.0) bad(v);
      config.gravity.payload.mass_kg = d;
    } else if (arg == "--servo-hz") {
      const char* v = value();
      if (!parse_double(v, &d) || d <= 0.0 || d > 200.0) bad(v);
      config.servo.natural_frequency_hz = d;
    } else if (arg == "--servo-delay-ms") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0 || d > 50.0) bad(v);
      config.servo.transport_delay_s = d * 1e-3;
    } else if (arg == "--no-auto-command") {
      config.auto_command = false;
    } else if (arg == "--seal") {
      config.seal_messages = true;
    } else if (arg == "--arm" || arg == "--daemon-config") {
      const char* v = value();
      try {
        if (arg == "--arm") {
          arm = laprob::daemon::load_arm_description(v);
        } else {
          arm = laprob::daemon::load_config(v).mechanism;
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "laprob_iiwa_sim: %s\n", e.what());
        return 2;
      }
    } else if (arg == "--duration") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0) bad(v);
      duration_s = d;
    } else if (arg == "--stats-every") {
      const char* v = value();
      if (!parse_double(v, &d) || d < 0.0) bad(v);
      stats_every_s = d;
    } else {
      std::fprintf(stderr, "laprob_iiwa_sim: unknown option '%s' (see --help)\n", arg.c_str());
      return 2;
    }
  }
  if (!laprob::fri::parse_ipv4(client_address, &config.client.address)) {
    std::fprintf(stderr, "laprob_iiwa_sim: not an IPv4 address: '%s'\n", client_address.c_str());
    return 2;
  }

  if (arm) {
    try {
      config = laprob::iiwa_sim::with_arm(config, *arm);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "laprob_iiwa_sim: %s\n", e.what());
      return 2;
    }
    std::fprintf(stderr, "laprob_iiwa_sim: arm %s: %d joints, gravity %s\n", arm->name.c_str(), config.joint_count,
                 config.gravity_modelled ? "modelled (iiwa 7 R800)" : "not modelled (torques: external only)");
  }

  std::string error;
  auto transport = laprob::fri::UdpTransport::open(udp, &error);
  if (!transport) {
    std::fprintf(stderr, "laprob_iiwa_sim: %s\n", error.c_str());
    return 1;
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::int64_t start = monotonic_ns();
  Simulator sim(config, transport.get(), start);
  sim.open_session();
  std::fprintf(stderr, "laprob_iiwa_sim: %s -> client %s, send period %d ms, multiplier %d\n",
               laprob::fri::to_string(transport->local()).c_str(),
               laprob::fri::to_string(config.client).c_str(), config.send_period_ms,
               config.receive_multiplier);

  std::int64_t next_stats = start + static_cast<std::int64_t>(stats_every_s * 1e9);
  const std::int64_t end =
      duration_s > 0.0 ? start + static_cast<std::int64_t>(duration_s * 1e9) : INT64_MAX;
  while (!g_stop.load()) {
    std::int64_t now = monotonic_ns();
    if (now >= end) {
      break;
    }
    const std::int64_t wake = std::min(sim.next_event_ns(), end);
    if (wake > now) {
      laprob::fri::wait_readable(transport->poll_fd(), wake - now);
      now = monotonic_ns();
    }
    sim.step(now);
    if (stats_every_s > 0.0 && now >= next_stats) {
      print_stats(sim, 1e-9 * static_cast<double>(now - start));
      next_stats += static_cast<std::int64_t>(stats_every_s * 1e9);
    }
  }
  sim.close_session();
  sim.step(sim.next_send_ns());
  print_stats(sim, 1e-9 * static_cast<double>(monotonic_ns() - start));
  return 0;
}
