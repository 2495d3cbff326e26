// Specification of the exact macro-micro instrument: the VLRI's shaft carrying the real parallel
// wrist (design.md sect. 2, last paragraph, and sect. 4).
#include "laprob/common/exact_instrument.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace laprob::exact {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Eigen::Vector3d vec(const wrist::Vec3<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

Eigen::Matrix3d mat(const wrist::Mat3<double>& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m.m[i][j];
  }
  return r;
}

/// Random joints: shaft inside its ranges and clear of its guards (roll within +-gamma_max),
/// wrist bend in [0, max_bend] with a uniform azimuth, thrust s.
Joints random_joints(std::mt19937_64& rng, double max_bend_rad, double s_m, double gamma_max_rad = 170 * kDeg) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.04, 0.25), b(0.0, 1.0);
  Joints q;
  q.phi_rad = u(rng) * 50 * kDeg;
  q.psi_rad = u(rng) * 50 * kDeg;
  q.rho_m = r(rng);
  q.gamma_rad = u(rng) * gamma_max_rad;
  const wrist::Task<double> x = wrist::task_from_bend(b(rng) * max_bend_rad, u(rng) * kPi, s_m);
  q.wx_rad = x.wx_rad;
  q.wy_rad = x.wy_rad;
  q.s_m = s_m;
  return q;
}

