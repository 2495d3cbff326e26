// Client against simulator in deterministic lockstep over an in-memory pipe: the whole session,
// trajectory tracking with the stated servo lag, loss -> quality -> commanding stops, the guard
// against limit violations, safety stops on raw commands injected past the guard, timeouts.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "laprob/fri/client.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"

namespace {

using namespace laprob;
using fri::LinkEvent;
using fri::SessionState;
using iiwa7::Joints;

constexpr std::int64_t kStartNs = 1'000'000'000;
constexpr std::int64_t kClientDelayNs = 100'000;  // client runs 0.1 ms after the send instant
constexpr std::int64_t kDrainDelayNs = 200'000;   // the simulator drains 0.2 ms after it

// One client, one simulator, one pipe; the test owns the clock.
struct Rig {
  explicit Rig(const iiwa_sim::Config& sim_config = {}, const fri::ClientConfig& client_config = {})
      : pipe(64, 2048), sim(sim_config, &pipe.b(), kStartNs), client(client_config, &pipe.a()) {}

  std::int64_t period_ns() const {
    return static_cast<std::int64_t>(sim.config().send_period_ms) * 1'000'000;
  }

  // One send period: the simulator's send instant, the client's cycle, the simulator's drain.
  fri::CycleResult cycle(const fri::Command& command = {}) {
    sim.step(t);
    const fri::CycleResult r = client.update(command, t + kClientDelayNs);
    sim.step(t + kDrainDelayNs);
    seen |= r.events;
    t += period_ns();
    ++cycles;
    return r;
  }

  // Cycles (holding the last command) until pred() or max_cycles; true if pred() became true.
  bool run_until(const std::function<bool()>& pred, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (pred()) {
        return true;
      }
      cycle(hold());
    }
    return pred();
  }

  // What a daemon holding still sends: the last command, once there is one (from the
  // COMMANDING_WAIT echo on), so the first COMMANDING_ACTIVE answer already has a target.
  fri::Command hold() const {
    fri::Command c;
    if (client.commanding() || client.session_state() == SessionState::kCommandingWait) {
      c.joint_position_rad = client.last_command_rad();
    }
    return c;
  }

  bool saw(LinkEvent e) const { return fri::has_event(seen, e); }

  void to_active() {
    ASSERT_TRUE(sim.open_session());
    ASSERT_TRUE(run_until([&] { return client.session_state() == SessionState::kMonitoringReady; }, 200));
    ASSERT_TRUE(sim.start_commanding());
    ASSERT_TRUE(run_until([&] { return client.commanding(); }, 100));
  }

  fri::MemoryPipe pipe;
  iiwa_sim::Simulator sim;
  fri::Client client;
  std::int64_t t = kStartNs;
  fri::EventMask seen = 0;
  int cycles = 0;
};

std::vector<std::uint8_t> encode_command(const Joints& q, std::uint32_t sequence, std::uint32_t reflected) {
  fri::CommandMessage c;
  c.header = {fri::kCommandMessageId, sequence, reflected};
  c.command_data = fri::CommandData{};
  c.command_data->joint_position = fri::to_joint_values(q);
  std::uint8_t buffer[fri::kMaxDatagramBytes];
  const fri::EncodeResult r = fri::encode(c, buffer, sizeof buffer);
  return std::vector<std::uint8_t>(buffer, buffer + r.size);
}

TEST(FriLockstep, IdleSendsNothingAndClosingEndsInIdle) {
  Rig rig;
  for (int i = 0; i < 10; ++i) {
    rig.cycle();
  }
  EXPECT_EQ(rig.sim.statistics().monitoring_sent, 0u);
  EXPECT_FALSE(rig.client.has_message());

  ASSERT_TRUE(rig.sim.open_session());
  ASSERT_TRUE(rig.run_until([&] { return rig.client.session_state() == SessionState::kMonitoringReady; }, 200));
  const std::size_t answers_before = rig.sim.record_count();
  rig.sim.close_session();
  const fri::CycleResult last = rig.cycle();
  EXPECT_EQ(last.rx, fri::RxResult::kNewMessage);
  EXPECT_EQ(rig.client.session_state(), SessionState::kIdle);
  EXPECT_EQ(last.tx, fri::TxResult::kIdle) << "IDLE: the client sends nothing";
  EXPECT_EQ(rig.sim.record_count(), answers_before);
  // Then silence; the client reports the timeout.
  for (int i = 0; i < 30; ++i) {
    rig.cycle();
  }
  EXPECT_TRUE(rig.saw(LinkEvent::kTimeout));
  EXPECT_EQ(rig.sim.record_count(), answers_before);
}

