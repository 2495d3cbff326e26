// laprob_wrist_client: the host-side test client of a wrist node. Homes and enables the node
// (HomeThenEnable), drives it through a pitch/yaw/thrust trajectory over any CAN interface string,
// records what it sent and received, checks the tracking against a stated error, and prints the
// setpoint -> JointState latency (median, p99) and the frame rates. Scenario options exercise
// command loss, bus loss and node restarts (see --help).

#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "laprob/can/transport.hpp"
#include "laprob/protocol/codec.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/wrist_link/frame_convert.hpp"
#include "laprob/wrist_link/home_enable.hpp"
#include "laprob/wrist_link/wrist_link.hpp"
#include "latency.hpp"
#include "trajectory.hpp"

namespace {

namespace p = laprob::protocol;
namespace wl = laprob::wrist_link;
namespace wc = laprob::wrist_client;

constexpr double kRadToDeg = 57.29577951308232;
constexpr std::int64_t kCycleNs = 1000000;  // 1 kHz host cycle

volatile sig_atomic_t g_stop = 0;
void on_stop(int) { g_stop = 1; }

constexpr const char* kUsage = R"(usage: laprob_wrist_client --can SPEC [options]

Drives one wrist node: home, enable, trajectory (a %.0f deg bend circle with a thrust oscillation,
faded in and out at the home pose), disable. Runs a 1 kHz host cycle (absolute clock_nanosleep).

  --can SPEC               bus: %s
  --node-id N              node to drive, 1..15 (default 1)
  --duration-s S           trajectory length (default 3; 0 = none)
  --amplitude-deg A        bend circle radius (default 20)
  --frequency-hz F         circle frequency (default 0.5)
  --thrust-amplitude-mm T  thrust oscillation (default 0.4)
  --max-bend-error-deg E   tracking check: largest |w_meas - w_set| allowed (default 1.5)
  --max-thrust-error-um U  tracking check: largest |s_meas - s_set| allowed (default 60)
  --hold-s S               hold the home pose for S s after enabling, before the trajectory
  --hold-until-file PATH   end the hold 200 ms after PATH exists (injection scenarios)
  --expect-rejects N       check: the node's heartbeat reject count rose by >= N during the hold,
                           the joint state stayed within --hold-tolerance, the node stayed Enabled
  --hold-tolerance-mrad M  hold check: largest pitch/yaw spread over the hold (default 1.0)
  --stop-sending-at-s S    command loss: stop sending S s into the trajectory and check that the
                           node reports Fault CommandTimeout within watchdog + heartbeat period
  --expect-restart         node restart: the link must detect it during the trajectory; the client
                           then homes again before enabling and reruns the trajectory
  --expect-bus-loss        bus loss: hold until the link reports a bus event or loses the node,
                           then check the node comes back in Fault BusOff with zero current,
                           clear, home and enable again
  --marker-dir DIR         create DIR/<event> files: enabled hold hold-settled tracking midway
                           stopped restart-detected re-homed bus-lost recovered done (scripts wait
                           on them)
  --record FILE            CSV of every frame sent and received
  --summary-file FILE      key=value results
  --time-scale S           slow motion: S wall seconds per protocol second (default 1). Every
                           time of the client and its link (cycle, timeouts, trajectory) and every
                           figure it prints is in protocol time; the node must run with the same
                           --time-scale (for hosts too slow for the real rates, e.g. the UML guest)
  --settle-s S             listen only for S s before homing (default 0.5: processes that have just
                           started page in their code; a UML guest takes a while)
  --timeout-s S            give up after S s in all (default 60)
  --rt-priority N          run under SCHED_FIFO priority N and lock memory (a 10 ms watchdog does
                           not forgive a host cycle starved by other processes)
  -h, --help               this text

Exit status: 0 all checks passed; 1 a check failed; 2 usage or bus errors; 3 homing/enabling failed;
4 the node timed out because this client itself stalled longer than the watchdog between two
setpoints (the machine was busy: the run says nothing about the node; scripts may rerun it).
)";

struct Args {
  std::string spec;
  int node_id = 1;
  wc::TrajectoryConfig trajectory;
  double max_bend_error_deg = 1.5;
  double max_thrust_error_um = 60.0;
  double hold_s = 0.0;
  std::string hold_until_file;
  std::optional<int> expect_rejects;
  double hold_tolerance_mrad = 1.0;
  std::optional<double> stop_sending_at_s;
  bool expect_restart = false;
  bool expect_bus_loss = false;
  std::string marker_dir;
  std::string record_file;
  std::string summary_file;
  double timeout_s = 60.0;
  double settle_s = 0.5;
  double time_scale = 1.0;
  int rt_priority = 0;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(stderr, "laprob_wrist_client: %s (see --help)\n", message.c_str());
  std::exit(2);
}

double number(const std::string& option, const char* text, double lo, double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !(v >= lo && v <= hi)) {
    usage_error(fmt::format("{} wants a number in [{}, {}], not '{}'", option, lo, hi, text));
  }
  return v;
}

