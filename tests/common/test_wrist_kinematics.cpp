// Tests of the freestanding wrist model (common/include/laprob/wrist), read as its specification:
// design.md sect. 4 (3-RSR / 3-PRR parametric wrist, proposed parameter set).
//
// Deterministic: every random sample comes from a fixed-seed std::mt19937_64. The measured
// accuracies are printed as "[ measured ]" lines so a run documents what the model achieves.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <type_traits>

#include "laprob/wrist/wrist.hpp"

namespace {

using namespace laprob::wrist;  // NOLINT(google-build-using-namespace): test-local

using Taskd = Task<double>;
using Vec3d = Vec3<double>;
using Mat3d = Mat3<double>;

// ---- compile-time checks: the float instantiation and the freestanding value types ----------

static_assert(std::is_trivially_copyable_v<Vec3<float>>);
static_assert(std::is_trivially_copyable_v<Mat3<float>>);
static_assert(std::is_trivially_copyable_v<Geometry<float>>);
static_assert(std::is_trivially_copyable_v<IkSolution<float>>);
static_assert(std::is_trivially_copyable_v<Jacobians<float>>);
static_assert(std::is_trivially_copyable_v<Monitors<float>>);
static_assert(sizeof(Vec3<float>) == 3 * sizeof(float));
static_assert(Geometry<double>{}.link_m == 6e-3);
static_assert(Geometry<float>{}.branch == -1);
static_assert(to_string(Status::kOk)[0] == 'O');
static_assert(kNumLegs == 3);

// Every public entry point instantiated with T = float (the firmware's scalar). Compiling this
// function under the test's -Wconversion -Werror is the in-test half of the float check; the
// stricter half (-Wdouble-promotion -Wfloat-conversion -fno-exceptions -fno-rtti) is
// tests/common/wrist_float_instantiation.cpp.
[[maybe_unused]] float instantiate_float() {
  const Geometry<float> g;
  const Limits<float> lim;
  const Task<float> x = task_from_bend(0.3f, 1.0f, 6.5e-3f);
  IkSolution<float> sol;
  Monitors<float> mo;
  Jacobians<float> j;
  Task<float> xf;
  Vec3<float> q;
  Vec3<float> f;
  int it = 0;
  (void)inverse_kinematics(g, x, sol);
  (void)inverse_kinematics_checked(g, lim, x, sol, &mo);
  (void)compute_jacobians(g, x, j);
  (void)forward_kinematics(g, sol.q_m, sol.b_rad, xf);
  (void)forward_kinematics_newton(g, sol.q_m, x, xf, &it);
  (void)home_motor_positions(g, q);
  (void)tip_force_from_motor_forces(j, q, f);
  return motor_forces_from_tip_force(j, f)[0] + platform_pose(g, x).tip_m[0] +
         condition_number(j.J_tq) + constraint_measure(g, x, sol.b_rad);
}

// ---- helpers ---------------------------------------------------------------------------------

const Geometry<double> kGeom{};
const double kL = kGeom.link_m;

double deg(double d) { return deg_to_rad(d); }

double lerp3(double th_deg, double v0, double v45, double v90) {
  return th_deg <= 45.0 ? v0 + (v45 - v0) * th_deg / 45.0 : v45 + (v90 - v45) * (th_deg - 45.0) / 45.0;
}

// design.md's bend-dependent thrust range (s/l: 0.30-1.89 at 0 deg, 0.56-1.73 at 45, 0.93-1.32 at
// 90), linearly interpolated in the bend and shrunk by 0.05 l at both ends: the round-trip range.
void safe_thrust_range(double th_deg, double& s_lo, double& s_hi) {
  s_lo = (lerp3(th_deg, 0.30, 0.56, 0.93) + 0.05) * kL;
  s_hi = (lerp3(th_deg, 1.89, 1.73, 1.32) - 0.05) * kL;
}

// A random task in the round-trip workspace: |w| <= 90 deg (area-uniform on the disk, with
// exact 0 and 90 deg and tiny bends mixed in), all azimuths, thrust inside the safe range.
Taskd random_task(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double pick = u(rng);
  double th_deg = 90.0 * std::sqrt(u(rng));
  if (pick < 0.02) {
    th_deg = 0.0;
  } else if (pick < 0.04) {
    th_deg = 90.0;
  } else if (pick < 0.06) {
    th_deg = 1e-7 * u(rng);
  }
  double lo = 0.0;
  double hi = 0.0;
  safe_thrust_range(th_deg, lo, hi);
  return task_from_bend(deg(th_deg), 2.0 * kPi<double> * u(rng), lo + (hi - lo) * u(rng));
}

double werr(const Taskd& a, const Taskd& b) {
  return std::max(std::abs(a.wx_rad - b.wx_rad), std::abs(a.wy_rad - b.wy_rad));
}

Taskd offset(const Taskd& x, int j, double h) {
  Taskd y = x;
  if (j == 0) {
    y.wx_rad += h;
  } else if (j == 1) {
    y.wy_rad += h;
  } else {
    y.s_m += h;
  }
  return y;
}

// Rodrigues' rotation by the rotation vector w.
Mat3d rodrigues(const Vec3d& w) {
  const double th = norm(w);
  Mat3d k;
  k(0, 1) = -w[2];
  k(0, 2) = w[1];
  k(1, 0) = w[2];
  k(1, 2) = -w[0];
  k(2, 0) = -w[1];
  k(2, 1) = w[0];
  const double a = th > 0 ? std::sin(th) / th : 1.0;
  const double b = th > 0 ? (1.0 - std::cos(th)) / (th * th) : 0.5;
  return Mat3d::identity() + a * k + b * (k * k);
}

double mat_max_diff(const Mat3d& a, const Mat3d& b) { return max_abs(a - b); }

// Coplanarity of two lines (point, direction), normalised: 0 when they meet or are parallel
// (zero-pitch screws on such lines are reciprocal).
double coplanarity(const Vec3d& p1, const Vec3d& d1, const Vec3d& p2, const Vec3d& d2) {
  return std::abs(triple(p2 - p1, d1, d2)) / (norm(p2 - p1) * norm(d1) * norm(d2));
}

// ---- scalar helpers and 3x3 algebra ----------------------------------------------------------

TEST(WristScalar, SmoothSeriesMatchDirectFormulas) {
  for (double x : {1e-12, 1e-6, 9.99e-4, 1e-3, 0.01, 0.3, 0.7, 0.999999, 1.0, 1.3, 3.0}) {
    const long double xl = x;
    const long double s_ref = std::sin(xl) / xl;
    const long double g_ref =
        x < 1e-3 ? -1.0L / 3.0L + xl * xl / 30.0L
                 : (xl * std::cos(xl) - std::sin(xl)) / (xl * xl * xl);
    EXPECT_NEAR(sin_over_x(x), static_cast<double>(s_ref), 4e-16) << x;
    // The direct long-double formula itself loses ~eps_ld / x^2 to cancellation.
    EXPECT_NEAR(sinc_derivative_over_x(x), static_cast<double>(g_ref), 4e-16 + 1e-19 / (x * x)) << x;
  }
  EXPECT_EQ(sin_over_x(0.0), 1.0);
  EXPECT_NEAR(sinc_derivative_over_x(0.0), -1.0 / 3.0, 1e-17);
  EXPECT_NEAR(std::abs(wrap_angle(3.0 * kPi<double>)), kPi<double>, 1e-15);
  EXPECT_NEAR(std::abs(wrap_angle(-7.0)), std::abs(-7.0 + 2.0 * kPi<double>), 1e-15);
}

TEST(WristMat3, InverseSolveSingularValues) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    Mat3d a;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 3; ++c) {
        a(r, c) = u(rng);
      }
    }
    const double cond = condition_number(a);
    if (cond > 1e6) {
      continue;
    }
    Mat3d inv;
    ASSERT_TRUE(invert(a, inv));
    EXPECT_LT(mat_max_diff(a * inv, Mat3d::identity()), 1e-14 * cond);
    const Vec3d b(u(rng), u(rng), u(rng));
    Vec3d x;
    ASSERT_TRUE(solve(a, b, x));
    EXPECT_LT(max_abs(a * x - b), 1e-14 * cond);
    // Singular values: sum of squares = Frobenius norm^2, product = |det|.
    const Vec3d s = singular_values(a);
    double fro = 0.0;
    for (std::size_t r = 0; r < 3; ++r) {
      fro += dot(a.row(r), a.row(r));
    }
    EXPECT_NEAR(dot(s, s), fro, 1e-13 * fro);
    EXPECT_NEAR(s[0] * s[1] * s[2], std::abs(det(a)), 1e-12 * s[0] * s[0] * s[0]);
    EXPECT_GE(s[0], s[1]);
    EXPECT_GE(s[1], s[2]);
  }
  // A singular matrix is reported and leaves the outputs untouched.
  const Mat3d sing = Mat3d::from_rows(Vec3d(1, 2, 3), Vec3d(2, 4, 6), Vec3d(0, 1, 0));
  Mat3d inv = Mat3d::identity();
  Vec3d x(7, 7, 7);
  EXPECT_FALSE(invert(sing, inv));
  EXPECT_FALSE(solve(sing, Vec3d(1, 1, 1), x));
  EXPECT_EQ(mat_max_diff(inv, Mat3d::identity()), 0.0);
  EXPECT_EQ(x[0], 7.0);
  EXPECT_FALSE(std::isfinite(condition_number(sing)) && condition_number(sing) < 1e12);
  // Diagonal: singular values are the sorted |entries|.
  const Vec3d s = singular_values(Mat3d::diagonal(Vec3d(-2.0, 5.0, 0.5)));
  EXPECT_NEAR(s[0], 5.0, 1e-14);
  EXPECT_NEAR(s[1], 2.0, 1e-14);
  EXPECT_NEAR(s[2], 0.5, 1e-14);
}

