#pragma once
/// @file
/// Run-time singularity monitors (design.md sect. 4) and the limit-checked IK.
///
/// - Leg margin `1 - |k_i|/hypot(a_i, c)` -> 0 at a leg's reach limit (db/dx blows up).
/// - Crank gain `|dq_i/db_i| / a_c` -> 0 at a slider-crank dead centre (crank collinear with its
///   rod; design.md words it "perpendicular", but perpendicular is where the gain peaks).
/// - Constraint measure: each RSR leg transmits one constraint force, on the line through S_i
///   that meets both of the leg's revolute axes. By the mirror symmetry the three lines lie in
///   the mid-plane (direction d_i ~ n x N_i, N_i = sin b_i e_r,i - cos b_i e_z the normal of the
///   base link's plane), so they span the in-plane force and the torsion moment unless they meet
///   in one point (or are all parallel): then torsion becomes possible. The measure is
///   |det[W_1; W_2; W_3]| with `W_i = (d_i + (m_i / rho) n) / |...|`, d_i unit, m_i = n . (S_i x d_i)
///   (moment about the mid-plane centre), rho the mean distance of the S_i from that centre:
///   scale-free in [0, 1], 0 for concurrent lines, ~0.92 at home.

#include <cstddef>
#include <cstdint>

#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/inverse_kinematics.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Task range and singularity thresholds. Defaults fit the default Geometry (design.md's scan:
/// min margin 0.14, no tripping over |w| <= 90 deg, s = 5.7..7.2 mm).
template <typename T>
struct Limits {
  T max_bend_rad = T(1.6580627893946132);  ///< |w| above this is kOutOfRange (95 deg)
  T min_thrust_m = T(1.5e-3);              ///< s below this is kOutOfRange
  T max_thrust_m = T(12e-3);               ///< s above this is kOutOfRange
  T min_leg_margin = T(0.05);              ///< leg margin below this: kLegUnreachable
  T min_crank_gain = T(0.2);               ///< |dq/db| / a_c below this: kCrankSingular
  T min_constraint_measure = T(0.1);       ///< constraint measure below this: kConstraintSingular
};

/// Monitor values at one pose and the first violated limit.
template <typename T>
struct Monitors {
  T min_leg_margin = T(0);          ///< smallest leg margin
  T min_crank_gain = T(0);          ///< smallest |dq_i/db_i| / a_c
  T constraint_measure = T(0);      ///< see the file comment; 0 = constraint singular
  std::uint8_t margin_leg = 0;      ///< leg (0..2) with the smallest margin
  std::uint8_t crank_leg = 0;       ///< leg (0..2) with the smallest crank gain
  Status first_violation = Status::kOk;  ///< kOk, or the first tripped monitor in the order
                                         ///< leg margin, crank gain, constraint measure
};

/// Concurrency measure of three lines lying in the plane with unit normal n: line i passes
/// through point p_i with in-plane direction d_i (any length). Moments are taken about `centre`
/// (a point of the plane) and scaled by the mean distance of the p_i from it. Returns
/// |det[W_1; W_2; W_3]| in [0, 1] (file comment), 0 for degenerate input.
template <typename T>
inline T planar_line_concurrency(const Vec3<T>& n, const Vec3<T>& centre, const Vec3<T> p[3],
                                 const Vec3<T> d[3]) {
  T rho = T(0);
  for (std::size_t i = 0; i < 3; ++i) {
    rho += norm(p[i] - centre);
  }
  rho /= T(3);
  if (!(rho > T(0)) || !std::isfinite(rho)) {
    return T(0);
  }
  Vec3<T> w[3];
  const Vec3<T> zero;
  for (std::size_t i = 0; i < 3; ++i) {
    const T dn = norm(d[i]);
    if (!(dn > T(0)) || !std::isfinite(dn)) {
      return T(0);
    }
    const Vec3<T> du = d[i] * (T(1) / dn);
    const T m = dot(n, cross(p[i] - centre, du));
    w[i] = normalized_or(du + n * (m / rho), zero);
  }
  const T v = std::abs(triple(w[0], w[1], w[2]));
  return std::isfinite(v) ? v : T(0);
}

