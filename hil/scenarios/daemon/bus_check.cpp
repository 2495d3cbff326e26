// laprob_daemon_bus_check: the bus side of the daemon scenarios (hil/scenarios/daemon), on a bus
// log in candump -L format (candump -L on vcan, laprob_can_dump on a local: bus), checked with the
// protocol itself. The wrist scenarios' laprob_wrist_log_check does the rest (decode, loss, busoff).
//
//   laprob_daemon_bus_check inject-frames LOG [--node N]
//       Frames that the host's receiver must count and drop, made from the log's latest frames of
//       node N (one per line, "FRAME <what> <frame>"), and one line "EXPECT <counter>=<n> ..." with
//       the increments of the daemon's lcmt_link_stats counters they must cause. Exit 3 while the
//       log does not hold the frames they are made from yet.
//   laprob_daemon_bus_check after LOG --since T [--node N]
//       After wall time T (seconds since the epoch, the scenario's action), the node must leave
//       Enabled, and the host must never bring it back: no Home, Enable or ClearFault command from the
//       host and no Enabled heartbeat after that. Prints when the node left Enabled and every host
//       command after T.
//
// Exit status: 0 pass; 1 fail; 2 usage or an unreadable log; 3 (inject-frames) not yet.

#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../wrist/can_log.hpp"
#include "../wrist/check_cli.hpp"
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
  std::optional<double> since_s;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "laprob_daemon_bus_check: %s\nusage: laprob_daemon_bus_check inject-frames LOG [--node N]\n"
               "       laprob_daemon_bus_check after LOG --since T [--node N]\n",
               why.c_str());
  std::exit(2);
}

struct Decoded {
  const hil::LogFrame* log = nullptr;
  p::CanFrame frame;
  p::MsgId msg = p::MsgId::kModeCommand;
  bool ok = false;  ///< a frame of node N that the protocol accepts as well formed (check_frame kOk)
};

std::vector<Decoded> decode_all(const hil::CanLog& log, int node) {
  std::vector<Decoded> out;
  out.reserve(log.frames.size());
  for (const hil::LogFrame& lf : log.frames) {
    Decoded d;
    d.log = &lf;
    if (const std::optional<p::CanFrame> f = wl::to_protocol(lf.frame)) {
      d.frame = *f;
      const p::FrameCheck c = p::check_frame(*f);
      d.ok = c.status == p::RxStatus::kOk && c.node_id == node;
      if (d.ok) d.msg = p::kMessages[c.msg_index].id;
    }
    out.push_back(d);
  }
  return out;
}

template <typename M>
bool unpack_as(const Decoded& d, M& m) {
  return d.ok && d.msg == M::kMsgId && p::unpack(d.frame, m);
}

std::string text(const p::CanFrame& f) { return laprob::can::format_frame(wl::to_transport(f)); }

/// The frame with its E2E CRC recomputed (a frame the CRC check passes).
p::CanFrame resealed(p::CanFrame f) {
  f.data[0] = p::e2e_crc(p::e2e_data_id(f.id), f.data.data(), f.dlc);
  return f;
}

/// A copy of `f` (a well formed frame) with one signal's raw bits set outside its range, CRC resealed:
/// check_frame() says kOutOfRange. Empty if no signal of the message has such values.
std::optional<p::CanFrame> out_of_range_copy(const p::CanFrame& f) {
  const p::FrameCheck c = p::check_frame(f);
  const p::MessageDef& m = p::kMessages[c.msg_index];
  const std::uint8_t first = m.e2e ? 2 : 0;  // CRC and counter are not signals with a range
  for (std::uint8_t i = first; i < m.signal_count; ++i) {
    const p::SignalDef& s = m.signals[i];
    const std::uint32_t all_ones = s.length >= 32 ? 0xFFFFFFFFu : ((1u << s.length) - 1u);
    for (std::uint32_t bits : {all_ones, all_ones - 1u, 0u, 1u << (s.length - 1)}) {
      std::uint64_t word = p::detail::load_word(f);
      p::detail::put_bits(word, s, bits & all_ones);
      p::CanFrame g = f;
      p::detail::store_word(word, g);
      g = resealed(g);
      if (p::check_frame(g).status == p::RxStatus::kOutOfRange) return g;
    }
  }
  return std::nullopt;
}

