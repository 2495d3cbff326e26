// laprob_fri_bench: cost of the FRI client cycle, and a loopback round trip against the simulator.
//
//   1. Per message, in one thread: decode of a 7-joint monitoring message, the command guard,
//      encode of the command; then the whole Client::update over an in-memory pipe (with the
//      session / statistics bookkeeping), each timed per call (median, p99).
//   2. Real UDP on 127.0.0.1 (ephemeral ports): the simulator thread sends every 1 ms, the
//      client thread answers each message at once; N cycles in COMMANDING_ACTIVE. Reported: the
//      simulator's send -> answer arrival time (median, p99, max), the share of answers in time
//      (before the next message), the client's receive -> answer time.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "laprob/fri/client.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/fri/command_guard.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"

namespace {

using namespace laprob;

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::ceil(q * static_cast<double>(v.size())) - 1.0));
  return v[i];
}

fri::MonitoringMessage active_message(std::uint32_t sequence) {
  const iiwa7::Joints q = iiwa_sim::default_start_pose_rad();
  fri::MonitoringMessage m;
  m.header = {fri::kMonitoringMessageId, sequence, sequence - 1};
  fri::RobotInfo ri;
  ri.number_of_joints = 7;
  ri.safety_state = fri::SafetyState::kNormalOperation;
  ri.drive_state_count = 7;
  ri.drive_state.fill(fri::DriveState::kActive);
  ri.operation_mode = fri::OperationMode::kAutomaticMode;
  ri.control_mode = fri::ControlMode::kPosition;
  m.robot_info = ri;
  fri::MonitorData md;
  md.measured_joint_position = fri::to_joint_values(q);
  md.measured_torque = fri::to_joint_values(q * 10.0);
  md.commanded_joint_position = fri::to_joint_values(q);
  md.commanded_torque = fri::to_joint_values(q * 10.0);
  md.external_torque = fri::to_joint_values(q * 0.1);
  md.timestamp = fri::TimeStamp{1700000000u, 123456789u};
  m.monitor_data = md;
  fri::ConnectionInfo ci;
  ci.session_state = fri::SessionState::kCommandingActive;
  ci.quality = fri::ConnectionQuality::kExcellent;
  ci.send_period_ms = 1;
  ci.receive_multiplier = 1;
  m.connection_info = ci;
  fri::IpoData ipo;
  ipo.joint_position = fri::to_joint_values(q);
  ipo.client_command_mode = fri::ClientCommandMode::kPosition;
  ipo.overlay_type = fri::OverlayType::kJoint;
  ipo.tracking_performance = 1.0;
  m.ipo_data = ipo;
  return m;
}

