// The teleop pipeline's gates and mapping: idle, alignment gate, scaling, clutch (offsets kept, no
// jump), link timeout, operator presence, rate limits, gripper, bad time. Lockstep at 1 kHz with a
// perfect robot (the tool is where the last target was).

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "teleop_rig.hpp"

namespace laprob::teleop {
namespace {

using test::aligned_handle;
using test::angle_between;
using test::home_tool;
using test::Rig;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Config no_filter() {
  Config c;
  c.tremor.enabled = false;
  return c;
}

/// Moves the master by `dp` (in {M}) over `cycles` cycles, linearly.
void move_master(Rig& rig, const Eigen::Vector3d& dp, int cycles) {
  const Eigen::Vector3d start = rig.master.p_master_handle_m;
  for (int i = 1; i <= cycles; ++i) {
    rig.master.p_master_handle_m = start + dp * (static_cast<double>(i) / cycles);
    rig.step();
  }
}

/// Turns the master by `angle` about `axis` (in {M}) over `cycles` cycles.
void turn_master(Rig& rig, const Eigen::Vector3d& axis, double angle, int cycles) {
  const Eigen::Quaterniond start = rig.master.q_master_handle;
  for (int i = 1; i <= cycles; ++i) {
    rig.master.q_master_handle =
        Eigen::Quaterniond(Eigen::AngleAxisd(angle * i / cycles, axis.normalized())) * start;
    rig.step();
  }
}

TEST(TeleopPipeline, IdleWithoutMasterOrToolPose) {
  Rig rig;
  rig.sample.reset();
  Input in;
  in.t_s = 0.0;
  in.T_trocar_tool_measured = rig.tool;
  Output out;
  Pipeline& p = rig.pipeline;
  EXPECT_EQ(p.update(in, out), Result::kOk);
  EXPECT_EQ(out.state, TeleopState::kIdle);
  EXPECT_TRUE(out.reasons.has(Reason::kNoMaster));
  EXPECT_FALSE(out.following);
  EXPECT_FALSE(out.target_valid);

  Rig blind;
  blind.tool_known = false;
  blind.step();
  EXPECT_EQ(blind.out.state, TeleopState::kIdle);
  EXPECT_TRUE(blind.out.reasons.has(Reason::kNoToolPose));
  EXPECT_FALSE(blind.out.target_valid);
}

TEST(TeleopPipeline, NoFollowingUntilAlignedThenFollowingStartsWithinTolerance) {
  Rig rig;
  const Eigen::Quaterniond aligned = rig.master.q_master_handle;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, 0.2).normalized();
  rig.master.q_master_handle = Eigen::Quaterniond(Eigen::AngleAxisd(30 * kDeg, axis)) * aligned;
  rig.step();
  const Eigen::Isometry3d hold = rig.out.T_trocar_tip_target;
  EXPECT_EQ(rig.out.state, TeleopState::kAligning);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kMisaligned));
  EXPECT_FALSE(rig.out.following);
  EXPECT_NEAR(rig.out.misalignment_rad, 30 * kDeg, 1e-9);
  EXPECT_TRUE(hold.isApprox(home_tool(), 1e-12));

  // The hand wanders while misaligned: the tool does not move.
  move_master(rig, Eigen::Vector3d(0.02, -0.01, 0.015), 200);
  EXPECT_EQ(rig.out.state, TeleopState::kAligning);
  EXPECT_TRUE(rig.out.T_trocar_tip_target.isApprox(hold, 1e-15));

  // Turn towards alignment, 0.05 deg per cycle.
  bool engaged = false;
  double misalignment_before = 0.0;
  for (int i = 0; i < 1000 && !engaged; ++i) {
    misalignment_before = rig.out.misalignment_rad;
    rig.master.q_master_handle =
        Eigen::Quaterniond(Eigen::AngleAxisd(-0.05 * kDeg, axis)) * rig.master.q_master_handle;
    rig.step();
    if (rig.out.following) {
      engaged = true;
      EXPECT_TRUE(rig.out.engaged);
      EXPECT_EQ(rig.out.state, TeleopState::kFollowing);
      EXPECT_LE(rig.out.misalignment_rad, 10 * kDeg + 1e-9);
      EXPECT_GT(misalignment_before, 10 * kDeg);
      // No jump on engage: the first following target is the hold.
      EXPECT_LT((rig.out.T_trocar_tip_target.translation() - hold.translation()).norm(), 1e-12);
      EXPECT_LT(angle_between(rig.out.T_trocar_tip_target.linear(), hold.linear()), 1e-9);
    } else {
      EXPECT_EQ(rig.out.state, TeleopState::kAligning);
      EXPECT_TRUE(rig.out.T_trocar_tip_target.isApprox(hold, 1e-15));
    }
  }
  EXPECT_TRUE(engaged);
  EXPECT_EQ(rig.pipeline.state().engage_count, 1u);
}

