// The simulator's parts: gravity model against the DH kinematics and the potential energy, servo
// dynamics against their stated lag, quality meter, impairment.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "laprob/common/iiwa7.hpp"
#include "laprob/iiwa_sim/gravity.hpp"
#include "laprob/iiwa_sim/impairment.hpp"
#include "laprob/iiwa_sim/quality_meter.hpp"
#include "laprob/iiwa_sim/servo.hpp"

namespace {

using namespace laprob;
using iiwa7::Joints;

Joints random_joints(std::mt19937_64& rng) {
  const Joints lim = iiwa7::r800_position_limits_rad();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Joints::NullaryExpr(7, [&](Eigen::Index i) { return 0.95 * lim[i] * u(rng); });
}

TEST(IiwaSimGravity, UrdfChainMatchesTheDhFlange) {
  std::mt19937_64 rng(11);
  const iiwa7::Config arm;
  for (int n = 0; n < 1000; ++n) {
    const Joints q = random_joints(rng);
    const Eigen::Vector3d urdf = iiwa_sim::link_frames(q).flange.translation();
    const Eigen::Vector3d dh = iiwa7::forward_kinematics(arm, q).translation();
    ASSERT_LT((urdf - dh).norm(), 1e-12) << n;
  }
}

TEST(IiwaSimGravity, TorqueIsTheGradientOfThePotentialEnergy) {
  std::mt19937_64 rng(12);
  iiwa_sim::GravityConfig config;
  for (int n = 0; n < 200; ++n) {
    const Joints q = random_joints(rng);
    const Joints tau = iiwa_sim::gravity_torque_Nm(config, q);
    for (int i = 0; i < 7; ++i) {
      const double h = 1e-6;
      Joints qp = q;
      Joints qm = q;
      qp[i] += h;
      qm[i] -= h;
      const double dv = (iiwa_sim::potential_energy_J(config, qp) -
                         iiwa_sim::potential_energy_J(config, qm)) / (2 * h);
      ASSERT_NEAR(tau[i], dv, 1e-6) << n << " joint " << i;
    }
  }
}

TEST(IiwaSimGravity, PlausibleMagnitudesAndPayload) {
  iiwa_sim::GravityConfig config;
  // Upright: the shoulder carries almost nothing.
  EXPECT_LT(iiwa_sim::gravity_torque_Nm(config, Joints::Zero()).cwiseAbs().maxCoeff(), 2.0);
  // Arm stretched horizontally (q2 = 90 deg): joint 2 holds everything beyond it:
  // about 63 Nm with these masses (every link and the payload on a horizontal lever).
  Joints q = Joints::Zero();
  q[1] = M_PI / 2;
  const Joints tau = iiwa_sim::gravity_torque_Nm(config, q);
  EXPECT_GT(std::abs(tau[1]), 60.0);
  EXPECT_LT(std::abs(tau[1]), 80.0);
  // A 1 kg heavier payload adds 1 kg * g * 1.026 m (flange 0.926 m + COM 0.1 m out) ~ 10 Nm.
  iiwa_sim::GravityConfig heavier = config;
  heavier.payload.mass_kg += 1.0;
  const double added = std::abs(iiwa_sim::gravity_torque_Nm(heavier, q)[1]) - std::abs(tau[1]);
  EXPECT_NEAR(added, 9.80665 * (0.34 + 0.40 + 0.40 + 0.126 + 0.10 - 0.34 - 0.0), 0.2);
}

TEST(IiwaSimServo, StepResponseDoesNotOvershoot) {
  iiwa_sim::ServoConfig config;
  const Joints q0 = Joints::Zero();
  iiwa_sim::ServoPlant plant(config, q0, 0);
  Joints goal = Joints::Zero();
  goal[0] = 0.01;
  plant.command(0, goal, 1e-3);
  double max_q = 0.0;
  double max_speed = 0.0;
  for (std::int64_t t = 0; t <= 500'000'000; t += 100'000) {
    plant.advance_to(t);
    max_q = std::max(max_q, plant.q_rad()[0]);
    max_speed = std::max(max_speed, plant.qd_rad_s()[0]);
    if (t < 2'000'000) {
      ASSERT_EQ(plant.q_rad()[0], 0.0) << "moved before the transport delay";
    }
  }
  EXPECT_LE(max_q, 0.01 * (1 + 1e-9));
  EXPECT_NEAR(plant.q_rad()[0], 0.01, 1e-9);
  // The interpolator caps the reference speed at 0.01 rad / 1 ms = 10 rad/s > qd_max(A1): qd_max.
  EXPECT_LE(max_speed, config.qd_max_rad_s[0] * (1 + 1e-9));
}

TEST(IiwaSimServo, RampLagsByTheStatedTime) {
  iiwa_sim::ServoConfig config;
  iiwa_sim::ServoPlant plant(config, Joints::Zero(), 0);
  const double v = 0.5;  // rad/s
  const double period = 1e-3;
  double q_cmd = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * 1'000'000;
    q_cmd = v * k * period;
    plant.command(t, Joints::Constant(q_cmd), period);
    plant.advance_to(t);
  }
  // At t = 1 s, command v * 1 s was just given; the arm is v * lag behind.
  const double lag = (q_cmd - plant.q_rad()[0]) / v;
  EXPECT_NEAR(lag, iiwa_sim::ramp_lag_s(config, period), 2e-4);
  EXPECT_NEAR(iiwa_sim::ramp_lag_s(config, period), 0.0189, 1e-4);
}

