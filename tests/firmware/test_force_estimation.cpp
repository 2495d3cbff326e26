// Tip-force estimation: a known force at the tip of the simulated wrist (mapped to the motors by
// the wrist statics, f = J_tq^T F) is recovered by the per-motor reaction force observers and the
// statics F = J_tq^-T f_ext at the FK pose.
//
// Stated figures (defaults: g_r = 1200 rad/s RFOB, g_d = 600 rad/s DOB, 1 kHz statics):
//   static 2 N along x, y or z, at home and at a 30 deg bend: |F_est - F| <= 5 % of 2 N
//   (the aim was 10 %);
//   2 N sinusoid at 5 Hz: amplitude within 3 %, phase lag <= 5 deg;
//   frequency response of the x estimate (measured): gain 1.00 / 1.05 / 1.13 / 1.15 / 1.01 / 0.76 at
//   20 / 100 / 150 / 200 / 250 / 300 Hz, lag 6 / 28 / 47 / 71 / 98 / 121 deg; -3 dB at ~310 Hz.
//   The lag is the RFOB's first order (g_r = 1200 rad/s, 191 Hz); the gain peak above it is the
//   position loop's resonance seen through the inertia term (m_n beta x', with x' from the g_v
//   pseudo-derivative) and the current-loop lag. Stated: gain within 5 % at 50 Hz, <= 1.25 up to
//   250 Hz, -3 dB between 250 and 400 Hz.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace laprob::firmware {
namespace {

using test::kDeg;

float norm3(const Vec3& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

Vec3 sub(const Vec3& a, const Vec3& b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }

struct StaticCase {
  const char* name;
  Vec3 force;
  float bend_x_rad;
};

class StaticForce : public ::testing::TestWithParam<StaticCase> {};

TEST_P(StaticForce, TwoNewtonsEstimatedWithin5pct) {
  const StaticCase c = GetParam();
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  Setpoint sp = test::home_setpoint(s);
  sp.pose.w_x_rad = c.bend_x_rad;
  s.stream(4000, sp);
  const Vec3 before = s.output().tip_force_N;
  s.plant().disturbance().tip_force_N = c.force;
  s.stream(3000, sp);
  ASSERT_TRUE(s.output().tip_force_valid);
  ASSERT_EQ(s.output().mode, Mode::kEnabled);
  const float err = norm3(sub(s.output().tip_force_N, c.force));
  std::printf("%s: estimate (%.3f %.3f %.3f) N, error %.1f %% of 2 N (unloaded %.3f N)\n", c.name,
              static_cast<double>(s.output().tip_force_N.x), static_cast<double>(s.output().tip_force_N.y),
              static_cast<double>(s.output().tip_force_N.z), static_cast<double>(err / 2.0f * 100.0f),
              static_cast<double>(norm3(before)));
  EXPECT_LE(err, 0.05f * 2.0f);
  EXPECT_LE(norm3(before), 0.05f * 2.0f);  // no force, no estimate
}

INSTANTIATE_TEST_SUITE_P(
    HomeAndBent, StaticForce,
    ::testing::Values(StaticCase{"x at home", Vec3{2.0f, 0.0f, 0.0f}, 0.0f},
                      StaticCase{"y at home", Vec3{0.0f, 2.0f, 0.0f}, 0.0f},
                      StaticCase{"z at home", Vec3{0.0f, 0.0f, 2.0f}, 0.0f},
                      StaticCase{"x at 30 deg", Vec3{2.0f, 0.0f, 0.0f}, 30.0f * kDeg},
                      StaticCase{"y at 30 deg", Vec3{0.0f, 2.0f, 0.0f}, 30.0f * kDeg},
                      StaticCase{"z at 30 deg", Vec3{0.0f, 0.0f, 2.0f}, 30.0f * kDeg}),
    [](const ::testing::TestParamInfo<StaticCase>& i) {
      return std::string(i.param.force.x != 0.0f ? "X" : (i.param.force.y != 0.0f ? "Y" : "Z")) +
             (i.param.bend_x_rad != 0.0f ? "Bent30" : "Home");
    });

/// Gain and phase (deg, + = lag) of the x estimate for a 2 N sinusoid along x at `freq_hz`.
void sine_response(float freq_hz, float& gain, float& lag_deg, bool measured_current = false) {
  ControllerConfig config = default_controller_config();
  config.observer_uses_measured_current = measured_current;
  sim::Lockstep s(config, sim::default_plant_config());
  test::home_and_enable(s);
  const Setpoint sp = test::home_setpoint(s);
  const float w = 2.0f * 3.14159265f * freq_hz;
  // Settle 0.2 s, then fit over an integer number of periods (>= 0.4 s) at the 1 kHz estimate.
  const uint32_t periods = static_cast<uint32_t>(std::ceil(0.4f * freq_hz));
  const uint32_t settle = 2000;
  const uint32_t n = settle + static_cast<uint32_t>(static_cast<float>(periods) / freq_hz * 10000.0f + 0.5f);
  double a = 0.0, b = 0.0;
  int samples = 0;
  for (uint32_t k = 0; k < n; ++k) {
    const float t = static_cast<float>(k) * 1.0e-4f;
    s.plant().disturbance().tip_force_N = Vec3{2.0f * std::sin(w * t), 0.0f, 0.0f};
    s.stream(1, sp);
    if (k >= settle && s.output().slow_step_ran) {
      // The estimate of the slow step in tick k was computed from the plant state at tick k.
      const double y = static_cast<double>(s.output().tip_force_N.x);
      a += y * std::sin(static_cast<double>(w * t));
      b += y * std::cos(static_cast<double>(w * t));
      ++samples;
    }
  }
  EXPECT_EQ(s.output().mode, Mode::kEnabled);
  a *= 2.0 / samples;
  b *= 2.0 / samples;
  gain = static_cast<float>(std::sqrt(a * a + b * b) / 2.0);
  lag_deg = static_cast<float>(-std::atan2(b, a) * 180.0 / 3.14159265358979);
}

TEST(ForceEstimation, Sinusoid5HzAmplitudeWithin3pctLagBelow5deg) {
  float gain = 0.0f;
  float lag = 0.0f;
  sine_response(5.0f, gain, lag);
  std::printf("5 Hz: gain %.4f lag %.2f deg\n", static_cast<double>(gain), static_cast<double>(lag));
  EXPECT_NEAR(gain, 1.0f, 0.03f);
  EXPECT_LE(lag, 5.0f);
  EXPECT_GE(lag, -1.0f);
}

TEST(ForceEstimation, FlatWithin25pctTo250HzMinus3dBBetween250And400Hz) {
  const float freqs[] = {20.0f, 50.0f, 100.0f, 150.0f, 200.0f, 250.0f, 300.0f, 350.0f, 400.0f};
  float f3db = -1.0f;
  float previous_f = 0.0f;
  float previous_gain = 1.0f;
  float gain50 = 0.0f;
  float peak_gain = 0.0f;
  for (float f : freqs) {
    float gain = 0.0f;
    float lag = 0.0f;
    sine_response(f, gain, lag);
    std::printf("%5.0f Hz: gain %.3f lag %.1f deg\n", static_cast<double>(f), static_cast<double>(gain),
                static_cast<double>(lag));
    if (f <= 250.0f) peak_gain = std::fmax(peak_gain, gain);
    if (f == 50.0f) gain50 = gain;
    if (f3db < 0.0f && gain < 0.7071f) {
      // Linear interpolation between the last two frequencies.
      f3db = previous_f + (f - previous_f) * (previous_gain - 0.7071f) / (previous_gain - gain);
    }
    previous_f = f;
    previous_gain = gain;
  }
  std::printf("-3 dB bandwidth ~ %.0f Hz\n", static_cast<double>(f3db));
  EXPECT_NEAR(gain50, 1.0f, 0.05f);
  EXPECT_LE(peak_gain, 1.25f);
  EXPECT_GE(f3db, 250.0f);
  EXPECT_LE(f3db, 400.0f);
}

TEST(ForceEstimation, NoEstimateBeforeHoming) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  s.run_until(100, [](sim::Lockstep&) { return false; });
  EXPECT_FALSE(s.output().tip_force_valid);
}

}  // namespace
}  // namespace laprob::firmware