TEST(TeleopPipeline, ReportedMisalignmentRotationAlignsTheHandle) {
  Rig rig;
  rig.master.q_master_handle =
      Eigen::Quaterniond(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d(1, -2, 0.5).normalized())) *
      rig.master.q_master_handle;
  rig.step();
  ASSERT_EQ(rig.out.state, TeleopState::kAligning);
  const Eigen::Vector3d w = rig.out.misalignment_rotvec_master_rad;
  EXPECT_NEAR(w.norm(), rig.out.misalignment_rad, 1e-12);
  rig.master.q_master_handle = Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())) * rig.master.q_master_handle;
  rig.step();
  EXPECT_TRUE(rig.out.following);
  EXPECT_NEAR(rig.out.misalignment_rad, 0.0, 1e-9);
}

TEST(TeleopPipeline, PositionIsScaledOrientationIsOneToOne) {
  Rig rig(no_filter());
  rig.run(5);
  ASSERT_TRUE(rig.out.following);
  const Eigen::Isometry3d start = rig.tool;
  move_master(rig, Eigen::Vector3d(0.010, 0, 0), 200);
  // master +x -> trocar +x, scaled by 0.3.
  EXPECT_LT((rig.tool.translation() - start.translation() - Eigen::Vector3d(0.003, 0, 0)).norm(), 1e-12);
  move_master(rig, Eigen::Vector3d(0, 0, 0.010), 200);
  // master +z (towards the operator) -> trocar -z: the tool comes out 3 mm.
  EXPECT_LT((rig.tool.translation() - start.translation() - Eigen::Vector3d(0.003, 0, -0.003)).norm(), 1e-12);
  const Eigen::Matrix3d before = rig.tool.linear();
  turn_master(rig, Eigen::Vector3d::UnitY(), 20 * kDeg, 200);
  // The tool turns by the same angle about the registered axis (master y -> trocar -y).
  const Eigen::AngleAxisd turned(rig.tool.linear() * before.transpose());
  EXPECT_NEAR(turned.angle(), 20 * kDeg, 1e-9);
  EXPECT_NEAR(turned.axis().dot(-Eigen::Vector3d::UnitY()), 1.0, 1e-9);
  EXPECT_FALSE(rig.out.reasons.any());

  // With the tremor filter on, the same motion lands at the same place once settled.
  Rig filtered;
  filtered.run(5);
  const Eigen::Isometry3d s2 = filtered.tool;
  move_master(filtered, Eigen::Vector3d(0.010, 0, 0), 200);
  filtered.run(1000);
  EXPECT_LT((filtered.tool.translation() - s2.translation() - Eigen::Vector3d(0.003, 0, 0)).norm(), 1e-9);
}