int inject_frames(const Options& o, const hil::CanLog& log) {
  const std::vector<Decoded> all = decode_all(log, o.node);
  const Decoded* joint = nullptr;
  const Decoded* heartbeat = nullptr;
  const Decoded* setpoint = nullptr;
  bool enabled = false;
  for (const Decoded& d : all) {
    p::Heartbeat hb;
    if (unpack_as(d, hb)) {
      heartbeat = &d;
      enabled = hb.state == p::WristState::kEnabled;
    } else if (d.ok && d.msg == p::MsgId::kJointState) {
      joint = &d;
    } else if (d.ok && d.msg == p::MsgId::kSetpoint) {
      setpoint = &d;
    }
  }
  if (joint == nullptr || heartbeat == nullptr || setpoint == nullptr || !enabled) return 3;

  // What the host's receiver (Role kHost, node N) makes of each (protocol/receiver.hpp, in its
  // order): every one is dropped, none is accepted.
  std::map<std::string, int> expect;
  auto frame = [&](const char* what, const p::CanFrame& f, const char* counter) {
    std::printf("FRAME %s %s\n", what, text(f).c_str());
    ++expect[counter];
  };
  p::CanFrame bad_crc = joint->frame;
  bad_crc.data[0] ^= 0x5A;  // the CRC byte
  frame("bad-crc-joint-state", bad_crc, "bad_crc");
  p::CanFrame short_hb = heartbeat->frame;
  short_hb.data[short_hb.dlc - 1] = 0;
  --short_hb.dlc;
  frame("short-heartbeat", short_hb, "wrong_dlc");
  if (const std::optional<p::CanFrame> oor = out_of_range_copy(joint->frame)) {
    frame("out-of-range-joint-state", *oor, "out_of_range");
  } else if (const std::optional<p::CanFrame> oor_hb = out_of_range_copy(heartbeat->frame)) {
    frame("out-of-range-heartbeat", *oor_hb, "out_of_range");
  }
  p::CanFrame unknown = joint->frame;
  unknown.id = 0x7F0u | static_cast<std::uint32_t>(o.node);  // message class 0x7F: not in the table
  frame("unknown-message-class", unknown, "unknown_id");
  p::CanFrame node0 = heartbeat->frame;
  node0.id = static_cast<std::uint32_t>(p::MsgId::kHeartbeat) << p::kNodeIdBits;  // node 0: reserved
  frame("node-0-heartbeat", resealed(node0), "unknown_id");
  p::CanFrame extended = joint->frame;
  extended.id = 0x1ABCDE00u | static_cast<std::uint32_t>(o.node);
  extended.extended = true;
  frame("extended-id", extended, "unknown_id");
  // A well formed frame of another node: ignored (not counted as a rejection, still not accepted).
  p::Heartbeat other;
  other.state = p::WristState::kFault;
  other.fault_code = p::FaultCode::kBusOff;
  other.fault_bits = p::fault_bit(p::FaultCode::kBusOff);
  p::CanFrame foreign;
  const std::uint8_t other_node = static_cast<std::uint8_t>(o.node == 2 ? 3 : 2);
  p::pack(other, other_node, 0, foreign);
  frame("foreign-node-fault-heartbeat", foreign, "other_node");
  // A replay of the host's own latest setpoint: the host sees a frame in the wrong direction; the
  // node a stale counter (it counts it in its heartbeat's RxRejectCount).
  frame("replayed-host-setpoint", setpoint->frame, "wrong_direction");
  // Last, a frame of node 15 (ignored by everyone): sent 20 ms after the others, it keeps a
  // short-lived sender on a local: bus until they are delivered (host/can local_bus.cpp drops a
  // peer it is writing to when the other end leaves).
  p::CanFrame last = foreign;
  p::pack(other, static_cast<std::uint8_t>(o.node == 15 ? 14 : 15), 0, last);
  frame("foreign-node-15-heartbeat", last, "other_node");

  std::string line = "EXPECT";
  int total = 0;
  for (const auto& [k, n] : expect) {
    line += fmt::format(" {}={}", k, n);
    total += n;
  }
  std::printf("%s dropped=%d\n", line.c_str(), total);
  return 0;
}