// ---- platform pose -----------------------------------------------------------------------------

TEST(WristPose, PlatformIsTheMirrorImageAndRotatesByW) {
  std::mt19937_64 rng(1);
  for (int n = 0; n < 2000; ++n) {
    const Taskd x = random_task(rng);
    const PlatformPose<double> pp = platform_pose(kGeom, x);
    EXPECT_NEAR(norm(pp.n), 1.0, 1e-15);
    EXPECT_LT(mat_max_diff(pp.R, rodrigues(Vec3d(x.wx_rad, x.wy_rad, 0.0))), 2e-15);
    EXPECT_NEAR(det(pp.R), 1.0, 1e-14);
    EXPECT_LT(max_abs(pp.z_p - pp.R.col(2)), 2e-15);
    EXPECT_LT(max_abs(pp.tip_m - (pp.p_m + pp.z_p * kGeom.tool_length_m)), 1e-17);
    EXPECT_LT(max_abs(pp.tip_m - tip_position(kGeom, x)), 1e-17);
    // The angle between the tool axis and the shaft is the bend.
    EXPECT_NEAR(std::acos(std::clamp(pp.z_p.z(), -1.0, 1.0)), bend_rad(x), 2e-8);
    for (std::size_t i = 0; i < kNumLegs; ++i) {
      // The platform revolute point p + R A_i is the mirror image of A_i in the mid-plane.
      const Vec3d a = base_joint(kGeom, i);
      EXPECT_LT(max_abs(pp.p_m + pp.R * a - mirror_point(pp.n, x.s_m, a)), 1e-17);
    }
  }
}

TEST(WristPose, SmoothAtZeroBendAndInvertible) {
  // n at tiny bend equals its limit; the derivative formulas agree with finite differences
  // everywhere, including at and near theta = 0.
  const Taskd tiny{1e-9, -2e-9, 6e-3};
  const Vec3d n0 = mid_plane_normal(tiny);
  EXPECT_NEAR(n0.x(), 0.5 * tiny.wy_rad, 1e-24);
  EXPECT_NEAR(n0.y(), -0.5 * tiny.wx_rad, 1e-24);
  EXPECT_EQ(mid_plane_normal(Taskd{0.0, 0.0, 6e-3}).z(), 1.0);
  for (const Taskd& x : {Taskd{0.0, 0.0, 6e-3}, tiny, Taskd{1e-4, 2e-4, 6e-3}, Taskd{0.4, -0.9, 6e-3},
                         Taskd{1.1, 1.0, 6e-3}, Taskd{-1.5707963267948966, 0.0, 6e-3}}) {
    const MidPlane<double> mp = mid_plane(x);
    const double h = 1e-6;
    const Vec3d fdx = (mid_plane_normal(offset(x, 0, h)) - mid_plane_normal(offset(x, 0, -h))) * (0.5 / h);
    const Vec3d fdy = (mid_plane_normal(offset(x, 1, h)) - mid_plane_normal(offset(x, 1, -h))) * (0.5 / h);
    EXPECT_LT(max_abs(mp.dn_dwx - fdx), 1e-9);
    EXPECT_LT(max_abs(mp.dn_dwy - fdy), 1e-9);
    Taskd back;
    ASSERT_TRUE(task_from_normal(mp.n * 3.0, x.s_m, back));
    EXPECT_LT(werr(back, x), 1e-15);
  }
  // Bend and azimuth round trip.
  const Taskd x = task_from_bend(deg(50.0), deg(-120.0), 5e-3);
  EXPECT_NEAR(bend_rad(x), deg(50.0), 1e-15);
  EXPECT_NEAR(bend_azimuth_rad(x), deg(-120.0), 1e-15);
  // The tool leans towards the azimuth.
  const Vec3d z = platform_pose(kGeom, x).z_p;
  EXPECT_NEAR(std::atan2(z.y(), z.x()), deg(-120.0), 1e-14);
}

// ---- leg IK and actuation ----------------------------------------------------------------------

