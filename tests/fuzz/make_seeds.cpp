// Writes the seed corpora of the fuzz harnesses: valid messages made by the project's own encoders
// (protocol Transmitter / pack, FRI encode from a real simulator session, teleop encode_master /
// encode_status, the shipped YAML files) plus a few edge cases, in each harness's input layout.
//
//   laprob_fuzz_make_seeds <corpus dir> <source dir>
//
// writes <corpus dir>/<harness>/<name>; tests/fuzz/corpus/ is its committed output.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_can_frames.hpp"
#include "fuzz_fri_rig.hpp"
#include "fuzz_support.hpp"
#include "fuzz_teleop_key.hpp"
#include "laprob/can/event.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/protocol/protocol.hpp"
#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/wire.hpp"
#include "laprob/wrist_link/frame_convert.hpp"

namespace {

namespace fs = std::filesystem;
namespace p = laprob::protocol;
namespace fri = laprob::fri;
namespace tw = laprob::teleop::wire;
namespace fz = laprob::fuzz;

fs::path g_out;

void write(const std::string& harness, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const fs::path dir = g_out / harness;
  fs::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void write_text(const std::string& harness, const std::string& name, const std::string& text) {
  write(harness, name, std::vector<std::uint8_t>(text.begin(), text.end()));
}

template <typename M>
p::CanFrame packed(const M& m, std::uint8_t node = p::kDefaultNodeId, std::uint8_t counter = 0) {
  p::CanFrame f;
  if (!p::pack(m, node, counter, f).frame_written()) {
    std::cerr << "make_seeds: pack refused a seed message\n";
    std::exit(1);
  }
  return f;
}

p::ModeCommand mode(p::Command c) {
  p::ModeCommand m;
  m.command = c;
  return m;
}

p::Setpoint<double> setpoint(double pitch, double yaw, double thrust, double grip) {
  p::Setpoint<double> s;
  s.pitch_rad = pitch;
  s.yaw_rad = yaw;
  s.thrust_m = thrust;
  s.grip_rad = grip;
  return s;
}

// ---- fuzz_firmware_can: u8 start, then ops (0 frame, 1 ticks, 2 bus state) -------------------

constexpr std::uint8_t kFix = fz::kCtrlFixCrc | fz::kCtrlNextCounter;  // the snapshot's counters

void fw_frame(fz::Writer& w, const p::CanFrame& f, std::uint8_t ctrl = kFix) {
  w.u8(0);
  fz::write_frame(w, f, ctrl);
}
void fw_ticks(fz::Writer& w, int n) {
  while (n > 0) {
    const int k = n > 32 ? 32 : n;
    w.u8(1);
    w.u8(static_cast<std::uint8_t>(k - 1));
    n -= k;
  }
}

void firmware_seeds() {
  const std::string h = "fuzz_firmware_can";
  const double thrust = 6.45e-3;
  {  // booted: home, feed setpoints
    fz::Writer w;
    w.u8(0);
    fw_frame(w, packed(mode(p::Command::kHome)));
    for (int i = 0; i < 20; ++i) {
      fw_frame(w, packed(setpoint(0, 0, thrust, 0.2)));
      fw_ticks(w, 10);
    }
    write(h, "booted-home", w.out);
  }
  {  // homed: parameter reads and writes (valid, out of range, unknown, read-only), then enable
    fz::Writer w;
    w.u8(1);
    p::ParamWrite pw;
    pw.param_id = static_cast<std::uint8_t>(p::ParamId::kWatchdogTimeout);
    pw.value = 0.05f;
    fw_frame(w, packed(pw));
    fw_ticks(w, 2);
    pw.param_id = static_cast<std::uint8_t>(p::ParamId::kCurrentLimit);
    pw.value = 1000.0f;
    fw_frame(w, packed(pw));
    fw_ticks(w, 2);
    pw.param_id = static_cast<std::uint8_t>(p::ParamId::kForceConstant);
    pw.value = 12.0f;
    fw_frame(w, packed(pw));
    fw_ticks(w, 2);
    pw.param_id = 0xEE;
    fw_frame(w, packed(pw));
    fw_ticks(w, 2);
    p::ParamReadRequest pr;
    pr.param_id = static_cast<std::uint8_t>(p::ParamId::kNodeId);
    fw_frame(w, packed(pr));
    fw_ticks(w, 2);
    fw_frame(w, packed(mode(p::Command::kEnable)));
    for (int i = 0; i < 10; ++i) {
      fw_frame(w, packed(setpoint(0.1 * i / 10, -0.05, thrust, 0.3)));
      fw_ticks(w, 10);
    }
    write(h, "homed-params-enable", w.out);
  }
  {  // enabled: a bend ramp, then e-stop and clear
    fz::Writer w;
    w.u8(2);
    for (int i = 0; i < 40; ++i) {
      fw_frame(w, packed(setpoint(0.3 * std::sin(i * 0.1), 0.3 * std::cos(i * 0.1) - 0.3, thrust + 1e-4, 0.5)));
      fw_ticks(w, 10);
    }
    fw_frame(w, packed(mode(p::Command::kEStop)));
    fw_ticks(w, 10);
    fw_frame(w, packed(mode(p::Command::kClearFault)));
    fw_ticks(w, 10);
    write(h, "enabled-ramp-estop", w.out);
  }
  {  // enabled: the rejections (bad CRC, wrong DLC, extended, remote, other node, repeated
     // counter, wrong direction), a bus-off spell, and a setpoint beyond the workspace
    fz::Writer w;
    w.u8(2);
    p::CanFrame f = packed(setpoint(0, 0, thrust, 0.2));
    p::CanFrame bad = f;
    bad.data[3] ^= 0x10;
    fw_frame(w, bad, fz::kCtrlNextCounter);  // CRC now wrong
    p::CanFrame dlc = f;
    dlc.dlc = 7;
    fw_frame(w, dlc, kFix);
    p::CanFrame ext = f;
    ext.extended = true;
    fw_frame(w, ext, kFix);
    p::CanFrame rtr = f;
    rtr.remote = true;
    fw_frame(w, rtr, kFix);
    fw_frame(w, packed(setpoint(0, 0, thrust, 0.2), 7), kFix);
    fw_frame(w, packed(mode(p::Command::kEStop)), fz::kCtrlFixCrc);  // counter 0: repeated or jump
    p::Heartbeat hb;
    fw_frame(w, packed(hb), kFix);
    fw_ticks(w, 5);
    w.u8(2);
    w.u8(static_cast<std::uint8_t>(3));  // bus-off
    w.u8(255);
    w.u8(0);
    fw_ticks(w, 50);
    w.u8(2);
    w.u8(0);
    w.u8(0);
    w.u8(0);
    fw_frame(w, packed(setpoint(1.5, 1.5, 0.02, 2.0)));
    fw_ticks(w, 30);
    write(h, "enabled-rejections", w.out);
  }
}

// ---- fuzz_protocol_codec: ops 0 frame, 1 encode ------------------------------------------------

void protocol_seeds() {
  const std::string h = "fuzz_protocol_codec";
  p::Transmitter host(p::Role::kHost, 1), node(p::Role::kNode, 1);
  fz::Writer w;
  auto frame = [&](const p::CanFrame& f) {
    w.u8(0);
    fz::write_frame(w, f);
  };
  p::CanFrame f;
  for (int i = 0; i < 3; ++i) {
    host.encode(setpoint(0.1 * i, -0.2, 6e-3, 0.4), f);
    frame(f);
    host.encode(mode(p::Command::kEnable), f);
    frame(f);
    p::JointState<double> js;
    js.pitch_rad = 0.1 * i;
    js.thrust_m = 6e-3;
    node.encode(js, f);
    frame(f);
    p::Heartbeat hb;
    hb.state = p::WristState::kEnabled;
    node.encode(hb, f);
    frame(f);
    p::TipForce<double> tf;
    tf.status = p::ForceStatus::kValid;
    tf.fx_N = 0.5;
    tf.fz_N = -1.0;
    node.encode(tf, f);
    frame(f);
  }
  p::MotorPosition<double> mp;
  mp.q_m = {1e-3, -2e-3, 3e-3, 0};
  node.encode(mp, f);
  frame(f);
  p::MotorCurrent<double> mc;
  mc.i_A = {0.5, -0.5, 1.0, 0};
  node.encode(mc, f);
  frame(f);
  p::Version v;
  v.protocol_major = p::kProtocolVersionMajor;
  v.git_hash = 0xABCDEF;
  node.encode(v, f);
  frame(f);
  p::ParamResponse prsp;
  prsp.param_id = 5;
  prsp.value = 0.01f;
  node.encode(prsp, f);
  frame(f);
  p::ParamWrite pw;
  pw.param_id = 5;
  pw.value = 0.02f;
  host.encode(pw, f);
  frame(f);
  write(h, "both-directions", w.out);

  fz::Writer e;  // encode ops: a setpoint (double), a saturated one, a NaN one, a tip force (float)
  e.u8(1);
  e.u8(2);
  e.f64(0.1);
  e.f64(-0.1);
  e.f64(6e-3);
  e.f64(0.5);
  e.u8(1);
  e.u8(3);
  e.u8(1);
  e.u8(2);
  e.f64(100.0);
  e.f64(-std::numeric_limits<double>::infinity());
  e.f64(1.0);
  e.f64(0.0);
  e.u8(2);
  e.u8(4);
  e.u8(1);
  e.u8(2);
  e.f64(std::numeric_limits<double>::quiet_NaN());
  e.f64(0);
  e.f64(0);
  e.f64(0);
  e.u8(1);
  e.u8(0);
  e.u8(1);
  e.u8(11 + 4);
  e.u8(0);
  e.f32(1.5f);
  e.f32(-2.5f);
  e.f32(0.25f);
  e.u8(1);
  e.u8(0);
  e.u8(1);
  e.u8(7);  // ParamWrite with an infinite value
  e.u32(0);
  e.u32(4);
  e.f32(std::numeric_limits<float>::infinity());
  e.u8(1);
  e.u8(9);
  write(h, "encode", e.out);
}

// ---- fuzz_wrist_link: 0 frame, 3 raw, 4 event, 5 update, 6 setpoint, 7 command ---------------

void wrist_link_seeds() {
  const std::string h = "fuzz_wrist_link";
  p::Transmitter node(p::Role::kNode, 1);
  fz::Writer w;
  auto frame = [&](const auto& msg) {
    p::CanFrame f;
    node.encode(msg, f);
    w.u8(0);
    fz::write_frame(w, f);
  };
  auto update = [&](int ms) {
    w.u8(5);
    w.u16(static_cast<std::uint16_t>(ms * 100));
  };
  auto heartbeat = [&](p::WristState s) {
    p::Heartbeat hb;
    hb.state = s;
    frame(hb);
  };
  auto joint = [&](double thrust) {
    p::JointState<double> js;
    js.thrust_m = thrust;
    frame(js);
  };
  p::Version v;
  v.protocol_major = p::kProtocolVersionMajor;
  frame(v);
  heartbeat(p::WristState::kDisabled);
  update(1);
  w.u8(7);
  w.u8(static_cast<std::uint8_t>(p::Command::kHome));
  for (int i = 0; i < 3; ++i) {
    heartbeat(p::WristState::kHoming);
    joint(0.0);
    update(10);
  }
  heartbeat(p::WristState::kDisabled);
  update(1);
  joint(6.45e-3);
  update(1);
  w.u8(7);
  w.u8(static_cast<std::uint8_t>(p::Command::kEnable));
  w.u8(6);
  w.f64(0.1);
  w.f64(0.0);
  w.f64(6.45e-3);
  w.f64(0.3);
  for (int i = 0; i < 5; ++i) {
    heartbeat(p::WristState::kEnabled);
    joint(6.45e-3);
    p::TipForce<double> tf;
    tf.status = p::ForceStatus::kValid;
    tf.fx_N = 0.1 * i;
    frame(tf);
    p::MotorCurrent<double> mc;
    frame(mc);
    p::MotorPosition<double> mp;
    frame(mp);
    update(1);
  }
  p::ParamResponse pr;
  frame(pr);
  update(1);
  write(h, "home-enable-stream", w.out);

  fz::Writer e;  // events, foreign and malformed frames, a silent node, a NaN setpoint
  e.u8(4);
  e.u8(static_cast<std::uint8_t>(laprob::can::EventKind::kErrorPassive));
  e.u8(0);
  e.u8(130);
  e.u8(0);
  e.u32(0);
  e.u8(4);
  e.u8(static_cast<std::uint8_t>(laprob::can::EventKind::kBusOff));
  e.u8(0);
  e.u8(255);
  e.u8(0);
  e.u32(0);
  e.u8(3);  // an FD frame
  e.u32(0x021);
  e.u8(12);
  e.u8(laprob::can::kFdFdf);
  e.u8(0);
  for (int i = 0; i < 12; ++i) e.u8(static_cast<std::uint8_t>(i));
  e.u8(3);  // an error frame
  e.u32(laprob::can::kErrFlag | laprob::can::err::kBusOff);
  e.u8(8);
  e.u8(0);
  e.u8(0);
  for (int i = 0; i < 8; ++i) e.u8(0);
  e.u8(3);  // classic with DLC 12 in len8_dlc
  e.u32(0x051);
  e.u8(8);
  e.u8(0);
  e.u8(12);
  for (int i = 0; i < 8; ++i) e.u8(0);
  e.u8(5);
  e.u16(100);
  e.u8(6);
  e.f64(std::numeric_limits<double>::quiet_NaN());
  e.f64(0);
  e.f64(0);
  e.f64(0);
  e.u8(5);
  e.u16(5000);
  write(h, "events-malformed", e.out);
}

// ---- fuzz_can_text ------------------------------------------------------------------------------

void can_text_seeds() {
  const std::string h = "fuzz_can_text";
  const char* lines[] = {"123#DEADBEEF",   "12345678#01",     "123#R",           "123#R8",
                         "123##1AABB",     "123#11.22.33",    "123#0011223344556677_F",
                         "20000040#0000000000000000",          "041#5A10000000000000", "7FF#",
                         "800#00",         "123##",           "123#0"};
  int i = 0;
  for (const char* l : lines) write_text(h, "line-" + std::to_string(i++), l);
}

// ---- fuzz_fri_monitoring / fuzz_fri_command: a real session of the simulator and the client ---

/// Records what passes through a datagram endpoint.
class Tap final : public fri::DatagramTransport {
 public:
  explicit Tap(fri::DatagramTransport& inner) : inner_(inner) {}
  fri::ReceiveStatus receive(std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                             fri::Endpoint* from) override {
    const fri::ReceiveStatus st = inner_.receive(buffer, capacity, size, from);
    if (st == fri::ReceiveStatus::kDatagram) received.emplace_back(buffer, buffer + *size);
    return st;
  }
  fri::SendStatus send(const std::uint8_t* data, std::size_t size, const fri::Endpoint& to) override {
    return inner_.send(data, size, to);
  }
  int poll_fd() const override { return -1; }
  fri::Endpoint local() const override { return inner_.local(); }
  std::vector<std::vector<std::uint8_t>> received;

 private:
  fri::DatagramTransport& inner_;
};

/// A monitoring-harness record: 1 ms step, the daemon's command "last command + offset".
void monitoring_record(fz::Writer& w, const std::vector<std::uint8_t>& d, std::int8_t offset_mrad) {
  w.u8(static_cast<std::uint8_t>((1u << 4) | 1u));
  w.u16(static_cast<std::uint16_t>(d.size()));
  w.bytes(d.data(), d.size());
  for (int j = 0; j < 7; ++j) w.u8(static_cast<std::uint8_t>(offset_mrad));
}

void command_record(fz::Writer& w, const fri::CommandMessage& c, bool through_pipe = false,
                    bool seal = false) {
  std::uint8_t buf[fri::kMaxDatagramBytes];
  fri::EncodeOptions o;
  o.seal = seal;
  const fri::EncodeResult r = fri::encode(c, buf, sizeof buf, o);
  if (r.status != fri::EncodeStatus::kOk) {
    std::cerr << "make_seeds: FRI encode failed\n";
    std::exit(1);
  }
  w.u8(static_cast<std::uint8_t>((10u << 2) | (seal ? 0x02u : 0u) | (through_pipe ? 0x01u : 0u)));
  w.u16(static_cast<std::uint16_t>(r.size));
  w.bytes(buf, r.size);
}

void fri_seeds() {
  {  // monitoring: the whole session as the client receives it
    fri::MemoryPipe pipe(16, 2048);
    laprob::iiwa_sim::Simulator sim(fz::FriRig::config(), &pipe.b(), fz::kFriStartNs);
    Tap tap(pipe.a());
    fri::Client client(fri::ClientConfig{}, &tap);
    std::int64_t t = fz::kFriStartNs;
    auto cycle = [&] {
      sim.step(t);
      fri::Command c;
      if (client.commanding() || client.session_state() == fri::SessionState::kCommandingWait) {
        c.joint_position_rad = client.last_command_rad();
      }
      client.update(c, t + 100'000);
      sim.step(t + 200'000);
      t += 1'000'000;
    };
    sim.open_session();
    std::size_t mark[4] = {0, 0, 0, 0};
    for (int i = 0; i < 400 && sim.state().session != fri::SessionState::kMonitoringReady; ++i) cycle();
    mark[0] = tap.received.size();
    sim.start_commanding();
    for (int i = 0; i < 400 && sim.state().session != fri::SessionState::kCommandingActive; ++i) cycle();
    mark[1] = tap.received.size();
    for (int i = 0; i < 30; ++i) cycle();
    mark[2] = tap.received.size();
    sim.stop_commanding();
    for (int i = 0; i < 5; ++i) cycle();
    sim.close_session();
    for (int i = 0; i < 3; ++i) cycle();
    mark[3] = tap.received.size();
    const auto& m = tap.received;
    auto piece = [&](const std::string& name, std::size_t from, std::size_t to, std::int8_t off) {
      fz::Writer w;
      for (std::size_t i = from; i < to && i < from + 25; ++i) monitoring_record(w, m[i], off);
      write("fuzz_fri_monitoring", name, w.out);
    };
    piece("session-open", 0, mark[0], 0);
    piece("commanding-start", mark[0] > 5 ? mark[0] - 5 : 0, mark[1] + 10, 1);
    piece("commanding-active", mark[1], mark[2], -2);
    piece("session-close", mark[2], mark[3], 0);
    // One sealed message (checked with verify_end_of_message) and a garbage datagram.
    fri::MonitoringMessage msg;
    if (fri::decode(m[mark[1]].data(), m[mark[1]].size(), &msg) == fri::DecodeStatus::kOk) {
      std::uint8_t buf[fri::kMaxDatagramBytes];
      fri::EncodeOptions o;
      o.seal = true;
      const fri::EncodeResult r = fri::encode(msg, buf, sizeof buf, o);
      fz::Writer w;
      w.u8(static_cast<std::uint8_t>((1u << 4) | 0x0Cu));
      w.u16(static_cast<std::uint16_t>(r.size));
      w.bytes(buf, r.size);
      w.u8(0x10);
      w.u16(3);
      w.u8(0x0A);
      w.u8(0xFF);
      w.u8(0xFF);
      write("fuzz_fri_monitoring", "sealed-and-garbage", w.out);
    }
  }
  for (int active = 0; active < 2; ++active) {  // commands, as the harness feeds them
    fz::FriRig rig;
    if (!rig.prepare(active != 0)) {
      std::cerr << "make_seeds: the FRI rig did not reach its start session\n";
      std::exit(1);
    }
    fz::Writer w;
    w.u8(static_cast<std::uint8_t>(active));
    std::uint32_t own = 1000;
    std::uint8_t buf[2048];
    std::size_t sz = 0;
    fri::Endpoint from;
    for (int i = 0; i < 20; ++i) {
      fri::CommandMessage c;
      c.header.message_identifier = fri::kCommandMessageId;
      c.header.sequence_counter = ++own;
      c.header.reflected_sequence_counter = rig.simulator.last_message().header.sequence_counter;
      if (active != 0) {
        laprob::iiwa7::Joints q = rig.simulator.state().commanded_rad;
        q[0] += 1e-4 * i;  // a slow move of joint 1
        c.command_data = fri::CommandData{};
        c.command_data->joint_position = fri::to_joint_values(q);
      }
      const bool pipe_path = (i % 5) == 4;
      command_record(w, c, pipe_path, i == 7);
      // Mirror the harness: deliver, advance, step, drain.
      std::uint8_t enc[fri::kMaxDatagramBytes];
      fri::EncodeOptions o;
      o.seal = i == 7;
      const fri::EncodeResult r = fri::encode(c, enc, sizeof enc, o);
      if (pipe_path) {
        rig.pipe.a().send(enc, r.size, rig.pipe.b().local());
      } else {
        rig.simulator.inject_datagram(enc, r.size, rig.t);
      }
      rig.t += 1'000'000;
      rig.simulator.step(rig.t);
      while (rig.pipe.a().receive(buf, sizeof buf, &sz, &from) == fri::ReceiveStatus::kDatagram) {
      }
    }
    if (active != 0) {  // then a command far outside the limits, and a non-finite one
      fri::CommandMessage c;
      c.header.message_identifier = fri::kCommandMessageId;
      c.header.sequence_counter = ++own;
      c.header.reflected_sequence_counter = rig.simulator.last_message().header.sequence_counter + 1;
      laprob::iiwa7::Joints q = rig.simulator.state().commanded_rad;
      q[3] = 3.0;
      c.command_data = fri::CommandData{};
      c.command_data->joint_position = fri::to_joint_values(q);
      command_record(w, c);
      q[3] = std::numeric_limits<double>::quiet_NaN();
      c.command_data->joint_position = fri::to_joint_values(q);
      c.header.reflected_sequence_counter += 1;
      command_record(w, c);
    }
    write("fuzz_fri_command", active != 0 ? "active-slow-move" : "monitoring-headers", w.out);
  }
}

// ---- fuzz_teleop_wire: u8 mode, records (u8 flags, u16 size, bytes) ----------------------------

void teleop_record(fz::Writer& w, std::uint8_t flags, const std::uint8_t* d, std::size_t n) {
  w.u8(flags);
  w.u16(static_cast<std::uint16_t>(n));
  w.bytes(d, n);
}

void teleop_seeds() {
  const laprob::teleop::HmacSha512_256 hmac(fz::teleop_test_key());
  for (int authenticated = 0; authenticated < 2; ++authenticated) {
    const tw::Authenticator* auth = authenticated != 0 ? &hmac : nullptr;
    fz::Writer w;
    w.u8(static_cast<std::uint8_t>(authenticated));
    for (std::uint32_t i = 0; i < 12; ++i) {
      tw::MasterPacket m;
      m.header.sequence = 100 + i;
      m.header.timestamp_ns = 5'000'000'000ull + i * 1'000'000ull;
      m.reading.p_master_handle_m = Eigen::Vector3d(0.01 * i, -0.02, 0.03);
      m.reading.q_master_handle = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitZ()));
      m.reading.gripper_rad = 0.3;
      m.reading.buttons = laprob::teleop::buttons::kOperatorPresent | (i > 8 ? laprob::teleop::buttons::kClutch : 0u);
      m.session = fz::kTeleopFuzzSession;
      tw::MasterDatagram d;
      tw::encode_master(m, auth, d);
      teleop_record(w, static_cast<std::uint8_t>(i == 5 ? 0x02 : 0x00), d.data(), d.size());  // one replay
    }
    tw::StatusPacket s;
    s.header.sequence = 7;
    s.state = 2;
    s.following = true;
    s.echo_sequence = 111;
    s.session = fz::kTeleopFuzzSession;
    tw::StatusDatagram sd;
    tw::encode_status(s, auth, sd);
    teleop_record(w, 0x01, sd.data(), sd.size());
    // Edge cases: a NaN position, an unknown button, a short datagram, a stale sequence, a datagram
    // of another session (a recording) and one without a nonce (a console before the status).
    tw::MasterPacket bad;
    bad.session = fz::kTeleopFuzzSession;
    bad.header.sequence = 200;
    bad.header.timestamp_ns = 6'000'000'000ull;
    bad.reading.p_master_handle_m.x() = std::numeric_limits<double>::quiet_NaN();
    tw::MasterDatagram d;
    tw::encode_master(bad, auth, d);
    teleop_record(w, 0x00, d.data(), d.size());
    bad.reading.p_master_handle_m.x() = 0.0;
    bad.reading.buttons = 1u << 20;
    tw::encode_master(bad, auth, d);
    teleop_record(w, 0x00, d.data(), d.size());
    teleop_record(w, 0x00, d.data(), 60);
    bad.reading.buttons = 0;
    bad.header.sequence = 50;
    tw::encode_master(bad, auth, d);
    teleop_record(w, 0x00, d.data(), d.size());
    bad.header.sequence = 300;
    bad.header.timestamp_ns = 7'000'000'000ull;
    bad.session = fz::kTeleopFuzzSession ^ 0x8000000000000000ull;
    tw::encode_master(bad, auth, d);
    teleop_record(w, 0x00, d.data(), d.size());
    bad.session = tw::kNoSession;
    tw::encode_master(bad, auth, d);
    teleop_record(w, 0x00, d.data(), d.size());
    write("fuzz_teleop_wire", authenticated != 0 ? "signed-stream" : "unsigned-stream", w.out);
  }
}

// ---- fuzz_config_yaml ---------------------------------------------------------------------------

void config_seeds(const fs::path& src) {
  const std::string h = "fuzz_config_yaml";
  for (const char* f : {"sim.yaml", "real-hardware.yaml"}) {
    std::ifstream in(src / "config" / f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    write_text(h, f, ss.str());
  }
  write_text(h, "empty-map", "{}\n");
  write_text(h, "loop-only", "loop:\n  period_s: 0.002\n  realtime: false\n");
  write_text(h, "unknown-key", "loop:\n  period_s: 0.001\n  perod_s: 2\n");
  write_text(h, "out-of-range", "arm:\n  port: 70000\n  send_period_ms: 0\n");
  write_text(h, "not-finite", "loop:\n  period_s: .nan\nwrist:\n  thrust_m: .inf\n");
  write_text(h, "wrong-types", "loop: [1, 2]\narm:\n  bind_address: {a: 1}\n");
  write_text(h, "anchors", "a: &x {period_s: 0.001}\nloop: *x\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: laprob_fuzz_make_seeds <corpus dir> <source dir>\n";
    return 2;
  }
  g_out = argv[1];
  const fs::path src = argv[2];
  firmware_seeds();
  protocol_seeds();
  wrist_link_seeds();
  can_text_seeds();
  fri_seeds();
  teleop_seeds();
  config_seeds(src);
  return 0;
}
