// WristLink against the real firmware (FirmwareRunner + CAN adapter on the simulated board) over an
// in-process local: bus, in lockstep: state tracking, the guard, spacing, loss, restart, command
// loss, bus-off, corrupted / replayed / foreign frames.

#include <cmath>

#include <gtest/gtest.h>

#include "laprob/can/event.hpp"
#include "laprob/firmware/fault.hpp"
#include "laprob/protocol/codec.hpp"
#include "laprob/protocol/ids.hpp"
#include "rig.hpp"

namespace laprob::wrist_link::test {
namespace {

namespace p = laprob::protocol;
namespace fw = laprob::firmware;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

p::Setpoint<double> home() { return p::Setpoint<double>{0.0, 0.0, 6.45e-3, 0.0}; }

TEST(WristLink, HomesEnablesAndTracksEveryNodeStream) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable()) << to_string(rig.procedure().error());
  rig.run_ms(1100);  // one Version period
  const NodeState& s = rig.link().state();
  EXPECT_TRUE(s.online);
  EXPECT_TRUE(s.homed);
  EXPECT_EQ(s.mode(), p::WristState::kEnabled);
  EXPECT_EQ(s.fault(), p::FaultCode::kNone);
  EXPECT_EQ(rig.node().mode(), fw::Mode::kEnabled);
  EXPECT_TRUE(s.joint.valid && s.tip_force.valid && s.motor_position.valid && s.motor_current.valid);
  ASSERT_TRUE(s.version.valid);
  EXPECT_EQ(s.version.value.protocol_major, p::kProtocolVersionMajor);
  // 1 kHz JointState and TipForce, 100 Hz heartbeat: every frame of the node accepted.
  EXPECT_GT(s.joint.count, 2000U);
  EXPECT_GT(s.tip_force.count, 2000U);
  EXPECT_GT(s.heartbeat.count, 200U);
  EXPECT_EQ(rig.link().stats().frames_rejected, 0U);
  EXPECT_EQ(rig.link().rx_counters().lost_frames, 0U);
  EXPECT_EQ(s.restarts, 0U);
  EXPECT_NEAR(s.joint.value.thrust_m, 6.45e-3, 20e-6);
  EXPECT_EQ(s.tip_force.value.status, p::ForceStatus::kValid);
  EXPECT_EQ(rig.count_events(LinkEventKind::kNodeOnline), 1U);
  EXPECT_EQ(rig.node().runner()->can().stats().rejected, 0U);
}

TEST(WristLink, SetpointIsTracked) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  p::Setpoint<double> sp = home();
  sp.pitch_rad = 10.0 * kDeg;
  sp.yaw_rad = -5.0 * kDeg;
  sp.thrust_m = 6.8e-3;
  ASSERT_EQ(rig.link().set_setpoint(sp), SetpointCheck::kOk);
  rig.run_ms(500);
  const auto& j = rig.link().state().joint.value;
  EXPECT_NEAR(j.pitch_rad, sp.pitch_rad, 0.2 * kDeg);
  EXPECT_NEAR(j.yaw_rad, sp.yaw_rad, 0.2 * kDeg);
  EXPECT_NEAR(j.thrust_m, sp.thrust_m, 10e-6);
}

TEST(WristLink, RefusedSetpointIsNeverSent) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  p::Setpoint<double> good = home();
  good.pitch_rad = 0.1;
  ASSERT_EQ(rig.link().set_setpoint(good), SetpointCheck::kOk);
  rig.run_ms(20);
  p::Setpoint<double> wild = good;
  wild.pitch_rad = 2.0;  // beyond the Setpoint signal's +-pi/2: the codec would saturate it
  EXPECT_EQ(rig.link().set_setpoint(wild), SetpointCheck::kOutsideProtocol);
  wild = good;
  wild.thrust_m = 10e-3;  // inside the protocol's range, outside ThrustMax
  EXPECT_EQ(rig.link().set_setpoint(wild), SetpointCheck::kOutsideWorkspace);
  EXPECT_EQ(rig.link().stats().setpoints_refused, 2U);
  rig.run_ms(20);
  EXPECT_DOUBLE_EQ(rig.link().setpoint().pitch_rad, 0.1);
  // What the firmware last received is still the good setpoint.
  EXPECT_NEAR(rig.node().runner()->controller().state().latest_setpoint.pose.w_x_rad, 0.1, 1e-4);
  for (const FrameRecord& r : rig.sent()) {
    const std::optional<p::CanFrame> f = to_protocol(r.frame);
    ASSERT_TRUE(f);
    p::Setpoint<double> sp;
    if (p::unpack(*f, sp)) {
      EXPECT_LE(std::fabs(sp.pitch_rad), 0.1 + 1e-9);
    }
  }
}