void bench_cycle(int n) {
  std::printf("== client cycle cost, %d messages ==\n", n);
  std::uint8_t mon_bytes[fri::kMaxDatagramBytes];
  const fri::MonitoringMessage mon = active_message(1000);
  const fri::EncodeResult enc = fri::encode(mon, mon_bytes, sizeof mon_bytes);
  std::printf("monitoring message: %zu bytes\n", enc.size);

  fri::GuardConfig gc;
  fri::CommandGuard guard(gc);
  guard.seed(iiwa_sim::default_start_pose_rad());
  fri::MonitoringMessage decoded;
  fri::CommandMessage cmd;
  cmd.header.message_identifier = fri::kCommandMessageId;
  cmd.command_data = fri::CommandData{};
  std::uint8_t cmd_bytes[fri::kMaxDatagramBytes];
  std::size_t cmd_size = 0;
  volatile double sink = 0.0;

  // Each stage in a batch (mean ns per message).
  auto batch = [&](const char* name, auto&& body) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      body(i);
    }
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("  %-34s %8.1f ns/message (mean)\n", name,
                std::chrono::duration<double, std::nano>(t1 - t0).count() / n);
  };
  batch("decode monitoring", [&](int) {
    (void)fri::decode(mon_bytes, enc.size, &decoded);
    sink = sink + decoded.header.sequence_counter;
  });
  batch("guard (pos + vel + acc + braking)", [&](int i) {
    const iiwa7::Joints target =
        iiwa_sim::default_start_pose_rad() + iiwa7::Joints::Constant(1e-3 * std::sin(1e-3 * i));
    fri::GuardReport report;
    sink = sink + guard.step(&target, 1e-3, &report)[0];
  });
  batch("encode command", [&](int i) {
    cmd.header.sequence_counter = static_cast<std::uint32_t>(i);
    cmd.command_data->joint_position = fri::to_joint_values(guard.last_rad());
    cmd_size = fri::encode(cmd, cmd_bytes, sizeof cmd_bytes).size;
  });
  std::printf("command message: %zu bytes\n", cmd_size);

  std::vector<double> per_call;
  per_call.reserve(static_cast<std::size_t>(n));
  batch("decode + guard + encode", [&](int i) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)fri::decode(mon_bytes, enc.size, &decoded);
    const iiwa7::Joints target =
        iiwa_sim::default_start_pose_rad() + iiwa7::Joints::Constant(1e-3 * std::sin(1e-3 * i));
    fri::GuardReport report;
    cmd.header.sequence_counter = static_cast<std::uint32_t>(i);
    cmd.header.reflected_sequence_counter = decoded.header.sequence_counter;
    cmd.command_data->joint_position = fri::to_joint_values(guard.step(&target, 1e-3, &report));
    cmd_size = fri::encode(cmd, cmd_bytes, sizeof cmd_bytes).size;
    const auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  });
  std::printf("  decode + guard + encode, timed per call: median %.1f ns, p99 %.1f ns\n",
              quantile(per_call, 0.5), quantile(per_call, 0.99));

  // The whole client cycle over an in-memory pipe.
  fri::MemoryPipe pipe(8, 2048);
  fri::ClientConfig cc;
  fri::Client client(cc, &pipe.a());
  std::vector<double> update_ns;
  update_ns.reserve(static_cast<std::size_t>(n));
  fri::Command command;
  std::uint8_t tmp[2048];
  std::size_t tmp_size = 0;
  for (int i = 0; i < n; ++i) {
    fri::MonitoringMessage m = mon;
    m.header.sequence_counter = static_cast<std::uint32_t>(i + 1);
    const fri::EncodeResult e = fri::encode(m, mon_bytes, sizeof mon_bytes);
    pipe.b().send(mon_bytes, e.size, pipe.a().local());
    command.joint_position_rad =
        iiwa_sim::default_start_pose_rad() + iiwa7::Joints::Constant(1e-3 * std::sin(1e-3 * i));
    const auto t0 = std::chrono::steady_clock::now();
    (void)client.update(command, i * 1'000'000LL);
    const auto t1 = std::chrono::steady_clock::now();
    update_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    fri::Endpoint from;
    while (pipe.b().receive(tmp, sizeof tmp, &tmp_size, &from) == fri::ReceiveStatus::kDatagram) {
    }
  }
  double mean = 0.0;
  for (double v : update_ns) {
    mean += v;
  }
  mean /= static_cast<double>(update_ns.size());
  std::printf("  Client::update (pipe, all bookkeeping): mean %.1f ns, median %.1f ns, p99 %.1f ns"
              " (%llu answers, %llu guard-limited)\n",
              mean, quantile(update_ns, 0.5), quantile(update_ns, 0.99),
              static_cast<unsigned long long>(client.statistics().answers),
              static_cast<unsigned long long>(client.guard_counters().limited));
  (void)sink;
}