/// The exact forward kinematics composed by hand: frame {4} from the VLRI's DH table, the base
/// c before it along z4 and turned by zeta, the platform and tip from laprob::wrist, the tool
/// frame fixed to the platform as the VLRI's G at zero bend.
Eigen::Isometry3d composed_by_hand(const Config& cfg, const Joints& q) {
  const vlri::Joints qv{q.phi_rad, q.psi_rad, q.rho_m, q.gamma_rad, 0.0, 0.0};
  const Eigen::Isometry3d t04 = vlri::frame_pose(qv, 4);
  const Eigen::Matrix3d c = (t04.inverse() * vlri::frame_pose(qv, 6)).linear();  // 4_6R(0, 0)
  const Eigen::Isometry3d t4b =
      Eigen::Translation3d(0.0, 0.0, -cfg.base_offset_m) * Eigen::AngleAxisd(cfg.base_rotation_rad, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d t0b = t04 * t4b;
  wrist::Task<double> x;
  x.wx_rad = q.wx_rad;
  x.wy_rad = q.wy_rad;
  x.s_m = q.s_m;
  const wrist::PlatformPose<double> pp = wrist::platform_pose(cfg.wrist, x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = t0b * vec(pp.tip_m);
  t.linear() = t0b.linear() * mat(pp.R) *
               Eigen::AngleAxisd(-cfg.base_rotation_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * c;
  return t;
}

Config turned_config() {
  Config cfg;
  cfg.base_rotation_rad = 0.7;
  cfg.base_offset_m = 2.0e-3;
  return cfg;
}

// ----------------------------------------------------------------------------------------------
// Frames and forward kinematics
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentFk, MatchesAnIndependentComposition) {
  std::mt19937_64 rng(11);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (int n = 0; n < 2000; ++n) {
      const Joints q = random_joints(rng, 90 * kDeg, 4e-3 + 5e-3 * std::uniform_real_distribution<double>(0, 1)(rng));
      const Eigen::Isometry3d a = forward_kinematics(cfg, q);
      const Eigen::Isometry3d b = composed_by_hand(cfg, q);
      EXPECT_LT((a.translation() - b.translation()).norm(), 1e-15);
      EXPECT_LT((a.linear() - b.linear()).cwiseAbs().maxCoeff(), 1e-14);
      // The same through the public frames.
      const Eigen::Isometry3d c = base_pose(cfg, q) * tip_in_base(cfg, task(q));
      EXPECT_LT((a.matrix() - c.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

TEST(ExactInstrumentFk, ToolAxisIsMinusYOfTheToolFrameAndThePlatformAxis) {
  std::mt19937_64 rng(12);
  const Config cfg = turned_config();
  for (int n = 0; n < 500; ++n) {
    const Joints q = random_joints(rng, 90 * kDeg, cfg.wrist.home_thrust_m);
    const Eigen::Vector3d z_p = vec(wrist::tool_axis(wrist::mid_plane_normal(task(q))));
    const Eigen::Vector3d a = -forward_kinematics(cfg, q).linear().col(1);
    EXPECT_LT((a - base_pose(cfg, q).linear() * z_p).norm(), 1e-14);
  }
}

TEST(ExactInstrumentFk, AtZeroBendEqualsTheFixedCentreModel) {
  std::mt19937_64 rng(13);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (int n = 0; n < 200; ++n) {
      Joints q = random_joints(rng, 0.0, 5e-3 + 2e-3 * std::uniform_real_distribution<double>(0, 1)(rng));
      const double off = pivot_offset_m(cfg, q.s_m);
      const vlri::Joints qv{q.phi_rad, q.psi_rad, q.rho_m + off, q.gamma_rad, 0.0, 0.0};
      const Eigen::Isometry3d a = forward_kinematics(cfg, q);
      const Eigen::Isometry3d b = vlri::forward_kinematics(vlri_config(cfg, q.s_m), qv);
      EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-15);
      // And both models put the end effector at the same place.
      const Eigen::Isometry3d ea = end_effector_pose(cfg, q);
      const Eigen::Isometry3d eb = vlri::end_effector_pose(vlri_config(cfg, q.s_m), qv);
      EXPECT_LT((ea.matrix() - eb.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

TEST(ExactInstrumentFk, HomeTipIsThrustPlusGripperAheadOfTheBase) {
  const Config cfg;
  Joints q;
  q.rho_m = 0.1;
  q.s_m = cfg.wrist.home_thrust_m;
  const Eigen::Isometry3d t = forward_kinematics(cfg, q);
  // phi = psi = 0: the shaft is the trocar's z axis.
  EXPECT_NEAR(t.translation().z(), 0.1 - cfg.base_offset_m + cfg.wrist.home_thrust_m + cfg.wrist.tool_length_m, 1e-15);
  EXPECT_NEAR(t.translation().head<2>().norm(), 0.0, 1e-15);
  // The tool frame is the VLRI's G at alpha = beta = 0.
  vlri::Joints qv;
  qv.rho_m = 0.1;
  EXPECT_LT((t.linear() - vlri::frame_pose(qv, 6).linear()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((vlri::frame_pose(qv, 4).linear().transpose() * vlri::frame_pose(qv, 6).linear() - tool_rotation_at_home())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

TEST(ExactInstrumentFk, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(14);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (int n = 0; n < 300; ++n) {
      // Include the zero bend (the left Jacobian's series) and near-zero bends.
      const double bend = n % 3 == 0 ? 0.0 : (n % 3 == 1 ? 0.05 : 90.0) * kDeg;
      const Joints q = random_joints(rng, bend, cfg.wrist.home_thrust_m);
      const Jacobian j = jacobian(cfg, q);
      const Eigen::Isometry3d t0 = forward_kinematics(cfg, q);
      for (int c = 0; c < 7; ++c) {
        const double h = 1e-6;
        Vector7 vp = to_vector(q), vm = to_vector(q);
        vp[c] += h;
        vm[c] -= h;
        const Eigen::Isometry3d tp = forward_kinematics(cfg, from_vector(vp));
        const Eigen::Isometry3d tm = forward_kinematics(cfg, from_vector(vm));
        const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
        const Eigen::Vector3d w = (rotation_vector(tp.linear() * t0.linear().transpose()) -
                                   rotation_vector(tm.linear() * t0.linear().transpose())) /
                                  (2 * h);
        EXPECT_LT((v - j.col(c).head<3>()).norm(), 1e-8) << "column " << c;
        EXPECT_LT((w - j.col(c).tail<3>()).norm(), 1e-8) << "column " << c;
      }
    }
  }
}

// ----------------------------------------------------------------------------------------------
// The VLRI <-> real wrist mapping
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentMapping, ToolDirectionOfBothModelsAgreesAtEveryBend) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (int n = 0; n < 2000; ++n) {
      const double s = cfg.wrist.home_thrust_m;
      Joints q = random_joints(rng, 0.0, s);
      const double alpha = u(rng) * 89 * kDeg, beta = u(rng) * 89 * kDeg;
      const wrist::Task<double> x = task_from_vlri(cfg, alpha, beta, s);
      q.wx_rad = x.wx_rad;
      q.wy_rad = x.wy_rad;
      const vlri::Joints qv{q.phi_rad, q.psi_rad, q.rho_m, q.gamma_rad, alpha, beta};
      const Eigen::Vector3d a = -forward_kinematics(cfg, q).linear().col(1);
      const Eigen::Vector3d b = -vlri::forward_kinematics(vlri_config(cfg, s), qv).linear().col(1);
      EXPECT_LT((a - b).norm(), 1e-14);
      // The bend is the angle between the tool and the shaft.
      EXPECT_NEAR(wrist::bend_rad(x), std::acos(std::cos(alpha) * std::cos(beta)), 1e-12);
      double alpha2 = 0, beta2 = 0;
      ASSERT_TRUE(vlri_from_task(cfg, x, alpha2, beta2));
      EXPECT_NEAR(alpha2, alpha, 1e-12);
      EXPECT_NEAR(beta2, beta, 1e-12);
    }
  }
}

TEST(ExactInstrumentMapping, FirstOrderIsWxBetaWyMinusAlpha) {
  const Config cfg;
  const double e = 1e-4;
  const wrist::Task<double> xa = task_from_vlri(cfg, e, 0.0, 6e-3);
  const wrist::Task<double> xb = task_from_vlri(cfg, 0.0, e, 6e-3);
  EXPECT_NEAR(xa.wx_rad, 0.0, 1e-15);
  EXPECT_NEAR(xa.wy_rad, -e, 1e-15);
  EXPECT_NEAR(xb.wx_rad, e, 1e-15);
  EXPECT_NEAR(xb.wy_rad, 0.0, 1e-15);
  // A pure alpha or beta is a pure bend of the same angle, at any size.
  const wrist::Task<double> xc = task_from_vlri(cfg, 0.0, 60 * kDeg, 6e-3);
  EXPECT_NEAR(xc.wx_rad, 60 * kDeg, 1e-15);
  EXPECT_NEAR(xc.wy_rad, 0.0, 1e-15);
}

TEST(ExactInstrumentMapping, TheGimbalsTorsionIsAboutAlphaBetaOverTwoAboutTheToolAxis) {
  // Same tool axis; the VLRI's frame G is the zero-torsion one rolled about that axis.
  const Config cfg;
  for (const double a : {0.01, -0.02, 0.5}) {
    for (const double b : {0.01, 0.03, -0.5}) {
      const Eigen::Matrix3d re = tip_in_base(cfg, task_from_vlri(cfg, a, b, 6e-3)).linear();
      const Eigen::Matrix3d rv = vlri::tip_in_frame4(vlri::Config{}, a, b).linear();
      const Eigen::Vector3d roll = rotation_vector(rv * re.transpose());
      const Eigen::Vector3d tool = -re.col(1);
      EXPECT_LT((roll - roll.dot(tool) * tool).norm(), 1e-14);
      const double second_order = 0.5 * a * b;
      EXPECT_NEAR(roll.dot(tool), second_order, std::abs(a * b) * (a * a + b * b));
    }
  }
}

TEST(ExactInstrumentMapping, VlriFromTaskRefusesToolsBehindTheBasePlane) {
  const Config cfg;
  double a = 7, b = 7;
  EXPECT_FALSE(vlri_from_task(cfg, wrist::task_from_bend(95 * kDeg, 0.3, 6e-3), a, b));
  wrist::Task<double> nan_task;
  nan_task.wx_rad = std::nan("");
  EXPECT_FALSE(vlri_from_task(cfg, nan_task, a, b));
  EXPECT_EQ(a, 7);
  EXPECT_EQ(b, 7);
}

// ----------------------------------------------------------------------------------------------
// Closed-form seeds and the tip error without the correction
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentSeed, PositionErrorIsTheCentreMotionSTimesOneMinusCosHalfBend) {
  // Both seeds solve the fixed-centre model exactly, with the tool direction right: the real tip
  // is off by the platform centre's departure from the sphere, s (1 - cos(theta/2)), along n.
  std::mt19937_64 rng(31);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (int n = 0; n < 2000; ++n) {
      const double s = 5.7e-3 + 1.5e-3 * std::uniform_real_distribution<double>(0, 1)(rng);
      // Roll within +-120 deg: the VLRI's roll carries the gimbal's torsion (up to ~45 deg here)
      // and must stay inside its +-175 deg.
      const Joints q0 = random_joints(rng, 80 * kDeg, s, 120 * kDeg);
      const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
      for (const Seed seed : {Seed::kVlri, Seed::kZeroTorsion}) {
        Joints q;
        ASSERT_EQ(closed_form(cfg, target, s, seed, std::nullopt, q), vlri::Status::kOk);
        const TipError e = tip_error(forward_kinematics(cfg, q), target);
        EXPECT_NEAR(e.position_m, s * (1.0 - std::cos(0.5 * wrist::bend_rad(task(q)))), 1e-12) << to_string(seed);
        if (seed == Seed::kZeroTorsion) {
          EXPECT_LT(e.orientation_rad, 1e-12);  // the orientation is exact
        }
        // The tool direction is exact for both.
        EXPECT_LT((forward_kinematics(cfg, q).linear().col(1) - target.linear().col(1)).norm(), 1e-12);
      }
    }
  }
}

TEST(ExactInstrumentSeed, ErrorIsOfTheOrderOfTheWristAt45DegAndTheCorrectionRemovesIt) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  std::mt19937_64 rng(32);
  for (int n = 0; n < 200; ++n) {
    Joints q0 = random_joints(rng, 0.0, s, 120 * kDeg);
    const wrist::Task<double> x = wrist::task_from_bend(45 * kDeg, std::uniform_real_distribution<double>(-kPi, kPi)(rng), s);
    q0.wx_rad = x.wx_rad;
    q0.wy_rad = x.wy_rad;
    const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
    for (const Seed seed : {Seed::kVlri, Seed::kZeroTorsion}) {
      Joints q;
      ASSERT_EQ(closed_form(cfg, target, s, seed, std::nullopt, q), vlri::Status::kOk);
      const double e = tip_error(forward_kinematics(cfg, q), target).position_m;
      EXPECT_GT(e, 0.1e-3);  // 6.45 mm (1 - cos 22.5 deg) = 0.49 mm
      EXPECT_LT(e, 1.0e-3);
      SolveOptions o;
      o.seed = seed;
      Solution sol;
      const Result r = solve(cfg, target, s, std::nullopt, o, sol);
      ASSERT_TRUE(r.ok()) << to_string(r.status);
      const TipError ec = tip_error(forward_kinematics(cfg, sol.q), target);
      EXPECT_LE(ec.position_m, 1e-9);
      EXPECT_LE(ec.orientation_rad, 1e-9);
      EXPECT_LE(r.iterations, 6);
    }
  }
}

TEST(ExactInstrumentSeed, RefusalsAreTyped) {
  const Config cfg;
  Joints q;
  q.rho_m = 7;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = tool_rotation_at_home();
  t.translation() = Eigen::Vector3d(0, 0, 0.5 * 6e-3 + cfg.wrist.tool_length_m + 0.001);  // centre 1 mm from the trocar
  EXPECT_EQ(closed_form(cfg, t, 6e-3, Seed::kZeroTorsion, std::nullopt, q), vlri::Status::kRhoNearZero);
  EXPECT_EQ(closed_form(cfg, t, 6e-3, Seed::kVlri, std::nullopt, q), vlri::Status::kRhoNearZero);
  t.translation() = Eigen::Vector3d(0, 0, 0.1);
  EXPECT_EQ(closed_form(cfg, t, std::nan(""), Seed::kZeroTorsion, std::nullopt, q), vlri::Status::kNonFinite);
  t.linear() *= 1.1;
  EXPECT_EQ(closed_form(cfg, t, 6e-3, Seed::kZeroTorsion, std::nullopt, q), vlri::Status::kNotARotation);
  EXPECT_EQ(q.rho_m, 7);
}

// ----------------------------------------------------------------------------------------------
// Exact inverse kinematics
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentIk, RoundTripsOverRandomTargetsToOneNanometre) {
  std::mt19937_64 rng(41);
  for (const Config& cfg : {Config{}, turned_config()}) {
    for (const Seed seed : {Seed::kVlri, Seed::kZeroTorsion}) {
      SolveOptions o;
      o.seed = seed;
      int worst = 0;
      for (int n = 0; n < 3000; ++n) {
        const double s = 5.7e-3 + 1.5e-3 * std::uniform_real_distribution<double>(0, 1)(rng);
        const Joints q0 = random_joints(rng, 80 * kDeg, s, seed == Seed::kVlri ? 120 * kDeg : 170 * kDeg);
        const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
        Solution sol;
        const Result r = solve(cfg, target, s, std::nullopt, o, sol);
        ASSERT_TRUE(r.ok()) << to_string(r.status) << " " << to_string(seed);
        const TipError e = tip_error(forward_kinematics(cfg, sol.q), target);
        EXPECT_LE(e.position_m, 1e-9);
        EXPECT_LE(e.orientation_rad, 1e-9);
        EXPECT_NEAR(r.position_error_m, e.position_m, 1e-12);
        EXPECT_LE(r.iterations, o.max_iterations);
        EXPECT_EQ(r.phases, 1);
        EXPECT_FALSE(r.warm_started);
        EXPECT_DOUBLE_EQ(sol.q.s_m, s);
        EXPECT_FALSE(sol.thrust_adjusted);
        // The solution is the configuration the target was made from.
        EXPECT_LT((to_vector(sol.q) - to_vector(q0)).cwiseAbs().maxCoeff(), 1e-7);
        // The wrist's own IK ran on it.
        EXPECT_GT(sol.monitors.min_leg_margin, cfg.wrist_limits.min_leg_margin);
        worst = std::max(worst, r.iterations);
      }
      std::printf("[ info     ] %s seed: at most %d Newton steps from a cold start\n", to_string(seed), worst);
    }
  }
}

TEST(ExactInstrumentIk, WarmStartAlongAContinuousTrajectoryConvergesInFewSteps) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  SolveOptions o;
  std::optional<Solution> prev;
  int worst = 0, total = 0;
  const int cycles = 4000;  // 4 s at 1 kHz
  for (int k = 0; k < cycles; ++k) {
    const double t = k * 1e-3;
    // The shaft circles (20 mm radius at 0.25 Hz), inserts and rolls; the wrist sweeps 0 -> 80 deg
    // of bend while its azimuth turns at 90 deg/s.
    Joints q0;
    q0.phi_rad = 0.2 * std::sin(0.5 * kPi * t);
    q0.psi_rad = 0.2 * std::cos(0.5 * kPi * t);
    q0.rho_m = 0.12 + 0.03 * std::sin(0.7 * t);
    q0.gamma_rad = 1.5 * std::sin(0.4 * t);
    const wrist::Task<double> x = wrist::task_from_bend(80 * kDeg * 0.5 * (1 - std::cos(0.8 * t)), 0.5 * kPi * t, s);
    q0.wx_rad = x.wx_rad;
    q0.wy_rad = x.wy_rad;
    q0.s_m = s;
    const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
    Solution sol;
    const Result r = solve(cfg, target, s, prev, o, sol);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << " at cycle " << k;
    EXPECT_LE(tip_error(forward_kinematics(cfg, sol.q), target).position_m, 1e-9);
    if (k > 0) {
      EXPECT_TRUE(r.warm_started);
      EXPECT_FALSE(r.fell_back);
      EXPECT_LT(std::abs(sol.q.gamma_rad - prev->q.gamma_rad), 0.01);  // continuous roll
    }
    EXPECT_LT((to_vector(sol.q) - to_vector(q0)).cwiseAbs().maxCoeff(), 1e-7);
    if (k > 0) worst = std::max(worst, r.iterations);
    total += r.iterations;
    prev = sol;
  }
  std::printf("[ info     ] warm start: at most %d, mean %.2f Newton steps per 1 ms cycle\n", worst,
              static_cast<double>(total) / cycles);
  EXPECT_LE(worst, 2);
}

TEST(ExactInstrumentIk, AFailedWarmStartFallsBackToTheSeed) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  std::mt19937_64 rng(43);
  const Joints q0 = random_joints(rng, 60 * kDeg, s);
  const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
  Solution far;
  far.q = random_joints(rng, 60 * kDeg, s);  // unrelated previous cycle
  far.q.gamma_rad = q0.gamma_rad + 3.0;
  far.q.phi_rad = -q0.phi_rad;
  SolveOptions o;
  o.max_iterations = 3;  // enough from the seed, not from there
  Solution sol;
  Result r = solve(cfg, target, s, far, o, sol);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_TRUE(r.fell_back);
  EXPECT_FALSE(r.warm_started);
  o.fall_back_to_seed = false;
  Solution untouched;
  untouched.q.rho_m = 42;
  r = solve(cfg, target, s, far, o, untouched);
  EXPECT_EQ(r.status, Status::kNotConverged);
  EXPECT_EQ(untouched.q.rho_m, 42);
}

TEST(ExactInstrumentIk, WristOutOfRangeAndMonitorsGiveTypedFailures) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  Joints q0;
  q0.phi_rad = 0.1;
  q0.psi_rad = -0.2;
  q0.rho_m = 0.1;
  q0.gamma_rad = 0.3;
  q0.s_m = s;
  Solution out;
  out.q.rho_m = 42;
  // A 100 deg bend: beyond the wrist's 95 deg.
  {
    const wrist::Task<double> x = wrist::task_from_bend(100 * kDeg, 0.4, s);
    Joints q = q0;
    q.wx_rad = x.wx_rad;
    q.wy_rad = x.wy_rad;
    const Result r = solve(cfg, forward_kinematics(cfg, q), s, std::nullopt, SolveOptions{}, out);
    EXPECT_EQ(r.status, Status::kWristRefused);
    EXPECT_EQ(r.wrist, wrist::Status::kOutOfRange);
    // The VLRI seed cannot even represent it (gimbal beyond 90 deg).
    SolveOptions o;
    o.seed = Seed::kVlri;
    EXPECT_EQ(solve(cfg, forward_kinematics(cfg, q), s, std::nullopt, o, out).status, Status::kSeedRefused);
  }
  // Thrust outside its range (either side), and not finite.
  const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
  for (const double bad : {13e-3, 1e-3, -1e-3}) {
    const Result r = solve(cfg, target, bad, std::nullopt, SolveOptions{}, out);
    EXPECT_EQ(r.status, Status::kWristRefused) << bad;
    EXPECT_EQ(r.wrist, wrist::Status::kOutOfRange) << bad;
  }
  EXPECT_EQ(solve(cfg, target, std::nan(""), std::nullopt, SolveOptions{}, out).status, Status::kInvalidTarget);
  // In range but unreachable for the legs: 10 mm of thrust at 80 deg of bend.
  {
    const wrist::Task<double> x = wrist::task_from_bend(80 * kDeg, 1.0, 10e-3);
    Joints q = q0;
    q.wx_rad = x.wx_rad;
    q.wy_rad = x.wy_rad;
    q.s_m = 10e-3;
    const Result r = solve(cfg, forward_kinematics(cfg, q), 10e-3, std::nullopt, SolveOptions{}, out);
    EXPECT_EQ(r.status, Status::kWristRefused);
    EXPECT_EQ(r.wrist, wrist::Status::kLegUnreachable);
    // Without the wrist check it is solved (the tip is reachable for the kinematics).
    SolveOptions o;
    o.check_wrist = false;
    Solution sol;
    EXPECT_TRUE(solve(cfg, forward_kinematics(cfg, q), 10e-3, std::nullopt, o, sol).ok());
  }
  EXPECT_EQ(out.q.rho_m, 42);
}

TEST(ExactInstrumentIk, InvalidTargetsAndShaftLimitsGiveTypedFailures) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  Solution out;
  out.q.rho_m = 42;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = tool_rotation_at_home();
  t.translation() = Eigen::Vector3d(0.01, 0.0, 0.1);
  Eigen::Isometry3d bad = t;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(solve(cfg, bad, s, std::nullopt, SolveOptions{}, out).status, Status::kInvalidTarget);
  bad = t;
  bad.linear() *= 2.0;
  EXPECT_EQ(solve(cfg, bad, s, std::nullopt, SolveOptions{}, out).status, Status::kInvalidTarget);
  // rho below the 20 mm range (outside the cannula).
  Joints q;
  q.rho_m = 0.015;
  q.s_m = s;
  Result r = solve(cfg, forward_kinematics(cfg, q), s, std::nullopt, SolveOptions{}, out);
  EXPECT_EQ(r.status, Status::kShaftRefused);
  EXPECT_EQ(r.shaft, vlri::Status::kRhoOutOfRange);
  // A pivot beyond 80 deg.
  q.rho_m = 0.1;
  q.phi_rad = 85 * kDeg;
  r = solve(cfg, forward_kinematics(cfg, q), s, std::nullopt, SolveOptions{}, out);
  EXPECT_EQ(r.status, Status::kShaftRefused);
  EXPECT_EQ(r.shaft, vlri::Status::kPhiOutOfRange);
  // The wrist centre 1 mm from the trocar: the seed refuses (rho guard).
  t.translation() = Eigen::Vector3d(0.0, 0.0, 0.5 * s + cfg.wrist.tool_length_m + 0.001);
  r = solve(cfg, t, s, std::nullopt, SolveOptions{}, out);
  EXPECT_EQ(r.status, Status::kSeedRefused);
  EXPECT_EQ(r.shaft, vlri::Status::kRhoNearZero);
  EXPECT_EQ(out.q.rho_m, 42);
}

TEST(ExactInstrumentIk, RollIsWrappedIntoRangeNearestThePreviousCycle) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  Joints q0;
  q0.rho_m = 0.1;
  q0.gamma_rad = 170 * kDeg;
  q0.s_m = s;
  const wrist::Task<double> x = wrist::task_from_bend(30 * kDeg, 0.2, s);
  q0.wx_rad = x.wx_rad;
  q0.wy_rad = x.wy_rad;
  const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
  Solution prev;
  prev.q = q0;
  prev.q.gamma_rad = 174 * kDeg;
  Solution sol;
  ASSERT_TRUE(solve(cfg, target, s, prev, SolveOptions{}, sol).ok());
  EXPECT_NEAR(sol.q.gamma_rad, 170 * kDeg, 1e-9);
  // From a cold start with a previous roll near -180: the in-range equivalent is still 170 deg
  // (-190 deg is outside +-175).
  Solution cold_prev;
  cold_prev.q = q0;
  cold_prev.q.gamma_rad = -174 * kDeg;
  SolveOptions o;
  o.warm_start = false;
  ASSERT_TRUE(solve(cfg, target, s, cold_prev, o, sol).ok());
  EXPECT_NEAR(sol.q.gamma_rad, 170 * kDeg, 1e-9);
}