TEST(TeleopPipeline, ClutchHoldsTheToolAndKeepsOffsetsSoReleaseDoesNotJump) {
  Rig rig;
  rig.engage_and_settle();
  move_master(rig, Eigen::Vector3d(0.01, 0.01, 0), 200);
  rig.run(500);
  ASSERT_TRUE(rig.out.following);

  rig.press(buttons::kClutch);
  rig.step();
  const Eigen::Isometry3d hold = rig.out.T_trocar_tip_target;
  EXPECT_EQ(rig.out.state, TeleopState::kClutched);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kClutched));
  EXPECT_FALSE(rig.out.following);
  EXPECT_EQ(rig.pipeline.state().clutch_count, 1u);

  // The hand re-centres and turns a little while clutched: the tool holds exactly.
  const Eigen::Vector3d dp(-0.04, -0.02, 0.03);
  const Eigen::Vector3d start = rig.master.p_master_handle_m;
  for (int i = 1; i <= 400; ++i) {
    rig.master.p_master_handle_m = start + dp * (i / 400.0);
    rig.master.q_master_handle =
        Eigen::Quaterniond(Eigen::AngleAxisd(5 * kDeg / 400, Eigen::Vector3d::UnitX())) * rig.master.q_master_handle;
    rig.step();
    ASSERT_EQ(rig.out.state, TeleopState::kClutched);
    ASSERT_TRUE(rig.out.T_trocar_tip_target.isApprox(hold, 1e-15));
  }

  rig.release(buttons::kClutch);
  rig.step();
  EXPECT_EQ(rig.out.state, TeleopState::kFollowing);
  EXPECT_TRUE(rig.out.engaged);
  EXPECT_LT((rig.out.T_trocar_tip_target.translation() - hold.translation()).norm(), 1e-12);
  EXPECT_LT(angle_between(rig.out.T_trocar_tip_target.linear(), hold.linear()), 1e-9);
  // After release the tool follows relative motion from where it was held.
  rig.run(200);
  EXPECT_LT((rig.tool.translation() - hold.translation()).norm(), 1e-12);
  move_master(rig, Eigen::Vector3d(0.01, 0, 0), 200);
  rig.run(1000);
  EXPECT_LT((rig.tool.translation() - hold.translation() - Eigen::Vector3d(0.003, 0, 0)).norm(), 1e-9);
  EXPECT_LT(angle_between(rig.tool.linear(), hold.linear()), 1e-9);
  EXPECT_EQ(rig.pipeline.state().engage_count, 2u);
}

TEST(TeleopPipeline, ReleasingATwistedClutchRealignsFirst) {
  Rig rig;
  rig.engage_and_settle();
  rig.press(buttons::kClutch);
  rig.step();
  const Eigen::Isometry3d hold = rig.out.T_trocar_tip_target;
  turn_master(rig, Eigen::Vector3d::UnitZ(), 25 * kDeg, 100);
  rig.release(buttons::kClutch);
  rig.step();
  EXPECT_EQ(rig.out.state, TeleopState::kAligning);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kMisaligned));
  EXPECT_NEAR(rig.out.misalignment_rad, 25 * kDeg, 1e-6);
  turn_master(rig, Eigen::Vector3d::UnitZ(), -25 * kDeg, 100);
  EXPECT_EQ(rig.out.state, TeleopState::kFollowing);
  EXPECT_LT((rig.out.T_trocar_tip_target.translation() - hold.translation()).norm(), 1e-12);
}