TEST(WristLeg, ClosedFormSatisfiesTheMidPlaneConstraint) {
  std::mt19937_64 rng(2);
  for (int n = 0; n < 5000; ++n) {
    const Taskd x = random_task(rng);
    const Vec3d nn = mid_plane_normal(x);
    for (std::size_t i = 0; i < kNumLegs; ++i) {
      const LegSolution<double> leg = solve_leg(kGeom, nn, x.s_m, i);
      ASSERT_TRUE(leg.reachable);
      EXPECT_GT(leg.margin, 0.0);
      EXPECT_LE(leg.margin, 1.0);
      EXPECT_NEAR(leg_constraint(kGeom, nn, x.s_m, i, leg.b_rad), 0.0, 1e-17);
      // dF/db = -branch sqrt(h^2 - k^2): vanishes exactly with the margin.
      const double ner = dot(nn, leg_radial<double>(i));
      const double h = kL * std::hypot(ner, nn.z());
      const double k = 0.5 * x.s_m - kGeom.base_radius_m * ner;
      EXPECT_NEAR(leg_constraint_db(kGeom, nn, i, leg.b_rad), std::sqrt(h * h - k * k), 1e-17);
    }
  }
  // Home: b = 90 deg - acos(s / 2l) ~ 32.5 deg on all legs.
  const double b_home = home_leg_angle_rad(kGeom);
  EXPECT_NEAR(b_home, kPi<double> / 2 - std::acos(kGeom.home_thrust_m / (2 * kL)), 1e-15);
  EXPECT_NEAR(rad_to_deg(b_home), 32.51, 0.01);
}

TEST(WristActuation, SliderCrankRoundTripRootsAndDerivative) {
  const Geometry<double>& g = kGeom;
  // The dead centre b* = g* - delta, g* = -acos(e/(a_c+L_r)) (crank and rod collinear, pin
  // between axis and slider); the other one is ~180 deg further. Between them lies the operating
  // branch, and the two roots of b(q) are mirror images about b*.
  const double g_star = -std::acos(g.slider_offset_m / (g.crank_radius_m + g.rod_length_m));
  const double b_dead = g_star - g.crank_phase_rad;
  EXPECT_NEAR(rad_to_deg(b_dead), -53.88, 0.01);
  for (double b_deg = -45.0; b_deg <= 120.0; b_deg += 0.5) {
    const double b = deg(b_deg);
    CrankSolution<double> c;
    ASSERT_EQ(motor_from_leg(g, b, c), Status::kOk);
    // The datum: design.md's q is this q minus L_r.
    const double ang = b + g.crank_phase_rad;
    const double u = g.crank_radius_m * std::cos(ang) - g.slider_offset_m;
    const double q_design = g.crank_radius_m * std::sin(ang) - std::sqrt(g.rod_length_m * g.rod_length_m - u * u);
    EXPECT_NEAR(c.q_m - g.rod_length_m, q_design, 1e-16);
    // dq/db against a central difference.
    const double h = 1e-6;
    CrankSolution<double> cp;
    CrankSolution<double> cm;
    ASSERT_EQ(motor_from_leg(g, b + h, cp), Status::kOk);
    ASSERT_EQ(motor_from_leg(g, b - h, cm), Status::kOk);
    EXPECT_NEAR(c.dq_db_m_per_rad, (cp.q_m - cm.q_m) / (2 * h), 1e-12);
    // Inverse from a previous value up to 40 deg away (either side) returns b.
    for (double off : {-40.0, -5.0, 0.0, 5.0, 40.0}) {
      const double prev = b + deg(off);
      if (prev <= b_dead || prev >= b_dead + kPi<double>) {
        continue;  // a previous value on the other branch selects the mirror root (below)
      }
      double b_back = 0.0;
      ASSERT_EQ(leg_from_motor(g, c.q_m, prev, b_back), Status::kOk);
      EXPECT_NEAR(b_back, b, 2e-12) << b_deg << " " << off;
    }
    // Continuity: a previous value one turn away returns b plus that turn.
    double b_turn = 0.0;
    ASSERT_EQ(leg_from_motor(g, c.q_m, b + 2 * kPi<double>, b_turn), Status::kOk);
    EXPECT_NEAR(b_turn, b + 2 * kPi<double>, 2e-12);
  }
  // The other root: the crank mirrored about the line from its axis to the slider, at angle
  // phi = atan2(q - L_r, e) (phi -> g* as q -> the dead centre), selected by a previous value on
  // the far side of the dead centre; it reproduces the same q.
  const double b = deg(10.0);
  CrankSolution<double> c;
  ASSERT_EQ(motor_from_leg(g, b, c), Status::kOk);
  const double phi = std::atan2(c.q_m - g.rod_length_m, g.slider_offset_m);
  const double b_mirror = 2 * phi - (b + g.crank_phase_rad) - g.crank_phase_rad;
  double b_other = 0.0;
  ASSERT_EQ(leg_from_motor(g, c.q_m, 2 * b_dead - b, b_other), Status::kOk);
  EXPECT_NEAR(b_other, b_mirror, 1e-11);
  CrankSolution<double> c_other;
  ASSERT_EQ(motor_from_leg(g, b_other, c_other), Status::kOk);
  EXPECT_NEAR(c_other.q_m, c.q_m, 1e-17);
  // Beyond the dead centre (below the lowest slider position) there is no root.
  CrankSolution<double> cd;
  ASSERT_EQ(motor_from_leg(g, b_dead, cd), Status::kOk);
  double untouched = 123.0;
  EXPECT_EQ(leg_from_motor(g, cd.q_m - 1e-7, b, untouched), Status::kCrankSingular);
  EXPECT_EQ(untouched, 123.0);
  EXPECT_EQ(leg_from_motor(g, std::nan(""), b, untouched), Status::kOutOfRange);
}

// ---- IK -> FK round trips ----------------------------------------------------------------------

TEST(WristKinematics, RoundTripDouble) {
  std::mt19937_64 rng(3);
  double max_w = 0.0;
  double max_s = 0.0;
  double max_tip = 0.0;
  double max_q = 0.0;
  const int kSamples = 20000;
  for (int n = 0; n < kSamples; ++n) {
    const Taskd x = random_task(rng);
    IkSolution<double> sol;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
    ASSERT_TRUE(all_finite(sol.q_m));
    // Closed-form FK from the home leg angles (no knowledge of the answer).
    Taskd back;
    Vec3d b_back;
    ASSERT_EQ(forward_kinematics(kGeom, sol.q_m, home_leg_angles_rad(kGeom), back, &b_back), Status::kOk);
    max_w = std::max(max_w, werr(back, x));
    max_s = std::max(max_s, std::abs(back.s_m - x.s_m));
    max_tip = std::max(max_tip, max_abs(tip_position(kGeom, back) - tip_position(kGeom, x)));
    EXPECT_LT(max_abs(b_back - sol.b_rad), 1e-11);
    // And back to the motors.
    Vec3d q2;
    ASSERT_EQ(motor_positions(kGeom, back, q2), Status::kOk);
    max_q = std::max(max_q, max_abs(q2 - sol.q_m));
  }
  std::printf("[ measured ] double IK->FK over %d poses: max |dw| %.2e rad, |ds| %.2e m, |dtip| %.2e m, "
              "|dq| %.2e m\n",
              kSamples, max_w, max_s, max_tip, max_q);
  // Measured ~2e-15 rad, ~6e-18 m, ~2e-17 m, ~7e-18 m (a few ulp).
  EXPECT_LT(max_w, 3e-14);
  EXPECT_LT(max_s, 1e-16);
  EXPECT_LT(max_tip, 2e-16);
  EXPECT_LT(max_q, 1e-16);
}