// ----------------------------------------------------------------------------------------------
// The thrust as the redundant axis
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentRedundancy, KeepsRhoAtTheComfortLevelWhereTheFixedThrustSolveGoesBelow) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  Joints q0;
  q0.phi_rad = 0.2;
  q0.psi_rad = 0.1;
  q0.rho_m = 0.0246;  // 0.4 mm below the 25 mm comfort level
  q0.gamma_rad = -0.5;
  const wrist::Task<double> x = wrist::task_from_bend(40 * kDeg, 2.0, s);
  q0.wx_rad = x.wx_rad;
  q0.wy_rad = x.wy_rad;
  q0.s_m = s;
  const Eigen::Isometry3d target = forward_kinematics(cfg, q0);

  SolveOptions fixed;
  Solution a;
  ASSERT_TRUE(solve(cfg, target, s, std::nullopt, fixed, a).ok());
  EXPECT_NEAR(a.q.rho_m, 0.0246, 1e-9);
  EXPECT_FALSE(a.thrust_adjusted);

  SolveOptions red;
  red.redundancy.enabled = true;
  Solution b;
  const Result r = solve(cfg, target, s, std::nullopt, red, b);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(r.phases, 2);
  EXPECT_TRUE(b.thrust_adjusted);
  EXPECT_NEAR(b.q.rho_m, red.redundancy.rho_comfort_m, 1e-12);
  EXPECT_LT(b.q.s_m, s - 0.3e-3);
  EXPECT_GE(b.q.s_m, red.redundancy.min_thrust_m);
  const TipError e = tip_error(forward_kinematics(cfg, b.q), target);
  EXPECT_LE(e.position_m, 1e-9);
  EXPECT_LE(e.orientation_rad, 1e-9);
  std::printf("[ info     ] redundancy: rho %.4f -> %.4f mm with thrust %.4f -> %.4f mm\n", a.q.rho_m * 1e3,
              b.q.rho_m * 1e3, s * 1e3, b.q.s_m * 1e3);
}