TEST(TeleopPipeline, LinkTimeoutStopsMotionAndRecoveryDoesNotJump) {
  Rig rig;
  rig.engage_and_settle();
  // Move steadily so the tool is in motion when the link drops.
  const Eigen::Vector3d v_m_per_cycle(2e-5, 0, 0);
  for (int i = 0; i < 300; ++i) {
    rig.master.p_master_handle_m += v_m_per_cycle;
    rig.step();
  }
  ASSERT_TRUE(rig.out.following);
  // Datagrams stop: the last sample stays, ageing. Still fresh up to 50 ms.
  int lost_events = 0;
  int cycles_to_loss = -1;
  for (int i = 1; i <= 200; ++i) {
    rig.master.p_master_handle_m += v_m_per_cycle;  // the hand goes on; nothing arrives
    rig.step(false);
    lost_events += rig.out.link_lost ? 1 : 0;
    if (cycles_to_loss < 0 && rig.out.state == TeleopState::kLinkLost) cycles_to_loss = i;
  }
  EXPECT_EQ(lost_events, 1);
  EXPECT_GE(cycles_to_loss, 50);
  EXPECT_LE(cycles_to_loss, 52);
  EXPECT_EQ(rig.out.state, TeleopState::kLinkLost);
  EXPECT_FALSE(rig.out.following);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kLinkLost));
  EXPECT_GT(rig.out.master_age_s, 0.05);
  const Eigen::Isometry3d stopped = rig.out.T_trocar_tip_target;
  rig.run(100, false);
  EXPECT_TRUE(rig.out.T_trocar_tip_target.isApprox(stopped, 1e-15));
  EXPECT_EQ(rig.pipeline.state().link_lost_count, 1u);

  // The link returns with the hand elsewhere: re-engage without a jump.
  rig.step();
  EXPECT_TRUE(rig.out.link_restored);
  EXPECT_TRUE(rig.out.engaged);
  EXPECT_EQ(rig.out.state, TeleopState::kFollowing);
  EXPECT_LT((rig.out.T_trocar_tip_target.translation() - stopped.translation()).norm(), 1e-12);

  // A master that disappears altogether (no sample at all) is a lost link too.
  rig.sample.reset();
  rig.step(false);
  EXPECT_EQ(rig.out.state, TeleopState::kLinkLost);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kNoMaster));
}

TEST(TeleopPipeline, OperatorPresenceAndEnableGateFollowing) {
  Rig rig;
  rig.engage_and_settle(10);
  ASSERT_TRUE(rig.out.following);
  rig.release(buttons::kOperatorPresent);
  rig.step();
  EXPECT_EQ(rig.out.state, TeleopState::kIdle);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kOperatorAbsent));
  EXPECT_FALSE(rig.out.following);
  EXPECT_TRUE(rig.out.target_valid);  // the tool holds
  rig.press(buttons::kOperatorPresent);
  rig.step();
  EXPECT_TRUE(rig.out.following);
  rig.enable = false;
  rig.step();
  EXPECT_EQ(rig.out.state, TeleopState::kIdle);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kNotEnabled));

  Config c;
  c.require_operator_present = false;
  Rig free_rig(c);
  free_rig.master.buttons = 0;
  free_rig.step();
  EXPECT_TRUE(free_rig.out.following);
}

TEST(TeleopPipeline, RateLimitsBoundEveryStep) {
  Rig rig(no_filter());
  rig.run(5);
  const Config& c = rig.pipeline.config();
  const double max_step_m = c.max_tip_speed_m_per_s * c.period_s;
  const double max_step_rad = c.max_tip_angular_speed_rad_per_s * c.period_s;
  // A 100 mm hand jump (30 mm at the tip) in one cycle.
  rig.master.p_master_handle_m += Eigen::Vector3d(0.1, 0, 0);
  Eigen::Isometry3d last = rig.tool;
  int limited = 0;
  for (int i = 0; i < 400; ++i) {
    rig.step();
    const double step = (rig.tool.translation() - last.translation()).norm();
    EXPECT_LE(step, max_step_m * (1 + 1e-9));
    limited += rig.out.reasons.has(Reason::kRateLimitPosition) ? 1 : 0;
    last = rig.tool;
  }
  EXPECT_NEAR(limited, 300, 1);
  EXPECT_NEAR(rig.tool.translation().x(), 0.03, 1e-9);
  // A 30 deg turn in one cycle.
  rig.master.q_master_handle =
      Eigen::Quaterniond(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ())) * rig.master.q_master_handle;
  int turned = 0;
  for (int i = 0; i < 300; ++i) {
    rig.step();
    EXPECT_LE(angle_between(rig.tool.linear(), last.linear()), max_step_rad * (1 + 1e-9));
    turned += rig.out.reasons.has(Reason::kRateLimitOrientation) ? 1 : 0;
    last = rig.tool;
  }
  EXPECT_NEAR(turned, static_cast<int>(std::ceil(30 * kDeg / max_step_rad)) - 1, 1);
}