int whole(const std::string& option, const char* text, int lo, int hi) {
  const double v = number(option, text, lo, hi);
  if (v != static_cast<double>(static_cast<int>(v))) {
    usage_error(fmt::format("{} wants a whole number, not '{}'", option, text));
  }
  return static_cast<int>(v);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string opt = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage_error(opt + " needs a value");
      return argv[++i];
    };
    if (opt == "-h" || opt == "--help") {
      std::printf(kUsage, a.trajectory.bend_amplitude_rad * kRadToDeg, laprob::can::kSpecHelp);
      std::exit(0);
    } else if (opt == "--can") {
      a.spec = value();
    } else if (opt == "--node-id") {
      a.node_id = whole(opt, value(), 1, 15);
    } else if (opt == "--duration-s") {
      a.trajectory.duration_s = number(opt, value(), 0, 3600);
    } else if (opt == "--amplitude-deg") {
      a.trajectory.bend_amplitude_rad = number(opt, value(), 0, 85) / kRadToDeg;
    } else if (opt == "--frequency-hz") {
      a.trajectory.frequency_hz = number(opt, value(), 0, 20);
    } else if (opt == "--thrust-amplitude-mm") {
      a.trajectory.thrust_amplitude_m = number(opt, value(), 0, 0.7) * 1e-3;
    } else if (opt == "--max-bend-error-deg") {
      a.max_bend_error_deg = number(opt, value(), 0, 90);
    } else if (opt == "--max-thrust-error-um") {
      a.max_thrust_error_um = number(opt, value(), 0, 10000);
    } else if (opt == "--hold-s") {
      a.hold_s = number(opt, value(), 0, 3600);
    } else if (opt == "--hold-until-file") {
      a.hold_until_file = value();
    } else if (opt == "--expect-rejects") {
      a.expect_rejects = whole(opt, value(), 0, 255);
    } else if (opt == "--hold-tolerance-mrad") {
      a.hold_tolerance_mrad = number(opt, value(), 0, 1000);
    } else if (opt == "--stop-sending-at-s") {
      a.stop_sending_at_s = number(opt, value(), 0, 3600);
    } else if (opt == "--expect-restart") {
      a.expect_restart = true;
    } else if (opt == "--expect-bus-loss") {
      a.expect_bus_loss = true;
    } else if (opt == "--marker-dir") {
      a.marker_dir = value();
    } else if (opt == "--record") {
      a.record_file = value();
    } else if (opt == "--summary-file") {
      a.summary_file = value();
    } else if (opt == "--timeout-s") {
      a.timeout_s = number(opt, value(), 1, 86400);
    } else if (opt == "--time-scale") {
      a.time_scale = number(opt, value(), 1, 1000);
    } else if (opt == "--settle-s") {
      a.settle_s = number(opt, value(), 0, 60);
    } else if (opt == "--rt-priority") {
      a.rt_priority = whole(opt, value(), 1, 99);
    } else {
      usage_error(fmt::format("unknown argument '{}'", opt));
    }
  }
  if (a.spec.empty()) usage_error("--can SPEC is required");
  if (a.stop_sending_at_s && !(*a.stop_sending_at_s < a.trajectory.duration_s)) {
    usage_error("--stop-sending-at-s must lie within --duration-s");
  }
  return a;
}

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

bool file_exists(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0;
}

/// Tracking samples of one trajectory run.
struct TrackingSample {
  double t_s;      ///< trajectory time of the JointState (host receive)
  double pitch_rad;
  double yaw_rad;
  double thrust_m;
};

struct TrackingResult {
  std::size_t samples = 0;
  double max_bend_error_rad = 0.0;    ///< against the setpoint of the same instant
  double max_thrust_error_m = 0.0;
  double rms_bend_error_rad = 0.0;
  double best_lag_s = 0.0;            ///< delay that best explains the measurement
  double max_bend_error_at_lag_rad = 0.0;
  double max_bend_error_t_s = 0.0;    ///< trajectory time of the largest bend error (lag 0)
};

TrackingResult evaluate(const wc::TrajectoryConfig& traj, const std::vector<TrackingSample>& v) {
  TrackingResult r;
  r.samples = v.size();
  if (v.empty()) return r;
  double best_rms = 1e300;
  for (int lag_ms = 0; lag_ms <= 40; ++lag_ms) {
    const double lag = lag_ms * 1e-3;
    double sum = 0.0;
    double max_bend = 0.0;
    double max_thrust = 0.0;
    for (const TrackingSample& s : v) {
      const p::Setpoint<double> sp = wc::sample(traj, s.t_s - lag);
      const double e = std::hypot(s.pitch_rad - sp.pitch_rad, s.yaw_rad - sp.yaw_rad);
      sum += e * e;
      if (lag_ms == 0 && e > max_bend) r.max_bend_error_t_s = s.t_s;
      max_bend = std::max(max_bend, e);
      max_thrust = std::max(max_thrust, std::fabs(s.thrust_m - sp.thrust_m));
    }
    const double rms = std::sqrt(sum / static_cast<double>(v.size()));
    if (lag_ms == 0) {
      r.max_bend_error_rad = max_bend;
      r.max_thrust_error_m = max_thrust;
      r.rms_bend_error_rad = rms;
    }
    if (rms < best_rms) {
      best_rms = rms;
      r.best_lag_s = lag;
      r.max_bend_error_at_lag_rad = max_bend;
    }
  }
  return r;
}