TEST(WristKinematics, RoundTripFloat) {
  // IK and FK both in float, compared with the double task. The float limits come from the
  // motor positions' resolution (q ~ mm, ulp ~ 2e-10 m) divided by dq/db (~0.5..4 mm/rad).
  std::mt19937_64 rng(4);
  const Geometry<float> gf;
  double max_w = 0.0;
  double max_s = 0.0;
  double max_tip = 0.0;
  double max_q = 0.0;
  const int kSamples = 20000;
  for (int n = 0; n < kSamples; ++n) {
    const Taskd x = random_task(rng);
    const Task<float> xf{static_cast<float>(x.wx_rad), static_cast<float>(x.wy_rad),
                         static_cast<float>(x.s_m)};
    IkSolution<float> sf;
    ASSERT_EQ(inverse_kinematics(gf, xf, sf), Status::kOk);
    IkSolution<double> sd;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sd), Status::kOk);
    for (std::size_t i = 0; i < kNumLegs; ++i) {
      max_q = std::max(max_q, std::abs(static_cast<double>(sf.q_m[i]) - sd.q_m[i]));
    }
    Task<float> back;
    ASSERT_EQ(forward_kinematics(gf, sf.q_m, home_leg_angles_rad(gf), back), Status::kOk);
    const Taskd bd{back.wx_rad, back.wy_rad, back.s_m};
    max_w = std::max(max_w, werr(bd, x));
    max_s = std::max(max_s, std::abs(bd.s_m - x.s_m));
    max_tip = std::max(max_tip, max_abs(tip_position(kGeom, bd) - tip_position(kGeom, x)));
  }
  std::printf("[ measured ] float IK->FK over %d poses: max |dw| %.2e rad, |ds| %.2e m, |dtip| %.2e m; "
              "float IK vs double |dq| %.2e m\n",
              kSamples, max_w, max_s, max_tip, max_q);
  // Measured ~1.5e-6 rad, ~3.5e-9 m, ~1.1e-8 m, ~1.5e-9 m.
  EXPECT_LT(max_w, 1e-5);
  EXPECT_LT(max_s, 2e-8);
  EXPECT_LT(max_tip, 5e-8);
  EXPECT_LT(max_q, 1e-8);
}

TEST(WristKinematics, HomeMotorPositionsAndStroke) {
  Vec3d q_home;
  ASSERT_EQ(home_motor_positions(kGeom, q_home), Status::kOk);
  EXPECT_EQ(q_home[0], q_home[1]);
  EXPECT_EQ(q_home[1], q_home[2]);
  Taskd back;
  ASSERT_EQ(forward_kinematics(kGeom, q_home, back), Status::kOk);
  EXPECT_LT(werr(back, home_task(kGeom)), 1e-15);
  EXPECT_NEAR(back.s_m, kGeom.home_thrust_m, 1e-17);
  // Motor stroke over design.md's scanned workspace (|w| <= 90 deg, s = 5.7..7.2 mm): ~6.7 mm.
  double q_lo = 1.0;
  double q_hi = -1.0;
  for (double th = 0.0; th <= 90.0 + 1e-9; th += 2.5) {
    for (double az = 0.0; az < 360.0; az += 5.0) {
      for (double s = 5.7e-3; s <= 7.2e-3 + 1e-12; s += 0.1e-3) {
        IkSolution<double> sol;
        ASSERT_EQ(inverse_kinematics(kGeom, task_from_bend(deg(th), deg(az), s), sol), Status::kOk);
        for (std::size_t i = 0; i < kNumLegs; ++i) {
          q_lo = std::min(q_lo, sol.q_m[i] - q_home[i]);
          q_hi = std::max(q_hi, sol.q_m[i] - q_home[i]);
        }
      }
    }
  }
  std::printf("[ measured ] home q = %.6f mm (datum L_r below the crank axis), stroke over the scanned "
              "workspace %.3f mm (%.3f..%.3f mm from home)\n",
              q_home[0] * 1e3, (q_hi - q_lo) * 1e3, q_lo * 1e3, q_hi * 1e3);
  EXPECT_NEAR(q_hi - q_lo, 6.7e-3, 0.1e-3);
}

TEST(WristKinematics, NewtonFkConvergesInThreeIterations) {
  // Seeds 3 deg off in w (random direction) and 0.2 mm off in s (random sign), over the whole
  // round-trip workspace. design.md: "3 iterations to 1e-10". Measured: true for bends up to
  // ~30 deg and for ~99 % of all seeds; near 90 deg bend at the thrust edges (leg margins
  // ~0.1) the first update only gains ~4x and a 4th update is needed. 4 updates always reach
  // ~1e-14.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double max_err_w[5] = {0, 0, 0, 0, 0};
  double max_err_s[5] = {0, 0, 0, 0, 0};
  double max_err3_low_bend = 0.0;
  int max_iter_default = 0;
  int seeds = 0;
  int ok3 = 0;
  const int kSamples = 4000;
  for (int n = 0; n < kSamples; ++n) {
    const Taskd x = random_task(rng);
    IkSolution<double> sol;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
    const double dir = 2 * kPi<double> * u(rng);
    Taskd seed = x;
    seed.wx_rad += deg(3.0) * std::cos(dir);
    seed.wy_rad += deg(3.0) * std::sin(dir);
    seed.s_m += (u(rng) < 0.5 ? -1.0 : 1.0) * 0.2e-3;
    IkSolution<double> seed_sol;
    if (inverse_kinematics(kGeom, seed, seed_sol) != Status::kOk) {
      continue;  // a seed pushed 0.2 mm beyond the thrust edge may leave the workspace
    }
    ++seeds;
    // Errors after exactly k = 1..4 updates (a negative tolerance is never met, so the solver
    // returns kNotConverged with its last iterate).
    for (int k = 1; k <= 4; ++k) {
      NewtonOptions<double> opt;
      opt.max_iterations = k;
      opt.tolerance_rad = -1.0;
      opt.tolerance_m = -1.0;
      Taskd xk;
      int it = 0;
      ASSERT_EQ(forward_kinematics_newton(kGeom, sol.q_m, seed, xk, &it, opt), Status::kNotConverged);
      EXPECT_EQ(it, k);
      max_err_w[k] = std::max(max_err_w[k], werr(xk, x));
      max_err_s[k] = std::max(max_err_s[k], std::abs(xk.s_m - x.s_m));
      if (k == 3 && bend_rad(x) <= deg(30.0)) {
        max_err3_low_bend = std::max(max_err3_low_bend, werr(xk, x));
      }
    }
    // With tolerance 1e-10 and a cap of 3 updates the solver reports kOk when it got there.
    NewtonOptions<double> opt3;
    opt3.max_iterations = 3;
    opt3.tolerance_rad = 1e-10;
    opt3.tolerance_m = 1e-10 * kL;
    Taskd x3;
    int it3 = 0;
    const Status st3 = forward_kinematics_newton(kGeom, sol.q_m, seed, x3, &it3, opt3);
    ASSERT_TRUE(st3 == Status::kOk || st3 == Status::kNotConverged);
    if (st3 == Status::kOk) {
      ++ok3;
      EXPECT_LE(it3, 3);
      EXPECT_LT(werr(x3, x), 1e-10);
      EXPECT_LT(std::abs(x3.s_m - x.s_m), 1e-10 * kL);
    }
    // Default options (100 eps) converge.
    Taskd xd;
    int itd = 0;
    ASSERT_EQ(forward_kinematics_newton(kGeom, sol.q_m, seed, xd, &itd), Status::kOk);
    EXPECT_LT(werr(xd, x), 1e-13);
    EXPECT_LT(std::abs(xd.s_m - x.s_m), 1e-16);
    max_iter_default = std::max(max_iter_default, itd);
  }
  const double frac3 = static_cast<double>(ok3) / seeds;
  std::printf("[ measured ] Newton FK from 3 deg / 0.2 mm (%d seeds): max |dw| after 1..4 updates %.1e, %.1e, "
              "%.1e, %.1e rad (bend <= 30 deg: %.1e after 3); |ds| %.1e, %.1e, %.1e, %.1e m; "
              "%.2f %% reach 1e-10 in <= 3; default tolerance needs <= %d updates\n",
              seeds, max_err_w[1], max_err_w[2], max_err_w[3], max_err_w[4], max_err3_low_bend, max_err_s[1],
              max_err_s[2], max_err_s[3], max_err_s[4], 100.0 * frac3, max_iter_default);
  EXPECT_LT(max_err3_low_bend, 1e-10);
  EXPECT_GT(frac3, 0.98);
  EXPECT_LT(max_err_w[4], 1e-12);
  EXPECT_LT(max_err_s[4], 1e-12 * kL);
  EXPECT_LE(max_iter_default, 5);
}

