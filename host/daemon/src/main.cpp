/// laprobd: the host daemon. A thin real-time shell around laprob::daemon::Core:
///   one 1 kHz loop on CLOCK_MONOTONIC absolute deadlines (clock_nanosleep TIMER_ABSTIME), phase
///   locked to the robot's FRI monitoring messages once they flow (deadline 200 us ahead of them), optional
///   SCHED_FIFO + mlockall (warned and skipped when not permitted), the master UDP receiver, the
///   FRI UDP socket, the CAN transport, LCM telemetry, SIGINT/SIGTERM -> orderly stop.
///
///   laprobd --config config/sim.yaml [--duration-s T] [--lcm-url URL] [--can SPEC] [--ik exact|vlri]
///           [--master-key-file KEY]
///
/// The master link is authenticated (HMAC-SHA-512-256, master.key_file or --master-key-file) unless
/// the configuration says master.authentication: none, which is logged as a warning at start.
///
/// Exit status: 0 normal end (no fault latched); 1 a fault was latched during the run; 2 bad
/// arguments or configuration; 3 a transport or LCM could not be opened.
#include <fmt/format.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "laprob/can/transport.hpp"
#include "laprob/config/reader.hpp"
#include "laprob/daemon/config.hpp"
#include "laprob/daemon/core.hpp"
#include "laprob/daemon/loop_timing.hpp"
#include "laprob/daemon/master_link_stats.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/telemetry/publisher.hpp"

namespace {

std::atomic<int> g_signal{0};

void on_signal(int signo) { g_signal.store(signo); }

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void sleep_until(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (g_signal.load() != 0) return;
  }
}

void go_realtime(const laprob::daemon::LoopConfig& loop) {
  if (!loop.realtime) {
    spdlog::info("real time: off (loop.realtime: false)");
    return;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    spdlog::warn("mlockall failed ({}): running with pageable memory", std::strerror(errno));
  }
  sched_param p{};
  p.sched_priority = loop.priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    spdlog::warn("SCHED_FIFO priority {} not permitted ({}): running under SCHED_OTHER", loop.priority,
                 std::strerror(errno));
  } else {
    spdlog::info("real time: SCHED_FIFO priority {}", loop.priority);
  }
}

