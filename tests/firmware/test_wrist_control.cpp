// Wrist-level control with the plant in lockstep: setpoints in task space (pitch = w_x, yaw = w_y,
// thrust s), 1 kHz IK + shaping, 10 kHz motor loops; measured by FK of the encoder positions.
//
// Stated figures (defaults; the setpoint shaper limits |dw/dt| to 6 rad/s and |ds/dt| to 20 mm/s,
// so a step becomes a ramp of 58 ms for 20 deg and 25 ms for 0.5 mm):
//   20 deg pitch or yaw step: 10-90 % rise <= 60 ms, overshoot <= 3 %, |error| <= 0.05 deg at 0.4 s;
//   0.5 mm thrust step:       10-90 % rise <= 30 ms, overshoot <= 5 %,  |error| <= 2 um at 0.3 s;
//   90 deg pitch sweep (raised cosine, 2 s up, 2 s down, peak 71 deg/s): |error| <= 0.25 deg
//   (measured 0.12 deg: mostly the 1 ms IK-to-target delay).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace laprob::firmware {
namespace {

using test::kDeg;
using test::StepFigures;
using test::StepMeter;

enum class Axis { kPitch, kYaw, kThrust };

float axis_of(const TaskPose& p, Axis a) {
  return a == Axis::kPitch ? p.w_x_rad : (a == Axis::kYaw ? p.w_y_rad : p.thrust_m);
}

void set_axis(TaskPose& p, Axis a, float v) {
  if (a == Axis::kPitch) p.w_x_rad = v;
  if (a == Axis::kYaw) p.w_y_rad = v;
  if (a == Axis::kThrust) p.thrust_m = v;
}

StepFigures step_response(Axis axis, float delta, uint32_t ticks) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  Setpoint sp = test::home_setpoint(s);
  const float start = axis_of(sp.pose, axis);
  set_axis(sp.pose, axis, start + delta);
  StepMeter meter(start, start + delta, 1.0e-4f);
  for (uint32_t k = 0; k < ticks; ++k) {
    s.stream(1, sp);
    meter.add(axis_of(s.output().measured_pose, axis));
  }
  EXPECT_EQ(s.output().mode, Mode::kEnabled);
  return meter.figures();
}

TEST(WristControl, PitchStep20degRisesIn60msOvershoots3pctSettlesTo0p05deg) {
  const StepFigures f = step_response(Axis::kPitch, 20.0f * kDeg, 4000);
  std::printf("pitch 20 deg: rise %.1f ms overshoot %.2f %% error %.4f deg\n",
              static_cast<double>(f.rise_time_s * 1e3f), static_cast<double>(f.overshoot_pct),
              static_cast<double>(f.final_error / kDeg));
  EXPECT_GT(f.rise_time_s, 0.0f);
  EXPECT_LE(f.rise_time_s, 0.060f);
  EXPECT_LE(f.overshoot_pct, 3.0f);
  EXPECT_LE(f.final_error, 0.05f * kDeg);
}

TEST(WristControl, YawStep20degRisesIn60msOvershoots3pctSettlesTo0p05deg) {
  const StepFigures f = step_response(Axis::kYaw, 20.0f * kDeg, 4000);
  std::printf("yaw 20 deg: rise %.1f ms overshoot %.2f %% error %.4f deg\n",
              static_cast<double>(f.rise_time_s * 1e3f), static_cast<double>(f.overshoot_pct),
              static_cast<double>(f.final_error / kDeg));
  EXPECT_GT(f.rise_time_s, 0.0f);
  EXPECT_LE(f.rise_time_s, 0.060f);
  EXPECT_LE(f.overshoot_pct, 3.0f);
  EXPECT_LE(f.final_error, 0.05f * kDeg);
}