TEST(ExactInstrumentRedundancy, RescuesATargetTheFixedThrustSolveRefusesAndClampsTheThrust) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  Joints q0;
  q0.rho_m = 0.0196;  // below the 20 mm range at the commanded thrust
  q0.s_m = s;
  const wrist::Task<double> x = wrist::task_from_bend(20 * kDeg, -1.0, s);
  q0.wx_rad = x.wx_rad;
  q0.wy_rad = x.wy_rad;
  const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
  Solution a;
  const Result ra = solve(cfg, target, s, std::nullopt, SolveOptions{}, a);
  EXPECT_EQ(ra.status, Status::kShaftRefused);
  EXPECT_EQ(ra.shaft, vlri::Status::kRhoOutOfRange);
  SolveOptions red;
  red.redundancy.enabled = true;
  Solution b;
  const Result rb = solve(cfg, target, s, std::nullopt, red, b);
  ASSERT_TRUE(rb.ok()) << to_string(rb.status) << " " << vlri::to_string(rb.shaft);
  EXPECT_DOUBLE_EQ(b.q.s_m, red.redundancy.min_thrust_m);  // as far as it may retract
  EXPECT_GT(b.q.rho_m, cfg.shaft_limits.rho_min_m);
  EXPECT_LT(b.q.rho_m, red.redundancy.rho_comfort_m);
  EXPECT_TRUE(b.thrust_adjusted);
  EXPECT_LE(tip_error(forward_kinematics(cfg, b.q), target).position_m, 1e-9);
}