TEST(WristLink, EnableIsRefusedUntilAHomingCompleted) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  EXPECT_EQ(rig.link().command(p::Command::kEnable), CommandStatus::kRefusedNotHomed);
  EXPECT_EQ(rig.link().command(static_cast<p::Command>(9)), CommandStatus::kRefusedInvalid);
  ASSERT_TRUE(rig.home_and_enable());
  EXPECT_EQ(rig.link().command(p::Command::kEnable), CommandStatus::kQueued);
}

TEST(WristLink, ModeCommandsAreSpacedExceptEStop) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  ASSERT_EQ(rig.link().command(p::Command::kDisable), CommandStatus::kQueued);
  rig.cycle();
  ASSERT_EQ(rig.link().command(p::Command::kDisable), CommandStatus::kQueued);
  rig.run_ms(30);
  ASSERT_EQ(rig.link().command(p::Command::kEStop), CommandStatus::kQueued);
  EXPECT_EQ(rig.link().command(p::Command::kClearFault), CommandStatus::kRefusedEStopPending);
  rig.cycle();
  std::vector<std::int64_t> times;
  const std::uint32_t mode_id = p::make_can_id(p::MsgId::kModeCommand, 1);
  for (const FrameRecord& r : rig.sent()) {
    if (r.frame.id == mode_id) times.push_back(r.host_ns);
  }
  ASSERT_EQ(times.size(), 3U);
  EXPECT_GE(times[1] - times[0], 20000000);  // message table: ModeCommand <= 1 / 20 ms
  EXPECT_LT(times[2] - times[1], 20000000);  // EStop goes at once
  rig.run_ms(20);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kEStop);
}

TEST(WristLink, NodeLossAndRecoveryAreReported) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  rig.run_ms(100);
  rig.set_node_running(false);
  rig.run_ms(60);
  const LinkEvent* lost = rig.find_event(LinkEventKind::kNodeLost);
  ASSERT_NE(lost, nullptr);
  EXPECT_FALSE(rig.link().state().online);
  rig.set_node_running(true);
  rig.run_ms(30);
  EXPECT_NE(rig.find_event(LinkEventKind::kNodeRecovered), nullptr);
  EXPECT_TRUE(rig.link().state().online);
  EXPECT_EQ(rig.link().state().restarts, 0U);
  EXPECT_EQ(rig.link().state().losses, 1U);
}

TEST(WristLink, LossIsNoticedWithinTheHeartbeatTimeout) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  rig.run_ms(100);
  const std::int64_t last_hb = rig.link().state().heartbeat.host_ns;
  rig.set_node_running(false);
  rig.run_ms(60);
  const LinkEvent* lost = rig.find_event(LinkEventKind::kNodeLost);
  ASSERT_NE(lost, nullptr);
  const double ms = static_cast<double>(lost->time_ns - last_hb) * 1e-6;
  EXPECT_GT(ms, 35.0);
  EXPECT_LE(ms, 37.0);
}

TEST(WristLink, RestartWhileEnabledIsDetectedAndForcesARehoming) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(200);
  const std::size_t before = rig.events().size();
  rig.node().reset();
  rig.run_ms(100);
  const LinkEvent* e = rig.find_event(LinkEventKind::kNodeRestarted, before);
  ASSERT_NE(e, nullptr);
  // The first evidence: JointState without a pose (tick 1 after boot), before the heartbeat
  // Enabled -> Disabled (tick 3); one restart, one event.
  EXPECT_EQ(e->restart_reason, RestartReason::kLostReference);
  EXPECT_EQ(rig.count_events(LinkEventKind::kNodeRestarted), 1U);
  EXPECT_FALSE(rig.link().state().homed);
  EXPECT_EQ(rig.link().state().restarts, 1U);
  EXPECT_EQ(rig.link().command(p::Command::kEnable), CommandStatus::kRefusedNotHomed);
  // The restarted node's counters start at 0: accepted after the silence, nothing rejected.
  EXPECT_EQ(rig.link().stats().frames_rejected, 0U);
  ASSERT_TRUE(rig.home_and_enable());
  EXPECT_TRUE(rig.link().state().homed);
  EXPECT_EQ(rig.node().mode(), fw::Mode::kEnabled);
}

TEST(WristLink, RestartWhileDisabledAndHomedIsDetected) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.link().command(p::Command::kDisable);
  rig.run_ms(100);
  ASSERT_EQ(rig.link().state().mode(), p::WristState::kDisabled);
  ASSERT_TRUE(rig.link().state().homed);
  const std::size_t before = rig.events().size();
  rig.node().reset();
  rig.run_ms(100);
  const LinkEvent* e = rig.find_event(LinkEventKind::kNodeRestarted, before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->restart_reason, RestartReason::kLostReference);
  EXPECT_FALSE(rig.link().state().homed);
  EXPECT_EQ(rig.link().state().restarts, 1U);  // one restart, one event
}

