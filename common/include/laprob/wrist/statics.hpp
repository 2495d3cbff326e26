#pragma once
/// @file
/// Statics of the wrist (design.md sect. 4 and 5), by virtual work `F_tip . dT = f . dq`.
///
/// `f` is the set of forces along +q_i that is statically equivalent to the tip force F_tip:
/// a load F_tip pushing on the tip is felt by the motors as f = J_tq^T F_tip (the motors must
/// push -f to hold it). Three motors observe a 3-D tip force only; tip moments go into the
/// legs' constraint forces. The force estimator inverts it: from per-motor external forces
/// f_ext (the reaction force observers) the tip force solves `J_tx^T F = J_qx^T f_ext`,
/// i.e. F = J_tq^-T f_ext, without forming J_tq^-1.

#include "laprob/wrist/jacobian.hpp"
#include "laprob/wrist/mat3.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Motor forces f = J_tq^T F_tip (N) equivalent to the tip force F_tip (N, base frame).
template <typename T>
inline Vec3<T> motor_forces_from_tip_force(const Jacobians<T>& j, const Vec3<T>& tip_force_N) {
  return transpose(j.J_tq) * tip_force_N;
}

/// Tip force (N, base frame) from per-motor external forces (N, along +q_i): solves
/// J_tx^T F = J_qx^T f_ext. kJacobianSingular (F untouched) when J_tx is near-singular or an
/// input is not finite.
template <typename T>
inline Status tip_force_from_motor_forces(const Jacobians<T>& j, const Vec3<T>& motor_force_N,
                                          Vec3<T>& tip_force_N, T rel_tol = kDefaultSingularTol<T>) {
  const Vec3<T> rhs = transpose(j.J_qx) * motor_force_N;
  return solve(transpose(j.J_tx), rhs, tip_force_N, rel_tol) ? Status::kOk
                                                             : Status::kJacobianSingular;
}

}  // namespace laprob::wrist
