#pragma once
/// @file
/// Full inverse kinematics: task x = (w_x, w_y, s) -> leg angles b_i -> motor positions q_i,
/// closed form, no iteration; and the home pose the firmware references its stroke limits to.

#include <cstddef>

#include "laprob/wrist/actuation.hpp"
#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/leg.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Everything the IK computes per leg; the Jacobians and monitors reuse it.
template <typename T>
struct IkSolution {
  Vec3<T> q_m;               ///< motor positions (q1, q2, q3), actuation.hpp datum
  Vec3<T> b_rad;             ///< base revolute angles b_i
  Vec3<T> margin;            ///< leg margins 1 - |k_i| / hypot(a_i, c), in [0, 1]
  Vec3<T> dq_db_m_per_rad;   ///< slider-crank gains dq_i/db_i
  Vec3<T> dF_db_m_per_rad;   ///< leg constraint derivatives n . dS_i/db_i (0 at the reach limit)
};

/// Inverse kinematics of the whole wrist. Fails, leaving `out` untouched, with kOutOfRange for a
/// non-finite x, a bend >= 180 deg (mid-plane normal leaves the upper half-space) or s <= 0;
/// kLegUnreachable when a leg cannot reach the mid-plane; kCrankSingular when a rod cannot
/// reach its crank pin. No limits are applied here (see monitors.hpp: inverse_kinematics_checked).
template <typename T>
inline Status inverse_kinematics(const Geometry<T>& g, const Task<T>& x, IkSolution<T>& out) {
  if (!is_finite(x) || !(x.s_m > T(0))) {
    return Status::kOutOfRange;
  }
  const Vec3<T> n = mid_plane_normal(x);
  if (!(n.z() > T(0))) {
    return Status::kOutOfRange;
  }
  IkSolution<T> sol;
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    const LegSolution<T> leg = solve_leg(g, n, x.s_m, i);
    if (!leg.reachable) {
      return Status::kLegUnreachable;
    }
    CrankSolution<T> crank;
    const Status st = motor_from_leg(g, leg.b_rad, crank);
    if (st != Status::kOk) {
      return st;
    }
    sol.b_rad[i] = leg.b_rad;
    sol.margin[i] = leg.margin;
    sol.q_m[i] = crank.q_m;
    sol.dq_db_m_per_rad[i] = crank.dq_db_m_per_rad;
    sol.dF_db_m_per_rad[i] = leg_constraint_db(g, n, i, leg.b_rad);
  }
  out = sol;
  return Status::kOk;
}

/// Motor positions only (q1, q2, q3); `q_m` untouched on failure.
template <typename T>
inline Status motor_positions(const Geometry<T>& g, const Task<T>& x, Vec3<T>& q_m) {
  IkSolution<T> sol;
  const Status st = inverse_kinematics(g, x, sol);
  if (st == Status::kOk) {
    q_m = sol.q_m;
  }
  return st;
}

/// The home pose: w = 0, s = Geometry::home_thrust_m.
template <typename T>
constexpr Task<T> home_task(const Geometry<T>& g) {
  Task<T> x;
  x.s_m = g.home_thrust_m;
  return x;
}

/// The home leg angles, equal for the three legs: b = pi/2 + branch acos(s_home / (2 l))
/// (~32.5 deg for the default set). Falls back to pi/4 if the home thrust is unreachable.
template <typename T>
inline T home_leg_angle_rad(const Geometry<T>& g) {
  const LegSolution<T> leg = solve_leg(g, unit_z<T>(), g.home_thrust_m, 0);
  return leg.reachable ? leg.b_rad : kPi<T> / T(4);
}

/// The home leg angles as a triplet (the natural `b_prev` seed of forward_kinematics()).
template <typename T>
inline Vec3<T> home_leg_angles_rad(const Geometry<T>& g) {
  const T b = home_leg_angle_rad(g);
  return Vec3<T>(b, b, b);
}

/// The motor positions at the home pose (all three equal by symmetry); the firmware defines its
/// stroke limits relative to these. `q_m` untouched on failure.
template <typename T>
inline Status home_motor_positions(const Geometry<T>& g, Vec3<T>& q_m) {
  return motor_positions(g, home_task(g), q_m);
}

}  // namespace laprob::wrist