TEST(ExactInstrumentRedundancy, IsInactiveFarFromTheTrocarAndContinuousAlongAnApproach) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  SolveOptions red;
  red.redundancy.enabled = true;
  std::optional<Solution> prev;
  int worst = 0;
  double max_ds = 0.0;
  // 3 s: the wrist centre goes from 40 mm to 21 mm and back out, 30 deg bend.
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    Joints q0;
    q0.phi_rad = 0.1;
    q0.psi_rad = -0.05;
    q0.rho_m = 0.0305 - 0.0095 * std::cos(2 * kPi * t / 3.0);
    q0.gamma_rad = 0.2;
    const wrist::Task<double> x = wrist::task_from_bend(30 * kDeg, 0.3 + 0.5 * t, s);
    q0.wx_rad = x.wx_rad;
    q0.wy_rad = x.wy_rad;
    q0.s_m = s;
    const Eigen::Isometry3d target = forward_kinematics(cfg, q0);
    Solution sol;
    const Result r = solve(cfg, target, s, prev, red, sol);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << " at " << k;
    EXPECT_LE(tip_error(forward_kinematics(cfg, sol.q), target).position_m, 1e-9);
    if (q0.rho_m >= red.redundancy.rho_comfort_m + 1e-6) {
      EXPECT_DOUBLE_EQ(sol.q.s_m, s) << k;
      EXPECT_FALSE(sol.thrust_adjusted) << k;
    } else if (sol.q.s_m > red.redundancy.min_thrust_m) {
      EXPECT_NEAR(sol.q.rho_m, red.redundancy.rho_comfort_m, 1e-12) << k;
    } else {
      EXPECT_GT(sol.q.rho_m, q0.rho_m);
    }
    if (prev) {
      max_ds = std::max(max_ds, std::abs(sol.q.s_m - prev->q.s_m));
      worst = std::max(worst, r.iterations);
    }
    prev = sol;
  }
  std::printf("[ info     ] redundancy along an approach: at most %d Newton steps, |ds| <= %.2e m per cycle\n",
              worst, max_ds);
  EXPECT_LT(max_ds, 2e-5);  // continuous: no jump of the thrust
  EXPECT_LE(worst, 6);
}