TEST(FriLockstep, AnIdleMessageCancelsAnAnswerPendingInTheSameCycle) {
  Rig rig;
  rig.to_active();
  // Two datagrams in one cycle: an active message, then the session's last IDLE message.
  rig.sim.step(rig.t);  // an active message, not read yet
  rig.t += rig.period_ns();
  rig.sim.close_session();
  rig.sim.step(rig.t);  // and the IDLE message
  const std::size_t records = rig.sim.record_count();
  const fri::CycleResult r = rig.client.update(rig.hold(), rig.t + kClientDelayNs);
  rig.sim.step(rig.t + kDrainDelayNs);
  EXPECT_EQ(r.tx, fri::TxResult::kIdle);
  EXPECT_TRUE(fri::has_event(r.events, LinkEvent::kStaleSkipped));
  EXPECT_TRUE(fri::has_event(r.events, LinkEvent::kCommandingStopped));
  EXPECT_EQ(rig.sim.record_count(), records);
}

TEST(FriLockstep, FullSessionFromIdleToCommandingActive) {
  Rig rig;
  ASSERT_TRUE(rig.sim.open_session());
  rig.cycle();
  EXPECT_EQ(rig.client.session_state(), SessionState::kMonitoringWait);
  EXPECT_TRUE(rig.saw(LinkEvent::kLinkUp));
  EXPECT_TRUE(rig.saw(LinkEvent::kQualityBelowGood)) << "the link starts POOR";
  ASSERT_TRUE(rig.run_until([&] { return rig.client.session_state() == SessionState::kMonitoringReady; }, 200));
  EXPECT_TRUE(rig.saw(LinkEvent::kQualityRecovered));
  const int ready_after = rig.cycles;
  EXPECT_GT(ready_after, 85);  // 90 of the 100-slot window must be in time first
  EXPECT_LT(ready_after, 100);
  EXPECT_FALSE(rig.client.commanding());

  ASSERT_TRUE(rig.sim.start_commanding());
  ASSERT_TRUE(rig.run_until([&] { return rig.client.session_state() == SessionState::kCommandingWait; }, 5));
  ASSERT_TRUE(rig.run_until([&] { return rig.client.commanding(); }, 30));
  EXPECT_TRUE(rig.saw(LinkEvent::kCommandingStarted));
  EXPECT_EQ(rig.sim.state().session, SessionState::kCommandingActive);
  EXPECT_EQ(rig.sim.statistics().commanding_starts, 1u);
  for (int i = 0; i < 20; ++i) {
    rig.cycle(rig.hold());
  }

  // The simulator's record of what it received: in MONITORING_* headers only; in
  // COMMANDING_WAIT the IPO position echoed exactly; our sequence counter counting up and the
  // reflected counter naming a monitoring message; commanding started without a jump.
  std::uint32_t last_sequence = 0;
  int wait_records = 0;
  Joints last_wait = Joints::Zero();
  bool first_active = true;
  for (std::size_t i = 0; i < rig.sim.record_count(); ++i) {
    const iiwa_sim::CommandRecord& r = rig.sim.record(i);
    EXPECT_EQ(r.sequence, last_sequence + 1);
    last_sequence = r.sequence;
    EXPECT_GE(r.reflected, 1u);
    EXPECT_LE(r.reflected, rig.sim.state().sequence);
    if (r.session == SessionState::kMonitoringWait || r.session == SessionState::kMonitoringReady) {
      EXPECT_FALSE(r.has_position);
    } else if (r.session == SessionState::kCommandingWait) {
      ASSERT_TRUE(r.has_position);
      EXPECT_TRUE((r.q_rad - rig.sim.config().q_start_rad).isZero(0.0));
      last_wait = r.q_rad;
      ++wait_records;
    } else if (r.session == SessionState::kCommandingActive && first_active) {
      ASSERT_TRUE(r.has_position);
      EXPECT_TRUE((r.q_rad - last_wait).isZero(0.0)) << "jump when commanding started";
      first_active = false;
    }
  }
  EXPECT_GE(wait_records, rig.sim.config().commanding_wait_cycles);
  EXPECT_FALSE(first_active);
  EXPECT_EQ(rig.client.guard_counters().limited, 0u);
  EXPECT_EQ(rig.sim.statistics().answers_missing, 0u);
  EXPECT_EQ(rig.client.statistics().lost, 0u);
}

