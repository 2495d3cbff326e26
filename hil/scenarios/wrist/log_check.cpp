// laprob_wrist_log_check: checks a wrist HIL scenario's bus log (candump -L / laprob_can_dump
// format) with the protocol itself: every frame through check_frame() and unpack() against the
// message table (and the DBC file), E2E counters per stream, the measured bus load against the
// protocol's budget, and the scenario's own claims (watchdog time, rejected injections, re-homing
// after a restart, safe state after bus-off).
//
//   laprob_wrist_log_check decode LOG [--node N] [--dbc FILE] [--informational]
//   laprob_wrist_log_check loss LOG [--node N] [--watchdog-ms MS] [--slack-ms MS]
//   laprob_wrist_log_check inject-frames LOG [--node N]
//   laprob_wrist_log_check injection LOG [--node N] [--min-rejects K] [--order-tolerance T]
//   laprob_wrist_log_check restart LOG [--node N]
//   laprob_wrist_log_check busoff LOG [--node N] [--min-gap-ms MS]
//
// Every command takes --time-scale S for a run slowed down S times (times are divided by S).
//
// Exit status: 0 the check passed; 1 it failed; 2 usage errors or an unreadable log; 3 (inject-frames)
// the log does not hold the frames yet.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "can_log.hpp"
#include "check_cli.hpp"
#include "laprob/can/candump_format.hpp"
#include "laprob/protocol/protocol.hpp"
#include "laprob/wrist_link/event.hpp"
#include "laprob/wrist_link/frame_convert.hpp"

namespace {

namespace p = laprob::protocol;
namespace hil = laprob::hil;
namespace wl = laprob::wrist_link;

struct Options {
  std::string command;
  std::string log;
  int node = 1;
  std::string dbc;
  double watchdog_ms = 10.0;
  int min_rejects = 3;
  double min_gap_ms = 50.0;
  int order_tolerance = 0;
  double slack_ms = 3.0;
  double time_scale = 1.0;
  bool informational = false;  ///< decode: report, never fail (scenarios that inject or drop frames)
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "laprob_wrist_log_check: %s\nusage: laprob_wrist_log_check {decode|loss|inject-frames|injection|"
               "restart|busoff} LOG [--node N] [--dbc FILE] [--watchdog-ms MS] [--min-rejects K] [--min-gap-ms MS]\n",
               why.c_str());
  std::exit(2);
}

double ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

/// The protocol's decoded view of one log frame of node N.
struct Decoded {
  const hil::LogFrame* log = nullptr;
  p::CanFrame frame;
  p::FrameCheck check;
  p::MsgId msg = p::MsgId::kModeCommand;
  p::Role sender = p::Role::kHost;
  bool ours = false;  ///< standard frame of a known message of the chosen node, CRC and ranges ok
};

std::vector<Decoded> decode_all(const hil::CanLog& log, int node) {
  std::vector<Decoded> out;
  out.reserve(log.frames.size());
  for (const hil::LogFrame& lf : log.frames) {
    Decoded d;
    d.log = &lf;
    const std::optional<p::CanFrame> f = wl::to_protocol(lf.frame);
    if (f) {
      d.frame = *f;
      d.check = p::check_frame(*f);
      if (d.check.status != p::RxStatus::kUnknownId) {
        d.msg = p::kMessages[d.check.msg_index].id;
        d.sender = p::kMessages[d.check.msg_index].sender;
      }
      d.ours = d.check.status == p::RxStatus::kOk && d.check.node_id == node;
    }
    out.push_back(d);
  }
  return out;
}

template <typename M>
bool unpack_as(const Decoded& d, M& m) {
  return d.ours && d.msg == M::kMsgId && p::unpack(d.frame, m);
}

/// The DBC's messages: id -> (dlc, sender).
struct DbcMessage {
  int dlc = 0;
  std::string sender;
};

bool read_dbc(const std::string& path, std::map<std::uint32_t, DbcMessage>& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("BO_ ", 0) != 0) continue;
    std::istringstream s(line.substr(4));
    std::uint32_t id = 0;
    std::string name;
    int dlc = 0;
    std::string sender;
    if (s >> id >> name >> dlc >> sender) out[id] = DbcMessage{dlc, sender};
  }
  return !out.empty();
}