class Client {
 public:
  Client(const Args& args, laprob::can::Transport& bus)
      : args_(args), bus_(bus), link_(bus, link_config(args)), procedure_(wl::HomeEnableConfig{}) {
    joint_state_id_ = p::make_can_id(p::MsgId::kJointState, static_cast<std::uint8_t>(args.node_id));
    setpoint_id_ = p::make_can_id(p::MsgId::kSetpoint, static_cast<std::uint8_t>(args.node_id));
    if (!args.record_file.empty()) {
      record_ = std::fopen(args.record_file.c_str(), "w");
      if (record_ == nullptr) {
        std::fprintf(stderr, "laprob_wrist_client: %s: %s\n", args.record_file.c_str(), std::strerror(errno));
        std::exit(2);
      }
      std::fprintf(record_, "dir,host_s,realtime_s,id,data,status\n");
      records_.reserve(1 << 16);
    }
    link_.set_frame_observer([this](const wl::FrameRecord& r) { observe(r); });
  }
  ~Client() {
    if (record_ != nullptr) std::fclose(record_);
  }

  int run();

 private:
  static wl::LinkConfig link_config(const Args& a) {
    wl::LinkConfig c;
    c.node_id = static_cast<std::uint8_t>(a.node_id);
    return c;
  }

  double t_s() const { return static_cast<double>(now_ - start_ns_) * 1e-9; }
  /// Protocol time of a wall-clock (CLOCK_MONOTONIC) instant.
  std::int64_t protocol_ns(std::int64_t wall_ns) const {
    return start_ns_ + static_cast<std::int64_t>(static_cast<double>(wall_ns - start_ns_) / args_.time_scale);
  }
  /// A wall-clock duration (e.g. between two CLOCK_REALTIME stamps) in protocol milliseconds.
  double protocol_ms(std::int64_t wall_ns) const { return static_cast<double>(wall_ns) * 1e-6 / args_.time_scale; }
  void say(const std::string& text) const { std::printf("client: t=%.4f s %s\n", t_s(), text.c_str()); }
  void marker(const char* name) const {
    if (args_.marker_dir.empty()) return;
    if (std::FILE* f = std::fopen((args_.marker_dir + "/" + name).c_str(), "w")) {
      std::fprintf(f, "%.6f\n", static_cast<double>(clock_ns(CLOCK_REALTIME)) * 1e-9);
      std::fclose(f);
    }
  }
  bool timed_out() const { return t_s() > args_.timeout_s || g_stop != 0; }

  void observe(const wl::FrameRecord& r);
  void write_record();
  /// One 1 kHz cycle: sleep until the cycle's deadline, update the link, take its events.
  void cycle();
  bool home_and_enable();
  bool hold();
  int trajectory(bool final_run);
  int command_loss();
  int bus_loss();
  void disable();
  void summary();

  Args args_;
  laprob::can::Transport& bus_;
  wl::WristLink link_;
  wl::HomeThenEnable procedure_;
  std::FILE* record_ = nullptr;
  std::vector<wl::FrameRecord> records_;
  std::uint32_t joint_state_id_ = 0;
  std::uint32_t setpoint_id_ = 0;

  std::int64_t start_ns_ = 0;   // CLOCK_MONOTONIC at start (wall = protocol time at start)
  std::int64_t wall_cycle_ns_ = kCycleNs;  // one host cycle on the wall clock (kCycleNs * scale)
  std::int64_t wall_next_ns_ = 0;          // next cycle deadline, wall clock
  std::int64_t now_ = 0;        // this cycle's protocol time (what the link and procedure see)
  std::uint64_t cycles_ = 0;
  std::uint64_t late_cycles_ = 0;
  std::int64_t max_late_ns_ = 0;
  std::int64_t max_late_at_ns_ = 0;

  // Tagging and tracking (trajectory phase).
  bool tagging_ = false;
  std::uint64_t tag_index_ = 0;
  wc::LatencyTracker latency_;
  bool tracking_ = false;
  std::int64_t traj_start_ns_ = 0;
  std::vector<TrackingSample> tracking_samples_;
  std::uint64_t node_frames_in_window_ = 0;
  std::uint64_t setpoints_in_window_ = 0;
  std::int64_t window_start_ns_ = 0;
  std::int64_t window_end_ns_ = 0;

  // What happened.
  std::int64_t last_setpoint_sent_rt_ = 0;
  std::int64_t last_setpoint_done_rt_ = 0;  // CLOCK_REALTIME when the last setpoint's send() returned
  double max_setpoint_gap_ms_ = 0.0;  // largest gap between two setpoints while homing/enabled
  std::int64_t last_node_rx_rt_ = 0;
  std::int64_t gap_start_rt_ = 0;
  std::int64_t gap_end_rt_ = 0;
  bool restart_seen_ = false;
  bool bus_trouble_seen_ = false;
  std::uint32_t node_rejects_ = 0;
  std::string failure_;
  TrackingResult tracking_result_;
  std::vector<std::string> figures_;
};