TEST(FriLockstep, ReceiveMultiplierTwoAnswersEverySecondMessage) {
  iiwa_sim::Config config;
  config.receive_multiplier = 2;
  Rig rig(config);
  rig.to_active();
  const auto& st = rig.client.statistics();
  EXPECT_NEAR(static_cast<double>(st.answers), static_cast<double>(st.accepted) / 2.0, 1.0);
  EXPECT_EQ(rig.sim.statistics().answers_missing, 0u);
  // The guard's period is send period * multiplier: 2 ms.
  fri::Command c;
  c.joint_position_rad = rig.client.last_command_rad();
  (*c.joint_position_rad)[0] += 0.05;
  for (int i = 0; i < 4; ++i) {
    rig.cycle(c);
  }
  EXPECT_GT(rig.client.guard_counters().acceleration, 0u);
  EXPECT_EQ(rig.sim.statistics().safety_stops, 0u);
}

TEST(FriLockstep, TrajectoryTrackedWithTheStatedServoLag) {
  Rig rig;
  rig.to_active();
  const Joints q0 = rig.client.last_command_rad();
  const double amplitude = 0.2;  // rad, all joints
  const double f = 0.5;          // Hz
  const double w = 2 * M_PI * f;
  const std::int64_t t0 = rig.t;
  auto target_at = [&](double s) -> Joints {
    return q0 + Joints::Constant(amplitude * (1.0 - std::cos(w * std::max(s, 0.0))));
  };
  struct Sample {
    double time_s;
    Joints q;
  };
  std::vector<Sample> samples;
  for (int k = 0; k < 4000; ++k) {
    fri::Command c;
    c.joint_position_rad = target_at(1e-9 * static_cast<double>(rig.t - t0));
    rig.cycle(c);
    samples.push_back({1e-9 * static_cast<double>(rig.t - rig.period_ns() + kDrainDelayNs - t0),
                       rig.sim.state().q_rad});
  }
  // The command for send instant t arrives at t + 0.2 ms; the servo adds delay + interpolation +
  // 2 zeta / wn (servo.hpp): 18.9 ms at the defaults.
  const double stated = 0.2e-3 + iiwa_sim::ramp_lag_s(rig.sim.config().servo, 1e-3);
  double max_error = 0.0;
  for (const Sample& s : samples) {
    if (s.time_s > 1.0) {
      max_error = std::max(max_error, (s.q - target_at(s.time_s - stated)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(max_error, 5e-4) << "rad, against the target delayed by " << stated * 1e3 << " ms";
  // The lag that fits best.
  double best_lag = 0.0;
  double best_rms = 1e9;
  for (double lag = 0.0; lag <= 0.04; lag += 1e-4) {
    double sum = 0.0;
    int n = 0;
    for (const Sample& s : samples) {
      if (s.time_s > 1.0) {
        sum += (s.q - target_at(s.time_s - lag)).squaredNorm();
        ++n;
      }
    }
    const double rms = std::sqrt(sum / n);
    if (rms < best_rms) {
      best_rms = rms;
      best_lag = lag;
    }
  }
  EXPECT_NEAR(best_lag, stated, 3e-4);  // 0.1 ms integration step: ~0.1 ms early
  std::printf("tracking: stated lag %.2f ms, best-fit lag %.2f ms, max error %.2e rad (rms at best "
              "fit %.2e rad)\n", stated * 1e3, best_lag * 1e3, max_error, best_rms);
  EXPECT_EQ(rig.client.guard_counters().limited, 0u);
  EXPECT_EQ(rig.client.guard_counters().refused, 0u);
  EXPECT_EQ(rig.sim.statistics().safety_stops, 0u);
  EXPECT_LT(rig.sim.statistics().max_command_speed_ratio, 0.5);
  EXPECT_TRUE(rig.client.commanding());
}

TEST(FriLockstep, PacketLossDropsQualityAndCommandingStops) {
  Rig rig;
  rig.to_active();
  iiwa_sim::ImpairmentConfig lossy;
  lossy.loss_probability = 0.4;
  rig.sim.set_impairment(lossy, {});
  ASSERT_TRUE(rig.run_until([&] { return !rig.client.commanding(); }, 500));
  EXPECT_TRUE(rig.saw(LinkEvent::kCommandingStopped));
  EXPECT_TRUE(rig.saw(LinkEvent::kQualityBelowGood));
  EXPECT_TRUE(rig.saw(LinkEvent::kSequenceGap));
  EXPECT_LT(rig.client.quality(), fri::ConnectionQuality::kGood);
  EXPECT_EQ(rig.sim.statistics().commanding_aborts, 1u);
  EXPECT_LT(rig.sim.state().quality, fri::ConnectionQuality::kGood);
  EXPECT_EQ(rig.sim.state().session, SessionState::kMonitoringWait);
  EXPECT_EQ(rig.sim.statistics().safety_stops, 0u);
  const auto& cs = rig.client.statistics();
  EXPECT_GE(cs.count(LinkEvent::kCommandingStopped), 1u);
  EXPECT_GT(cs.lost, 0u);
  EXPECT_LE(cs.lost, rig.sim.statistics().monitoring_dropped);
  EXPECT_GE(cs.lost + 10, rig.sim.statistics().monitoring_dropped);
  // The quality history recorded the fall.
  ASSERT_GE(cs.quality.change_count, 3u);
  EXPECT_LT(cs.quality.newest(0).to, fri::ConnectionQuality::kGood);
}

TEST(FriLockstep, GuardClampsViolationsAndTheSimulatorNeverSeesThem) {
  iiwa_sim::Config config;
  config.q_start_rad[1] = 117.0 * iiwa7::kDegToRad;  // 3 deg below the A2 limit
  Rig rig(config);
  rig.to_active();
  // A step request far above the velocity limit on A1 ...
  for (int i = 0; i < 50; ++i) {
    fri::Command c;
    c.joint_position_rad = rig.client.last_command_rad();
    (*c.joint_position_rad)[0] += 0.05;
    rig.cycle(c);
  }
  EXPECT_GT(rig.client.guard_counters().velocity, 0u);
  EXPECT_GT(rig.client.guard_counters().acceleration, 0u);
  // ... then a target beyond the A2 position limit (A1 held).
  for (int i = 0; i < 1000; ++i) {
    fri::Command c;
    c.joint_position_rad = rig.client.last_command_rad();
    (*c.joint_position_rad)[1] = rig.sim.config().arm.q_max_rad[1] + 0.03;
    rig.cycle(c);
  }
  EXPECT_GT(rig.client.guard_counters().position, 0u);
  EXPECT_GT(rig.client.guard_counters().braking, 0u);
  EXPECT_TRUE(rig.saw(LinkEvent::kGuardLimited));
  EXPECT_NEAR(rig.sim.state().q_rad[1], rig.sim.config().arm.q_max_rad[1], 1e-4);

  const auto& st = rig.sim.statistics();
  EXPECT_EQ(st.safety_stops, 0u);
  EXPECT_EQ(st.commands_outside_limits, 0u);
  EXPECT_EQ(st.commands_over_speed, 0u);
  EXPECT_EQ(st.max_command_limit_excess_rad, 0.0);
  EXPECT_LE(st.max_command_speed_ratio, 1.0 + 1e-9);
  EXPECT_GT(st.active_commands, 1000u);
  for (std::size_t i = 0; i < rig.sim.record_count(); ++i) {
    const iiwa_sim::CommandRecord& r = rig.sim.record(i);
    if (r.has_position) {
      for (int j = 0; j < 7; ++j) {
        ASSERT_LE(r.q_rad[j], rig.sim.config().arm.q_max_rad[j]);
        ASSERT_GE(r.q_rad[j], rig.sim.config().arm.q_min_rad[j]);
      }
    }
  }
  EXPECT_TRUE(rig.client.commanding());
}

void expect_safety_stop_on_injection(const Joints& bad, iiwa_sim::StopReason reason) {
  Rig rig;
  rig.to_active();
  for (int i = 0; i < 10; ++i) {
    rig.cycle(rig.hold());
  }
  // Past the guard: straight into the simulator, answering the next monitoring message.
  const std::vector<std::uint8_t> raw = encode_command(bad, 1'000'000, rig.sim.state().sequence + 1);
  rig.sim.inject_datagram(raw.data(), raw.size(), rig.t - rig.period_ns() + kDrainDelayNs + 1000);
  EXPECT_EQ(rig.sim.state().safety, fri::SafetyState::kSafetyStop1);
  EXPECT_EQ(rig.sim.state().stop_reason, reason);
  ASSERT_TRUE(rig.run_until([&] { return !rig.client.commanding(); }, 5));
  EXPECT_TRUE(rig.saw(LinkEvent::kSafetyStop));
  EXPECT_TRUE(rig.saw(LinkEvent::kCommandingStopped));
  ASSERT_TRUE(rig.client.message().robot_info && rig.client.message().robot_info->safety_state);
  EXPECT_EQ(*rig.client.message().robot_info->safety_state, fri::SafetyState::kSafetyStop1);
  // STOP 1: braking, then the drives go off.
  ASSERT_TRUE(rig.run_until([&] { return rig.sim.state().drives == fri::DriveState::kOff; }, 1000));
  rig.cycle();
  EXPECT_EQ(rig.client.message().robot_info->drive_state[0], fri::DriveState::kOff);
  EXPECT_FALSE(rig.sim.start_commanding());
  EXPECT_TRUE(rig.sim.acknowledge_safety_stop());
  rig.cycle();
  EXPECT_TRUE(rig.saw(LinkEvent::kSafetyCleared));
  EXPECT_EQ(rig.sim.statistics().safety_stops, 1u);
  // And commanding can start again, from where the arm stopped.
  ASSERT_TRUE(rig.sim.start_commanding());
  ASSERT_TRUE(rig.run_until([&] { return rig.client.commanding(); }, 200));
  EXPECT_LT((rig.client.last_command_rad() - rig.sim.state().q_rad).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(FriLockstep, SafetyStopOnARawVelocityViolationInjectedPastTheGuard) {
  Joints bad = iiwa_sim::default_start_pose_rad();
  bad[0] += 0.05;  // 50 rad/s in one cycle
  expect_safety_stop_on_injection(bad, iiwa_sim::StopReason::kCommandVelocityLimit);
}

TEST(FriLockstep, SafetyStopOnARawPositionViolationInjectedPastTheGuard) {
  Joints bad = iiwa_sim::default_start_pose_rad();
  bad[3] = iiwa7::r800_position_limits_rad()[3] + 0.01;
  expect_safety_stop_on_injection(bad, iiwa_sim::StopReason::kCommandPositionLimit);
}

TEST(FriLockstep, TimeoutWhenTheRobotFallsSilentAndRestore) {
  Rig rig;
  rig.to_active();
  // The simulator stops (not stepped); the client keeps cycling.
  std::int64_t t = rig.t;
  fri::EventMask seen = 0;
  for (int i = 0; i < 30; ++i) {
    seen |= rig.client.update(rig.hold(), t + kClientDelayNs).events;
    t += rig.period_ns();
  }
  EXPECT_TRUE(fri::has_event(seen, LinkEvent::kTimeout));
  EXPECT_TRUE(fri::has_event(seen, LinkEvent::kCommandingStopped));
  EXPECT_FALSE(rig.client.commanding());
  EXPECT_EQ(rig.client.statistics().count(LinkEvent::kTimeout), 1u);
  rig.t = t;
  rig.cycle();
  EXPECT_TRUE(rig.saw(LinkEvent::kLinkRestored));
}

TEST(FriLockstep, MalformedDatagramsAreCountedAndTheValidOneAnswered) {
  Rig rig;
  ASSERT_TRUE(rig.sim.open_session());
  rig.cycle();
  const std::uint8_t garbage[3] = {0xff, 0xff, 0xff};
  rig.pipe.b().send(garbage, sizeof garbage, {});
  const std::vector<std::uint8_t> command = encode_command(Joints::Zero(), 1, 1);
  rig.pipe.b().send(command.data(), command.size(), {});
  const std::vector<std::uint8_t> big(1600, 0);
  rig.pipe.b().send(big.data(), big.size(), {});
  const fri::CycleResult r = rig.cycle();
  EXPECT_EQ(r.rx, fri::RxResult::kNewMessage);
  EXPECT_EQ(r.tx, fri::TxResult::kSent);
  EXPECT_TRUE(fri::has_event(r.events, LinkEvent::kDecodeError));
  const fri::DecodeCounters& d = rig.client.decode_counters();
  EXPECT_EQ(d[fri::DecodeStatus::kWrongIdentifier], 1u);
  EXPECT_EQ(d[fri::DecodeStatus::kOversized], 1u);
  EXPECT_EQ(d.errors(), 3u);
  EXPECT_EQ(rig.client.statistics().count(LinkEvent::kDecodeError), 3u);
}

TEST(FriLockstep, ReorderedMessagesAreDroppedNeverAnsweredBackwards) {
  iiwa_sim::Config config;
  config.to_client.reorder_probability = 0.2;
  config.to_client.reorder_delay_s = 1.5e-3;
  config.seed = 5;
  Rig rig(config);
  ASSERT_TRUE(rig.sim.open_session());
  for (int i = 0; i < 300; ++i) {
    rig.cycle();
  }
  EXPECT_GT(rig.client.statistics().count(LinkEvent::kOutOfOrder), 10u);
  std::uint32_t last = 0;
  for (std::size_t i = 0; i < rig.sim.record_count(); ++i) {
    EXPECT_GT(rig.sim.record(i).reflected, last);
    last = rig.sim.record(i).reflected;
  }
}

TEST(FriLockstep, SealedMessagesBothWaysWithTheEndOfMessageRequired) {
  iiwa_sim::Config sim_config;
  sim_config.seal_messages = true;
  sim_config.decode.require_end_of_message = true;
  fri::ClientConfig client_config;
  client_config.seal_commands = true;
  client_config.decode.require_end_of_message = true;
  Rig rig(sim_config, client_config);
  rig.to_active();
  EXPECT_EQ(rig.client.decode_counters().errors(), 0u);
  EXPECT_EQ(rig.sim.statistics().decode.errors(), 0u);
  EXPECT_GT(rig.sim.statistics().decode[fri::DecodeStatus::kOk], 100u);
  // An unsealed command is now refused by the simulator, with its code.
  const std::vector<std::uint8_t> plain = encode_command(rig.client.last_command_rad(), 1, 1);
  rig.sim.inject_datagram(plain.data(), plain.size(), rig.t);
  EXPECT_EQ(rig.sim.statistics().decode[fri::DecodeStatus::kMissingEndOfMessage], 1u);
}

TEST(FriLockstep, GravityTorquesAndExternalTorqueReachTheClient) {
  iiwa_sim::Config config;
  Rig rig(config);
  ASSERT_TRUE(rig.sim.open_session());
  Joints tau_ext = Joints::Zero();
  tau_ext[1] = 5.0;
  rig.sim.set_external_torque(tau_ext);
  rig.cycle();
  rig.cycle();
  const auto& md = rig.client.message().monitor_data;
  ASSERT_TRUE(md);
  const auto measured = fri::to_joints(md->measured_torque);
  const auto external = fri::to_joints(md->external_torque);
  ASSERT_TRUE(measured && external);
  const Joints gravity = iiwa_sim::gravity_torque_Nm(config.gravity, rig.sim.state().q_rad);
  EXPECT_LT((*measured - gravity - tau_ext).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ((*external)[1], 5.0);
  EXPECT_GT(gravity.cwiseAbs().maxCoeff(), 5.0);
}

}  // namespace
