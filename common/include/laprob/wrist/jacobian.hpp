#pragma once
/// @file
/// Differential kinematics (design.md sect. 4), analytic.
///
/// db/dx by implicit differentiation of the leg constraint F_i = n . S_i(b_i) - s/2 = 0:
/// `db_i/dw_j = -(S_i . dn/dw_j) / F_b,i`, `db_i/ds = (1/2) / F_b,i` with F_b,i = n . dS_i/db.
/// `J_qx = diag(dq_i/db_i) db/dx`; tip Jacobian in task space J_tx = dT/dx (pose.hpp); tip
/// Jacobian in motor space `J_tq = J_tx J_qx^-1` (tip displacement per motor displacement,
/// dimensionless).

#include <cstddef>

#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/inverse_kinematics.hpp"
#include "laprob/wrist/mat3.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// The wrist Jacobians at one pose. Task columns are (w_x, w_y, s); motor columns (q1, q2, q3).
template <typename T>
struct Jacobians {
  Mat3<T> db_dx;            ///< leg angles w.r.t. task (rad/rad, rad/m)
  Vec3<T> dq_db_m_per_rad;  ///< slider-crank gains (the diagonal of dq/db)
  Mat3<T> J_qx;             ///< motors w.r.t. task: diag(dq/db) db/dx (m/rad, 1)
  Mat3<T> J_qx_inv;         ///< its inverse, task w.r.t. motors
  Mat3<T> J_tx;             ///< tip w.r.t. task (m/rad, 1)
  Mat3<T> J_tq;             ///< tip w.r.t. motors: J_tx J_qx^-1 (1)
};

/// db/dx from an IK solution at x. kLegUnreachable if a leg is at its reach limit
/// (|F_b| <= 16 eps l); `db_dx` untouched on failure.
template <typename T>
inline Status leg_jacobian(const Geometry<T>& g, const Task<T>& x, const IkSolution<T>& sol,
                           Mat3<T>& db_dx) {
  const MidPlane<T> mp = mid_plane(x);
  const T tiny = T(16) * eps<T>() * g.link_m;
  Mat3<T> j;
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    const T fb = sol.dF_db_m_per_rad[i];
    if (!(std::abs(fb) > tiny)) {
      return Status::kLegUnreachable;
    }
    const Vec3<T> s = spherical_centre(g, i, sol.b_rad[i]);
    const T inv = T(1) / fb;
    j.set_row(i, Vec3<T>(-dot(s, mp.dn_dwx) * inv, -dot(s, mp.dn_dwy) * inv, T(0.5) * inv));
  }
  db_dx = j;
  return Status::kOk;
}

/// All Jacobians from an IK solution at x. Fails, leaving `out` untouched, with
/// kLegUnreachable (a leg at its reach limit), kCrankSingular (|dq/db| <= 16 eps a_c) or
/// kJacobianSingular (J_qx near-singular, relative tolerance `rel_tol`, see mat3.hpp).
template <typename T>
inline Status compute_jacobians(const Geometry<T>& g, const Task<T>& x, const IkSolution<T>& sol,
                                Jacobians<T>& out, T rel_tol = kDefaultSingularTol<T>) {
  Jacobians<T> j;
  const Status st = leg_jacobian(g, x, sol, j.db_dx);
  if (st != Status::kOk) {
    return st;
  }
  const T tiny = T(16) * eps<T>() * g.crank_radius_m;
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    if (!(std::abs(sol.dq_db_m_per_rad[i]) > tiny)) {
      return Status::kCrankSingular;
    }
  }
  j.dq_db_m_per_rad = sol.dq_db_m_per_rad;
  j.J_qx = Mat3<T>::diagonal(sol.dq_db_m_per_rad) * j.db_dx;
  if (!invert(j.J_qx, j.J_qx_inv, rel_tol)) {
    return Status::kJacobianSingular;
  }
  j.J_tx = tip_task_jacobian(g, x);
  j.J_tq = j.J_tx * j.J_qx_inv;
  out = j;
  return Status::kOk;
}

/// All Jacobians at x (runs the IK first). Same failures as inverse_kinematics() and the
/// overload above; `out` untouched on failure.
template <typename T>
inline Status compute_jacobians(const Geometry<T>& g, const Task<T>& x, Jacobians<T>& out,
                                T rel_tol = kDefaultSingularTol<T>) {
  IkSolution<T> sol;
  const Status st = inverse_kinematics(g, x, sol);
  if (st != Status::kOk) {
    return st;
  }
  return compute_jacobians(g, x, sol, out, rel_tol);
}

}  // namespace laprob::wrist