TEST(WristKinematics, NewtonFkFloat) {
  std::mt19937_64 rng(6);
  const Geometry<float> gf;
  double max_w = 0.0;
  double max_s = 0.0;
  int max_it = 0;
  for (int n = 0; n < 2000; ++n) {
    const Taskd x = random_task(rng);
    if (bend_rad(x) > deg(86.0)) {
      continue;
    }
    IkSolution<double> sd;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sd), Status::kOk);
    const Vec3<float> qf(static_cast<float>(sd.q_m[0]), static_cast<float>(sd.q_m[1]),
                         static_cast<float>(sd.q_m[2]));
    const Task<float> seed{static_cast<float>(x.wx_rad + deg(2.0)), static_cast<float>(x.wy_rad - deg(2.0)),
                           static_cast<float>(x.s_m + 0.2e-3)};
    Task<float> xf;
    int it = 0;
    ASSERT_EQ(forward_kinematics_newton(gf, qf, seed, xf, &it), Status::kOk);
    max_it = std::max(max_it, it);
    max_w = std::max(max_w, werr(Taskd{xf.wx_rad, xf.wy_rad, xf.s_m}, x));
    max_s = std::max(max_s, std::abs(static_cast<double>(xf.s_m) - x.s_m));
  }
  std::printf("[ measured ] float Newton FK: max |dw| %.2e rad, |ds| %.2e m, <= %d updates\n", max_w, max_s,
              max_it);
  // Measured ~8e-7 rad, ~2e-9 m, 3 updates.
  EXPECT_LT(max_w, 1e-5);
  EXPECT_LT(max_s, 2e-8);
  EXPECT_LE(max_it, 6);
}

// ---- Jacobians ---------------------------------------------------------------------------------

TEST(WristJacobian, AnalyticMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  double worst[5] = {0, 0, 0, 0, 0};  // db/dx, J_qx, J_tx, J_tq, dq/db (relative)
  for (int n = 0; n < 500; ++n) {
    const Taskd x = random_task(rng);
    IkSolution<double> sol;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
    Jacobians<double> j;
    ASSERT_EQ(compute_jacobians(kGeom, x, sol, j), Status::kOk);
    Mat3d fd_b;
    Mat3d fd_q;
    Mat3d fd_t;
    for (int c = 0; c < 3; ++c) {
      const double h = c < 2 ? 1e-6 : 1e-9;
      IkSolution<double> sp;
      IkSolution<double> sm;
      ASSERT_EQ(inverse_kinematics(kGeom, offset(x, c, h), sp), Status::kOk);
      ASSERT_EQ(inverse_kinematics(kGeom, offset(x, c, -h), sm), Status::kOk);
      fd_b.set_col(static_cast<std::size_t>(c), (sp.b_rad - sm.b_rad) * (0.5 / h));
      fd_q.set_col(static_cast<std::size_t>(c), (sp.q_m - sm.q_m) * (0.5 / h));
      fd_t.set_col(static_cast<std::size_t>(c),
                   (tip_position(kGeom, offset(x, c, h)) - tip_position(kGeom, offset(x, c, -h))) * (0.5 / h));
    }
    // J_tq: tip of the FK of perturbed motor positions.
    Mat3d fd_tq;
    for (std::size_t c = 0; c < 3; ++c) {
      const double h = 1e-9;
      Vec3d qp = sol.q_m;
      Vec3d qm = sol.q_m;
      qp[c] += h;
      qm[c] -= h;
      Taskd xp;
      Taskd xm;
      ASSERT_EQ(forward_kinematics(kGeom, qp, sol.b_rad, xp), Status::kOk);
      ASSERT_EQ(forward_kinematics(kGeom, qm, sol.b_rad, xm), Status::kOk);
      fd_tq.set_col(c, (tip_position(kGeom, xp) - tip_position(kGeom, xm)) * (0.5 / h));
    }
    Vec3d fd_g;
    for (std::size_t i = 0; i < 3; ++i) {
      CrankSolution<double> cp;
      CrankSolution<double> cm;
      ASSERT_EQ(motor_from_leg(kGeom, sol.b_rad[i] + 1e-6, cp), Status::kOk);
      ASSERT_EQ(motor_from_leg(kGeom, sol.b_rad[i] - 1e-6, cm), Status::kOk);
      fd_g[i] = (cp.q_m - cm.q_m) / 2e-6;
      EXPECT_EQ(motor_gain(kGeom, sol.b_rad[i]), sol.dq_db_m_per_rad[i]);
    }
    worst[0] = std::max(worst[0], mat_max_diff(j.db_dx, fd_b) / max_abs(j.db_dx));
    worst[1] = std::max(worst[1], mat_max_diff(j.J_qx, fd_q) / max_abs(j.J_qx));
    worst[2] = std::max(worst[2], mat_max_diff(j.J_tx, fd_t) / max_abs(j.J_tx));
    worst[3] = std::max(worst[3], mat_max_diff(j.J_tq, fd_tq) / max_abs(j.J_tq));
    worst[4] = std::max(worst[4], max_abs(j.dq_db_m_per_rad - fd_g) / max_abs(j.dq_db_m_per_rad));
    EXPECT_LT(mat_max_diff(j.J_qx, Mat3d::diagonal(j.dq_db_m_per_rad) * j.db_dx), 1e-18);
    EXPECT_LT(mat_max_diff(j.J_qx * j.J_qx_inv, Mat3d::identity()), 1e-12);
  }
  std::printf("[ measured ] Jacobians vs central differences (max relative): db/dx %.1e, J_qx %.1e, "
              "J_tx %.1e, J_tq %.1e, dq/db %.1e\n",
              worst[0], worst[1], worst[2], worst[3], worst[4]);
  for (double w : worst) {
    EXPECT_LT(w, 1e-6);
  }
}

