// The command guard: position, velocity, acceleration and braking limits; refusals; a seeded
// property run.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "laprob/fri/command_guard.hpp"

namespace {

using laprob::fri::CommandGuard;
using laprob::fri::GuardConfig;
using laprob::fri::GuardReport;
using laprob::iiwa7::Joints;

constexpr double kDt = 1e-3;

Joints start_pose() {
  return (Joints() << 0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.4).finished();
}

TEST(FriGuard, RefusesWithoutSeed) {
  GuardConfig config;
  CommandGuard guard(config);
  GuardReport r;
  const Joints target = start_pose();
  guard.step(&target, kDt, &r);
  EXPECT_TRUE(r.invalid_period);
  EXPECT_FALSE(guard.seeded());
}

TEST(FriGuard, SeedStartsAtRestWithoutJump) {
  GuardConfig config;
  CommandGuard guard(config);
  guard.seed(start_pose());
  GuardReport r;
  const Joints same = start_pose();
  const Joints q = guard.step(&same, kDt, &r);
  EXPECT_TRUE((q - start_pose()).isZero(0.0));
  EXPECT_FALSE(r.limited());
  EXPECT_FALSE(r.refused());
}

TEST(FriGuard, SeedOutsideLimitsIsClamped) {
  GuardConfig config;
  CommandGuard guard(config);
  Joints q = start_pose();
  q[1] = 2.5;  // beyond 120 deg
  GuardReport r;
  guard.seed(q, &r);
  EXPECT_EQ(r.position_mask, 0x02);
  EXPECT_DOUBLE_EQ(guard.last_rad()[1], config.arm.q_max_rad[1]);
}

TEST(FriGuard, VelocityAndAccelerationClampAStep) {
  GuardConfig config;
  CommandGuard guard(config);
  guard.seed(start_pose());
  Joints target = start_pose();
  target[0] += 0.05;  // 50 rad/s requested
  GuardReport r;
  const Joints q = guard.step(&target, kDt, &r);
  EXPECT_EQ(r.velocity_mask, 0x01);
  EXPECT_EQ(r.acceleration_mask, 0x01);
  // From rest: at most qdd_max * dt of speed in the first cycle.
  EXPECT_NEAR((q[0] - start_pose()[0]) / kDt, config.qdd_max_rad_s2[0] * kDt, 1e-12);
  // Held there, it reaches qd_max after qd_max / qdd_max and never exceeds it.
  double max_speed = 0.0;
  for (int i = 0; i < 400; ++i) {
    const Joints before = guard.last_rad();
    guard.step(&target, kDt, &r);
    max_speed = std::max(max_speed, (guard.last_rad()[0] - before[0]) / kDt);
    if (guard.last_rad()[0] >= target[0]) {
      break;
    }
  }
  EXPECT_LE(max_speed, config.arm.qd_max_rad_s[0] * (1 + 1e-12));
}

TEST(FriGuard, StopsAtAPositionLimitWithoutOvershoot) {
  GuardConfig config;
  CommandGuard guard(config);
  Joints q0 = start_pose();
  q0[3] = config.arm.q_max_rad[3] - 0.09;
  guard.seed(q0);
  GuardReport r;
  bool braked = false;
  bool clamped = false;
  for (int i = 0; i < 2000; ++i) {
    // Chase a target 0.08 rad ahead, beyond the limit near the end.
    Joints target = guard.last_rad();
    target[3] += 0.08;
    guard.step(&target, kDt, &r);
    braked |= r.braking_mask != 0;
    clamped |= r.position_mask != 0;
    ASSERT_LE(guard.last_rad()[3], config.arm.q_max_rad[3]);
  }
  EXPECT_TRUE(braked);
  EXPECT_TRUE(clamped);
  EXPECT_NEAR(guard.last_rad()[3], config.arm.q_max_rad[3], 1e-9);
  EXPECT_NEAR(guard.last_velocity_rad_s()[3], 0.0, 1e-6);
}

TEST(FriGuard, RefusesNonFiniteFarAndMissingTargetsAndBrakes) {
  GuardConfig config;
  CommandGuard guard(config);
  guard.seed(start_pose());
  GuardReport r;
  // Get moving on joint 2 at 0.5 rad/s.
  for (int i = 0; i < 200; ++i) {
    Joints target = guard.last_rad();
    target[2] += 0.5 * kDt;
    guard.step(&target, kDt, &r);
  }
  ASSERT_NEAR(guard.last_velocity_rad_s()[2], 0.5, 1e-9);

  Joints nan_target = guard.last_rad();
  nan_target[4] = std::numeric_limits<double>::quiet_NaN();
  guard.step(&nan_target, kDt, &r);
  EXPECT_TRUE(r.refused_non_finite);
  EXPECT_TRUE(r.refused());
  // Refused: hold, i.e. brake within the acceleration limit (not an instant stop).
  EXPECT_NEAR(guard.last_velocity_rad_s()[2], 0.5 - config.qdd_max_rad_s2[2] * kDt, 1e-9);

  Joints far = guard.last_rad();
  far[0] += 0.2;
  guard.step(&far, kDt, &r);
  EXPECT_TRUE(r.refused_distance);

  guard.step(nullptr, kDt, &r);
  EXPECT_TRUE(r.refused_missing);

  guard.step(&far, std::numeric_limits<double>::quiet_NaN(), &r);
  EXPECT_TRUE(r.invalid_period);
  EXPECT_GE(guard.counters().refused, 4u);
}

TEST(FriGuard, RandomTargetsNeverBreakALimit) {
  GuardConfig config;
  CommandGuard guard(config);
  guard.seed(start_pose());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jump(-0.09, 0.09);
  std::uniform_int_distribution<int> kind(0, 19);
  Joints v_prev = Joints::Zero();
  Joints target = start_pose();
  for (int n = 0; n < 20000; ++n) {
    const int k = kind(rng);
    if (k == 0) {
      target = guard.last_rad() + Joints::NullaryExpr([&] { return jump(rng); });
    } else if (k == 1) {
      target = Joints::NullaryExpr([&] { return 3.5 * jump(rng) / 0.09; });  // anywhere, often far
    }
    GuardReport r;
    const Joints q_prev = guard.last_rad();
    const Joints q = guard.step(&target, kDt, &r);
    const Joints v = (q - q_prev) / kDt;
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(q[i], config.arm.q_min_rad[i]) << n;
      ASSERT_LE(q[i], config.arm.q_max_rad[i]) << n;
      ASSERT_LE(std::abs(v[i]), config.arm.qd_max_rad_s[i] * (1 + 1e-9)) << n;
      if ((r.braking_mask & (1u << i)) == 0 && (r.position_mask & (1u << i)) == 0) {
        ASSERT_LE(std::abs(v[i] - v_prev[i]), config.qdd_max_rad_s2[i] * kDt * (1 + 1e-6) + 1e-9)
            << n << " joint " << i;
      }
    }
    v_prev = v;
  }
  EXPECT_GT(guard.counters().limited, 0u);
  EXPECT_GT(guard.counters().refused, 0u);
}

}  // namespace