int bench_loopback(int cycles) {
  std::printf("== loopback round trip, 1 ms send period, real UDP on 127.0.0.1 ==\n");
  std::string error;
  fri::UdpConfig client_udp;
  client_udp.bind_address = "127.0.0.1";
  client_udp.bind_port = 0;
  auto client_transport = fri::UdpTransport::open(client_udp, &error);
  fri::UdpConfig sim_udp = client_udp;
  auto sim_transport = fri::UdpTransport::open(sim_udp, &error);
  if (!client_transport || !sim_transport) {
    std::fprintf(stderr, "laprob_fri_bench: %s\n", error.c_str());
    return 1;
  }
  iiwa_sim::Config sc;
  sc.client = client_transport->local();
  sc.send_period_ms = 1;
  sc.auto_command = true;
  std::atomic<bool> stop{false};

  std::thread sim_thread([&] {
    iiwa_sim::Simulator sim(sc, sim_transport.get(), monotonic_ns());
    sim.open_session();
    while (!stop.load()) {
      std::int64_t now = monotonic_ns();
      const std::int64_t wake = sim.next_event_ns();
      if (wake > now) {
        fri::wait_readable(sim_transport->poll_fd(), wake - now);
        now = monotonic_ns();
      }
      sim.step(now);
    }
    const auto& st = sim.statistics();
    // Printed here, where the simulator lives.
    const double share = st.answer_slots != 0 ? static_cast<double>(st.answers_in_time) /
                                                    static_cast<double>(st.answer_slots)
                                              : 0.0;
    std::printf("  simulator: %llu messages sent, %llu answer slots, in time %.5f (missing %llu, "
                "late %llu), final %s / %s\n",
                static_cast<unsigned long long>(st.monitoring_sent),
                static_cast<unsigned long long>(st.answer_slots), share,
                static_cast<unsigned long long>(st.answers_missing),
                static_cast<unsigned long long>(st.answers_late),
                fri::to_string(sim.state().session), fri::to_string(sim.state().quality));
    std::printf("  send -> answer arrival (round trip): median %.1f us, p99 %.1f us, max %.1f us,"
                " mean %.1f us\n",
                1e-3 * static_cast<double>(st.answer_latency.quantile_ns(0.5)),
                1e-3 * static_cast<double>(st.answer_latency.quantile_ns(0.99)),
                1e-3 * static_cast<double>(st.answer_latency.max_ns()),
                1e-3 * st.answer_latency.mean_ns());
    std::printf("  commanding starts %llu, aborts %llu, safety stops %llu, overruns %llu\n",
                static_cast<unsigned long long>(st.commanding_starts),
                static_cast<unsigned long long>(st.commanding_aborts),
                static_cast<unsigned long long>(st.safety_stops),
                static_cast<unsigned long long>(st.send_overruns));
  });

  fri::ClientConfig cc;
  cc.robot_address = fri::kLoopbackAddress;
  fri::Client client(cc, client_transport.get());
  fri::Command command;
  int active_cycles = 0;
  const std::int64_t give_up = monotonic_ns() + 30'000'000'000LL;
  std::vector<double> rx_to_tx;
  rx_to_tx.reserve(static_cast<std::size_t>(cycles));
  while (active_cycles < cycles && monotonic_ns() < give_up) {
    if (!fri::wait_readable(client.poll_fd(), 100'000'000)) {
      continue;
    }
    const std::int64_t rx = monotonic_ns();
    if (client.receive(rx) != fri::RxResult::kNewMessage) {
      continue;
    }
    if (client.commanding()) {
      command.joint_position_rad = client.last_command_rad();
    }
    client.answer(command, monotonic_ns());
    const std::int64_t tx = monotonic_ns();
    if (client.commanding()) {
      ++active_cycles;
      rx_to_tx.push_back(static_cast<double>(tx - rx));
    }
  }
  stop.store(true);
  sim_thread.join();
  const auto& cs = client.statistics();
  std::printf("  client: %d cycles in COMMANDING_ACTIVE, %llu answers, %llu lost (sequence gaps), "
              "%llu timeouts, %llu quality drops\n",
              active_cycles, static_cast<unsigned long long>(cs.answers),
              static_cast<unsigned long long>(cs.lost),
              static_cast<unsigned long long>(cs.count(fri::LinkEvent::kTimeout)),
              static_cast<unsigned long long>(cs.count(fri::LinkEvent::kQualityBelowGood)));
  std::printf("  client receive -> answer sent: median %.1f us, p99 %.1f us\n",
              1e-3 * quantile(rx_to_tx, 0.5), 1e-3 * quantile(rx_to_tx, 0.99));
  return active_cycles == cycles ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  int messages = 200000;
  int cycles = 5000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "laprob_fri_bench [--messages N (200000)] [--cycles N (5000)] [--no-loopback]\n"
          "Client cycle cost (decode + guard + encode, Client::update) and a 1 ms loopback round\n"
          "trip against laprob_iiwa_sim's simulator over real UDP on 127.0.0.1.\n");
      return 0;
    } else if (arg == "--messages" && i + 1 < argc) {
      messages = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--cycles" && i + 1 < argc) {
      cycles = std::max(0, std::atoi(argv[++i]));
    } else if (arg == "--no-loopback") {
      cycles = 0;
    } else {
      std::fprintf(stderr, "laprob_fri_bench: unknown option '%s'\n", arg.c_str());
      return 2;
    }
  }
  bench_cycle(messages);
  return cycles > 0 ? bench_loopback(cycles) : 0;
}
