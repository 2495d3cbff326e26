// The arm link with a 6-axis arm (issue 9: the UR5e as the driving mechanism): FRI's repeated joint
// fields carry 6 values (codec round trip, to_joints / to_joint_values), the command guard limits 6
// joints on the configured arm's limits and speeds and holds the 7th slot at 0, and the client runs
// a whole session against the simulator configured with the same arm (iiwa_sim::with_arm), in
// lockstep over an in-memory pipe. A 7-joint client never commands a 6-joint robot.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "laprob/common/arms/examples.hpp"
#include "laprob/fri/client.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/fri/command_guard.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"

namespace {

using namespace laprob;
using fri::SessionState;
using iiwa7::Joints;

constexpr double kDt = 1e-3;
constexpr double kPi = 3.14159265358979323846;

// The UR5e's limits in the guard, as the daemon puts them (mechanism.cpp, arm_link_config).
fri::GuardConfig ur5e_guard() {
  const arms::Description d = arms::ur5e();
  fri::GuardConfig g;
  g.joint_count = 6;
  g.arm.q_min_rad.setZero();
  g.arm.q_max_rad.setZero();
  g.arm.qd_max_rad_s.setOnes();
  for (int i = 0; i < 6; ++i) {
    g.arm.q_min_rad[i] = d.joints[static_cast<std::size_t>(i)].min;
    g.arm.q_max_rad[i] = d.joints[static_cast<std::size_t>(i)].max;
    g.arm.qd_max_rad_s[i] = d.joints[static_cast<std::size_t>(i)].max_speed;
  }
  return g;
}

Joints ur5e_home() {
  Joints q = Joints::Zero();
  q.head(6) = *arms::ur5e().home;
  return q;
}

TEST(FriSixJoints, CodecRoundTripsSixJointValues) {
  const double q[6] = {0.1, -1.5, 1.4, -1.6, -1.57, 0.3};
  fri::MonitoringMessage m;
  m.header = {fri::kMonitoringMessageId, 17, 4};
  fri::RobotInfo ri;
  ri.number_of_joints = 6;
  ri.drive_state_count = 6;
  ri.drive_state.fill(fri::DriveState::kActive);
  m.robot_info = ri;
  fri::MonitorData md;
  md.measured_joint_position = fri::make_joint_values(q, 6);
  md.measured_torque = fri::make_joint_values(q, 6);
  md.commanded_joint_position = fri::make_joint_values(q, 6);
  md.external_torque = fri::make_joint_values(q, 6);
  m.monitor_data = md;
  fri::IpoData ipo;
  ipo.joint_position = fri::make_joint_values(q, 6);
  m.ipo_data = ipo;
  std::uint8_t buffer[fri::kMaxDatagramBytes];
  const fri::EncodeResult e = fri::encode(m, buffer, sizeof buffer);
  ASSERT_EQ(e.status, fri::EncodeStatus::kOk);
  fri::MonitoringMessage back;
  ASSERT_EQ(fri::decode(buffer, e.size, &back), fri::DecodeStatus::kOk);
  ASSERT_TRUE(back.robot_info && back.robot_info->number_of_joints);
  EXPECT_EQ(*back.robot_info->number_of_joints, 6);
  EXPECT_EQ(back.robot_info->drive_state_count, 6);
  ASSERT_TRUE(back.monitor_data && back.monitor_data->measured_joint_position && back.ipo_data);
  const fri::JointValues& mq = *back.monitor_data->measured_joint_position;
  ASSERT_EQ(mq.count, 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(mq.value[static_cast<std::size_t>(i)], q[i]);
  EXPECT_EQ(back.monitor_data->external_torque->count, 6);
  EXPECT_EQ(back.ipo_data->joint_position->count, 6);

  // to_joints with the arm's count: the 6 values and a 0 in the 7th slot; any other count: none.
  const std::optional<Joints> j = fri::to_joints(back.monitor_data->measured_joint_position, 6);
  ASSERT_TRUE(j.has_value());
  for (int i = 0; i < 6; ++i) EXPECT_EQ((*j)[i], q[i]);
  EXPECT_EQ((*j)[6], 0.0);
  EXPECT_FALSE(fri::to_joints(back.monitor_data->measured_joint_position).has_value());  // 7 expected
  EXPECT_FALSE(fri::to_joints(back.monitor_data->measured_joint_position, 5).has_value());
  const Joints seven = (Joints() << 1, 2, 3, 4, 5, 6, 7).finished();
  EXPECT_FALSE(fri::to_joints(fri::to_joint_values(seven), 6).has_value());

  // A command of 6 joints, and the 7th slot of the vector not sent.
  fri::CommandMessage c;
  c.header = {fri::kCommandMessageId, 5, 17};
  c.command_data = fri::CommandData{};
  c.command_data->joint_position = fri::to_joint_values(seven, 6);
  const fri::EncodeResult ce = fri::encode(c, buffer, sizeof buffer);
  ASSERT_EQ(ce.status, fri::EncodeStatus::kOk);
  fri::CommandMessage cb;
  ASSERT_EQ(fri::decode(buffer, ce.size, &cb), fri::DecodeStatus::kOk);
  ASSERT_TRUE(cb.command_data && cb.command_data->joint_position);
  EXPECT_EQ(cb.command_data->joint_position->count, 6);
  const std::optional<Joints> cq = fri::to_joints(cb.command_data->joint_position, 6);
  ASSERT_TRUE(cq.has_value());
  EXPECT_TRUE((cq->head(6) - seven.head(6)).isZero(0.0));
  EXPECT_EQ((*cq)[6], 0.0);
}

TEST(FriSixJoints, GuardLimitsSixJointsOnTheArmsLimitsAndHoldsTheSeventhSlotAtZero) {
  const fri::GuardConfig config = ur5e_guard();
  fri::CommandGuard guard(config);
  // A seed with garbage in the 7th slot: ignored, 0.
  Joints seed = ur5e_home();
  seed[6] = 2.0;
  fri::GuardReport r;
  guard.seed(seed, &r);
  ASSERT_TRUE(guard.seeded());
  EXPECT_EQ(r.position_mask, 0);
  EXPECT_EQ(guard.last_rad()[6], 0.0);
  EXPECT_TRUE((guard.last_rad().head(6) - ur5e_home().head(6)).isZero(0.0));

  // A feasible target stream passes through unchanged; the 7th slot's value is never looked at
  // (not a jump, not a NaN: it is not a joint of this arm).
  Joints target = ur5e_home();
  for (int k = 1; k <= 1000; ++k) {
    target[5] = ur5e_home()[5] + 0.5 * (1.0 - std::cos(kPi * k / 1000.0)) * 0.2;  // 0.2 rad in 1 s
    Joints sent = target;
    sent[6] = k % 2 ? std::numeric_limits<double>::quiet_NaN() : 5.0;
    const Joints q = guard.step(&sent, kDt, &r);
    ASSERT_FALSE(r.refused()) << k;
    EXPECT_FALSE(r.limited()) << k;
    EXPECT_EQ(q[6], 0.0);
    EXPECT_TRUE((q.head(6) - target.head(6)).isZero(0.0)) << k;
  }
  // Joint 6 asked to move faster than the UR5e's 180 deg/s: limited to it (joint 6 = bit 5).
  target = guard.last_rad();
  target[5] += 0.05;  // 50 rad/s asked
  Joints q = guard.step(&target, kDt, &r);
  EXPECT_NE(r.velocity_mask & 0x20, 0);
  for (int k = 0; k < 200; ++k) {
    const Joints before = guard.last_rad();
    q = guard.step(&target, kDt, &r);
    EXPECT_LE(std::abs(q[5] - before[5]), config.arm.qd_max_rad_s[5] * kDt * (1.0 + 1e-9));
  }
  EXPECT_NEAR(q[5], target[5], 1e-12);  // converged once the stream stood still
  // The elbow (joint 3, +-180 deg) at its limit: clamped to it, never beyond.
  for (int k = 0; k < 3000; ++k) {
    target = guard.last_rad();
    target[2] = std::min(target[2] + 0.002, kPi + 0.05);
    q = guard.step(&target, kDt, &r);
    ASSERT_LE(q[2], config.arm.q_max_rad[2]);
  }
  EXPECT_NEAR(q[2], kPi, 1e-9);
  EXPECT_GT(guard.counters().position, 0u);
  // A NaN in one of the 6 joints is refused; a jump of one of them too.
  target = guard.last_rad();
  target[0] = std::numeric_limits<double>::quiet_NaN();
  guard.step(&target, kDt, &r);
  EXPECT_TRUE(r.refused_non_finite);
  target = guard.last_rad();
  target[4] += 0.3;
  guard.step(&target, kDt, &r);
  EXPECT_TRUE(r.refused_distance);
  EXPECT_EQ(r.jump_joint, 4);
  EXPECT_EQ(guard.last_rad()[6], 0.0);
}

// Client and simulator in lockstep (the test owns the clock), as test_fri_lockstep's rig.
struct Link {
  Link(const iiwa_sim::Config& s, const fri::ClientConfig& c)
      : pipe(64, 2048), sim(s, &pipe.b(), t), client(c, &pipe.a()) {}
  void cycle(const fri::Command& command) {
    sim.step(t);
    client.update(command, t + 100'000);
    sim.step(t + 200'000);
    t += 1'000'000;
  }
  fri::Command hold() const {
    fri::Command c;
    if (client.commanding() || client.session_state() == SessionState::kCommandingWait) {
      c.joint_position_rad = client.last_command_rad();
    }
    return c;
  }
  std::int64_t t = 1'000'000'000;
  fri::MemoryPipe pipe;
  iiwa_sim::Simulator sim;
  fri::Client client;
};

iiwa_sim::Config ur5e_sim() {
  iiwa_sim::Config s;
  s.auto_command = true;
  return iiwa_sim::with_arm(s, arms::ur5e());
}

TEST(FriSixJoints, ClientCommandsASixJointArmThroughTheSimulator) {
  const iiwa_sim::Config sc = ur5e_sim();
  EXPECT_EQ(sc.joint_count, 6);
  EXPECT_FALSE(sc.gravity_modelled);
  EXPECT_TRUE((sc.q_start_rad - ur5e_home()).isZero(1e-15));  // the iiwa's start pose does not fit
  fri::ClientConfig cc;
  cc.guard = ur5e_guard();
  Link link(sc, cc);
  ASSERT_TRUE(link.sim.open_session());
  for (int k = 0; k < 300 && !link.client.commanding(); ++k) link.cycle(link.hold());
  ASSERT_TRUE(link.client.commanding());
  // The robot's messages carry 6 joints.
  const fri::MonitoringMessage& m = link.sim.last_message();
  ASSERT_TRUE(m.robot_info && m.robot_info->number_of_joints && m.monitor_data);
  EXPECT_EQ(*m.robot_info->number_of_joints, 6);
  EXPECT_EQ(m.monitor_data->measured_joint_position->count, 6);
  EXPECT_EQ(m.monitor_data->measured_torque->count, 6);
  EXPECT_EQ(m.ipo_data->joint_position->count, 6);
  // Gravity is not modelled on this arm: the measured torque is the external torque (here 0).
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m.monitor_data->measured_torque->value[static_cast<std::size_t>(i)], 0.0);

  // A 1 s ramp of joint 1 by 0.3 rad, then 0.5 s of hold: followed, no stop, the 7th slot at 0.
  const Joints start = link.client.last_command_rad();
  for (int k = 1; k <= 1500; ++k) {
    fri::Command c;
    Joints q = start;
    q[0] += 0.3 * std::min(1.0, k / 1000.0);
    q[6] = 1.0;  // not a joint of this arm: never sent
    c.joint_position_rad = q;
    link.cycle(c);
  }
  EXPECT_NEAR(link.sim.state().q_rad[0], start[0] + 0.3, 1e-4);
  EXPECT_EQ(link.sim.state().q_rad[6], 0.0);
  EXPECT_EQ(link.sim.statistics().safety_stops, 0u);
  EXPECT_EQ(link.sim.statistics().commands_outside_limits, 0u);
  EXPECT_GT(link.sim.statistics().active_commands, 1400u);
  ASSERT_GT(link.sim.record_count(), 0u);
  const iiwa_sim::CommandRecord& last = link.sim.record(link.sim.record_count() - 1);
  EXPECT_TRUE(last.has_position);
  EXPECT_EQ(last.q_rad[6], 0.0);
  EXPECT_EQ(link.client.guard_counters().refused, 0u);
  const std::optional<Joints> measured = fri::to_joints(link.client.message().monitor_data->measured_joint_position, 6);
  ASSERT_TRUE(measured.has_value());
  EXPECT_NEAR((*measured)[0], start[0] + 0.3, 1e-4);
}

TEST(FriSixJoints, ASevenJointClientNeverCommandsASixJointRobot) {
  Link link(ur5e_sim(), fri::ClientConfig{});  // the LBR's 7 joints
  ASSERT_TRUE(link.sim.open_session());
  for (int k = 0; k < 400; ++k) link.cycle(link.hold());
  // The robot waits in COMMANDING_WAIT for an echo the client cannot give (its joints are not 7).
  EXPECT_EQ(link.sim.state().session, SessionState::kCommandingWait);
  EXPECT_FALSE(link.client.commanding());
  EXPECT_EQ(link.sim.statistics().active_commands, 0u);
  EXPECT_FALSE(link.client.guard_report().seeded);
}

}  // namespace