// ---- statics -----------------------------------------------------------------------------------

TEST(WristStatics, VirtualWorkAndForceRoundTrip) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_vw = 0.0;
  double worst_rt = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Taskd x = random_task(rng);
    IkSolution<double> sol;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
    Jacobians<double> j;
    ASSERT_EQ(compute_jacobians(kGeom, x, sol, j), Status::kOk);
    const Vec3d f_tip(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng));
    const Vec3d f_mot = motor_forces_from_tip_force(j, f_tip);
    // Virtual work for a small motor motion dq (tip motion from the exact FK, central).
    const Vec3d dq = Vec3d(u(rng), u(rng), u(rng)) * 1e-8;
    Taskd xp;
    Taskd xm;
    ASSERT_EQ(forward_kinematics(kGeom, sol.q_m + dq, sol.b_rad, xp), Status::kOk);
    ASSERT_EQ(forward_kinematics(kGeom, sol.q_m - dq, sol.b_rad, xm), Status::kOk);
    const Vec3d dtip = (tip_position(kGeom, xp) - tip_position(kGeom, xm)) * 0.5;
    const double w_tip = dot(f_tip, dtip);
    const double w_mot = dot(f_mot, dq);
    worst_vw = std::max(worst_vw, std::abs(w_tip - w_mot) / (norm(f_mot) * norm(dq)));
    // Force estimation: per-motor external forces -> tip force, and back.
    Vec3d f_back;
    ASSERT_EQ(tip_force_from_motor_forces(j, f_mot, f_back), Status::kOk);
    worst_rt = std::max(worst_rt, max_abs(f_back - f_tip) / 3.0);
    Mat3d jtq_inv;
    ASSERT_TRUE(invert(j.J_tq, jtq_inv));
    EXPECT_LT(max_abs(transpose(jtq_inv) * f_mot - f_tip), 1e-11);
  }
  std::printf("[ measured ] statics: virtual work mismatch %.1e (relative), tip->motors->tip %.1e (relative)\n",
              worst_vw, worst_rt);
  EXPECT_LT(worst_vw, 1e-6);
  EXPECT_LT(worst_rt, 1e-12);
}

// ---- margins and singularity monitors ---------------------------------------------------------

TEST(WristMonitors, LegReachLimitGivesZeroMarginThenUnreachable) {
  // For a bend / azimuth, k_i is linear in s: leg i reaches its limit k_i = h_i at
  // s_i = 2 (h_i + r_b n . e_r,i). The smallest s_i is the first leg to run out.
  for (double th : {0.0, 30.0, 60.0, 90.0}) {
    for (double az : {0.0, 47.0, 90.0, 200.0}) {
      const Taskd dir = task_from_bend(deg(th), deg(az), 1.0);
      const Vec3d n = mid_plane_normal(dir);
      double s_lim = 1.0;
      std::size_t leg = 0;
      for (std::size_t i = 0; i < kNumLegs; ++i) {
        const double ner = dot(n, leg_radial<double>(i));
        const double si = 2.0 * (kL * std::hypot(ner, n.z()) + kGeom.base_radius_m * ner);
        if (si < s_lim) {
          s_lim = si;
          leg = i;
        }
      }
      Taskd at = dir;
      at.s_m = s_lim * (1.0 - 1e-12);
      IkSolution<double> sol;
      ASSERT_EQ(inverse_kinematics(kGeom, at, sol), Status::kOk) << th << " " << az;
      EXPECT_LT(sol.margin[leg], 1e-9);
      EXPECT_GE(sol.margin[leg], 0.0);
      Monitors<double> mo;
      IkSolution<double> untouched;
      untouched.q_m = Vec3d(1, 2, 3);
      EXPECT_EQ(inverse_kinematics_checked(kGeom, Limits<double>{}, at, untouched, &mo), Status::kLegUnreachable);
      EXPECT_EQ(untouched.q_m[0], 1.0);
      EXPECT_EQ(mo.first_violation, Status::kLegUnreachable);
      EXPECT_LT(mo.min_leg_margin, 1e-9);
      // At the limit dF/db -> 0 and db/ds blows up.
      Jacobians<double> j;
      const Status js = compute_jacobians(kGeom, at, sol, j);
      if (js == Status::kOk) {
        EXPECT_GT(std::abs(j.db_dx(leg, 2)), 1e3);
      }
      Taskd beyond = dir;
      beyond.s_m = s_lim * (1.0 + 1e-9);
      IkSolution<double> bad;
      bad.q_m = Vec3d(1, 2, 3);
      EXPECT_EQ(inverse_kinematics(kGeom, beyond, bad), Status::kLegUnreachable);
      EXPECT_EQ(bad.q_m[0], 1.0);
    }
  }
}

TEST(WristMonitors, CrankDeadCentreGivesZeroGain) {
  // dq/db vanishes where the crank is collinear with its rod (a dead centre), the pin between
  // the axis and the slider: cos(g*) = e / (a_c + L_r), g* < 0. Put the home pose there by
  // choosing delta = g* - b_home.
  Geometry<double> g = kGeom;
  const double g_star = -std::acos(g.slider_offset_m / (g.crank_radius_m + g.rod_length_m));
  g.crank_phase_rad = g_star - home_leg_angle_rad(g);
  IkSolution<double> sol;
  ASSERT_EQ(inverse_kinematics(g, home_task(g), sol), Status::kOk);
  Monitors<double> mo = evaluate_monitors(g, Limits<double>{}, home_task(g), sol);
  EXPECT_LT(mo.min_crank_gain, 1e-9);
  EXPECT_EQ(mo.first_violation, Status::kCrankSingular);
  EXPECT_GT(mo.min_leg_margin, 0.4);
  // Geometrically: crank (cos g, sin g) and rod (pin -> slider) are collinear.
  const double ang = sol.b_rad[0] + g.crank_phase_rad;
  const double px = g.crank_radius_m * std::cos(ang);
  const double pz = g.crank_radius_m * std::sin(ang);
  const double rx = g.slider_offset_m - px;
  const double rz = (sol.q_m[0] - g.rod_length_m) - pz;
  EXPECT_LT(std::abs(std::cos(ang) * rz - std::sin(ang) * rx) / g.rod_length_m, 1e-9);
  IkSolution<double> out;
  EXPECT_EQ(inverse_kinematics_checked(g, Limits<double>{}, home_task(g), out), Status::kCrankSingular);
  Jacobians<double> j;
  EXPECT_NE(compute_jacobians(g, home_task(g), sol, j), Status::kOk);

  // design.md calls this "crank perpendicular to rod"; perpendicular is in fact where the gain
  // peaks: with the default geometry, |dq/db| is largest (>= a_c) where crank . rod = 0.
  double best_b = 0.0;
  double best_gain = 0.0;
  for (double b = deg(-50.0); b <= deg(120.0); b += deg(0.01)) {
    const double gain = std::abs(motor_gain(kGeom, b));
    if (gain > best_gain) {
      best_gain = gain;
      best_b = b;
    }
  }
  CrankSolution<double> c;
  ASSERT_EQ(motor_from_leg(kGeom, best_b, c), Status::kOk);
  const double a2 = best_b + kGeom.crank_phase_rad;
  const double rx2 = kGeom.slider_offset_m - kGeom.crank_radius_m * std::cos(a2);
  const double rz2 = (c.q_m - kGeom.rod_length_m) - kGeom.crank_radius_m * std::sin(a2);
  const double cos_angle = (std::cos(a2) * rx2 + std::sin(a2) * rz2) / std::hypot(rx2, rz2);
  EXPECT_LT(std::abs(cos_angle), deg(0.02));
  EXPECT_GE(best_gain, kGeom.crank_radius_m);
}

