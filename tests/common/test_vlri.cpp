// Specification of the virtual laparoscopic robotic instrument (paper sect. III, design.md sect. 2).
#include "laprob/common/vlri.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace laprob::vlri {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// Craig's modified DH transform, written independently of the library (general a, alpha).
Eigen::Matrix4d modified_dh(double a_prev, double alpha_prev, double d, double theta) {
  const double ca = std::cos(alpha_prev), sa = std::sin(alpha_prev);
  const double ct = std::cos(theta), st = std::sin(theta);
  Eigen::Matrix4d t;
  t << ct, -st, 0, a_prev,             //
      st * ca, ct * ca, -sa, -sa * d,  //
      st * sa, ct * sa, ca, ca * d,    //
      0, 0, 0, 1;
  return t;
}

/// Table I of the paper as data.
Eigen::Matrix4d table_fk(const Joints& q, int upto) {
  const double alpha_prev[6] = {-kPi / 2, -kPi / 2, -kPi / 2, 0, kPi / 2, kPi / 2};
  const double d[6] = {0, 0, 0, q.rho_m, 0, 0};
  const double theta[6] = {-kPi / 2 + q.phi_rad, -kPi / 2 + q.psi_rad, 0, q.gamma_rad,
                           kPi / 2 + q.alpha_rad, kPi / 2 + q.beta_rad};
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < upto; ++i) t = t * modified_dh(0.0, alpha_prev[i], d[i], theta[i]);
  return t;
}

/// A random configuration inside the default ranges and clear of the singularity guards.
Joints random_joints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.021, 0.299);
  return Joints{u(rng) * 80 * kDeg, u(rng) * 80 * kDeg, r(rng), u(rng) * 175 * kDeg,
                u(rng) * 87.9 * kDeg, u(rng) * 89.9 * kDeg};
}

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TEST(VlriForwardKinematics, EveryFrameMatchesTableIOfThePaper) {
  std::mt19937_64 rng(1);
  for (int n = 0; n < 2000; ++n) {
    const Joints q = random_joints(rng);
    for (int i = 0; i <= 6; ++i) {
      EXPECT_LT((frame_pose(q, i).matrix() - table_fk(q, i)).cwiseAbs().maxCoeff(), 1e-14) << "frame " << i;
    }
  }
}