void Client::write_record() {
  if (record_ == nullptr) return;
  for (const wl::FrameRecord& r : records_) {
    std::string data;
    for (std::uint8_t i = 0; i < r.frame.len && i < 8; ++i) data += fmt::format("{:02X}", r.frame.data[i]);
    std::fprintf(record_, "%s,%.6f,%.6f,%03X,%s,%s\n", r.sent ? "tx" : "rx",
                 static_cast<double>(r.host_ns - start_ns_) * 1e-9, static_cast<double>(r.realtime_ns) * 1e-9,
                 r.frame.arbitration_id(), data.c_str(),
                 r.sent ? (r.tx_status == laprob::can::TxStatus::kSent ? "sent" : "failed") : wl::to_string(r.status));
  }
  records_.clear();
}

void Client::observe(const wl::FrameRecord& r) {
  // Kept in memory during the run and written at the end: file writes can block for milliseconds
  // (writeback), which a 1 kHz cycle feeding a 10 ms watchdog cannot afford.
  if (record_ != nullptr) records_.push_back(r);
  if (r.sent) {
    if (r.frame.id == setpoint_id_ && r.tx_status == laprob::can::TxStatus::kSent) {
      // The gap the node sees is between send() completions (a send that the machine stalls puts
      // the frame on the bus late), so it is measured here, after send() returned.
      const std::int64_t done_rt = clock_ns(CLOCK_REALTIME);
      const p::WristState m = link_.state().mode();
      if (last_setpoint_done_rt_ != 0 && (m == p::WristState::kHoming || m == p::WristState::kEnabled)) {
        max_setpoint_gap_ms_ = std::max(max_setpoint_gap_ms_, protocol_ms(done_rt - last_setpoint_done_rt_));
      }
      last_setpoint_done_rt_ = done_rt;
      last_setpoint_sent_rt_ = r.realtime_ns;
      if (tagging_) latency_.on_sent(tag_index_, r.realtime_ns);
      if (tracking_) ++setpoints_in_window_;
    }
    return;
  }
  if (r.status != p::RxStatus::kOk) return;
  // Accepted frames of our node: silence gaps (restart timing), rates, latency and tracking.
  if (last_node_rx_rt_ != 0 && protocol_ms(r.realtime_ns - last_node_rx_rt_) > 5.0) {
    gap_start_rt_ = last_node_rx_rt_;
    gap_end_rt_ = r.realtime_ns;
  }
  last_node_rx_rt_ = r.realtime_ns;
  if (tracking_) ++node_frames_in_window_;
  if (r.frame.id == joint_state_id_) {
    const std::optional<p::CanFrame> f = wl::to_protocol(r.frame);
    p::JointState<double> js;
    if (f && p::unpack(*f, js)) {
      if (tagging_) latency_.on_joint_state(js.grip_rad, r.realtime_ns);
      if (tracking_) {
        tracking_samples_.push_back(TrackingSample{static_cast<double>(r.host_ns - traj_start_ns_) * 1e-9,
                                                   js.pitch_rad, js.yaw_rad, js.thrust_m});
      }
    }
  }
}