TEST(WristMonitors, ConstraintLinesAndConcurrency) {
  // The measure on synthetic lines: concurrent -> 0; the home layout (tangential lines at equal
  // radius) -> 3 sqrt(3) / (4 sqrt(2)).
  const Vec3d ez(0, 0, 1);
  const Vec3d c0(0, 0, 0);
  Vec3d p[3] = {Vec3d(1, 0, 0), Vec3d(0, 2, 0), Vec3d(-1, -1, 0)};
  Vec3d d[3] = {Vec3d(0.3, 1, 0) - p[0], Vec3d(0.3, 1, 0) - p[1], Vec3d(0.3, 1, 0) - p[2]};
  EXPECT_LT(planar_line_concurrency(ez, c0, p, d), 1e-15);
  IkSolution<double> home;
  ASSERT_EQ(inverse_kinematics(kGeom, home_task(kGeom), home), Status::kOk);
  EXPECT_NEAR(constraint_measure(kGeom, home_task(kGeom), home.b_rad), 3 * std::sqrt(3.0) / (4 * std::sqrt(2.0)),
              1e-14);

  // The constraint lines are the right ones: through S_i, in the mid-plane, meeting both of the
  // leg's revolute axes, and reciprocal to every symmetric-mode motion (the platform point at
  // S_i moves perpendicular to the line).
  std::mt19937_64 rng(9);
  double worst_recip = 0.0;
  for (int n = 0; n < 300; ++n) {
    const Taskd x = random_task(rng);
    IkSolution<double> sol;
    ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
    const PlatformPose<double> pp = platform_pose(kGeom, x);
    const Mat3d mirror = mirror_matrix(pp.n);
    for (std::size_t i = 0; i < kNumLegs; ++i) {
      const Vec3d s = spherical_centre(kGeom, i, sol.b_rad[i]);
      const Vec3d dl = constraint_line_direction(pp.n, i, sol.b_rad[i]);
      ASSERT_GT(norm(dl), 1e-6);
      EXPECT_NEAR(dot(pp.n, s), 0.5 * x.s_m, 1e-17);
      EXPECT_NEAR(dot(pp.n, dl), 0.0, 1e-15);
      const Vec3d a = base_joint(kGeom, i);
      const Vec3d a_p = mirror_point(pp.n, x.s_m, a);
      EXPECT_LT(coplanarity(s, dl, a, leg_tangential<double>(i)), 1e-13);
      EXPECT_LT(coplanarity(s, dl, a_p, mirror * leg_tangential<double>(i)), 1e-13);
      const Vec3d y_local = transpose(pp.R) * (s - pp.p_m);
      for (int c = 0; c < 3; ++c) {
        // Velocity scale: ~l per radian of w, ~1 per metre of s.
        const double h = c < 2 ? 1e-5 : 1e-7;
        const double scale = c < 2 ? kL : 1.0;
        const PlatformPose<double> pa = platform_pose(kGeom, offset(x, c, h));
        const PlatformPose<double> pb = platform_pose(kGeom, offset(x, c, -h));
        const Vec3d v = ((pa.p_m + pa.R * y_local) - (pb.p_m + pb.R * y_local)) * (0.5 / h);
        worst_recip = std::max(worst_recip, std::abs(dot(v, dl)) / (scale * norm(dl)));
      }
    }
  }

  std::printf("[ measured ] constraint lines: |v . d| / scale <= %.1e for all symmetric-mode motions\n",
              worst_recip);
  EXPECT_LT(worst_recip, 1e-9);

  // The model does have constraint singularities, below design.md's bend-dependent thrust floor
  // (e.g. 45 deg bend, s/l ~ 0.3-0.4): find one and check the lines there nearly meet.
  double best = 1.0;
  Taskd best_x;
  for (double az = 0.0; az < 120.0; az += 1.0) {
    for (double sl = 0.28; sl <= 0.45; sl += 0.002) {
      const Taskd x = task_from_bend(deg(45.0), deg(az), sl * kL);
      IkSolution<double> sol;
      ASSERT_EQ(inverse_kinematics(kGeom, x, sol), Status::kOk);
      const double m = constraint_measure(kGeom, x, sol.b_rad);
      if (m < best) {
        best = m;
        best_x = x;
      }
    }
  }
  IkSolution<double> sol;
  ASSERT_EQ(inverse_kinematics(kGeom, best_x, sol), Status::kOk);
  const Monitors<double> mo = evaluate_monitors(kGeom, Limits<double>{}, best_x, sol);
  EXPECT_LT(best, 2e-3);
  EXPECT_EQ(mo.first_violation, Status::kConstraintSingular);
  const Vec3d n = mid_plane_normal(best_x);
  Vec3d s[3];
  Vec3d dl[3];
  for (std::size_t i = 0; i < 3; ++i) {
    s[i] = spherical_centre(kGeom, i, sol.b_rad[i]);
    dl[i] = normalized_or(constraint_line_direction(n, i, sol.b_rad[i]), Vec3d());
  }
  // Intersection of lines 0 and 1 (in the plane), then the distance of line 2 from it.
  const Vec3d w01 = cross(dl[0], dl[1]);
  const double t = dot(cross(s[1] - s[0], dl[1]), w01) / dot(w01, w01);
  const Vec3d meet = s[0] + dl[0] * t;
  const double miss = norm(cross(meet - s[2], dl[2]));
  std::printf("[ measured ] constraint singularity at bend 45 deg, azimuth %.0f deg, s/l %.3f: measure %.1e, "
              "third line misses the other two's meeting point by %.1e m\n",
              rad_to_deg(bend_azimuth_rad(best_x)), best_x.s_m / kL, best, miss);
  EXPECT_LT(miss, 0.05 * kL);
}

