// Building blocks against their closed forms: the first-order filter, the pseudo-derivative, the
// friction model, the PID (limits, slew, anti-windup) and the force observers.
#include <cmath>

#include <gtest/gtest.h>

#include "laprob/firmware/filter.hpp"
#include "laprob/firmware/force_observer.hpp"
#include "laprob/firmware/friction.hpp"
#include "laprob/firmware/pid.hpp"

namespace laprob::firmware {
namespace {

constexpr float kT = 1.0e-4f;  // 10 kHz

TEST(FirstOrderFilter, CoefficientIsOneMinusExpOfMinusGT) {
  const FirstOrderFilter f = FirstOrderFilter::make(600.0f, kT);
  EXPECT_FLOAT_EQ(f.alpha, 1.0f - std::exp(-600.0f * kT));
  EXPECT_FLOAT_EQ(FirstOrderFilter::make(0.0f, kT).alpha, 1.0f);  // g <= 0: pass-through
}

TEST(FirstOrderFilter, StepResponseEqualsClosedFormOneMinusExp) {
  // y_k = 1 - exp(-g k T_s) exactly (the discretisation is the step-invariant one).
  const float g = 1200.0f;
  const FirstOrderFilter f = FirstOrderFilter::make(g, kT);
  float y = 0.0f;
  for (int k = 1; k <= 200; ++k) {
    f.step(y, 1.0f);
    EXPECT_NEAR(y, 1.0f - std::exp(-g * kT * static_cast<float>(k)), 2e-6f) << k;
  }
}

TEST(PseudoDerivative, RampGivesItsSlopeExactlyAfterTheTransient) {
  const PseudoDerivative d = PseudoDerivative::make(2000.0f, kT);
  PseudoDerivativeState s;
  float v = 0.0f;
  for (int k = 0; k < 200; ++k) v = d.step(s, 0.01f * static_cast<float>(k) * kT);  // 10 mm/s
  EXPECT_NEAR(v, 0.01f, 1e-5f);
}

TEST(PseudoDerivative, StepGivesDecayingImpulseOfAreaOne) {
  // g s/(s+g) on a unit step is g exp(-g t): its integral is the step height.
  const float g = 1000.0f;
  const PseudoDerivative d = PseudoDerivative::make(g, kT);
  PseudoDerivativeState s;
  d.step(s, 0.0f);
  float area = 0.0f;
  float first = 0.0f;
  for (int k = 0; k < 200; ++k) {
    const float v = d.step(s, 1.0f);
    if (k == 0) first = v;
    area += v * kT;
  }
  EXPECT_NEAR(area, 1.0f, 1e-4f);
  EXPECT_NEAR(first, (1.0f - std::exp(-g * kT)) / kT, 1.0f);  // ~ g at t = 0
}

TEST(Friction, FastTanhIsWithin0p025OfTanhOddAndSaturated) {
  float worst = 0.0f;
  for (int i = -500; i <= 500; ++i) {
    const float x = static_cast<float>(i) * 0.01f;
    worst = std::fmax(worst, std::fabs(fast_tanh(x) - std::tanh(x)));
    EXPECT_EQ(fast_tanh(-x), -fast_tanh(x));
  }
  EXPECT_LT(worst, 0.025f);
  EXPECT_EQ(fast_tanh(3.0f), 1.0f);
  EXPECT_EQ(fast_tanh(-40.0f), -1.0f);
}

TEST(Friction, CoulombPlusViscous) {
  FrictionConfig c;
  EXPECT_EQ(friction_force_N(c, 0.0f), 0.0f);
  EXPECT_NEAR(friction_force_N(c, 0.1f), c.coulomb_N + c.viscous_N_s_per_m * 0.1f, 1e-6f);
  EXPECT_NEAR(friction_force_N(c, -0.1f), -(c.coulomb_N + c.viscous_N_s_per_m * 0.1f), 1e-6f);
}

PidConfig plain_pid() {
  PidConfig c;
  c.kp_N_per_m = 1000.0f;
  c.ki_N_per_m_s = 0.0f;
  c.kd_N_s_per_m = 0.0f;
  c.integrator_limit_N = 5.0f;
  c.output_limit_N = 10.0f;
  c.slew_limit_N_per_s = 0.0f;
  return c;
}

TEST(Pid, TermsAreKeptForTelemetry) {
  PidConfig c = plain_pid();
  c.ki_N_per_m_s = 1.0e4f;
  c.kd_N_s_per_m = 2.0f;
  PidState s;
  PidCommand cmd;
  cmd.position_m = 1.0e-3f;
  cmd.velocity_mps = 0.1f;
  cmd.feedforward_N = 0.5f;
  const float out = pid_update(c, s, cmd, 0.0f, 0.0f, kT);
  EXPECT_FLOAT_EQ(s.p_N, 1.0f);
  EXPECT_FLOAT_EQ(s.i_N, 1.0e4f * 1.0e-3f * kT);
  EXPECT_FLOAT_EQ(s.d_N, 0.2f);
  EXPECT_FLOAT_EQ(s.ff_N, 0.5f);
  EXPECT_FLOAT_EQ(out, s.p_N + s.i_N + s.d_N + s.ff_N);
}

TEST(Pid, OutputLimitClampsBothSigns) {
  const PidConfig c = plain_pid();
  PidState s;
  PidCommand cmd;
  cmd.position_m = 1.0f;  // 1000 N unlimited
  EXPECT_FLOAT_EQ(pid_update(c, s, cmd, 0.0f, 0.0f, kT), 10.0f);
  EXPECT_TRUE(s.output_limited);
  cmd.position_m = -1.0f;
  EXPECT_FLOAT_EQ(pid_update(c, s, cmd, 0.0f, 0.0f, kT), -10.0f);
}

TEST(Pid, SlewLimitBoundsTheChangePerStep) {
  PidConfig c = plain_pid();
  c.slew_limit_N_per_s = 1.0e4f;  // 1 N per 100 us step
  PidState s;
  PidCommand cmd;
  cmd.position_m = 0.008f;  // 8 N target
  for (int k = 1; k <= 8; ++k) {
    const float out = pid_update(c, s, cmd, 0.0f, 0.0f, kT);
    EXPECT_NEAR(out, static_cast<float>(k), 1e-4f);
    EXPECT_EQ(s.slew_limited, k < 8);
  }
}

TEST(Pid, AntiWindupHoldsTheIntegratorWhileSaturatedAndRecoversAtOnce) {
  PidConfig c = plain_pid();
  c.kp_N_per_m = 1000.0f;
  c.ki_N_per_m_s = 1.0e5f;
  c.integrator_limit_N = 100.0f;  // let anti-windup, not the integrator clamp, do the work
  PidState s;
  PidCommand cmd;
  cmd.position_m = 0.02f;  // P alone is 20 N > 10 N limit: saturated from the first step
  for (int k = 0; k < 10000; ++k) pid_update(c, s, cmd, 0.0f, 0.0f, kT);
  EXPECT_TRUE(s.windup_held);
  EXPECT_LT(s.i_N, 1.0e-3f);  // a plain integrator would hold 1e5 * 0.02 * 1 s = 2000 N
  // Error reverses: the output leaves saturation in the very first step.
  cmd.position_m = -0.001f;
  const float out = pid_update(c, s, cmd, 0.0f, 0.0f, kT);
  EXPECT_LT(out, 0.0f);
  EXPECT_FALSE(s.output_limited);
}

TEST(Pid, IntegratorLimitBoundsTheITerm) {
  PidConfig c = plain_pid();
  c.kp_N_per_m = 0.0f;
  c.ki_N_per_m_s = 1.0e5f;
  PidState s;
  PidCommand cmd;
  cmd.position_m = 1.0e-3f;
  for (int k = 0; k < 10000; ++k) pid_update(c, s, cmd, 0.0f, 0.0f, kT);
  EXPECT_FLOAT_EQ(s.i_N, c.integrator_limit_N);
}

TEST(Pid, ResetClearsTheIntegratorAndSetsTheSlewMemory) {
  PidState s;
  s.i_N = 3.0f;
  pid_reset(s, 2.0f);
  EXPECT_EQ(s.i_N, 0.0f);
  EXPECT_EQ(s.output_N, 2.0f);
}

TEST(ForceObserver, DobStepResponseIsFirstOrderWithBandwidthGd) {
  // At rest (v = 0) a current step K I appears in f_dis as K I (1 - exp(-g_d t)).
  ForceObserverConfig c;
  const ForceObserver o = ForceObserver::make(c, kT);
  ForceObserverState s;
  o.reset(s, 0.0f);
  for (int k = 1; k <= 100; ++k) {
    o.step(c, s, 0.5f, 0.0f);
    const float expected = c.force_constant_N_per_A * 0.5f *
                           (1.0f - std::exp(-c.dob_bandwidth_rad_per_s * kT * static_cast<float>(k)));
    EXPECT_NEAR(s.disturbance_N, expected, 1e-4f) << k;
  }
}

TEST(ForceObserver, RfobRemovesInertiaFrictionAndGravity) {
  // Free motion with the plant equation m a = K I - f_fric - f_grav and no external force: the
  // RFOB reads 0 while the DOB reads the friction + gravity. Constant acceleration a = 0.5 m/s^2.
  ForceObserverConfig c;
  c.gravity_force_N = 0.4f;
  const ForceObserver o = ForceObserver::make(c, kT);
  ForceObserverState s;
  o.reset(s, 0.0f);
  float v = 0.0f;
  const float a = 0.5f;
  for (int k = 0; k < 3000; ++k) {
    v += a * kT;
    const float f_fric = friction_force_N(c.friction, v);
    const float current = (c.mass_kg * a + f_fric + c.gravity_force_N) / c.force_constant_N_per_A;
    o.step(c, s, current, v);
  }
  EXPECT_NEAR(s.external_N, 0.0f, 2e-3f);
  EXPECT_NEAR(s.disturbance_N, friction_force_N(c.friction, v) + c.gravity_force_N, 2e-3f);
}

TEST(ForceObserver, RfobSeesAnExternalForceAtItsBandwidth) {
  ForceObserverConfig c;
  const ForceObserver o = ForceObserver::make(c, kT);
  ForceObserverState s;
  o.reset(s, 0.0f);
  // Held still against a 2 N external force: K I = 2 N. After 5 / g_r the estimate is within 1 %.
  const int n = static_cast<int>(5.0f / (c.rfob_bandwidth_rad_per_s * kT));
  for (int k = 0; k < n; ++k) o.step(c, s, 2.0f / c.force_constant_N_per_A, 0.0f);
  EXPECT_NEAR(s.external_N, 2.0f, 0.02f);
}

}  // namespace
}  // namespace laprob::firmware