TEST(VlriForwardKinematics, ClosedFormRotation03IsTheProductOfTheFirstThreeLinks) {
  std::mt19937_64 rng(8);
  for (int n = 0; n < 1000; ++n) {
    const Joints q = random_joints(rng);
    EXPECT_LT((rotation_0_3(q.phi_rad, q.psi_rad) - table_fk(q, 3).topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(VlriForwardKinematics, WristCentreIsRhoAlongTheShaftDirection) {
  std::mt19937_64 rng(2);
  for (int n = 0; n < 1000; ++n) {
    const Joints q = random_joints(rng);
    EXPECT_LT((frame_pose(q, 4).translation() - wrist_centre(q)).norm(), 1e-15);
    EXPECT_NEAR(wrist_centre(q).norm(), q.rho_m, 1e-15);
  }
}

TEST(VlriForwardKinematics, ToolPointsAlongMinusY6AtTheToolLength) {
  Config cfg;
  cfg.tool_length_m = 0.015;
  const Joints q{0.1, -0.2, 0.12, 0.3, 0.4, -0.5};
  const Eigen::Isometry3d tip = forward_kinematics(cfg, q);
  const Eigen::Isometry3d f6 = frame_pose(q, 6);
  EXPECT_LT((tip.linear() - f6.linear()).norm(), 1e-15);
  EXPECT_LT((tip.translation() - (f6.translation() - 0.015 * f6.linear().col(1))).norm(), 1e-15);
  // At alpha = beta = gamma = 0 the tool continues the shaft: Y6 = -z4.
  const Joints straight{0.1, -0.2, 0.12, 0.0, 0.0, 0.0};
  EXPECT_LT((frame_pose(straight, 6).linear().col(1) + frame_pose(straight, 4).linear().col(2)).norm(), 1e-15);
}

TEST(VlriInverseKinematics, RecoversOneHundredThousandRandomConfigurationsToOneNanoUnit) {
  std::mt19937_64 rng(3);
  const Config cfg;
  double worst = 0.0;
  for (int n = 0; n < 100000; ++n) {
    const Joints q = random_joints(rng);
    Joints back;
    ASSERT_EQ(inverse_kinematics(cfg, forward_kinematics(cfg, q), std::nullopt, back), Status::kOk);
    const double e = (to_vector(back) - to_vector(q)).cwiseAbs().maxCoeff();
    worst = std::max(worst, e);
    ASSERT_LE(e, 1e-9) << "configuration " << n;
  }
  RecordProperty("worst_joint_error", std::to_string(worst));
}

TEST(VlriInverseKinematics, PsiFromFrameOneEqualsTheTrocarFrameFormula) {
  // eq. (7)-(8) with the inverse of 0_1T, as the text says, against psi = atan2(-rho_y, hypot(rho_x, rho_z)).
  std::mt19937_64 rng(4);
  for (int n = 0; n < 1000; ++n) {
    const Joints q = random_joints(rng);
    const Eigen::Vector4d rho0(wrist_centre(q).x(), wrist_centre(q).y(), wrist_centre(q).z(), 1.0);
    const Eigen::Vector4d rho1 = table_fk(q, 1).inverse() * rho0;
    EXPECT_NEAR(std::atan2(-rho1.z(), rho1.x()), q.psi_rad, 1e-12);
  }
}

TEST(VlriInverseKinematics, NonFiniteOrNonRotationTargetsAreRefusedAndLeaveTheOutputAlone) {
  const Config cfg;
  const Joints sentinel{0.1, 0.2, 0.1, 0.3, 0.4, 0.5};
  Joints out = sentinel;
  Eigen::Isometry3d t = forward_kinematics(cfg, sentinel);
  t.translation().x() = std::nan("");
  EXPECT_EQ(inverse_kinematics(cfg, t, std::nullopt, out), Status::kNonFinite);
  t = forward_kinematics(cfg, sentinel);
  t.linear() *= 1.1;
  EXPECT_EQ(inverse_kinematics(cfg, t, std::nullopt, out), Status::kNotARotation);
  EXPECT_EQ(to_vector(out), to_vector(sentinel));
}

TEST(VlriSingularities, TargetsAtAndNearEachSingularityGiveTheRightReason) {
  const Config cfg;
  Joints out;
  struct Case {
    Joints q;
    Status expected;
  };
  const double edge = 90 * kDeg - cfg.singularity.psi_margin_rad;
  const Case cases[] = {
      {{0.1, 0.1, 0.0, 0.2, 0.1, 0.1}, Status::kRhoNearZero},
      {{0.1, 0.1, 0.004, 0.2, 0.1, 0.1}, Status::kRhoNearZero},
      {{0.1, 0.1, 0.006, 0.2, 0.1, 0.1}, Status::kRhoOutOfRange},  // clear of rho = 0, short of rho_min
      {{0.1, 90 * kDeg, 0.1, 0.2, 0.1, 0.1}, Status::kPsiNearSingular},
      {{0.1, -(edge + 1e-4), 0.1, 0.2, 0.1, 0.1}, Status::kPsiNearSingular},
      {{0.1, 0.2, 0.1, 0.2, 90 * kDeg, 0.1}, Status::kAlphaNearSingular},
      {{0.1, 0.2, 0.1, 0.2, -(edge + 1e-4), 0.1}, Status::kAlphaNearSingular},
      {{0.1, 0.2, 0.1, 0.2, edge - 1e-4, 0.1}, Status::kOk},
  };
  for (const Case& c : cases) {
    Eigen::Isometry3d t = forward_kinematics(cfg, c.q);
    EXPECT_EQ(inverse_kinematics(cfg, t, std::nullopt, out), c.expected)
        << "psi " << c.q.psi_rad << " alpha " << c.q.alpha_rad << " rho " << c.q.rho_m;
    EXPECT_EQ(check_singularity(cfg, c.q),
              c.expected == Status::kRhoOutOfRange ? Status::kOk : c.expected);
  }
}

TEST(VlriSingularities, MarginsAreRhoCosPsiCosAlpha) {
  const SingularityMargins m = singularity_margins(Joints{0.3, 0.4, 0.05, 0.1, 0.6, 0.2});
  EXPECT_DOUBLE_EQ(m.rho_m, 0.05);
  EXPECT_DOUBLE_EQ(m.cos_psi, std::cos(0.4));
  EXPECT_DOUBLE_EQ(m.cos_alpha, std::cos(0.6));
}

TEST(VlriRanges, TargetsOutsideEachRangeGiveTheRightReason) {
  Config cfg;
  Joints out;
  const Joints base{0.1, 0.2, 0.1, 0.3, 0.4, 0.5};
  auto with = [&](auto mutate) {
    Joints q = base;
    mutate(q);
    return inverse_kinematics(cfg, forward_kinematics(cfg, q), std::nullopt, out);
  };
  EXPECT_EQ(with([](Joints& q) { q.phi_rad = 85 * kDeg; }), Status::kPhiOutOfRange);
  EXPECT_EQ(with([](Joints& q) { q.psi_rad = -85 * kDeg; }), Status::kPsiOutOfRange);
  EXPECT_EQ(with([](Joints& q) { q.rho_m = 0.31; }), Status::kRhoOutOfRange);
  EXPECT_EQ(with([](Joints& q) { q.gamma_rad = 178 * kDeg; }), Status::kGammaOutOfRange);
  // |beta| > 90 deg has no in-range solution: the other branch needs |alpha| > 90 deg.
  EXPECT_EQ(with([](Joints& q) { q.beta_rad = 100 * kDeg; }), Status::kBetaOutOfRange);
  EXPECT_EQ(with([](Joints&) {}), Status::kOk);
}

TEST(VlriJacobian, MatchesCentralFiniteDifferencesOfPositionAndOrientation) {
  std::mt19937_64 rng(5);
  const Config cfg;
  const double h = 1e-6;
  for (int n = 0; n < 500; ++n) {
    const Joints q = random_joints(rng);
    const Jacobian j = jacobian_wrist_centre(q);
    const Jacobian jt = jacobian_tip(cfg, q);
    for (int c = 0; c < 6; ++c) {
      Vector6 dp = to_vector(q), dm = to_vector(q);
      dp[c] += h;
      dm[c] -= h;
      const Eigen::Isometry3d fp = frame_pose(from_vector(dp), 6), fm = frame_pose(from_vector(dm), 6);
      const Eigen::Vector3d v = (fp.translation() - fm.translation()) / (2 * h);
      const Eigen::Vector3d w = rotation_vector(fp.linear() * fm.linear().transpose()) / (2 * h);
      EXPECT_LT((j.col(c).head<3>() - v).norm(), 1e-8) << "column " << c;
      EXPECT_LT((j.col(c).tail<3>() - w).norm(), 1e-8) << "column " << c;
      const Eigen::Vector3d vt = (forward_kinematics(cfg, from_vector(dp)).translation() -
                                  forward_kinematics(cfg, from_vector(dm)).translation()) / (2 * h);
      EXPECT_LT((jt.col(c).head<3>() - vt).norm(), 1e-8) << "tip column " << c;
    }
  }
}

TEST(VlriJacobian, DeterminantIsMinusRhoSquaredCosPsiCosAlpha) {
  std::mt19937_64 rng(6);
  for (int n = 0; n < 2000; ++n) {
    const Joints q = random_joints(rng);
    const double expected = -q.rho_m * q.rho_m * std::cos(q.psi_rad) * std::cos(q.alpha_rad);
    EXPECT_NEAR(jacobian_wrist_centre(q).determinant(), expected, 1e-12);
    EXPECT_DOUBLE_EQ(jacobian_determinant(q), expected);
  }
  EXPECT_NEAR(jacobian_wrist_centre(Joints{0.3, 0.2, 0.0, 0.1, 0.2, 0.3}).determinant(), 0.0, 1e-15);
  EXPECT_NEAR(jacobian_wrist_centre(Joints{0.3, kPi / 2, 0.1, 0.1, 0.2, 0.3}).determinant(), 0.0, 1e-15);
  EXPECT_NEAR(jacobian_wrist_centre(Joints{0.3, 0.2, 0.1, 0.1, kPi / 2, 0.3}).determinant(), 0.0, 1e-15);
}

TEST(VlriEndEffector, SitsOnTheShaftLineAtLengthLFromTheWristCentreWithTheOrientationOfFrame4) {
  std::mt19937_64 rng(7);
  Config cfg;
  cfg.shaft_length_m = 0.38;
  for (int n = 0; n < 1000; ++n) {
    const Joints q = random_joints(rng);
    const Eigen::Isometry3d ee = end_effector_pose(cfg, q);
    const Eigen::Isometry3d f4 = frame_pose(q, 4);
    EXPECT_LT((ee.linear() - f4.linear()).norm(), 1e-15);
    EXPECT_NEAR((f4.translation() - ee.translation()).norm(), 0.38, 1e-12);
    // The trocar (origin) lies on the segment between the end effector and the wrist centre.
    const Eigen::Vector3d u = f4.linear().col(2);
    EXPECT_LT(ee.translation().cross(u).norm(), 1e-15);
    EXPECT_NEAR(ee.translation().dot(u), -(0.38 - q.rho_m), 1e-15);
  }
}

TEST(VlriRollContinuity, RollSweepGivesSmoothJointsAndStopsAtTheRangeEnd) {
  const Config cfg;
  Joints q{0.2, -0.1, 0.12, -170 * kDeg, 0.3, -0.2};
  const Eigen::Isometry3d start = forward_kinematics(cfg, q);
  const double step = 0.1 * kDeg;
  Joints prev = q;
  int steps = 0;
  for (double roll = 0.0; roll < 340 * kDeg; roll += step, ++steps) {
    // Roll the tip about the shaft axis (z4), which only changes gamma.
    Eigen::Isometry3d t = start;
    const Eigen::Vector3d axis = frame_pose(q, 4).linear().col(2);
    t.linear() = Eigen::AngleAxisd(roll, axis).toRotationMatrix() * start.linear();
    t.translation() = Eigen::AngleAxisd(roll, axis).toRotationMatrix() * start.translation();
    Joints next;
    ASSERT_EQ(inverse_kinematics(cfg, t, prev, next), Status::kOk) << roll;
    ASSERT_LE((to_vector(next) - to_vector(prev)).cwiseAbs().maxCoeff(), 1.01 * step);
    prev = next;
  }
  EXPECT_NEAR(prev.gamma_rad, 170 * kDeg, 0.2 * kDeg);
  EXPECT_GT(steps, 3000);
  // Rolling on past the paper's +-175 deg is refused, not wrapped to the other end.
  Eigen::Isometry3d beyond = start;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(346 * kDeg, frame_pose(q, 4).linear().col(2)).toRotationMatrix();
  beyond.linear() = r * start.linear();
  beyond.translation() = r * start.translation();
  Joints out;
  EXPECT_EQ(inverse_kinematics(cfg, beyond, prev, out), Status::kGammaOutOfRange);
}

TEST(VlriRollContinuity, AWiderRollRangeIsCrossedThroughPlusMinusPiWithoutAFlip) {
  Config cfg;
  cfg.limits.gamma_max_rad = 270 * kDeg;  // a continuous-roll instrument
  Joints prev{0.2, -0.1, 0.12, 150 * kDeg, 0.3, -0.2};
  const Eigen::Vector3d axis = frame_pose(prev, 4).linear().col(2);
  const Eigen::Isometry3d start = forward_kinematics(cfg, prev);
  for (double roll = 0.0; roll <= 100 * kDeg; roll += 0.5 * kDeg) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(roll, axis).toRotationMatrix();
    Eigen::Isometry3d t = start;
    t.linear() = r * start.linear();
    t.translation() = r * start.translation();
    Joints next;
    ASSERT_EQ(inverse_kinematics(cfg, t, prev, next), Status::kOk);
    ASSERT_LE(std::abs(next.gamma_rad - prev.gamma_rad), 0.51 * kDeg);
    prev = next;
  }
  EXPECT_NEAR(prev.gamma_rad, 250 * kDeg, 1e-9);
}

}  // namespace
}  // namespace laprob::vlri
