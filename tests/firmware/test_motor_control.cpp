// Motor-level position loop against the plant in lockstep: the controller's PID, velocity
// estimator, friction feed-forward and current limit with its default gains, one motor at a time.
//
// Stated figures (defaults: kp 20000 N/m, ki 1e6 N/(m s), kd 60 N s/m, plant m = 0.05 kg,
// K_f = 11.5 N/A, 2 kHz current loop, 1 um encoder):
//   0.2 mm step: 10-90 % rise time <= 6 ms (measured 5.1), overshoot <= 15 % (8.5), mean |error|
//   over 200..300 ms <= 1 um (one encoder count);
//   at rest the current noise (ADC noise + 1 um quantisation) stays below 0.05 A.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "laprob/firmware/controller.hpp"
#include "laprob/firmware/filter.hpp"
#include "laprob/firmware/friction.hpp"
#include "laprob/firmware/pid.hpp"
#include "laprob/firmware_sim/plant.hpp"

namespace laprob::firmware {
namespace {

using test::StepFigures;
using test::StepMeter;

/// The controller's per-motor fast path (control_enabled) on one plant motor.
class MotorLoop {
 public:
  explicit MotorLoop(std::size_t motor) : motor_(motor), plant_(sim::default_plant_config()) {
    config_ = default_controller_config();
    velocity_ = PseudoDerivative::make(config_.velocity_bandwidth_rad_per_s, config_.fast_period_s);
  }

  /// One tick towards `target_m`; returns the measured position.
  float tick(float target_m) {
    SenseSample s;
    plant_.sense(s);
    const float x = static_cast<float>(s.encoder_counts[motor_]) * config_.encoder_resolution_m;
    const float v = velocity_.step(vstate_, x);
    PidCommand cmd;
    cmd.position_m = target_m;
    cmd.feedforward_N = config_.observer.gravity_force_N;
    const float f = pid_update(config_.pid, pid_, cmd, x, v, config_.fast_period_s);
    float i = f / config_.observer.force_constant_N_per_A;
    const float lim = config_.limits.max_current_A;
    i = i > lim ? lim : (i < -lim ? -lim : i);
    DriveCommand d;
    d.enable = true;
    d.current_A[motor_] = i;
    last_current_A_ = i;
    plant_.step(d);
    return x;
  }
  float current_A() const { return last_current_A_; }

 private:
  std::size_t motor_;
  sim::Plant plant_;
  ControllerConfig config_;
  PseudoDerivative velocity_;
  PseudoDerivativeState vstate_;
  PidState pid_;
  float last_current_A_ = 0.0f;
};

class MotorStep : public ::testing::TestWithParam<std::size_t> {};

TEST_P(MotorStep, Step0p2mmRisesIn6msOvershoots15pctSettlesTo1um) {
  MotorLoop loop(GetParam());
  // Hold the power-up position (encoder 0) for 50 ms, then step +0.2 mm.
  for (int k = 0; k < 500; ++k) loop.tick(0.0f);
  StepMeter meter(0.0f, 0.2e-3f, 1.0e-4f);
  float settled_error = 0.0f;
  for (int k = 0; k < 3000; ++k) {
    const float x = loop.tick(0.2e-3f);
    meter.add(x);
    if (k >= 2000) settled_error += std::fabs(x - 0.2e-3f) / 1000.0f;
  }
  const StepFigures f = meter.figures();
  std::printf("motor %zu: rise %.2f ms, overshoot %.1f %%, mean settled error %.2f um\n", GetParam(),
              static_cast<double>(f.rise_time_s * 1e3f), static_cast<double>(f.overshoot_pct),
              static_cast<double>(settled_error * 1e6f));
  EXPECT_GT(f.rise_time_s, 0.0f);
  EXPECT_LE(f.rise_time_s, 6.0e-3f);
  EXPECT_LE(f.overshoot_pct, 15.0f);
  EXPECT_LE(settled_error, 1.0e-6f);
}

TEST_P(MotorStep, RestCurrentNoiseBelow50mA) {
  MotorLoop loop(GetParam());
  for (int k = 0; k < 1000; ++k) loop.tick(0.0f);
  float worst = 0.0f;
  for (int k = 0; k < 5000; ++k) {
    loop.tick(0.0f);
    worst = std::fmax(worst, std::fabs(loop.current_A()));
  }
  EXPECT_LT(worst, 0.05f);
}

INSTANTIATE_TEST_SUITE_P(EachMotor, MotorStep, ::testing::Values(0u, 1u, 2u));

TEST(MotorLoop, LargeStepIsCurrentLimitedAndStillSettles) {
  // 3 mm: the current saturates at max_current_A; anti-windup keeps the overshoot small.
  MotorLoop loop(1);
  for (int k = 0; k < 200; ++k) loop.tick(0.0f);
  StepMeter meter(0.0f, 3.0e-3f, 1.0e-4f);
  float peak_current = 0.0f;
  for (int k = 0; k < 3000; ++k) {
    meter.add(loop.tick(3.0e-3f));
    peak_current = std::fmax(peak_current, std::fabs(loop.current_A()));
  }
  const StepFigures f = meter.figures();
  std::printf("3 mm step: rise %.2f ms, overshoot %.1f %%, peak current %.2f A\n",
              static_cast<double>(f.rise_time_s * 1e3f), static_cast<double>(f.overshoot_pct),
              static_cast<double>(peak_current));
  EXPECT_LE(peak_current, default_controller_config().limits.max_current_A + 1e-6f);
  EXPECT_LE(f.overshoot_pct, 10.0f);
  EXPECT_LE(f.final_error, 3.0e-6f);
}

}  // namespace
}  // namespace laprob::firmware