TEST(WristLink, RestartOutOfALatchedStateIsDetected) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  rig.link().command(p::Command::kEStop);
  rig.run_ms(30);
  ASSERT_EQ(rig.link().state().mode(), p::WristState::kEStop);
  const std::size_t before = rig.events().size();
  rig.node().reset();
  rig.run_ms(100);
  const LinkEvent* e = rig.find_event(LinkEventKind::kNodeRestarted, before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->restart_reason, RestartReason::kUnexpectedDisabled);  // EStop leaves only by ClearFault
  EXPECT_EQ(rig.count_events(LinkEventKind::kNodeRestarted), 1U);
}

TEST(WristLink, ACommandedLeaveIsNoRestart) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  rig.link().command(p::Command::kEStop);
  rig.run_ms(30);
  rig.link().command(p::Command::kClearFault);
  rig.run_ms(30);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kDisabled);
  EXPECT_EQ(rig.link().state().restarts, 0U);
}

TEST(WristLink, RestartWithoutSilenceIsDetected) {
  wrist_node::NodeOptions o;
  o.reset_silence_s = 0.0;  // the node is back in the same tick
  Rig rig(o);
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(300);
  const std::size_t before = rig.events().size();
  rig.node().reset();
  rig.run_ms(50);
  ASSERT_NE(rig.find_event(LinkEventKind::kNodeRestarted, before), nullptr);
  EXPECT_FALSE(rig.link().state().homed);
}

TEST(WristLink, RestartOfAnUnhomedDisabledNodeIsSeenFromTheVersionSchedule) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().version.valid; }, 100);
  rig.run_ms(500);
  const std::size_t before = rig.events().size();
  rig.node().reset();
  rig.run_ms(200);
  const LinkEvent* e = rig.find_event(LinkEventKind::kNodeRestarted, before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->restart_reason, RestartReason::kVersionOffSchedule);
  // A long, regular run does not look like a restart.
  rig.run_ms(3000);
  EXPECT_EQ(rig.link().state().restarts, 1U);
}

TEST(WristLink, CommandLossTripsTheWatchdogWithinItsTime) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(100);
  const std::size_t before = rig.events().size();
  rig.link().stop_setpoints();
  rig.link().update(rig.now());  // the last cycle's frames; nothing sent now
  // Tick by tick: the drive must be off within the 10 ms watchdog.
  int ticks = 0;
  while (rig.node().output().drive.enable && ticks < 1000) {
    rig.node().run(1);
    ++ticks;
  }
  EXPECT_LE(ticks, 101) << "watchdog 10 ms = 100 ticks after the last setpoint";
  EXPECT_TRUE(rig.node().output().faults.has(fw::Fault::kCommandTimeout));
  rig.run_ms(30);
  const LinkEvent* e = rig.find_event(LinkEventKind::kFaultRaised, before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->fault, p::FaultCode::kCommandTimeout);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kFault);
  for (double i : rig.link().state().motor_current.value.i_A) EXPECT_LT(std::fabs(i), 0.02);
}

TEST(WristLink, BusOffIsReportedAndTheNodeIsSafe) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(100);
  const std::size_t before = rig.events().size();
  // A controller's bus-off error frame reaches every endpoint of the local bus as an event.
  rig.inject(can::make_error_frame(can::err::kBusOff));
  rig.cycle();
  const LinkEvent* e = rig.find_event(LinkEventKind::kBusEvent, before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->bus_event.kind, can::EventKind::kBusOff);
  EXPECT_EQ(rig.link().state().bus, HostBusState::kBusOff);
  EXPECT_TRUE(rig.node().bus_off());
  EXPECT_FALSE(rig.node().output().drive.enable);  // safe at once
  rig.run_ms(60);
  EXPECT_NE(rig.find_event(LinkEventKind::kNodeLost, before), nullptr);
  rig.run_ms(100);  // the node's controller restarts after 100 ms
  EXPECT_TRUE(rig.link().state().online);
  EXPECT_EQ(rig.link().state().bus, HostBusState::kActive);
  const p::Heartbeat& hb = rig.link().state().heartbeat.value;
  EXPECT_EQ(hb.state, p::WristState::kFault);
  EXPECT_NE(hb.fault_bits & p::fault_bit(p::FaultCode::kBusOff), 0);
  EXPECT_EQ(rig.link().state().restarts, 0U);
  // Clear, home, enable: back in business.
  ASSERT_TRUE(rig.home_and_enable());
}