TEST(WristMonitors, DefaultParameterSetOverTheScannedWorkspace) {
  // design.md: |w| <= 90 deg, all azimuths, s = 5.7..7.2 mm: every pose reachable, min margin
  // 0.14, no constraint singularity, cond(J_tq) <= 9, ~9-22 N of motor force per 3 N at the tip.
  const Limits<double> lim;
  double min_margin = 1.0;
  double min_gain = 1e9;
  double min_constraint = 1.0;
  double max_cond = 0.0;
  double max_force = 0.0;
  int poses = 0;
  for (double th = 0.0; th <= 90.0 + 1e-9; th += 1.0) {
    for (double az = 0.0; az < 360.0; az += 3.0) {
      for (double s = 5.7e-3; s <= 7.2e-3 + 1e-12; s += 0.05e-3) {
        const Taskd x = task_from_bend(deg(th), deg(az), s);
        IkSolution<double> sol;
        Monitors<double> mo;
        ASSERT_EQ(inverse_kinematics_checked(kGeom, lim, x, sol, &mo), Status::kOk) << th << " " << az << " " << s;
        Jacobians<double> j;
        ASSERT_EQ(compute_jacobians(kGeom, x, sol, j), Status::kOk);
        min_margin = std::min(min_margin, mo.min_leg_margin);
        min_gain = std::min(min_gain, mo.min_crank_gain);
        min_constraint = std::min(min_constraint, mo.constraint_measure);
        max_cond = std::max(max_cond, condition_number(j.J_tq));
        max_force = std::max(max_force, 3.0 * singular_values(j.J_tq)[0]);
        ++poses;
      }
    }
  }
  std::printf("[ measured ] scanned workspace (%d poses): min leg margin %.4f, min crank gain |dq/db|/a_c %.4f, "
              "min constraint measure %.4f, max cond(J_tq) %.3f, max |f| per 3 N tip force %.1f N\n",
              poses, min_margin, min_gain, min_constraint, max_cond, max_force);
  EXPECT_GE(min_margin, 0.135);
  EXPECT_LE(min_margin, 0.145);
  EXPECT_GT(min_gain, 2 * lim.min_crank_gain);
  EXPECT_GT(min_constraint, lim.min_constraint_measure);
  EXPECT_LT(max_cond, 9.2);
  EXPECT_LT(max_force, 23.0);
}

// ---- robustness --------------------------------------------------------------------------------

TEST(WristRobustness, BadInputsReportAndNeverProduceNaN) {
  const double nan = std::nan("");
  IkSolution<double> sol;
  sol.q_m = Vec3d(1, 2, 3);
  EXPECT_EQ(inverse_kinematics(kGeom, Taskd{nan, 0.0, 6e-3}, sol), Status::kOutOfRange);
  EXPECT_EQ(inverse_kinematics(kGeom, Taskd{0.0, 0.0, -1e-3}, sol), Status::kOutOfRange);
  EXPECT_EQ(inverse_kinematics(kGeom, task_from_bend(deg(200.0), 0.0, 6e-3), sol), Status::kOutOfRange);
  EXPECT_EQ(inverse_kinematics(kGeom, Taskd{0.0, 0.0, 1.0}, sol), Status::kLegUnreachable);
  EXPECT_EQ(sol.q_m[0], 1.0);
  const Limits<double> lim;
  EXPECT_EQ(inverse_kinematics_checked(kGeom, lim, task_from_bend(deg(96.0), 0.3, 6e-3), sol),
            Status::kOutOfRange);
  EXPECT_EQ(inverse_kinematics_checked(kGeom, lim, Taskd{0.0, 0.0, 13e-3}, sol), Status::kOutOfRange);
  Taskd x{9.0, 9.0, 9.0};
  EXPECT_EQ(forward_kinematics(kGeom, Vec3d(nan, 0, 0), x), Status::kOutOfRange);
  EXPECT_EQ(forward_kinematics(kGeom, Vec3d(1.0, 0, 0), x), Status::kCrankSingular);
  EXPECT_EQ(forward_kinematics_newton(kGeom, Vec3d(nan, 0, 0), home_task(kGeom), x), Status::kOutOfRange);
  EXPECT_EQ(x.s_m, 9.0);
  Vec3d f(5, 5, 5);
  Jacobians<double> j;
  EXPECT_EQ(tip_force_from_motor_forces(j, Vec3d(1, 1, 1), f), Status::kJacobianSingular);
  EXPECT_EQ(f[0], 5.0);
  // Fuzz: random (often unreachable) tasks and motor positions; whatever the status, every
  // output written is finite.
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int ok_ik = 0;
  int ok_fk = 0;
  for (int n = 0; n < 20000; ++n) {
    const Taskd t{3.5 * u(rng), 3.5 * u(rng), 15e-3 * u(rng)};
    IkSolution<double> s;
    if (inverse_kinematics(kGeom, t, s) == Status::kOk) {
      ++ok_ik;
      EXPECT_TRUE(all_finite(s.q_m) && all_finite(s.b_rad) && all_finite(s.dq_db_m_per_rad));
      Jacobians<double> jj;
      if (compute_jacobians(kGeom, t, s, jj) == Status::kOk) {
        EXPECT_TRUE(all_finite(jj.J_tq));
      }
    }
    const Vec3d q(8e-3 * u(rng), 8e-3 * u(rng), 8e-3 * u(rng));
    Taskd back;
    if (forward_kinematics(kGeom, q, back) == Status::kOk) {
      ++ok_fk;
      EXPECT_TRUE(is_finite(back));
      // Whatever FK accepts, the IK maps back to the same motor positions.
      Vec3d q_back;
      ASSERT_EQ(motor_positions(kGeom, back, q_back), Status::kOk);
      EXPECT_LT(max_abs(q_back - q), 1e-15);
    }
    Taskd nb;
    const Status ns = forward_kinematics_newton(kGeom, q, home_task(kGeom), nb);
    if (ns == Status::kOk || ns == Status::kNotConverged) {
      EXPECT_TRUE(is_finite(nb));
    }
  }
  EXPECT_GT(ok_ik, 100);
  EXPECT_GT(ok_fk, 100);
}

TEST(WristStatus, ToStringNamesEveryStatus) {
  const Status all[] = {Status::kOk,          Status::kOutOfRange,        Status::kLegUnreachable,
                        Status::kCrankSingular, Status::kConstraintSingular, Status::kJacobianSingular,
                        Status::kNotConverged};
  for (std::size_t a = 0; a < std::size(all); ++a) {
    ASSERT_NE(to_string(all[a]), nullptr);
    EXPECT_GT(std::char_traits<char>::length(to_string(all[a])), 1u);
    for (std::size_t b = a + 1; b < std::size(all); ++b) {
      EXPECT_STRNE(to_string(all[a]), to_string(all[b]));
    }
  }
  EXPECT_STREQ(to_string(Status::kCrankSingular), "CrankSingular");
}

TEST(WristFloat, FloatInstantiationRuns) {
  const float v = instantiate_float();
  EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
