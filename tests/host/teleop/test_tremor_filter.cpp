// The tremor filter: passband at 1 Hz, attenuation at 10 Hz (measured in simulation and compared
// with the exact discrete response), no overshoot, clean reset.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "laprob/teleop/tremor_filter.hpp"

namespace laprob::teleop {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Steady-state amplitude ratio of the filter for a sinusoid of `f_Hz` on the x position and,
/// separately, on a rotation angle about a fixed axis.
struct Measured {
  double position = 0.0;
  double orientation = 0.0;
};

Measured measure(const TremorFilterConfig& cfg, double f_Hz) {
  TremorFilterState st;
  const Eigen::Vector3d base(0.0, 0.0, 0.1);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 0).normalized();
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = base;
  reset_filter(st, start);
  const double amp_m = 1e-3, amp_rad = 0.01;
  const int settle = static_cast<int>(2.0 / cfg.period_s);
  const int n = static_cast<int>(10.0 / cfg.period_s);
  double peak_p = 0.0, peak_r = 0.0;
  for (int k = 0; k < settle + n; ++k) {
    const double t = k * cfg.period_s;
    const double s = std::sin(2.0 * kPi * f_Hz * t);
    Eigen::Isometry3d in = Eigen::Isometry3d::Identity();
    in.translation() = base + Eigen::Vector3d(amp_m * s, 0, 0);
    in.linear() = Eigen::AngleAxisd(amp_rad * s, axis).toRotationMatrix();
    const Eigen::Isometry3d out = filter(cfg, st, in);
    if (k >= settle) {
      peak_p = std::max(peak_p, std::abs(out.translation().x()));
      const Eigen::AngleAxisd aa(out.linear());
      peak_r = std::max(peak_r, std::abs(aa.angle()));
    }
  }
  return {peak_p / amp_m, peak_r / amp_rad};
}

TEST(TeleopTremorFilter, PassbandAt1HzAttenuationAt10Hz) {
  const TremorFilterConfig cfg;  // 6 Hz double pole at 1 kHz
  const Measured at1 = measure(cfg, 1.0);
  const Measured at10 = measure(cfg, 10.0);
  std::printf("tremor filter (double pole at %.1f Hz, %.0f Hz): 1 Hz gain %.4f (%.2f dB), 10 Hz gain %.4f (%.2f dB);"
              " analytic %.4f / %.4f\n",
              cfg.cutoff_Hz, 1.0 / cfg.period_s, at1.position, 20 * std::log10(at1.position), at10.position,
              20 * std::log10(at10.position), gain(cfg, 1.0), gain(cfg, 10.0));
  EXPECT_NEAR(gain(cfg, 1.0), 0.973, 1e-3);
  EXPECT_NEAR(gain(cfg, 10.0), 0.265, 1e-3);
  EXPECT_NEAR(at1.position, gain(cfg, 1.0), 2e-3);
  EXPECT_NEAR(at10.position, gain(cfg, 10.0), 2e-3);
  EXPECT_NEAR(at1.orientation, gain(cfg, 1.0), 2e-3);
  EXPECT_NEAR(at10.orientation, gain(cfg, 10.0), 2e-3);
  EXPECT_GT(at1.position, 0.95);   // voluntary motion passes
  EXPECT_LT(at10.position, 0.30);  // tremor is cut to under a third (-10.5 dB)
  // Across the whole physiological band.
  EXPECT_LT(gain(cfg, 8.0), 0.37);
  EXPECT_LT(gain(cfg, 12.0), 0.21);
}

TEST(TeleopTremorFilter, StepHasNoOvershootAndUnityDcGain) {
  TremorFilterConfig cfg;
  TremorFilterState st;
  reset_filter(st, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(0.01, 0, 0);
  step.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double previous = 0.0;
  double previous_angle = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Isometry3d out = filter(cfg, st, step);
    const double x = out.translation().x();
    const double angle = Eigen::AngleAxisd(out.linear()).angle();
    ASSERT_GE(x, previous - 1e-15);
    ASSERT_LE(x, 0.01 + 1e-15);
    ASSERT_GE(angle, previous_angle - 1e-12);
    ASSERT_LE(angle, 0.2 + 1e-12);
    previous = x;
    previous_angle = angle;
  }
  EXPECT_NEAR(previous, 0.01, 1e-9);
  EXPECT_NEAR(previous_angle, 0.2, 1e-9);
}

TEST(TeleopTremorFilter, ResetAndDisabled) {
  TremorFilterConfig cfg;
  TremorFilterState st;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  reset_filter(st, pose);
  const Eigen::Isometry3d out = filter(cfg, st, pose);
  EXPECT_TRUE(out.isApprox(pose, 1e-12));
  cfg.enabled = false;
  Eigen::Isometry3d other = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(filter(cfg, st, other).isApprox(other));
  EXPECT_DOUBLE_EQ(gain(cfg, 10.0), 1.0);
}

}  // namespace
}  // namespace laprob::teleop