/// Quantiles of microsecond samples (fixed histogram, 1 us bins to 20 ms).
struct UsHistogram {
  std::vector<std::uint64_t> bins = std::vector<std::uint64_t>(20001, 0);
  std::uint64_t n = 0;
  double sum = 0.0;
  void add(double us) {
    ++bins[static_cast<std::size_t>(std::clamp(us, 0.0, 20000.0))];
    ++n;
    sum += us;
  }
  double quantile(double q) const {
    if (n == 0) return 0.0;
    const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
    std::uint64_t acc = 0;
    for (std::size_t b = 0; b < bins.size(); ++b) {
      acc += bins[b];
      if (acc >= target) return static_cast<double>(b + 1);
    }
    return 20000.0;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace laprob;
  CLI::App app{"laprobd: the laprob host daemon (1 kHz: master -> teleop -> instrument IK -> arm (FRI) + wrist (CAN))"};
  std::string config_path = "config/sim.yaml";
  double duration_s = 0.0;
  std::string lcm_url;
  std::string can_spec;
  std::string ik;
  int arm_port = 0;
  int master_port = 0;
  std::string master_key_file;
  bool no_realtime = false;
  app.add_option("--config", config_path, "the robot's YAML configuration")->capture_default_str();
  app.add_option("--duration-s", duration_s, "stop after this many seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--lcm-url", lcm_url, "telemetry LCM URL (overrides telemetry.url), e.g. file://run.lcmlog?mode=w");
  app.add_option("--can", can_spec, "wrist CAN bus (overrides wrist.can), e.g. local:bus0");
  app.add_option("--ik", ik, "instrument IK (overrides instrument.ik)")->check(CLI::IsMember({"exact", "vlri"}));
  app.add_option("--arm-port", arm_port, "FRI client UDP port (overrides arm.port)")->check(CLI::Range(1, 65535));
  app.add_option("--master-port", master_port, "master UDP port on the master.bind address")->check(CLI::Range(1, 65535));
  app.add_option("--master-key-file", master_key_file, "master-link key (overrides master.key_file; mode 0600)");
  app.add_flag("--no-realtime", no_realtime, "do not try SCHED_FIFO / mlockall");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  daemon::Config cfg;
  try {
    cfg = daemon::load_config(config_path);
  } catch (const config::Error& e) {
    spdlog::error("configuration: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("configuration {}: {}", config_path, e.what());
    return 2;
  }
  if (!lcm_url.empty()) cfg.telemetry.url = lcm_url;
  if (!can_spec.empty()) cfg.wrist.can = can_spec;
  if (!ik.empty()) cfg.instrument.ik = ik == "vlri" ? daemon::IkMode::kVlri : daemon::IkMode::kExact;
  if (arm_port != 0) cfg.arm.port = static_cast<std::uint16_t>(arm_port);
  if (master_port != 0) cfg.master.bind.port = static_cast<std::uint16_t>(master_port);
  if (!master_key_file.empty()) {
    if (cfg.master.auth.kind == teleop::wire::AuthKind::kNone) {
      spdlog::error("--master-key-file {}: {} says master.authentication: none", master_key_file, cfg.source);
      return 2;
    }
    cfg.master.auth.key_file = master_key_file;
  }
  // The key is read (and its file's mode checked) before anything is opened.
  std::unique_ptr<teleop::wire::Authenticator> master_auth;
  {
    std::string auth_error;
    if (!teleop::make_authenticator(cfg.master.auth, master_auth, auth_error)) {
      spdlog::error("master link ({}): {}", cfg.source, auth_error);
      return 2;
    }
  }
  if (!master_auth) {
    spdlog::warn("master link authentication is OFF (master.authentication: none in {}): any local process can "
                 "send master datagrams to {} and move the robot; set master.authentication: hmac-sha512-256 "
                 "and master.key_file",
                 cfg.source, teleop::to_string(cfg.master.bind));
  }
  if (no_realtime) cfg.loop.realtime = false;

  spdlog::info("config {}: FRI {}:{}, wrist {} node {}, master {} ({}{}), IK {}, telemetry {}", cfg.source,
               cfg.arm.bind_address, cfg.arm.port, cfg.wrist.can, int{cfg.wrist.link.node_id},
               teleop::to_string(cfg.master.bind), teleop::auth_kind_name(cfg.master.auth.kind),
               master_auth ? ", key " + cfg.master.auth.key_file : std::string(),
               daemon::to_string(cfg.instrument.ik), cfg.telemetry.url);
  spdlog::info("driving mechanism: {}", cfg.mechanism ? fmt::format("{} ({}, {} joints)", cfg.mechanism->name,
                                                                    arms::to_string(cfg.mechanism->kind),
                                                                    cfg.mechanism->joint_count)
                                                      : std::string("iiwa7_closed_form (built-in R800)"));

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::string error;
  fri::UdpConfig udp_cfg;
  udp_cfg.bind_address = cfg.arm.bind_address;
  udp_cfg.bind_port = cfg.arm.port;
  std::unique_ptr<fri::UdpTransport> arm = fri::UdpTransport::open(udp_cfg, &error);
  if (!arm) {
    spdlog::error("FRI socket {}:{}: {}", cfg.arm.bind_address, cfg.arm.port, error);
    return 3;
  }
  can::OpenResult bus = can::open(cfg.wrist.can);
  if (!bus) {
    spdlog::error("CAN {}: {}", cfg.wrist.can, bus.error);
    return 3;
  }
  std::unique_ptr<teleop::MasterReceiver> master_receiver;
  try {
    master_receiver = std::make_unique<teleop::MasterReceiver>(cfg.master, master_auth.get());  // draws the nonce
  } catch (const std::exception& e) {
    spdlog::error("master link: {}", e.what());
    return 3;
  }
  teleop::MasterReceiver& master = *master_receiver;
  if (!master.open()) {
    spdlog::error("master socket {}: {}", teleop::to_string(cfg.master.bind), master.error());
    return 3;
  }
  spdlog::info("master link session nonce {:016x} (master datagrams must carry it; the console learns it from the status)",
               master.session());
  std::unique_ptr<telemetry::Publisher> tlm;
  try {
    tlm = std::make_unique<telemetry::Publisher>(cfg.telemetry);
  } catch (const std::exception& e) {
    spdlog::error("telemetry {}: {}", cfg.telemetry.url, e.what());
    return 3;
  }
  std::unique_ptr<daemon::Core> core;
  try {
    core = std::make_unique<daemon::Core>(cfg, *arm, *bus.transport);
  } catch (const std::exception& e) {
    spdlog::error("daemon: {}", e.what());
    return 2;
  }
  go_realtime(cfg.loop);

  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(cfg.loop.period_s * 1e9));
  const auto window = static_cast<std::size_t>(std::llround(cfg.loop.stats_window_s / cfg.loop.period_s));
  daemon::LoopTiming timing(window, cfg.loop.period_s);
  daemon::Output out;
  out.events.reserve(64);
  UsHistogram latency;  // master sample (sender's CLOCK_MONOTONIC) -> FRI command and CAN setpoint sent
  double tip_sq = 0.0, tip_max = 0.0, model_max = 0.0, rcm_max = 0.0, force_max = 0.0;
  std::uint64_t n_follow = 0;
  bool any_fault = false;
  std::string first_fault;

  const std::int64_t start_ns = monotonic_ns();
  const double cpu0 = thread_cpu_s();
  double cpu_window0 = cpu0;
  std::int64_t deadline = start_ns + period_ns;
  const std::int64_t send_period_ns = static_cast<std::int64_t>(cfg.arm.send_period_ms) * 1000000LL;
  std::int64_t last_msg_ns = 0;
  std::int64_t stop_ns = 0;
  std::uint64_t last_master_seq = 0;
  bool have_master_seq = false;
  bool enable_sent = false;
  std::uint64_t cycle = 0;
  for (;; ++cycle) {
    sleep_until(deadline);
    // Phase lock to the robot: the FRI client must answer each monitoring message within its send
    // period, so once messages flow the cycle starts when one arrives (waiting at most 0.9 period
    // past the deadline), and the deadline is steered to lead the messages by kLeadNs.
    bool synced = false;
    std::int64_t msg_ns = 0;
    // With a send period above the loop's, wait only in the cycle the next message is due in.
    const bool due = last_msg_ns == 0 || last_msg_ns + send_period_ns - deadline < period_ns;
    if (due && core->fri_client().has_message() && !core->fri_client().timed_out() && arm->poll_fd() >= 0) {
      const std::int64_t limit = deadline + period_ns * 9 / 10;
      const std::int64_t now0 = monotonic_ns();
      if (fri::wait_readable(arm->poll_fd(), std::max<std::int64_t>(0, limit - now0))) {
        msg_ns = monotonic_ns();
        last_msg_ns = msg_ns;
        synced = true;
      }
    }
    const std::int64_t wake = monotonic_ns();
    const bool stopping = stop_ns != 0;
    if (!stopping) {
      const int sig = g_signal.load();
      if (sig != 0 || (duration_s > 0.0 && static_cast<double>(wake - start_ns) * 1e-9 >= duration_s)) {
        stop_ns = wake;
        spdlog::info("stopping ({}): hold, wrist disabled, FRI stops commanding",
                     sig != 0 ? strsignal(sig) : "duration reached");
      }
    }
    master.poll(static_cast<double>(wake) * 1e-9);
    daemon::Input in;
    in.now_ns = wake;
    in.master = master.latest();
    in.master_fresh = in.master && (!have_master_seq || in.master->sequence != last_master_seq);
    if (in.master) {
      last_master_seq = in.master->sequence;
      have_master_seq = true;
    }
    if (stop_ns != 0) {
      in.request = daemon::Request::kDisable;
    } else if (!enable_sent && cfg.state_machine.auto_enable) {
      in.request = daemon::Request::kEnable;
      enable_sent = true;
    }
    core->update(in, out);
    const std::int64_t sent = monotonic_ns();
    if (in.master_fresh && out.arm_commanded) {
      latency.add(static_cast<double>(sent - static_cast<std::int64_t>(in.master->sender_time_ns)) * 1e-3);
    }

    for (lcmt_event& e : out.events) {
      const bool bad = e.severity >= lcmt_event::SEVERITY_ERROR;
      if (e.kind == lcmt_event::KIND_TRANSITION) {
        spdlog::log(bad ? spdlog::level::err : spdlog::level::info, "[{}] {} -> {}: {}", e.source, e.from_state_name,
                    e.to_state_name, e.reason);
      } else {
        spdlog::log(bad ? spdlog::level::err : (e.severity == lcmt_event::SEVERITY_WARNING ? spdlog::level::warn
                                                                                             : spdlog::level::info),
                    "[{}] {}", e.source, e.reason);
      }
      if (e.kind == lcmt_event::KIND_FAULT && !any_fault) {
        any_fault = true;
        first_fault = e.reason;
      }
      tlm->publish(e);
    }
    tlm->publish(out.robot_state);
    tlm->publish(out.wrench);
    tlm->publish(out.master);
    daemon::fill_master_link_stats(master.decoder_state(), master.auth_kind(), out.link_stats);
    out.link_stats.master_last_seq = in.master ? in.master->sequence : 0;
    out.link_stats.master_age_s = in.master ? static_cast<double>(wake) * 1e-9 - in.master->rx_time_s : -1.0;
    tlm->publish(out.link_stats);
    // Also to a console without this session's nonce yet (hello_peer): how it learns it.
    if (master.has_status_peer() && cycle % 10 == 0) master.send_status(out.status, static_cast<std::uint64_t>(wake));

    if (out.state == daemon::DaemonState::kFollowing) {
      ++n_follow;
      tip_sq += out.tip_error_m * out.tip_error_m;
      tip_max = std::max(tip_max, out.tip_error_m);
      model_max = std::max(model_max, out.tip_model_error_m);
      rcm_max = std::max(rcm_max, out.rcm_error_m);
      if (out.wrench.wrist_force_valid) {
        force_max = std::max(force_max, std::hypot(out.wrench.wrist_tip_force_N[0], out.wrench.wrist_tip_force_N[1],
                                                   out.wrench.wrist_tip_force_N[2]));
      }
    }

    const std::int64_t end = monotonic_ns();
    if (timing.record(wake, deadline, end)) {
      const daemon::PeriodStats& w = timing.window();
      lcmt_loop_stats ls{};
      ls.utime = end / 1000;
      ls.period_nominal_s = cfg.loop.period_s;
      ls.period_mean_s = w.mean_s;
      ls.period_std_s = w.std_s;
      ls.period_min_s = w.min_s;
      ls.period_max_s = w.max_s;
      ls.period_p99_s = w.p99_s;
      ls.compute_mean_s = w.compute_mean_s;
      ls.compute_max_s = w.compute_max_s;
      ls.window_cycles = static_cast<std::int64_t>(w.cycles);
      ls.cycles = static_cast<std::int64_t>(timing.cycles());
      ls.overruns = static_cast<std::int64_t>(timing.overruns());
      const double cpu = thread_cpu_s();
      ls.cpu_use = (cpu - cpu_window0) / (static_cast<double>(w.cycles) * cfg.loop.period_s);
      cpu_window0 = cpu;
      const telemetry::PublisherTotals t = tlm->totals();
      ls.telemetry_sent = static_cast<std::int64_t>(t.published);
      ls.telemetry_dropped = static_cast<std::int64_t>(t.dropped);
      ls.telemetry_failures = static_cast<std::int64_t>(t.failures);
      ls.telemetry_cost_max_s = tlm->take_cost_max_s();
      tlm->publish(ls);
    }
    if (stop_ns != 0 && ((out.safe && wake - stop_ns > 50 * period_ns) || wake - stop_ns > 1000 * period_ns)) break;
    deadline += period_ns;
    if (synced) {
      constexpr std::int64_t kLeadNs = 200000;
      constexpr std::int64_t kMaxStepNs = 50000;
      const std::int64_t phase_error_ns = msg_ns - (deadline - period_ns) - kLeadNs;
      deadline += std::clamp<std::int64_t>(phase_error_ns / 4, -kMaxStepNs, kMaxStepNs);
    }
    const std::int64_t now = monotonic_ns();
    if (now > deadline + 10 * period_ns) deadline = now;  // far behind (stall): do not burst
  }

  const double wall_s = static_cast<double>(monotonic_ns() - start_ns) * 1e-9;
  const double cpu_pct = 100.0 * (thread_cpu_s() - cpu0) / wall_s;
  if (!tlm->flush(std::chrono::milliseconds(2000))) spdlog::warn("telemetry: flush timed out");
  const telemetry::PublisherTotals t = tlm->totals();
  tlm.reset();  // closes the log file

  {
    lcmt_link_stats ms{};
    daemon::fill_master_link_stats(master.decoder_state(), master.auth_kind(), ms);
    spdlog::info("master link ({}): {} datagrams, {} accepted, {} refused: unauthenticated {}, auth failed {}, "
                 "replayed {}, out of order {}, out of window {}, sequence {}, source {}, wrong session {}, format {}",
                 teleop::auth_kind_name(master.auth_kind()), ms.master_rx, ms.master_accepted, ms.master_rejects,
                 ms.master_reject_unauthenticated, ms.master_reject_auth_failed, ms.master_reject_replayed,
                 ms.master_reject_out_of_order, ms.master_reject_out_of_window, ms.master_reject_sequence,
                 ms.master_reject_source, ms.master_reject_session, ms.master_reject_format);
  }
  const daemon::PeriodStats tot = timing.total();
  const daemon::CoreStats& cs = core->stats();
  const double rms = n_follow ? std::sqrt(tip_sq / static_cast<double>(n_follow)) : 0.0;
  fmt::print(
      "laprobd: summary tip_error_mm_rms={:.3f} tip_error_mm_max={:.3f} tip_model_error_mm_max={:.4f} "
      "rcm_error_mm_max={:.4f} overruns={} loop_p99_us={:.0f} loop_max_us={:.0f} loop_std_us={:.1f} "
      "compute_mean_us={:.1f} compute_max_us={:.0f} cpu_pct={:.1f} latency_master_to_cmd_us_mean={:.0f} "
      "latency_master_to_cmd_us_median={:.0f} latency_master_to_cmd_us_p99={:.0f} following_s={:.2f} ik={} ik_refused={} newton_mean={:.2f} "
      "wrist_force_max_N={:.3f} telemetry_sent={} telemetry_dropped={} final_state={} faults={}\n",
      rms * 1e3, tip_max * 1e3, model_max * 1e3, rcm_max * 1e3, timing.overruns(), tot.p99_s * 1e6, tot.max_s * 1e6,
      tot.std_s * 1e6, tot.compute_mean_s * 1e6, tot.compute_max_s * 1e6, cpu_pct, latency.mean(),
      latency.quantile(0.5), latency.quantile(0.99), static_cast<double>(n_follow) * cfg.loop.period_s, daemon::to_string(cfg.instrument.ik),
      cs.ik_refused, cs.following_cycles ? static_cast<double>(cs.newton_iterations) / static_cast<double>(cs.following_cycles) : 0.0,
      force_max, t.published, t.dropped, daemon::to_string(core->state()), any_fault ? "\"" + first_fault + "\"" : "none");
  std::fflush(stdout);
  return any_fault ? 1 : 0;
}