TEST(WristControl, ThrustStep0p5mmRisesIn30msOvershoots5pctSettlesTo2um) {
  const StepFigures f = step_response(Axis::kThrust, 0.5e-3f, 3000);
  std::printf("thrust 0.5 mm: rise %.1f ms overshoot %.2f %% error %.2f um\n",
              static_cast<double>(f.rise_time_s * 1e3f), static_cast<double>(f.overshoot_pct),
              static_cast<double>(f.final_error * 1e6f));
  EXPECT_GT(f.rise_time_s, 0.0f);
  EXPECT_LE(f.rise_time_s, 0.030f);
  EXPECT_LE(f.overshoot_pct, 5.0f);
  EXPECT_LE(f.final_error, 2.0e-6f);
}

TEST(WristControl, PitchSweepTo90degTrackedWithin0p25deg) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  Setpoint sp = test::home_setpoint(s);
  const float period_s = 4.0f;  // 0 -> 90 -> 0 deg
  const uint32_t n = static_cast<uint32_t>(period_s * 10000.0f);
  float worst = 0.0f;
  float peak = 0.0f;
  for (uint32_t k = 0; k < n; ++k) {
    const float t = static_cast<float>(k) * 1.0e-4f;
    sp.pose.w_x_rad = 90.0f * kDeg * 0.5f * (1.0f - std::cos(2.0f * 3.14159265f * t / period_s));
    s.stream(1, sp);
    // Compare at the slow step, against the setpoint the FK'd sample belongs to.
    if (s.output().slow_step_ran && k > 20) {
      worst = std::fmax(worst, std::fabs(s.output().measured_pose.w_x_rad - sp.pose.w_x_rad));
      peak = std::fmax(peak, s.output().measured_pose.w_x_rad);
    }
  }
  std::printf("90 deg sweep: worst tracking error %.3f deg, peak %.2f deg\n",
              static_cast<double>(worst / kDeg), static_cast<double>(peak / kDeg));
  EXPECT_EQ(s.output().mode, Mode::kEnabled);
  EXPECT_GT(peak, 89.0f * kDeg);
  EXPECT_LE(worst, 0.25f * kDeg);
}

TEST(WristControl, CombinedBendAt45degAzimuthReachesTheCommandedPose) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  Setpoint sp = test::home_setpoint(s);
  sp.pose.w_x_rad = 40.0f * kDeg;
  sp.pose.w_y_rad = -40.0f * kDeg;
  sp.pose.thrust_m = 6.8e-3f;
  s.stream(5000, sp);
  EXPECT_NEAR(s.output().measured_pose.w_x_rad, sp.pose.w_x_rad, 0.05f * kDeg);
  EXPECT_NEAR(s.output().measured_pose.w_y_rad, sp.pose.w_y_rad, 0.05f * kDeg);
  EXPECT_NEAR(s.output().measured_pose.thrust_m, sp.pose.thrust_m, 2.0e-6f);
}

TEST(WristControl, SlowStepRunsEveryTenthTickInItsSlot) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  int slow = 0;
  for (int k = 0; k < 1000; ++k) {
    s.tick(sim::HostInput{});
    const bool expected = (s.output().tick % 10u) == s.controller().config().slow_slot;
    EXPECT_EQ(s.output().slow_step_ran, expected) << k;
    slow += s.output().slow_step_ran ? 1 : 0;
  }
  EXPECT_EQ(slow, 100);
}

TEST(WristControl, IsDeterministicBitForBit) {
  sim::Lockstep a(default_controller_config(), sim::default_plant_config());
  sim::Lockstep b(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(a);
  test::home_and_enable(b);
  Setpoint sp = test::home_setpoint(a);
  sp.pose.w_x_rad = 0.3f;
  for (int k = 0; k < 2000; ++k) {
    a.stream(1, sp);
    b.stream(1, sp);
    for (std::size_t m = 0; m < kMotorCount; ++m) {
      ASSERT_EQ(a.output().drive.current_A[m], b.output().drive.current_A[m]) << k;
    }
  }
}

}  // namespace
}  // namespace laprob::firmware