TEST(TeleopPipeline, GripperFollowsWithinRangeAndRate) {
  Rig rig;
  rig.run(5);
  rig.master.gripper_rad = 0.6;
  rig.step();
  EXPECT_NEAR(rig.out.gripper_target_rad, 0.003, 1e-12);  // 3 rad/s
  EXPECT_TRUE(rig.out.reasons.has(Reason::kGripperLimit));
  rig.run(300);
  EXPECT_NEAR(rig.out.gripper_target_rad, 0.6, 1e-12);
  EXPECT_FALSE(rig.out.reasons.has(Reason::kGripperLimit));
  rig.master.gripper_rad = 1.5;
  rig.run(400);
  EXPECT_NEAR(rig.out.gripper_target_rad, 1.2, 1e-12);
  EXPECT_TRUE(rig.out.reasons.has(Reason::kGripperLimit));
}

TEST(TeleopPipeline, BadTimeHoldsAndDoesNotFollow) {
  Rig rig;
  rig.run(10);
  ASSERT_TRUE(rig.out.following);
  Input in;
  in.t_s = rig.t_s - 0.5;
  in.master = rig.sample;
  in.T_trocar_tool_measured = rig.tool;
  Output out;
  EXPECT_EQ(rig.pipeline.update(in, out), Result::kTimeWentBackwards);
  EXPECT_FALSE(out.following);
  EXPECT_TRUE(out.T_trocar_tip_target.isApprox(rig.tool, 1e-15));
  in.t_s = std::nan("");
  EXPECT_EQ(rig.pipeline.update(in, out), Result::kNonFiniteTime);
  EXPECT_FALSE(out.following);
}

}  // namespace
}  // namespace laprob::teleop

namespace laprob::teleop {
namespace {

TEST(TeleopPipeline, ConfigValidation) {
  EXPECT_EQ(validate(Config{}), ConfigError::kOk);
  Config c;
  c.position_scale = 0.0;
  EXPECT_EQ(validate(c), ConfigError::kScale);
  c = Config{};
  c.R_trocar_master(0, 0) = 2.0;
  EXPECT_EQ(validate(c), ConfigError::kRegistration);
  c = Config{};
  c.link_timeout_s = 0.0005;
  EXPECT_EQ(validate(c), ConfigError::kLinkTimeout);
  c = Config{};
  c.tremor.cutoff_Hz = 600.0;
  EXPECT_EQ(validate(c), ConfigError::kTremorFilter);
  c = Config{};
  c.workspace.insertion_min_m = 0.3;
  EXPECT_EQ(validate(c), ConfigError::kWorkspace);
  c = Config{};
  c.guard_bisection_steps = 0;
  EXPECT_EQ(validate(c), ConfigError::kGuard);
  EXPECT_STREQ(to_string(ConfigError::kGuard), "guard_bisection_steps");
}

}  // namespace
}  // namespace laprob::teleop

namespace laprob::teleop {
namespace {

TEST(TeleopPipeline, EveryReasonAndStateHasAName) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kReasonCount; ++i) names.insert(to_string(static_cast<Reason>(i)));
  EXPECT_EQ(names.size(), kReasonCount);
  EXPECT_FALSE(names.count("unknown"));
  std::set<std::string> states;
  for (std::size_t i = 0; i < kTeleopStateCount; ++i) states.insert(to_string(static_cast<TeleopState>(i)));
  EXPECT_EQ(states.size(), kTeleopStateCount);
  EXPECT_FALSE(states.count("unknown"));
}

}  // namespace
}  // namespace laprob::teleop