int after(const Options& o, const hil::CanLog& log) {
  if (!o.since_s) usage("after needs --since T");
  const auto since_ns = static_cast<std::int64_t>(*o.since_s * 1e9);
  const std::vector<Decoded> all = decode_all(log, o.node);
  bool enabled_before = false;
  std::int64_t t_left = 0;
  std::int64_t t_last = 0;
  std::string left_as;
  int enabled_again = 0;
  std::map<std::string, int> host_commands;
  std::int64_t t_first_forbidden = 0;
  std::int64_t t_last_node_frame_before = 0;
  std::int64_t t_last_enabled_hb = 0;  // the node's last Enabled heartbeat before it left Enabled
  for (const Decoded& d : all) {
    const std::int64_t t = d.log->t_ns;
    p::Heartbeat hb;
    p::ModeCommand mc;
    if (t < since_ns) {
      if (unpack_as(d, hb)) {
        enabled_before = hb.state == p::WristState::kEnabled;
        if (enabled_before) t_last_enabled_hb = t;
      }
      if (d.ok && p::message_def(d.msg).sender == p::Role::kNode) {
        t_last_node_frame_before = t;
      }
      continue;
    }
    t_last = t;
    if (unpack_as(d, hb)) {
      if (t_left == 0 && hb.state == p::WristState::kEnabled) t_last_enabled_hb = t;
      if (t_left == 0 && hb.state != p::WristState::kEnabled) {
        t_left = t;
        left_as = fmt::format("{} (fault {})", wl::to_string(hb.state), wl::to_string(hb.fault_code));
      } else if (t_left != 0 && hb.state == p::WristState::kEnabled) {
        ++enabled_again;
      }
    } else if (unpack_as(d, mc)) {
      const char* label = mc.command == p::Command::kDisable      ? "Disable"
                          : mc.command == p::Command::kEnable     ? "Enable"
                          : mc.command == p::Command::kHome       ? "Home"
                          : mc.command == p::Command::kClearFault ? "ClearFault"
                          : mc.command == p::Command::kEStop      ? "EStop"
                                                                  : "other";
      ++host_commands[label];
      if ((mc.command == p::Command::kEnable || mc.command == p::Command::kHome ||
           mc.command == p::Command::kClearFault) &&
          t_first_forbidden == 0) {
        t_first_forbidden = t;
      }
    }
  }
  auto ms = [&](std::int64_t t) { return static_cast<double>(t - since_ns) * 1e-6; };
  std::string cmds;
  for (const auto& [k, n] : host_commands) cmds += fmt::format(" {}x{}", n, k);
  std::printf("after: node %s before the action; last node frame before it %+.1f ms; left Enabled %+.1f ms as %s; "
              "bus log runs to %+.1f ms; host mode commands after the action:%s; Enabled heartbeats after leaving: %d\n",
              enabled_before ? "Enabled" : "NOT Enabled", t_last_node_frame_before ? ms(t_last_node_frame_before) : 0.0,
              t_left ? ms(t_left) : -1.0, t_left ? left_as.c_str() : "-", t_last ? ms(t_last) : -1.0,
              cmds.empty() ? " none" : cmds.c_str(), enabled_again);
  std::printf("FIGURE node_left_enabled_ms=%.1f node_last_enabled_heartbeat_ms=%.1f bus_log_after_ms=%.1f\n",
              t_left ? ms(t_left) : -1.0, t_last_enabled_hb ? ms(t_last_enabled_hb) : 0.0, t_last ? ms(t_last) : -1.0);
  // The same instant as wall time, for the daemon's side (its reaction to the node's silence).
  std::printf("LAST_ENABLED_HEARTBEAT %lld.%06lld\n", static_cast<long long>(t_last_enabled_hb / 1000000000),
              static_cast<long long>((t_last_enabled_hb % 1000000000) / 1000));
  const bool ok = enabled_before && t_left != 0 && t_first_forbidden == 0 && enabled_again == 0;
  if (!ok) {
    std::printf("after: FAIL:%s%s%s%s\n", enabled_before ? "" : " the node was not Enabled before the action;",
                t_left ? "" : " the node never left Enabled;",
                t_first_forbidden ? fmt::format(" the host sent Home/Enable/ClearFault {:+.1f} ms after it;",
                                                ms(t_first_forbidden)).c_str()
                                  : "",
                enabled_again ? " the node was Enabled again;" : "");
    return 1;
  }
  std::printf("after: PASS: the node left Enabled and the host never brought it back\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  hil::CheckArgs args;
  double since_s = 0.0;
  CLI::App app{"laprob_daemon_bus_check: the bus side of the daemon scenarios (see the file's header)"};
  hil::add_check_args(app, args, {"inject-frames", "after"});
  app.add_option("--since", since_s, "after: the scenario's action, wall time in seconds since the epoch");
  if (const std::optional<int> rc = hil::parse_check_args(app, argc, argv)) return *rc;
  o.command = args.command;
  o.log = args.log;
  o.node = args.node;
  if (app.count("--since") > 0) o.since_s = since_s;
  hil::CanLog log;
  if (!hil::load_check_log("laprob_daemon_bus_check", o.log, log)) return 2;
  if (o.command == "inject-frames") return inject_frames(o, log);
  return after(o, log);
}