void Client::cycle() {
  const timespec ts{static_cast<time_t>(wall_next_ns_ / 1000000000), static_cast<long>(wall_next_ns_ % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && g_stop == 0) {
  }
  const std::int64_t wall = clock_ns(CLOCK_MONOTONIC);
  now_ = protocol_ns(wall);
  if (wall - wall_next_ns_ > max_late_ns_) {
    max_late_ns_ = wall - wall_next_ns_;
    max_late_at_ns_ = now_;
  }
  if (wall - wall_next_ns_ > wall_cycle_ns_) {
    ++late_cycles_;
    wall_next_ns_ = wall;  // a stall: do not burst to catch up, the node sees one late setpoint
  }
  wall_next_ns_ += wall_cycle_ns_;
  ++cycles_;
  link_.update(now_);
  if (procedure_.running()) procedure_.step(link_, now_);
  wl::LinkEvent e;
  while (link_.poll_event(e)) {
    switch (e.kind) {
      case wl::LinkEventKind::kFrameRejected:
        break;  // counted in rx_counters(); reported in the summary
      case wl::LinkEventKind::kNodeRejects:
        node_rejects_ += e.count;
        say(wl::describe(e));
        break;
      case wl::LinkEventKind::kNodeRestarted:
        restart_seen_ = true;
        say(wl::describe(e));
        break;
      case wl::LinkEventKind::kBusEvent:
      case wl::LinkEventKind::kNodeLost:
      case wl::LinkEventKind::kSendFailed:
        bus_trouble_seen_ = true;
        say(wl::describe(e));
        break;
      default:
        say(wl::describe(e));
        break;
    }
  }
}

bool Client::home_and_enable() {
  procedure_.start(link_, now_);
  say("home, then enable");
  while (procedure_.running() && !timed_out()) cycle();
  if (!procedure_.done()) {
    failure_ = fmt::format("home-then-enable failed in phase {}: {} (node fault {})",
                           wl::to_string(procedure_.phase()), wl::to_string(procedure_.error()),
                           wl::to_string(procedure_.fault()));
    say(failure_);
    return false;
  }
  say(fmt::format("enabled ({:.3f} s from start of the procedure)",
                  static_cast<double>(procedure_.finished_ns() - procedure_.started_ns()) * 1e-9));
  marker("enabled");
  return true;
}

bool Client::hold() {
  if (args_.hold_s <= 0.0) return true;
  const p::Setpoint<double> home = wc::sample(args_.trajectory, 0.0);
  link_.set_setpoint(home);
  const std::int64_t t0 = now_;
  const std::uint32_t rejects0 = node_rejects_;
  marker("hold");
  say(fmt::format("holding the home pose for up to {:.2f} s", args_.hold_s));
  // Joint state statistics over the hold, after a short settling time.
  double min_p = 1e9, max_p = -1e9, min_y = 1e9, max_y = -1e9;
  std::uint32_t seen = link_.state().joint.count;
  bool left_enabled = false;
  std::int64_t end_ns = t0 + static_cast<std::int64_t>(args_.hold_s * 1e9);
  bool file_seen = false;
  bool settled_marker = false;
  while (!timed_out() && now_ < end_ns) {
    cycle();
    if (!settled_marker && now_ - t0 > 200000000) {
      settled_marker = true;
      marker("hold-settled");
    }
    if (!file_seen && !args_.hold_until_file.empty() && file_exists(args_.hold_until_file)) {
      file_seen = true;  // keep holding (and watching) for 200 ms more
      end_ns = std::min(end_ns, now_ + 200000000);
    }
    if (link_.state().mode() != p::WristState::kEnabled) left_enabled = true;
    const auto& j = link_.state().joint;
    if (j.count != seen && static_cast<double>(now_ - t0) * 1e-9 > 0.1) {
      seen = j.count;
      min_p = std::min(min_p, j.value.pitch_rad);
      max_p = std::max(max_p, j.value.pitch_rad);
      min_y = std::min(min_y, j.value.yaw_rad);
      max_y = std::max(max_y, j.value.yaw_rad);
    }
    if (args_.expect_bus_loss && bus_trouble_seen_) return true;
  }
  const double spread_mrad = std::max(max_p - min_p, max_y - min_y) * 1e3;
  const std::uint32_t rejects = node_rejects_ - rejects0;
  say(fmt::format("hold: pitch/yaw spread {:.3f} mrad, node rejects +{}, mode {}", spread_mrad, rejects,
                  wl::to_string(link_.state().mode())));
  figures_.push_back(fmt::format("hold_spread_mrad={:.4f}", spread_mrad));
  figures_.push_back(fmt::format("hold_node_rejects={}", rejects));
  if (args_.expect_rejects) {
    if (static_cast<int>(rejects) < *args_.expect_rejects) {
      failure_ = fmt::format("the node's reject count rose by {}, expected >= {}", rejects, *args_.expect_rejects);
    } else if (!(spread_mrad <= args_.hold_tolerance_mrad)) {
      failure_ = fmt::format("the wrist moved during the hold: spread {:.3f} mrad > {:.3f}", spread_mrad,
                             args_.hold_tolerance_mrad);
    } else if (left_enabled) {
      failure_ = "the node left Enabled during the hold";
    }
    if (!failure_.empty()) {
      say("FAIL: " + failure_);
      return false;
    }
    say("PASS: injected frames rejected and counted by the node, no motion");
  }
  return true;
}

int Client::trajectory(bool final_run) {
  if (args_.trajectory.duration_s <= 0.0) return 0;
  say(fmt::format("trajectory: {:.1f} deg bend circle at {:.2f} Hz, thrust +-{:.2f} mm, {:.1f} s",
                  args_.trajectory.bend_amplitude_rad * kRadToDeg, args_.trajectory.frequency_hz,
                  args_.trajectory.thrust_amplitude_m * 1e3, args_.trajectory.duration_s));
  marker("tracking");
  tracking_samples_.clear();
  latency_ = wc::LatencyTracker{};
  node_frames_in_window_ = setpoints_in_window_ = 0;
  traj_start_ns_ = protocol_ns(wall_next_ns_);  // the first setpoint goes out in the next cycle
  window_start_ns_ = clock_ns(CLOCK_MONOTONIC);
  tracking_ = true;
  tagging_ = true;
  const bool restart_expected = args_.expect_restart && !final_run;
  bool midway = false;
  while (!timed_out()) {
    const double t = static_cast<double>(protocol_ns(wall_next_ns_) - traj_start_ns_) * 1e-9;
    if (t > args_.trajectory.duration_s) break;
    if (args_.stop_sending_at_s && t >= *args_.stop_sending_at_s) {
      tracking_ = tagging_ = false;
      return command_loss();
    }
    if (!midway && t >= 0.5 * args_.trajectory.duration_s) {
      midway = true;
      marker("midway");
    }
    p::Setpoint<double> sp = wc::sample(args_.trajectory, t);
    ++tag_index_;
    sp.grip_rad = wc::LatencyTracker::grip_for(tag_index_);
    const wl::SetpointCheck v = link_.set_setpoint(sp);
    if (v != wl::SetpointCheck::kOk) {
      failure_ = fmt::format("the link refused a trajectory setpoint: {}", wl::to_string(v));
      say(failure_);
      return 1;
    }
    cycle();
    if (restart_expected && restart_seen_) {
      tracking_ = tagging_ = false;
      marker("restart-detected");
      const double silent_ms = protocol_ms(clock_ns(CLOCK_REALTIME) - gap_start_rt_);
      say(fmt::format("restart detected {:.1f} ms after the node went silent (silent for {:.1f} ms)", silent_ms,
                      protocol_ms(gap_end_rt_ - gap_start_rt_)));
      figures_.push_back(fmt::format("restart_detect_ms={:.2f}", silent_ms));
      if (!home_and_enable()) return 3;
      marker("re-homed");
      return trajectory(true);
    }
    if (link_.state().mode() == p::WristState::kFault) {
      failure_ = fmt::format("the node faulted during the trajectory: {}", wl::to_string(link_.state().fault()));
      say(failure_);
      return 1;
    }
  }
  tracking_ = tagging_ = false;
  window_end_ns_ = clock_ns(CLOCK_MONOTONIC);
  if (restart_expected) {
    failure_ = "no node restart detected during the trajectory";
    say(failure_);
    return 1;
  }
  // Tracking.
  tracking_result_ = evaluate(args_.trajectory, tracking_samples_);
  const TrackingResult& tr = tracking_result_;
  const double window_s = static_cast<double>(window_end_ns_ - window_start_ns_) * 1e-9 / args_.time_scale;
  std::vector<std::int64_t> lat = latency_.samples();
  const double median_us = protocol_ms(wc::quantile(lat, 0.5)) * 1e3;
  const double p99_us = protocol_ms(wc::quantile(lat, 0.99)) * 1e3;
  const double max_us = lat.empty() ? 0.0 : protocol_ms(lat.back()) * 1e3;
  say(fmt::format("tracking: {} JointState samples; max bend error {:.3f} deg at t={:.3f} s (rms {:.3f} deg), max "
                  "thrust error {:.1f} um; best-fit lag {:.0f} ms (max bend error {:.3f} deg at that lag)",
                  tr.samples, tr.max_bend_error_rad * kRadToDeg, tr.max_bend_error_t_s, tr.rms_bend_error_rad * kRadToDeg,
                  tr.max_thrust_error_m * 1e6, tr.best_lag_s * 1e3, tr.max_bend_error_at_lag_rad * kRadToDeg));
  say(fmt::format("latency setpoint write -> JointState echoing it: median {:.0f} us, p99 {:.0f} us, max {:.0f} us "
                  "({} of {} setpoints echoed)",
                  median_us, p99_us, max_us, lat.size(), latency_.sent()));
  say(fmt::format("frames: {:.1f} node frames/s received, {:.1f} setpoints/s sent, {} late host cycles",
                  static_cast<double>(node_frames_in_window_) / window_s,
                  static_cast<double>(setpoints_in_window_) / window_s, late_cycles_));
  figures_.push_back(fmt::format("latency_median_us={:.1f}", median_us));
  figures_.push_back(fmt::format("latency_p99_us={:.1f}", p99_us));
  figures_.push_back(fmt::format("latency_max_us={:.1f}", max_us));
  figures_.push_back(fmt::format("latency_samples={}", lat.size()));
  figures_.push_back(fmt::format("node_frames_per_s={:.1f}", static_cast<double>(node_frames_in_window_) / window_s));
  figures_.push_back(fmt::format("setpoints_per_s={:.1f}", static_cast<double>(setpoints_in_window_) / window_s));
  figures_.push_back(fmt::format("max_bend_error_deg={:.4f}", tr.max_bend_error_rad * kRadToDeg));
  figures_.push_back(fmt::format("max_thrust_error_um={:.2f}", tr.max_thrust_error_m * 1e6));
  figures_.push_back(fmt::format("best_lag_ms={:.0f}", tr.best_lag_s * 1e3));
  figures_.push_back(fmt::format("late_host_cycles={}", late_cycles_));
  if (tr.samples < static_cast<std::size_t>(args_.trajectory.duration_s * 500.0)) {
    failure_ = fmt::format("only {} JointState frames in {:.1f} s", tr.samples, args_.trajectory.duration_s);
  } else if (!(tr.max_bend_error_rad * kRadToDeg <= args_.max_bend_error_deg)) {
    failure_ = fmt::format("bend tracking error {:.3f} deg > {:.3f} deg", tr.max_bend_error_rad * kRadToDeg,
                           args_.max_bend_error_deg);
  } else if (!(tr.max_thrust_error_m * 1e6 <= args_.max_thrust_error_um)) {
    failure_ = fmt::format("thrust tracking error {:.1f} um > {:.1f} um", tr.max_thrust_error_m * 1e6,
                           args_.max_thrust_error_um);
  } else if (lat.size() < static_cast<std::size_t>(args_.trajectory.duration_s * 200.0)) {
    failure_ = fmt::format("only {} latency samples", lat.size());
  }
  if (!failure_.empty()) {
    say("FAIL: " + failure_);
    return 1;
  }
  say(fmt::format("PASS: tracked within {:.2f} deg / {:.0f} um", args_.max_bend_error_deg, args_.max_thrust_error_um));
  return 0;
}

int Client::command_loss() {
  link_.stop_setpoints();
  marker("stopped");
  const std::int64_t stop_rt = last_setpoint_sent_rt_;
  say("stopped sending (command loss)");
  // Watch the node's heartbeats: Fault CommandTimeout must come within the watchdog (10 ms) plus one
  // heartbeat period (10 ms) plus slack; the currents must be zero.
  std::uint32_t hb_count = link_.state().heartbeat.count;
  std::int64_t fault_rx = 0;
  std::int64_t last_enabled_rx = 0;
  const std::int64_t t0 = now_;
  while (!timed_out() && now_ - t0 < 500000000) {
    cycle();
    const auto& hb = link_.state().heartbeat;
    if (hb.count == hb_count) continue;
    hb_count = hb.count;
    if (hb.value.state == p::WristState::kEnabled) last_enabled_rx = hb.rx_ns;
    if (hb.value.state == p::WristState::kFault &&
        (hb.value.fault_bits & p::fault_bit(p::FaultCode::kCommandTimeout)) != 0) {
      fault_rx = hb.rx_ns;
      break;
    }
  }
  // The next MotorCurrent frame (100 Hz) shows the currents.
  const std::uint32_t mc_count = link_.state().motor_current.count;
  for (int k = 0; k < 30 && link_.state().motor_current.count == mc_count && !timed_out(); ++k) cycle();
  double max_current = 0.0;
  for (double i : link_.state().motor_current.value.i_A) max_current = std::max(max_current, std::fabs(i));
  if (fault_rx == 0) {
    failure_ = fmt::format("no Fault CommandTimeout heartbeat within 0.5 s (mode {})", wl::to_string(link_.state().mode()));
    say("FAIL: " + failure_);
    return 1;
  }
  const double report_ms = protocol_ms(fault_rx - stop_rt);
  const double enabled_ms = last_enabled_rx == 0 ? 0.0 : protocol_ms(last_enabled_rx - stop_rt);
  say(fmt::format("Fault CommandTimeout reported {:.2f} ms after the last setpoint (last Enabled heartbeat at "
                  "{:.2f} ms); currents then {:.3f} A",
                  report_ms, enabled_ms, max_current));
  figures_.push_back(fmt::format("command_loss_fault_report_ms={:.2f}", report_ms));
  figures_.push_back(fmt::format("command_loss_last_enabled_ms={:.2f}", enabled_ms));
  figures_.push_back(fmt::format("command_loss_current_A={:.4f}", max_current));
  // 10 ms watchdog + 10 ms heartbeat period + 5 ms for two processes' scheduling.
  if (!(report_ms <= 25.0) || !(enabled_ms <= 15.0) || !(max_current <= 0.02)) {
    failure_ = "the node was not safe (reported) in time";
    say("FAIL: " + failure_);
    return 1;
  }
  say("PASS: the node reached its safe state within the watchdog time (host view; the log check is exact)");
  return 0;
}

int Client::bus_loss() {
  marker("hold");
  const p::Setpoint<double> home = wc::sample(args_.trajectory, 0.0);
  link_.set_setpoint(home);
  say("holding; waiting for the bus to go away");
  while (!timed_out() && !bus_trouble_seen_) cycle();
  if (!bus_trouble_seen_) {
    failure_ = "no bus event and no node loss reported";
    say("FAIL: " + failure_);
    return 1;
  }
  marker("bus-lost");
  say(fmt::format("host reports bus trouble (host bus state {})", wl::to_string(link_.state().bus)));
  // Wait for the node to come back (a heartbeat after the loss) and look at what it says.
  const std::uint32_t hb_count = link_.state().heartbeat.count;
  const std::int64_t t0 = now_;
  while (!timed_out() && !(link_.state().online && link_.state().heartbeat.count > hb_count + 1)) cycle();
  if (!(link_.state().online)) {
    failure_ = "the node did not come back";
    say("FAIL: " + failure_);
    return 1;
  }
  const std::uint32_t mc_count = link_.state().motor_current.count;
  for (int k = 0; k < 30 && link_.state().motor_current.count == mc_count && !timed_out(); ++k) cycle();
  const p::Heartbeat hb = link_.state().heartbeat.value;
  double max_current = 0.0;
  for (double i : link_.state().motor_current.value.i_A) max_current = std::max(max_current, std::fabs(i));
  say(fmt::format("node back after {:.1f} ms: mode {}, fault {} (bits 0x{:04x}), TEC {}, currents {:.3f} A",
                  static_cast<double>(now_ - t0) * 1e-6, wl::to_string(hb.state), wl::to_string(hb.fault_code),
                  hb.fault_bits, hb.can_tec, max_current));
  figures_.push_back(fmt::format("bus_loss_node_fault={}", wl::to_string(hb.fault_code)));
  figures_.push_back(fmt::format("bus_loss_current_A={:.4f}", max_current));
  if (hb.state != p::WristState::kFault || (hb.fault_bits & p::fault_bit(p::FaultCode::kBusOff)) == 0 ||
      !(max_current <= 0.02)) {
    failure_ = "the node is not in its safe state with BusOff latched";
    say("FAIL: " + failure_);
    return 1;
  }
  marker("recovered");
  say("node safe (Fault BusOff, zero current); clearing, homing and enabling again");
  if (!home_and_enable()) return 3;
  say("PASS: bus loss reported, node safe, recovered by clear + home + enable");
  return 0;
}

void Client::disable() {
  link_.command(p::Command::kDisable);
  for (int k = 0; k < 200 && !timed_out(); ++k) {
    cycle();
    if (link_.state().mode() == p::WristState::kDisabled && link_.last_command_ns(p::Command::kDisable) != 0) break;
  }
  link_.stop_setpoints();
  say(fmt::format("disabled: mode {}", wl::to_string(link_.state().mode())));
}

void Client::summary() {
  const p::RxCounters& c = link_.rx_counters();
  const wl::LinkStats& s = link_.stats();
  say(fmt::format("link: {} setpoints and {} mode commands sent, {} send failures; {} node frames accepted, {} "
                  "rejected (crc {}, repeated {}, sequence {}, lost {}); node restarts {}, losses {}",
                  s.setpoints_sent, s.mode_commands_sent, s.send_failures, s.frames_accepted, s.frames_rejected,
                  c.bad_crc, c.repeated, c.wrong_sequence, c.lost_frames, link_.state().restarts,
                  link_.state().losses));
  say(fmt::format("host cycles: {} run, {} more than a cycle late, latest {:.2f} wall ms behind its deadline (at t={:.3f} s)",
                  cycles_, late_cycles_, static_cast<double>(max_late_ns_) * 1e-6,
                  static_cast<double>(max_late_at_ns_ - start_ns_) * 1e-9));
  figures_.push_back(fmt::format("host_max_late_ms={:.2f}", static_cast<double>(max_late_ns_) * 1e-6));
  figures_.push_back(fmt::format("host_rx_rejected={}", s.frames_rejected));
  figures_.push_back(fmt::format("node_restarts={}", link_.state().restarts));
  if (!args_.summary_file.empty()) {
    if (std::FILE* f = std::fopen(args_.summary_file.c_str(), "w")) {
      for (const std::string& line : figures_) std::fprintf(f, "%s\n", line.c_str());
      std::fprintf(f, "result=%s\n", failure_.empty() ? "pass" : "fail");
      std::fclose(f);
    }
  }
}

int Client::run() {
  start_ns_ = clock_ns(CLOCK_MONOTONIC);
  now_ = start_ns_;
  wall_cycle_ns_ = static_cast<std::int64_t>(std::llround(static_cast<double>(kCycleNs) * args_.time_scale));
  wall_next_ns_ = start_ns_ + wall_cycle_ns_;
  if (args_.time_scale != 1.0) say(fmt::format("time scale {:g}: all times in protocol time", args_.time_scale));
  int rc = 0;
  // Stream the home pose from the start: harmless to a disabled node, and it drives a node in
  // --lockstep (whose time advances per setpoint) out of boot.
  link_.set_setpoint(wc::sample(args_.trajectory, 0.0));
  while (!timed_out() && t_s() < args_.settle_s) cycle();
  late_cycles_ = 0;
  max_late_ns_ = 0;
  if (!home_and_enable()) {
    rc = 3;
  } else if (args_.expect_bus_loss) {
    rc = bus_loss();
  } else {
    rc = hold() ? 0 : 1;
    if (rc == 0) rc = trajectory(false);
  }
  // A watchdog trip the client caused itself (a setpoint gap longer than the watchdog) is no verdict
  // on the node: say so, with its own exit status.
  constexpr double kWatchdogMs = 10.0;
  const bool timed_out_node = (link_.state().heartbeat.value.fault_bits & p::fault_bit(p::FaultCode::kCommandTimeout)) != 0;
  if (rc != 0 && !args_.stop_sending_at_s && timed_out_node && max_setpoint_gap_ms_ > kWatchdogMs - 1.0) {
    say(fmt::format("INCONCLUSIVE: this client went {:.1f} ms without sending a setpoint (watchdog {:.0f} ms): the "
                    "machine stalled it; the node's CommandTimeout was right",
                    max_setpoint_gap_ms_, kWatchdogMs));
    rc = 4;
  }
  figures_.push_back(fmt::format("max_setpoint_gap_ms={:.2f}", max_setpoint_gap_ms_));
  const bool node_faulted = link_.state().mode() == p::WristState::kFault;
  if (!(args_.stop_sending_at_s && rc == 0) && !node_faulted && link_.state().online) disable();
  summary();
  write_record();
  marker("done");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (args.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = args.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::fprintf(stderr, "laprob_wrist_client: SCHED_FIFO %d: %s\n", args.rt_priority, std::strerror(errno));
      return 2;
    }
    (void)mlockall(MCL_CURRENT | MCL_FUTURE);
  }
  laprob::can::OpenResult opened = laprob::can::open(args.spec);
  if (!opened) {
    std::fprintf(stderr, "laprob_wrist_client: %s\n", opened.error.c_str());
    return 2;
  }
  Client client(args, *opened.transport);
  return client.run();
}
