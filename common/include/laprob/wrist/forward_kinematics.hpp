#pragma once
/// @file
/// Forward kinematics: motor positions (q1, q2, q3) -> task x = (w_x, w_y, s).
///
/// Closed form (symmetric mode, exact): b_i from q_i (actuation inverse, root nearest the
/// previous b_i), the spherical centres S_i, `n = normalize((S2 - S1) x (S3 - S1))` with n_z > 0,
/// `s = 2 n . S1`, then x from n (pose.hpp: task_from_normal).
/// Newton: x <- x - J_qx^-1 (q(x) - q*), warm-started from the last cycle's x; each iteration
/// costs one closed-form IK and one 3x3 inverse. Bounded: at most NewtonOptions::max_iterations.

#include <cstddef>
#include <limits>

#include "laprob/wrist/actuation.hpp"
#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/inverse_kinematics.hpp"
#include "laprob/wrist/jacobian.hpp"
#include "laprob/wrist/leg.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Closed-form FK. `b_prev_rad` picks each actuation root (use the last cycle's b, or
/// home_leg_angles_rad()). Fails, leaving the outputs untouched, with kOutOfRange (non-finite q,
/// or a mid-plane with s <= 0),
/// kCrankSingular (a q beyond a dead centre), kJacobianSingular (the spherical centres are
/// collinear to within 16 eps: no unique mid-plane) or kLegUnreachable (a leg sits on the other
/// IK branch of the resulting mid-plane, so the IK could not reproduce q). `b_out`, if given,
/// receives the b_i.
template <typename T>
inline Status forward_kinematics(const Geometry<T>& g, const Vec3<T>& q_m, const Vec3<T>& b_prev_rad,
                                 Task<T>& x_out, Vec3<T>* b_out = nullptr) {
  Vec3<T> b;
  Vec3<T> s[kNumLegs];
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    const Status st = leg_from_motor(g, q_m[i], b_prev_rad[i], b[i]);
    if (st != Status::kOk) {
      return st;
    }
    s[i] = spherical_centre(g, i, b[i]);
  }
  const Vec3<T> d1 = s[1] - s[0];
  const Vec3<T> d2 = s[2] - s[0];
  Vec3<T> n = cross(d1, d2);
  const T len = norm(n);
  if (!(len > T(16) * eps<T>() * norm(d1) * norm(d2))) {
    return Status::kJacobianSingular;
  }
  n *= (n.z() >= T(0) ? T(1) : T(-1)) / len;
  Task<T> x;
  const T thrust = T(2) * dot(n, s[0]);
  if (!(thrust > T(0)) || !task_from_normal(n, thrust, x)) {
    return Status::kOutOfRange;
  }
  // Each b_i must be the configured IK branch's solution for this mid-plane, i.e.
  // n . dS_i/db = -branch sqrt(h^2 - k^2) has the sign of -branch; otherwise the legs are in the
  // other assembly mode and inverse_kinematics(x) would not give back q.
  const T tol = T(16) * eps<T>() * g.link_m;
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    if (-branch_sign(g) * leg_constraint_db(g, n, i, b[i]) < -tol) {
      return Status::kLegUnreachable;
    }
  }
  x_out = x;
  if (b_out != nullptr) {
    *b_out = b;
  }
  return Status::kOk;
}

/// Closed-form FK seeded with the home leg angles.
template <typename T>
inline Status forward_kinematics(const Geometry<T>& g, const Vec3<T>& q_m, Task<T>& x_out) {
  return forward_kinematics(g, q_m, home_leg_angles_rad(g), x_out);
}

/// Options of the Newton FK.
template <typename T>
struct NewtonOptions {
  int max_iterations = 6;  ///< hard cap on Newton updates (clamped to 0..32)
  T tolerance_rad = T(100) * std::numeric_limits<T>::epsilon();  ///< on w_x, w_y
  T tolerance_m = T(1e-2) * T(100) * std::numeric_limits<T>::epsilon();  ///< on s
};

/// Newton FK from a seed (the last cycle's task pose). Each iteration applies one Newton update,
/// then evaluates the new residual r = q(x) - q*; it stops when the chord estimate J_qx^-1 r of
/// the remaining error is within tolerance (that chord correction is applied too, for free).
/// `iterations`, if given, receives the number of Newton updates applied.
/// On kNotConverged (max_iterations reached) `x_out` receives the last iterate (finite, but not
/// within tolerance: check the status). On any other failure (the IK / Jacobian status when an
/// iterate leaves the workspace or hits a singularity) `x_out` is untouched.
template <typename T>
inline Status forward_kinematics_newton(const Geometry<T>& g, const Vec3<T>& q_target_m,
                                        const Task<T>& seed, Task<T>& x_out,
                                        int* iterations = nullptr,
                                        const NewtonOptions<T>& opt = NewtonOptions<T>()) {
  if (iterations != nullptr) {
    *iterations = 0;
  }
  if (!all_finite(q_target_m)) {
    return Status::kOutOfRange;
  }
  const int cap = opt.max_iterations < 0 ? 0 : (opt.max_iterations > 32 ? 32 : opt.max_iterations);
  Task<T> x = seed;
  IkSolution<T> sol;
  Status st = inverse_kinematics(g, x, sol);
  if (st != Status::kOk) {
    return st;
  }
  Vec3<T> r = sol.q_m - q_target_m;
  for (int it = 1; it <= cap; ++it) {
    Jacobians<T> j;
    st = compute_jacobians(g, x, sol, j);
    if (st != Status::kOk) {
      return st;
    }
    Vec3<T> dx = j.J_qx_inv * r;
    x.wx_rad -= dx[0];
    x.wy_rad -= dx[1];
    x.s_m -= dx[2];
    st = inverse_kinematics(g, x, sol);
    if (st != Status::kOk) {
      return st;
    }
    r = sol.q_m - q_target_m;
    dx = j.J_qx_inv * r;  // chord estimate of the remaining error
    if (iterations != nullptr) {
      *iterations = it;
    }
    if (std::abs(dx[0]) <= opt.tolerance_rad && std::abs(dx[1]) <= opt.tolerance_rad &&
        std::abs(dx[2]) <= opt.tolerance_m) {
      x.wx_rad -= dx[0];
      x.wy_rad -= dx[1];
      x.s_m -= dx[2];
      x_out = x;
      return Status::kOk;
    }
  }
  x_out = x;
  return Status::kNotConverged;
}

}  // namespace laprob::wrist