TEST(IiwaSimServo, BrakesAtItsDecelerationAndStaysInsideTheLimits) {
  iiwa_sim::ServoConfig config;
  Joints q0 = Joints::Zero();
  q0[3] = config.q_max_rad[3] - 0.05;
  iiwa_sim::ServoPlant plant(config, q0, 0);
  // Move towards the limit at 1 rad/s, then brake at 10 rad/s^2: 0.05 rad of braking room.
  double q = q0[3];
  for (int k = 1; k <= 30; ++k) {
    q += 1e-3;
    Joints g = q0;
    g[3] = q;
    plant.command(static_cast<std::int64_t>(k) * 1'000'000, g, 1e-3);
    plant.advance_to(static_cast<std::int64_t>(k) * 1'000'000);
  }
  plant.brake(10.0);
  for (std::int64_t t = 31'000'000; t < 600'000'000; t += 1'000'000) {
    plant.advance_to(t);
    ASSERT_LE(plant.reference_rad()[3], config.q_max_rad[3]);
    ASSERT_LE(plant.q_rad()[3], config.q_max_rad[3] + 1e-12);
  }
  EXPECT_TRUE(plant.at_rest());
}

TEST(IiwaSimQuality, ThresholdsOverTheWindow) {
  iiwa_sim::QualityConfig config;
  iiwa_sim::QualityMeter meter(config);
  EXPECT_EQ(meter.quality(), fri::ConnectionQuality::kPoor);
  for (int i = 0; i < 70; ++i) {
    meter.record(true);
  }
  EXPECT_EQ(meter.quality(), fri::ConnectionQuality::kFair);
  for (int i = 0; i < 20; ++i) {
    meter.record(true);
  }
  EXPECT_EQ(meter.quality(), fri::ConnectionQuality::kGood);
  for (int i = 0; i < 10; ++i) {
    meter.record(true);
  }
  EXPECT_EQ(meter.quality(), fri::ConnectionQuality::kExcellent);
  for (int i = 0; i < 11; ++i) {
    meter.record(false);
  }
  EXPECT_NEAR(meter.share(), 0.89, 1e-12);
  EXPECT_EQ(meter.quality(), fri::ConnectionQuality::kFair);
}

TEST(IiwaSimImpairment, SeededLossDelayAndReordering) {
  iiwa_sim::ImpairmentConfig config;
  config.loss_probability = 0.2;
  config.delay_s = 0.5e-3;
  config.jitter_s = 0.2e-3;
  config.reorder_probability = 0.1;
  iiwa_sim::Impairment a(config, 99);
  iiwa_sim::Impairment b(config, 99);
  int kept = 0;
  int reordered = 0;
  for (int i = 0; i < 100000; ++i) {
    std::int64_t ra = 0;
    std::int64_t rb = 0;
    const bool ka = a.admit(0, &ra);
    ASSERT_EQ(ka, b.admit(0, &rb));
    if (ka) {
      ASSERT_EQ(ra, rb);
      ASSERT_GE(ra, 500'000);
      ++kept;
      reordered += ra >= 2'000'000;
    }
  }
  EXPECT_NEAR(kept / 100000.0, 0.8, 0.01);
  EXPECT_NEAR(reordered / static_cast<double>(kept), 0.1, 0.01);

  iiwa_sim::DelayQueue queue(4, 16);
  const std::uint8_t one = 1;
  const std::uint8_t two = 2;
  ASSERT_TRUE(queue.push(2000, &one, 1));
  ASSERT_TRUE(queue.push(1000, &two, 1));
  std::uint8_t out[16];
  std::size_t size = 0;
  EXPECT_FALSE(queue.pop_due(999, out, &size, nullptr));
  ASSERT_TRUE(queue.pop_due(5000, out, &size, nullptr));
  EXPECT_EQ(out[0], 2);  // the later-sent datagram with the shorter delay overtakes
  ASSERT_TRUE(queue.pop_due(5000, out, &size, nullptr));
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(queue.earliest_release_ns(), std::numeric_limits<std::int64_t>::max());
}

}  // namespace