// ----------------------------------------------------------------------------------------------
// The numbers: tip error with and without the correction
// ----------------------------------------------------------------------------------------------

TEST(ExactInstrumentReport, TenThousandTargetsWithBendsUpTo80Deg) {
  const Config cfg;
  const double s = cfg.wrist.home_thrust_m;
  std::mt19937_64 rng(51);
  std::vector<Eigen::Isometry3d> targets;
  targets.reserve(10000);
  for (int n = 0; n < 10000; ++n) targets.push_back(forward_kinematics(cfg, random_joints(rng, 80 * kDeg, s)));
  const CorrectionReport rep = compare_correction(cfg, targets, s, SolveOptions{});
  auto line = [](const char* name, const ErrorStats& e) {
    std::printf("[ info     ] %-24s n=%5zu  position mean %.4g max %.4g mm   orientation mean %.4g max %.4g deg\n", name,
                e.count, e.mean_position_m * 1e3, e.max_position_m * 1e3, e.mean_orientation_rad / kDeg,
                e.max_orientation_rad / kDeg);
  };
  line("VLRI closed form", rep.vlri_seed);
  line("zero-torsion closed form", rep.zero_torsion_seed);
  line("corrected (exact IK)", rep.corrected);
  std::printf("[ info     ] corrected: mean %.2f, max %d Newton steps from a cold start\n", rep.mean_iterations,
              rep.max_iterations);
  std::printf("[ info     ] the VLRI closed form refused %zu of %zu (its roll out of range), the zero-torsion one %zu\n",
              rep.vlri_seed_refused, targets.size(), rep.zero_torsion_seed_refused);
  EXPECT_EQ(rep.zero_torsion_seed_refused, 0u);
  EXPECT_LT(rep.vlri_seed_refused, 200u);
  EXPECT_EQ(rep.solve_failed, 0u);
  EXPECT_EQ(rep.corrected.count, 10000u);
  // Without the correction: of the order of the wrist (6.45 mm (1 - cos 40 deg) = 1.51 mm at 80 deg).
  EXPECT_GT(rep.vlri_seed.max_position_m, 1.4e-3);
  EXPECT_LT(rep.vlri_seed.max_position_m, 1.6e-3);
  EXPECT_GT(rep.vlri_seed.mean_position_m, 0.3e-3);
  EXPECT_GT(rep.vlri_seed.max_orientation_rad, 5 * kDeg);  // the gimbal's torsion
  EXPECT_LT(rep.zero_torsion_seed.max_orientation_rad, 1e-12);
  EXPECT_LE(rep.corrected.max_position_m, 1e-9);
  EXPECT_LE(rep.corrected.max_orientation_rad, 1e-9);
  EXPECT_LE(rep.max_iterations, 6);
}

}  // namespace
}  // namespace laprob::exact