/// Leg i's constraint-force line: it passes through S_i, direction (unnormalised)
/// n x (sin b e_r,i - cos b e_z).
template <typename T>
inline Vec3<T> constraint_line_direction(const Vec3<T>& n, std::size_t i, T b_rad) {
  const T sb = std::sin(b_rad);
  const Vec3<T> nn(sb * leg_cos<T>(i), sb * leg_sin<T>(i), -std::cos(b_rad));
  return cross(n, nn);
}

/// The constraint measure at task x with leg angles b (file comment).
template <typename T>
inline T constraint_measure(const Geometry<T>& g, const Task<T>& x, const Vec3<T>& b_rad) {
  const Vec3<T> n = mid_plane_normal(x);
  Vec3<T> p[3];
  Vec3<T> d[3];
  for (std::size_t i = 0; i < kNumLegs; ++i) {
    p[i] = spherical_centre(g, i, b_rad[i]);
    const Vec3<T> di = constraint_line_direction(n, i, b_rad[i]);
    // A direction below 16 eps of the unit normal means the leg's revolute planes coincide.
    d[i] = norm(di) > T(16) * eps<T>() ? di : Vec3<T>();
  }
  return planar_line_concurrency(n, n * (T(0.5) * x.s_m), p, d);
}

/// The monitors at task x from its IK solution, checked against `lim`.
template <typename T>
inline Monitors<T> evaluate_monitors(const Geometry<T>& g, const Limits<T>& lim, const Task<T>& x,
                                     const IkSolution<T>& sol) {
  Monitors<T> mo;
  mo.min_leg_margin = sol.margin[0];
  mo.min_crank_gain = std::abs(sol.dq_db_m_per_rad[0]) / g.crank_radius_m;
  for (std::size_t i = 1; i < kNumLegs; ++i) {
    if (sol.margin[i] < mo.min_leg_margin) {
      mo.min_leg_margin = sol.margin[i];
      mo.margin_leg = static_cast<std::uint8_t>(i);
    }
    const T gain = std::abs(sol.dq_db_m_per_rad[i]) / g.crank_radius_m;
    if (gain < mo.min_crank_gain) {
      mo.min_crank_gain = gain;
      mo.crank_leg = static_cast<std::uint8_t>(i);
    }
  }
  mo.constraint_measure = constraint_measure(g, x, sol.b_rad);
  if (!(mo.min_leg_margin >= lim.min_leg_margin)) {
    mo.first_violation = Status::kLegUnreachable;
  } else if (!(mo.min_crank_gain >= lim.min_crank_gain)) {
    mo.first_violation = Status::kCrankSingular;
  } else if (!(mo.constraint_measure >= lim.min_constraint_measure)) {
    mo.first_violation = Status::kConstraintSingular;
  }
  return mo;
}

/// kOk when x is finite and inside the configured bend and thrust range, else kOutOfRange.
template <typename T>
inline Status check_task_range(const Limits<T>& lim, const Task<T>& x) {
  if (!is_finite(x) || !(bend_rad(x) <= lim.max_bend_rad) || !(x.s_m >= lim.min_thrust_m) ||
      !(x.s_m <= lim.max_thrust_m)) {
    return Status::kOutOfRange;
  }
  return Status::kOk;
}

/// The IK the firmware runs on a command: range check, IK, monitors. Returns the first failure
/// (range, IK, then monitors in their order). `out` is written only on kOk; `monitors`, if given,
/// is written whenever the IK itself succeeded (also when a monitor tripped).
template <typename T>
inline Status inverse_kinematics_checked(const Geometry<T>& g, const Limits<T>& lim,
                                         const Task<T>& x, IkSolution<T>& out,
                                         Monitors<T>* monitors = nullptr) {
  Status st = check_task_range(lim, x);
  if (st != Status::kOk) {
    return st;
  }
  IkSolution<T> sol;
  st = inverse_kinematics(g, x, sol);
  if (st != Status::kOk) {
    return st;
  }
  const Monitors<T> mo = evaluate_monitors(g, lim, x, sol);
  if (monitors != nullptr) {
    *monitors = mo;
  }
  if (mo.first_violation != Status::kOk) {
    return mo.first_violation;
  }
  out = sol;
  return Status::kOk;
}

}  // namespace laprob::wrist
