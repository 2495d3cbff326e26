// Freestanding-compile check of the wrist model with T = float, as the Cortex-M4F firmware
// builds it. Not a test executable: it only has to compile, warning-free, with
//
//   g++ -std=c++17 -fsyntax-only -Wall -Wextra -Werror -Wshadow -Wconversion -Wdouble-promotion
//       -Wfloat-conversion -fno-exceptions -fno-rtti -I common/include
//       tests/common/wrist_float_instantiation.cpp
//
// (and the same with arm-none-eabi-g++ -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -c).
// Every public template is instantiated explicitly or called below, so any float -> double
// promotion or narrowing inside the headers is an error here.

#include "laprob/wrist/wrist.hpp"

namespace laprob::wrist {

template struct Vec3<float>;
template struct Mat3<float>;
template struct Geometry<float>;
template struct Task<float>;
template struct MidPlane<float>;
template struct PlatformPose<float>;
template struct LegSolution<float>;
template struct CrankSolution<float>;
template struct IkSolution<float>;
template struct Jacobians<float>;
template struct NewtonOptions<float>;
template struct Limits<float>;
template struct Monitors<float>;

}  // namespace laprob::wrist

namespace {

using laprob::wrist::Status;

// Calls every free function with float arguments; returns a checksum so nothing is unused.
float wrist_float_check(float wx, float wy, float s) {
  namespace w = laprob::wrist;
  const w::Geometry<float> g;
  const w::Limits<float> lim;
  float acc = 0.0f;
  int bad = 0;

  // scalar.hpp
  acc += w::deg_to_rad(10.0f) + w::rad_to_deg(0.1f) + w::sq(2.0f) + w::clamp(3.0f, 0.0f, 1.0f) +
         w::eps<float>() + w::wrap_angle(7.0f) + w::sin_over_x(0.2f) + w::sinc_derivative_over_x(0.2f) +
         w::kPi<float>;
  bad += w::is_finite(acc) ? 0 : 1;

  // vec3.hpp / mat3.hpp
  const w::Vec3<float> a(1.0f, 2.0f, 3.0f);
  const w::Vec3<float> b(-1.0f, 0.5f, 0.25f);
  const w::Vec3<float> c = a + b - (-a) * 2.0f + 0.5f * b;
  acc += w::dot(a, b) + w::cross(a, b)[0] + w::triple(a, b, c) + w::norm(c) + w::max_abs(c) +
         w::normalized_or(c, a)[1] + w::hadamard(a, b)[2];
  bad += w::all_finite(c) ? 0 : 1;
  const w::Mat3<float> m = w::Mat3<float>::from_rows(a, b, w::Vec3<float>(0.0f, 1.0f, 5.0f));
  w::Mat3<float> inv;
  w::Vec3<float> xs;
  bad += w::invert(m, inv) ? 0 : 1;
  bad += w::solve(m, a, xs) ? 0 : 1;
  const w::Mat3<float> mm = (m * inv + w::Mat3<float>::identity() - w::Mat3<float>::diagonal(a)) +
                            2.0f * w::transpose(w::Mat3<float>::from_cols(a, b, c));
  acc += w::det(mm) + w::max_abs(mm) + w::hadamard_ratio(m) + w::singularity_ratio(m) +
         w::symmetric_eigenvalues(m)[0] + w::singular_values(m)[2] + w::condition_number(m) + (m * a)[0] +
         mm(1, 1) + mm.row(0)[0] + mm.col(2)[1] + w::kDefaultSingularTol<float>;
  bad += w::all_finite(mm) ? 0 : 1;

  // status.hpp
  acc += static_cast<float>(w::to_string(Status::kNotConverged)[0]);

  // geometry.hpp
  for (std::size_t i = 0; i < w::kNumLegs; ++i) {
    acc += w::branch_sign(g) + w::leg_cos<float>(i) + w::leg_sin<float>(i) + w::leg_azimuth_rad<float>(i) +
           w::leg_radial<float>(i)[0] + w::leg_tangential<float>(i)[1] + w::unit_z<float>()[2] +
           w::base_joint(g, i)[0] + w::spherical_centre(g, i, 0.5f)[2] + w::spherical_centre_db(g, i, 0.5f)[2];
  }

  // pose.hpp
  const w::Task<float> x{wx, wy, s};
  const w::Task<float> xb = w::task_from_bend(0.5f, 1.0f, 6.5e-3f);
  acc += w::bend_rad(xb) + w::bend_azimuth_rad(xb);
  bad += w::is_finite(x) ? 0 : 1;
  const w::MidPlane<float> mp = w::mid_plane(x);
  const w::Vec3<float> n = w::mid_plane_normal(x);
  w::Task<float> xn;
  bad += w::task_from_normal(n, s, xn) ? 0 : 1;
  const w::PlatformPose<float> pp = w::platform_pose(g, x);
  acc += mp.dn_dwx[0] + pp.R(0, 0) + pp.tip_m[2] + w::tip_position(g, x)[2] + w::tool_axis(n)[2] +
         w::mirror_matrix(n)(2, 2) + w::mirror_point(n, s, a)[0] + w::tip_task_jacobian(g, x)(0, 0);

  // leg.hpp / actuation.hpp
  const w::LegSolution<float> leg = w::solve_leg(g, n, s, 0);
  acc += leg.b_rad + leg.margin + w::leg_constraint(g, n, s, 0, leg.b_rad) +
         w::leg_constraint_db(g, n, 0, leg.b_rad);
  w::CrankSolution<float> crank;
  float b_back = 0.0f;
  bad += w::motor_from_leg(g, leg.b_rad, crank) == Status::kOk ? 0 : 1;
  bad += w::leg_from_motor(g, crank.q_m, leg.b_rad, b_back) == Status::kOk ? 0 : 1;
  acc += w::motor_gain(g, leg.b_rad) + b_back;

  // inverse_kinematics.hpp
  w::IkSolution<float> sol;
  w::Vec3<float> q;
  w::Vec3<float> q_home;
  bad += w::inverse_kinematics(g, x, sol) == Status::kOk ? 0 : 1;
  bad += w::motor_positions(g, x, q) == Status::kOk ? 0 : 1;
  bad += w::home_motor_positions(g, q_home) == Status::kOk ? 0 : 1;
  acc += w::home_task(g).s_m + w::home_leg_angle_rad(g) + w::home_leg_angles_rad(g)[0];

  // jacobian.hpp / statics.hpp
  w::Mat3<float> db_dx;
  w::Jacobians<float> j;
  w::Jacobians<float> j2;
  bad += w::leg_jacobian(g, x, sol, db_dx) == Status::kOk ? 0 : 1;
  bad += w::compute_jacobians(g, x, sol, j) == Status::kOk ? 0 : 1;
  bad += w::compute_jacobians(g, x, j2) == Status::kOk ? 0 : 1;
  const w::Vec3<float> f = w::motor_forces_from_tip_force(j, w::Vec3<float>(1.0f, 0.0f, -2.0f));
  w::Vec3<float> f_tip;
  bad += w::tip_force_from_motor_forces(j, f, f_tip) == Status::kOk ? 0 : 1;
  acc += f[0] + f_tip[2] + db_dx(0, 0) + j2.J_tq(1, 1);

  // forward_kinematics.hpp
  w::Task<float> xf;
  w::Task<float> xf2;
  w::Task<float> xnewton;
  w::Vec3<float> b_out;
  int iterations = 0;
  bad += w::forward_kinematics(g, sol.q_m, sol.b_rad, xf, &b_out) == Status::kOk ? 0 : 1;
  bad += w::forward_kinematics(g, sol.q_m, xf2) == Status::kOk ? 0 : 1;
  w::NewtonOptions<float> opt;
  opt.max_iterations = 4;
  bad += w::forward_kinematics_newton(g, sol.q_m, xb, xnewton, &iterations, opt) == Status::kOk ? 0 : 1;
  acc += xf.s_m + xf2.wx_rad + xnewton.wy_rad + b_out[1] + static_cast<float>(iterations);

  // monitors.hpp
  w::Vec3<float> pts[3] = {a, b, c};
  w::Vec3<float> dirs[3] = {b, c, a};
  acc += w::planar_line_concurrency(n, a, pts, dirs) + w::constraint_line_direction(n, 1, 0.3f)[0] +
         w::constraint_measure(g, x, sol.b_rad);
  const w::Monitors<float> mo = w::evaluate_monitors(g, lim, x, sol);
  w::Monitors<float> mo2;
  bad += w::check_task_range(lim, x) == Status::kOk ? 0 : 1;
  bad += w::inverse_kinematics_checked(g, lim, x, sol, &mo2) == Status::kOk ? 0 : 1;
  acc += mo.min_leg_margin + mo2.constraint_measure + static_cast<float>(mo.margin_leg);

  return bad == 0 ? acc : -1.0f;
}

}  // namespace

// An external symbol so a real (non -fsyntax-only) compile keeps everything.
float laprob_wrist_float_instantiation_check(float wx, float wy, float s) { return wrist_float_check(wx, wy, s); }