// ---------------------------------------------------------------------------------------------

int decode(const Options& o, const hil::CanLog& log) {
  std::map<std::uint32_t, DbcMessage> dbc;
  if (!o.dbc.empty() && !read_dbc(o.dbc, dbc)) usage("cannot read DBC " + o.dbc);
  const std::vector<Decoded> all = decode_all(log, o.node);
  p::Receiver host_rx(p::Role::kHost, static_cast<std::uint8_t>(o.node));  // checks the node's frames
  p::Receiver node_rx(p::Role::kNode, static_cast<std::uint8_t>(o.node));  // checks the host's frames
  std::uint64_t errors = 0;
  std::uint64_t sequence_errors = 0;
  std::map<std::string, std::uint64_t> error_kinds;
  std::vector<std::uint64_t> count(p::kMessageCount, 0);
  auto error = [&](const Decoded& d, const std::string& what) {
    ++errors;
    ++error_kinds[what];
    if (errors <= 10) {
      std::printf("  line %zu: %s: %s\n", d.log->line, laprob::can::format_frame(d.log->frame).c_str(), what.c_str());
    }
  };
  std::int64_t window_start = 0;
  std::int64_t window_end = 0;
  const std::uint32_t setpoint_id = p::make_can_id(p::MsgId::kSetpoint, static_cast<std::uint8_t>(o.node));
  // Every check but the E2E counters, for one frame: what is wrong with it, or nothing.
  auto frame_error = [&](const Decoded& d) -> std::string {
    if (d.log->frame.is_fd() || d.log->frame.is_error()) return "not a classic data frame";
    if (d.check.status != p::RxStatus::kOk) return fmt::format("check_frame: {}", wl::to_string(d.check.status));
    if (d.check.node_id != o.node) return fmt::format("frame of node {}, not {}", d.check.node_id, o.node);
    // unpack() into the message's struct must work for every frame the check passed.
    bool unpacked = false;
    switch (d.msg) {
      case p::MsgId::kModeCommand: { p::ModeCommand m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kHeartbeat: { p::Heartbeat m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kSetpoint: { p::Setpoint<double> m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kJointState: { p::JointState<double> m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kTipForce: { p::TipForce<double> m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kMotorPosition: { p::MotorPosition<double> m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kMotorCurrent: { p::MotorCurrent<double> m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kParamWrite: { p::ParamWrite m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kParamReadRequest: { p::ParamReadRequest m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kParamResponse: { p::ParamResponse m; unpacked = p::unpack(d.frame, m); break; }
      case p::MsgId::kVersion: { p::Version m; unpacked = p::unpack(d.frame, m); break; }
    }
    if (!unpacked) return "unpack failed";
    if (!dbc.empty() && o.node == 1) {
      const auto it = dbc.find(d.frame.id);
      const std::string sender = d.sender == p::Role::kHost ? "Host" : "Wrist1";
      if (it == dbc.end() || it->second.dlc != d.frame.dlc || it->second.sender != sender) {
        return "not in the DBC with this DLC and sender";
      }
    }
    return {};
  };
  // The E2E counters run per sender in the order its frames arrived (the log's line order): a bus
  // delivers each sender's frames in order, and the timestamps order frames across senders but not
  // always within one (a local: bus reader stamps the frames a new peer sent before the reader
  // accepted its connection when it reads them, after the stamps of the frames that follow).
  std::vector<std::size_t> arrival;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (frame_error(all[i]).empty()) arrival.push_back(i);
  }
  std::stable_sort(arrival.begin(), arrival.end(),
                   [&](std::size_t a, std::size_t b) { return all[a].log->line < all[b].log->line; });
  std::vector<p::RxResult> e2e(all.size());
  for (const std::size_t i : arrival) e2e[i] = (all[i].sender == p::Role::kNode ? host_rx : node_rx).receive(all[i].frame);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Decoded& d = all[i];
    if (const std::string what = frame_error(d); !what.empty()) {
      error(d, what);
      continue;
    }
    const p::RxResult& r = e2e[i];
    if (!r.accepted()) {
      ++sequence_errors;
      error(d, fmt::format("E2E counter: {}", wl::to_string(r.status)));
      continue;
    }
    ++count[d.check.msg_index];
    if (d.frame.id == setpoint_id) {
      if (window_start == 0) window_start = d.log->t_ns;
      window_end = d.log->t_ns;
    }
  }
  for (const std::string& bad : log.bad_lines) {
    ++errors;
    if (errors <= 10) std::printf("  unreadable line: %s\n", bad.c_str());
  }
  const std::uint64_t lost = host_rx.counters().lost_frames + node_rx.counters().lost_frames;
  std::printf("decode: %zu frames, %zu unreadable lines, %llu errors (%llu E2E counter), %llu frames lost "
              "within streams\n",
              log.frames.size(), log.bad_lines.size(), static_cast<unsigned long long>(errors),
              static_cast<unsigned long long>(sequence_errors), static_cast<unsigned long long>(lost));
  for (const auto& [what, n] : error_kinds) std::printf("  %llu x %s\n", static_cast<unsigned long long>(n), what.c_str());

  // Bus load over the setpoint stream's window (node + host both active).
  const double window_s = static_cast<double>(window_end - window_start) * 1e-9;
  double worst_bits = 0.0;
  double exact_bits = 0.0;
  std::uint64_t window_frames = 0;
  std::vector<std::uint64_t> window_count(p::kMessageCount, 0);
  std::vector<std::int64_t> times;
  std::vector<double> bits;
  for (const Decoded& d : all) {
    if (d.log->t_ns < window_start || d.log->t_ns > window_end || d.log->frame.is_error()) continue;
    const std::uint8_t len = static_cast<std::uint8_t>(std::min<std::size_t>(d.log->frame.len, 8));
    worst_bits += p::worst_case_frame_bits(len);
    const double e = hil::exact_frame_bits(d.log->frame);
    exact_bits += e;
    times.push_back(d.log->t_ns);
    bits.push_back(p::worst_case_frame_bits(len));
    ++window_frames;
    if (d.check.status == p::RxStatus::kOk) ++window_count[d.check.msg_index];
  }
  if (window_s < 0.5) {
    std::printf("decode: FAIL: the log has no setpoint stream of at least 0.5 s (%.3f s)\n", window_s);
    return 1;
  }
  // Peak over 100 ms windows.
  double peak_bits = 0.0;
  {
    std::size_t j = 0;
    double sum = 0.0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      sum += bits[i];
      while (times[i] - times[j] >= 100000000) sum -= bits[j++];
      if (times[i] - times[0] >= 100000000) peak_bits = std::max(peak_bits, sum);
    }
  }
  const double bitrate = static_cast<double>(p::kDefaultBitrate);
  const double load_worst = worst_bits / (window_s * bitrate);
  const double load_exact = exact_bits / (window_s * bitrate);
  const double load_peak = peak_bits / (0.1 * bitrate);
  const double budget = p::kDefaultBusLoad.load;
  std::printf("bus load over the %.3f s setpoint window: %.1f frames/s (%.3f per 1 ms cycle; budget %.3f)\n",
              window_s, static_cast<double>(window_frames) / window_s,
              static_cast<double>(window_frames) / window_s * 1e-3, p::kDefaultBusLoad.frames_per_cycle);
  std::printf("  %-18s %8s %10s %10s\n", "message", "frames", "rate Hz", "table Hz");
  for (std::uint8_t i = 0; i < p::kMessageCount; ++i) {
    std::printf("  %-18s %8llu %10.1f %10.1f\n", p::kMessages[i].name, static_cast<unsigned long long>(window_count[i]),
                static_cast<double>(window_count[i]) / window_s, 1e6 / static_cast<double>(p::kMessages[i].period_us));
  }
  std::printf("  measured load at 1 Mbit/s: %.2f %% with worst-case stuffing (peak 100 ms window %.2f %%), %.2f %% "
              "with the frames' actual stuffing; budget (kDefaultBusLoad) %.2f %%\n",
              load_worst * 100.0, load_peak * 100.0, load_exact * 100.0, budget * 100.0);
  std::printf("FIGURE bus_load_measured_pct=%.2f bus_load_exact_pct=%.2f bus_load_peak_pct=%.2f bus_load_budget_pct=%.2f "
              "bus_frames_per_s=%.1f\n",
              load_worst * 100.0, load_exact * 100.0, load_peak * 100.0, budget * 100.0,
              static_cast<double>(window_frames) / window_s);
  bool ok = errors == 0;
  if (!(load_worst <= budget)) {
    std::printf("decode: FAIL: measured load %.2f %% above the budget %.2f %%\n", load_worst * 100.0, budget * 100.0);
    ok = false;
  }
  if (o.informational) {
    std::printf("decode: %s (informational: this scenario injects frames or takes the bus away, errors are its "
                "point; its own check follows)\n",
                ok ? "no errors" : "errors as above");
    return 0;
  }
  std::printf("decode: %s\n", ok ? "PASS: every frame decodes, zero errors, load within the budget" : "FAIL");
  return ok ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------

int loss(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  std::int64_t t_stop = 0;
  for (const Decoded& d : all) {
    if (d.ours && d.sender == p::Role::kHost) t_stop = d.log->t_ns;
  }
  if (t_stop == 0) {
    std::printf("loss: FAIL: no host frame in the log\n");
    return 1;
  }
  std::int64_t t_enabled = 0;  // last heartbeat still Enabled
  std::int64_t t_fault = 0;    // first heartbeat Fault with CommandTimeout
  std::int64_t t_zero = 0;     // first MotorCurrent with every current at zero after the stop
  p::Heartbeat fault_hb;
  for (const Decoded& d : all) {
    if (d.log->t_ns < t_stop) continue;
    p::Heartbeat hb;
    p::MotorCurrent<double> mc;
    if (unpack_as(d, hb)) {
      if (t_fault == 0 && hb.state == p::WristState::kEnabled) t_enabled = d.log->t_ns;
      if (t_fault == 0 && hb.state == p::WristState::kFault &&
          (hb.fault_bits & p::fault_bit(p::FaultCode::kCommandTimeout)) != 0) {
        t_fault = d.log->t_ns;
        fault_hb = hb;
      }
    } else if (unpack_as(d, mc) && t_zero == 0) {
      double m = 0.0;
      for (double i : mc.i_A) m = std::max(m, std::fabs(i));
      if (m <= 0.02) t_zero = d.log->t_ns;
    }
  }
  if (t_fault == 0) {
    std::printf("loss: FAIL: no heartbeat with Fault CommandTimeout after the last host frame\n");
    return 1;
  }
  const double period_ms = static_cast<double>(p::message_def(p::MsgId::kHeartbeat).period_us) * 1e-3;
  // Bus timestamps include when the node got to send: its wake-up lateness and, with batched ticks,
  // the batch (the node's watchdog itself runs on node time and judges the host's frames by their
  // receive timestamps).
  const double slack_ms = o.slack_ms;
  std::printf("loss: last host frame at %.6f s; last Enabled heartbeat %+.2f ms; first Fault CommandTimeout "
              "heartbeat %+.2f ms (fault code %s); first all-zero MotorCurrent %+.2f ms\n",
              static_cast<double>(t_stop) * 1e-9, t_enabled ? ms(t_enabled - t_stop) : 0.0, ms(t_fault - t_stop),
              wl::to_string(fault_hb.fault_code), t_zero ? ms(t_zero - t_stop) : -1.0);
  std::printf("  => the node entered its safe state between %+.2f and %+.2f ms after the command stream stopped "
              "(watchdog %.1f ms, heartbeat period %.0f ms, scheduling slack %.1f ms)\n",
              t_enabled ? ms(t_enabled - t_stop) : 0.0, ms(t_fault - t_stop), o.watchdog_ms, period_ms, slack_ms);
  std::printf("FIGURE watchdog_last_enabled_ms=%.2f watchdog_fault_report_ms=%.2f watchdog_zero_current_ms=%.2f\n",
              t_enabled ? ms(t_enabled - t_stop) : 0.0, ms(t_fault - t_stop), t_zero ? ms(t_zero - t_stop) : -1.0);
  const bool enabled_ok = t_enabled == 0 || ms(t_enabled - t_stop) <= o.watchdog_ms + slack_ms;
  const bool report_ok = ms(t_fault - t_stop) <= o.watchdog_ms + period_ms + slack_ms;
  const bool current_ok = t_zero != 0 && t_zero <= t_fault + 10000000;
  if (!enabled_ok || !report_ok || !current_ok) {
    std::printf("loss: FAIL: %s%s%s\n", enabled_ok ? "" : "still Enabled after the watchdog time; ",
                report_ok ? "" : "the fault was reported too late; ", current_ok ? "" : "no zero current reported");
    return 1;
  }
  std::printf("loss: PASS: safe state (Fault CommandTimeout, zero current) within the watchdog time, as far as the "
              "heartbeat schedule shows\n");
  return 0;
}

// ---------------------------------------------------------------------------------------------

int inject_frames(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  const Decoded* home = nullptr;
  const Decoded* enable = nullptr;
  const Decoded* setpoint = nullptr;
  std::size_t setpoints_after_enable = 0;
  for (const Decoded& d : all) {
    p::ModeCommand mc;
    if (unpack_as(d, mc)) {
      if (mc.command == p::Command::kHome) home = &d;
      if (mc.command == p::Command::kEnable) {
        enable = &d;
        setpoints_after_enable = 0;
      }
    } else if (d.ours && d.msg == p::MsgId::kSetpoint) {
      setpoint = &d;
      if (enable != nullptr) ++setpoints_after_enable;
    }
  }
  if (home == nullptr || enable == nullptr || setpoints_after_enable < 20) return 3;
  laprob::can::Frame corrupt = setpoint->log->frame;
  corrupt.data[3] ^= 0x02;  // Pitch's sign bit (bit 25): a huge pitch, if it were accepted
  std::printf("corrupt %s\n", laprob::can::format_frame(corrupt).c_str());
  std::printf("replay-enable %s\n", laprob::can::format_frame(enable->log->frame).c_str());
  std::printf("replay-home %s\n", laprob::can::format_frame(home->log->frame).c_str());
  std::printf("replay-setpoint %s\n", laprob::can::format_frame(setpoint->log->frame).c_str());
  return 0;
}

int injection(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  // The node's view: every host frame of this node through a node-role receiver, in log order
  // (on a vcan, the order the node's socket saw).
  p::Receiver node_rx(p::Role::kNode, static_cast<std::uint8_t>(o.node));
  std::vector<const Decoded*> rejected;
  std::int64_t t_first = 0;
  std::int64_t t_last = 0;
  for (const Decoded& d : all) {
    const std::optional<p::CanFrame> f = wl::to_protocol(d.log->frame);
    if (!f || d.check.status == p::RxStatus::kUnknownId || d.check.node_id != o.node || d.sender != p::Role::kHost) {
      continue;
    }
    const p::RxResult r = node_rx.receive(*f);
    if (!r.accepted()) {
      rejected.push_back(&d);
      std::printf("injection: line %zu %s rejected by the node: %s\n", d.log->line,
                  laprob::can::format_frame(d.log->frame).c_str(), wl::to_string(r.status));
      if (t_first == 0) t_first = d.log->t_ns;
      t_last = d.log->t_ns;
    }
  }
  if (static_cast<int>(rejected.size()) < o.min_rejects) {
    std::printf("injection: FAIL: %zu frames rejected, expected >= %d\n", rejected.size(), o.min_rejects);
    return 1;
  }
  // The node's own count (heartbeat RxRejectCount) before and after; mode; motion; up to 100 ms
  // after the last injection or the host's next Disable, whichever comes first.
  std::int64_t window_end = t_last + 100000000;
  std::int64_t window_start = t_first - 100000000;
  for (const Decoded& d : all) {  // not before the node was Enabled (plus 50 ms to settle)
    p::Heartbeat hb;
    if (d.log->t_ns < t_first && unpack_as(d, hb) && hb.state == p::WristState::kEnabled) {
      window_start = std::max(window_start, d.log->t_ns + 50000000);
      break;
    }
  }
  for (const Decoded& d : all) {
    p::ModeCommand mc;
    if (d.log->t_ns > t_last && unpack_as(d, mc) && mc.command == p::Command::kDisable) {
      window_end = std::min(window_end, d.log->t_ns);
      break;
    }
  }
  int before = -1;
  int after = -1;
  bool left_enabled = false;
  double min_p = 1e9, max_p = -1e9, min_y = 1e9, max_y = -1e9, min_s = 1e9, max_s = -1e9;
  std::size_t joint_samples = 0;
  for (const Decoded& d : all) {
    p::Heartbeat hb;
    p::JointState<double> js;
    if (unpack_as(d, hb)) {
      if (d.log->t_ns < t_first) before = hb.rx_reject_count;
      if (d.log->t_ns > t_last && d.log->t_ns < t_last + 50000000) after = hb.rx_reject_count;
      if (d.log->t_ns > window_start && d.log->t_ns < window_end && hb.state != p::WristState::kEnabled) {
        left_enabled = true;
      }
    } else if (unpack_as(d, js) && d.log->t_ns > window_start && d.log->t_ns < window_end) {
      ++joint_samples;
      min_p = std::min(min_p, js.pitch_rad);
      max_p = std::max(max_p, js.pitch_rad);
      min_y = std::min(min_y, js.yaw_rad);
      max_y = std::max(max_y, js.yaw_rad);
      min_s = std::min(min_s, js.thrust_m);
      max_s = std::max(max_s, js.thrust_m);
    }
  }
  const int counted = (after >= 0 && before >= 0) ? static_cast<std::uint8_t>(after - before) : -1;
  const double spread_mrad = std::max(max_p - min_p, max_y - min_y) * 1e3;
  const double spread_um = (max_s - min_s) * 1e6;
  std::printf("injection: %zu rejected by the protocol (node view); node's heartbeat reject count %d -> %d (+%d); "
              "joint state from %.0f ms before to %.0f ms after the injections: %zu samples, pitch/yaw spread %.3f mrad, thrust spread "
              "%.1f um; %s\n",
              rejected.size(), before, after, counted, ms(t_first - window_start), ms(window_end - t_last),
              joint_samples, spread_mrad, spread_um,
              left_enabled ? "the node LEFT Enabled" : "the node stayed Enabled");
  std::printf("FIGURE injection_rejected=%zu injection_node_counted=%d injection_spread_mrad=%.3f\n", rejected.size(),
              counted, spread_mrad);
  // The node's count must be the protocol's verdict on the log. On a vcan the log is in the order
  // the node saw; a local: bus has no global order (and a short-lived sender's first frame is
  // stamped when read), so a replayed setpoint may fall on the other side of a host setpoint for
  // the node than for the recorder: one rejection more or less (--order-tolerance).
  const int reproduced = static_cast<int>(rejected.size());
  const bool count_ok = counted >= o.min_rejects && counted >= reproduced - o.order_tolerance &&
                        counted <= reproduced + o.order_tolerance;
  // "No motion": within the measurement's noise (JointState steps are 0.2 mrad and 1 um; holding,
  // the pose dithers by a step or two), against 1.6 rad that the corrupted frame would command.
  bool ok = count_ok && !left_enabled && joint_samples > 100 && spread_mrad <= 1.0 && spread_um <= 10.0;
  if (!count_ok) {
    std::printf("injection: the node counted %d rejections, the protocol finds %d in the log (tolerance %d)\n", counted,
                reproduced, o.order_tolerance);
  }
  std::printf("injection: %s\n", ok ? "PASS: rejected, counted by the node, no motion" : "FAIL");
  return ok ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------

/// The largest gap between consecutive node frames after `from` (returns its end index).
struct Gap {
  std::int64_t start = 0;
  std::int64_t end = 0;
  std::size_t end_index = 0;
};

Gap largest_node_gap(const std::vector<Decoded>& all) {
  Gap g;
  std::int64_t prev = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Decoded& d = all[i];
    if (!d.ours || d.sender != p::Role::kNode) continue;
    if (prev != 0 && d.log->t_ns - prev > g.end - g.start) g = Gap{prev, d.log->t_ns, i};
    prev = d.log->t_ns;
  }
  return g;
}

int restart(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  // The reset: the node's first heartbeat that is Disabled (or Boot) right after an Enabled one with
  // no Disable from the host in between, preceded by its boot silence.
  bool enabled = false;
  bool host_disabled = false;
  std::size_t reset_index = 0;
  std::int64_t t_reset = 0;
  for (std::size_t i = 0; i < all.size() && t_reset == 0; ++i) {
    p::Heartbeat hb;
    p::ModeCommand mc;
    if (unpack_as(all[i], mc) && (mc.command == p::Command::kDisable || mc.command == p::Command::kClearFault)) {
      host_disabled = true;
    } else if (unpack_as(all[i], hb)) {
      if (hb.state == p::WristState::kEnabled) {
        enabled = true;
        host_disabled = false;
      } else if (enabled && !host_disabled && (hb.state == p::WristState::kDisabled || hb.state == p::WristState::kBoot)) {
        reset_index = i;
        t_reset = all[i].log->t_ns;
      }
    }
  }
  if (t_reset == 0) {
    std::printf("restart: FAIL: no restart (Enabled -> Disabled without a host command) in the log\n");
    return 1;
  }
  // Everything the host did afterwards, and the node's states.
  std::int64_t t_home = 0, t_homing = 0, t_homed = 0, t_enable = 0, t_enabled = 0;
  bool enable_before_home = false;
  bool saw_homing = false;
  for (std::size_t i = reset_index; i < all.size(); ++i) {
    p::ModeCommand mc;
    p::Heartbeat hb;
    const std::int64_t t = all[i].log->t_ns;
    if (unpack_as(all[i], mc)) {
      if (mc.command == p::Command::kHome && t_home == 0) t_home = t;
      if (mc.command == p::Command::kEnable && t_enable == 0) {
        t_enable = t;
        if (t_homed == 0) enable_before_home = true;
      }
    } else if (unpack_as(all[i], hb)) {
      if (hb.state == p::WristState::kHoming && t_home != 0 && t_homing == 0) {
        t_homing = t;
        saw_homing = true;
      }
      if (saw_homing && hb.state == p::WristState::kDisabled && t_homed == 0) t_homed = t;
      if (t_enable != 0 && hb.state == p::WristState::kEnabled && t_enabled == 0) t_enabled = t;
    }
  }
  const Gap gap = largest_node_gap(all);
  std::printf("restart: node reset seen at %.6f s (node silent for %.1f ms before it); host Home %+.1f ms, node "
              "Homing %+.1f ms, homed (Disabled) %+.1f ms, host Enable %+.1f ms, node Enabled %+.1f ms\n",
              static_cast<double>(t_reset) * 1e-9, ms(gap.end - gap.start), t_home ? ms(t_home - t_reset) : -1.0,
              t_homing ? ms(t_homing - t_reset) : -1.0, t_homed ? ms(t_homed - t_reset) : -1.0,
              t_enable ? ms(t_enable - t_reset) : -1.0, t_enabled ? ms(t_enabled - t_reset) : -1.0);
  std::printf("FIGURE restart_home_after_ms=%.1f restart_enabled_after_ms=%.1f\n", t_home ? ms(t_home - t_reset) : -1.0,
              t_enabled ? ms(t_enabled - t_reset) : -1.0);
  const bool ok = t_home != 0 && t_homing != 0 && t_homed != 0 && t_enable != 0 && t_enabled != 0 &&
                  !enable_before_home && t_home < t_enable && t_homed < t_enable;
  std::printf("restart: %s\n", ok ? "PASS: the host homed again before enabling" : "FAIL: no Home -> Homing -> homed -> Enable sequence after the restart");
  return ok ? 0 : 1;
}

int busoff(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  const Gap gap = largest_node_gap(all);
  if (ms(gap.end - gap.start) < o.min_gap_ms) {
    std::printf("busoff: FAIL: no silence of the node of at least %.0f ms (largest %.1f ms)\n", o.min_gap_ms,
                ms(gap.end - gap.start));
    return 1;
  }
  // Before: Enabled. After: the first heartbeat is Fault with BusOff; currents zero; no Enabled
  // until the host enabled again.
  bool enabled_before = false;
  for (std::size_t i = 0; i < gap.end_index; ++i) {
    p::Heartbeat hb;
    if (unpack_as(all[i], hb)) enabled_before = hb.state == p::WristState::kEnabled;
  }
  std::optional<p::Heartbeat> first_hb;
  std::int64_t t_first_hb = 0;
  double first_current = -1.0;
  std::int64_t t_enable = 0;
  bool enabled_unasked = false;
  for (std::size_t i = gap.end_index; i < all.size(); ++i) {
    p::Heartbeat hb;
    p::MotorCurrent<double> mc;
    p::ModeCommand cmd;
    if (unpack_as(all[i], hb)) {
      if (!first_hb) {
        first_hb = hb;
        t_first_hb = all[i].log->t_ns;
      }
      if (hb.state == p::WristState::kEnabled && t_enable == 0) enabled_unasked = true;
    } else if (unpack_as(all[i], mc) && first_current < 0.0) {
      first_current = 0.0;
      for (double c : mc.i_A) first_current = std::max(first_current, std::fabs(c));
    } else if (unpack_as(all[i], cmd) && cmd.command == p::Command::kEnable && t_enable == 0) {
      t_enable = all[i].log->t_ns;
    }
  }
  const bool bus_off_latched =
      first_hb && first_hb->state == p::WristState::kFault && (first_hb->fault_bits & p::fault_bit(p::FaultCode::kBusOff)) != 0;
  std::printf("busoff: node silent %.1f ms (%s before); first heartbeat after %+.1f ms: %s, fault %s (bits 0x%04x); "
              "first currents %.3f A; host enabled again %+.1f ms after\n",
              ms(gap.end - gap.start), enabled_before ? "Enabled" : "not Enabled", ms(t_first_hb - gap.end),
              first_hb ? wl::to_string(first_hb->state) : "-", first_hb ? wl::to_string(first_hb->fault_code) : "-",
              first_hb ? first_hb->fault_bits : 0, first_current, t_enable ? ms(t_enable - gap.end) : -1.0);
  std::printf("FIGURE busoff_silence_ms=%.1f\n", ms(gap.end - gap.start));
  const bool ok = enabled_before && bus_off_latched && first_current >= 0.0 && first_current <= 0.02 && !enabled_unasked;
  std::printf("busoff: %s\n", ok ? "PASS: the node came back in its safe state (Fault BusOff, zero current)" : "FAIL");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  hil::CheckArgs args;
  CLI::App app{"laprob_wrist_log_check: checks a wrist HIL scenario's bus log (see the file's header)"};
  hil::add_check_args(app, args, {"decode", "loss", "inject-frames", "injection", "restart", "busoff"});
  app.add_option("--dbc", o.dbc, "decode: the DBC file to check the frames against too");
  app.add_option("--watchdog-ms", o.watchdog_ms, "loss: the firmware's watchdog")->check(CLI::Range(1e-3, 1e6))->capture_default_str();
  app.add_option("--min-rejects", o.min_rejects, "injection: rejected frames at least")->check(CLI::Range(0, 1000000))->capture_default_str();
  app.add_option("--min-gap-ms", o.min_gap_ms, "busoff: the node's silence at least")->check(CLI::Range(0.0, 1e6))->capture_default_str();
  app.add_option("--order-tolerance", o.order_tolerance, "injection: out-of-order frames allowed")->check(CLI::Range(0, 1000000))->capture_default_str();
  app.add_option("--slack-ms", o.slack_ms, "loss: slack on the watchdog time")->check(CLI::Range(0.0, 1e6))->capture_default_str();
  app.add_option("--time-scale", o.time_scale, "a run slowed down S times: the log's times are divided by S")->check(CLI::Range(1.0, 1e6))->capture_default_str();
  app.add_flag("--informational", o.informational, "decode: report, never fail (scenarios that inject or drop frames)");
  if (const std::optional<int> rc = hil::parse_check_args(app, argc, argv)) return *rc;
  o.command = args.command;
  o.log = args.log;
  o.node = args.node;
  hil::CanLog log;
  if (!hil::load_check_log("laprob_wrist_log_check", o.log, log)) return 2;
  // A run slowed down S times (--time-scale of node and client): times back to protocol time.
  if (o.time_scale != 1.0 && !log.frames.empty()) {
    const std::int64_t t0 = log.frames.front().t_ns;
    for (hil::LogFrame& f : log.frames) {
      f.t_ns = t0 + static_cast<std::int64_t>(static_cast<double>(f.t_ns - t0) / o.time_scale);
    }
    std::printf("(time scale %g: the log's times divided by it)\n", o.time_scale);
  }
  if (o.command == "decode") return decode(o, log);
  if (o.command == "loss") return loss(o, log);
  if (o.command == "inject-frames") return inject_frames(o, log);
  if (o.command == "injection") return injection(o, log);
  if (o.command == "restart") return restart(o, log);
  return busoff(o, log);
}