TEST(WristLink, CorruptedAndReplayedFramesAreRejectedCountedAndCauseNoMotion) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(300);
  const fw::MotorArray before = rig.node().output().position_m;
  const std::uint32_t rejected_before = rig.node().runner()->can().stats().rejected;
  const std::size_t events_before = rig.events().size();
  // Replay: the setpoint the host just sent, twice (same counter: repeated). Corruption: a setpoint
  // commanding 40 deg with one bit flipped (bad CRC).
  rig.link().update(rig.now());
  const FrameRecord last = rig.sent().back();
  rig.inject(last.frame);
  rig.inject(last.frame);
  p::Transmitter other_host(p::Role::kHost, 1);
  p::CanFrame wild;
  other_host.encode(p::Setpoint<double>{40.0 * kDeg, 0.0, 6.45e-3, 0.0}, wild);
  wild.data[3] ^= 0x04;
  rig.inject(wild);
  rig.node().run(10);
  EXPECT_EQ(rig.node().runner()->can().stats().rejected - rejected_before, 3U);
  EXPECT_EQ(rig.node().runner()->can().rx_counters().repeated, 2U);
  EXPECT_EQ(rig.node().runner()->can().rx_counters().bad_crc, 1U);
  rig.run_ms(50);
  const LinkEvent* e = rig.find_event(LinkEventKind::kNodeRejects, events_before);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->count, 3U);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kEnabled);
  for (std::size_t m = 0; m < fw::kMotorCount; ++m) {
    EXPECT_NEAR(rig.node().output().position_m[m], before[m], 3e-6) << "motor " << m;
  }
}

TEST(WristLink, ReplayedModeCommandsAreRejected) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.run_ms(100);
  const std::uint32_t mode_id = p::make_can_id(p::MsgId::kModeCommand, 1);
  std::vector<can::Frame> commands;
  for (const FrameRecord& r : rig.sent()) {
    if (r.frame.id == mode_id) commands.push_back(r.frame);
  }
  ASSERT_EQ(commands.size(), 2U);  // Home (counter 0), Enable (counter 1)
  const std::uint32_t rejected_before = rig.node().runner()->can().stats().rejected;
  rig.inject(commands[1]);  // Enable again: the same counter, repeated
  rig.inject(commands[0]);  // Home again: 15 steps back, wrong sequence
  rig.run_ms(20);
  EXPECT_EQ(rig.node().runner()->can().stats().rejected - rejected_before, 2U);
  EXPECT_EQ(rig.node().runner()->can().rx_counters().repeated, 1U);
  EXPECT_EQ(rig.node().runner()->can().rx_counters().wrong_sequence, 1U);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kEnabled);
  // The link's next command (counter 2) is 2 steps after the resync on the replayed Home: accepted.
  rig.link().command(p::Command::kDisable);
  rig.run_ms(30);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kDisabled);
}

TEST(WristLink, CorruptNodeFramesAreRejectedByTheHost) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  p::Transmitter fake_node(p::Role::kNode, 1);
  p::Heartbeat hb;
  hb.state = p::WristState::kEnabled;
  p::CanFrame f;
  fake_node.encode(hb, f);
  f.data[2] ^= 0x01;
  rig.inject(f);
  rig.cycle();
  EXPECT_EQ(rig.link().rx_counters().bad_crc, 1U);
  EXPECT_EQ(rig.link().stats().frames_rejected, 1U);
  const LinkEvent* e = rig.find_event(LinkEventKind::kFrameRejected);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->rx_status, p::RxStatus::kBadCrc);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kDisabled);
}

TEST(WristLink, OtherNodesAndHostFramesAreIgnored) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  const std::uint64_t ignored = rig.link().stats().frames_ignored;
  p::Transmitter node2(p::Role::kNode, 2);
  p::CanFrame f;
  p::Heartbeat hb;
  hb.state = p::WristState::kFault;
  node2.encode(hb, f);
  rig.inject(f);
  p::Transmitter host(p::Role::kHost, 1);
  host.encode(p::Setpoint<double>{0.0, 0.0, 6.45e-3, 0.0}, f);  // a host frame: not the node's
  rig.inject(f);
  rig.inject(can::Frame::fd(0x051, {1, 2, 3}));
  rig.link().update(rig.now());
  EXPECT_EQ(rig.link().stats().frames_ignored - ignored, 3U);
  EXPECT_EQ(rig.link().stats().frames_rejected, 0U);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kDisabled);
}

TEST(WristLink, VersionOfAnotherMajorIsReported) {
  Rig rig;
  rig.run_until([&] { return rig.link().state().online; }, 100);
  p::Version v;
  v.protocol_major = static_cast<std::uint8_t>(p::kProtocolVersionMajor + 1);
  p::CanFrame f;
  p::pack(v, 1, 0, f);
  rig.inject(f);
  rig.cycle();
  EXPECT_NE(rig.find_event(LinkEventKind::kVersionMismatch), nullptr);
}

}  // namespace
}  // namespace laprob::wrist_link::test
