#pragma once
/// @file
/// Closed-form leg inverse kinematics (design.md sect. 4).
///
/// In the symmetric mode each spherical centre lies on the mid-plane: `n . S_i(b_i) = s/2`, i.e.
/// `a_i cos b + c sin b = k_i` with `a_i = l (n . e_r,i)`, `c = l n_z`,
/// `k_i = s/2 - r_b (n . e_r,i)`, solved by `b_i = atan2(c, a_i) + branch acos(k_i / h_i)`,
/// `h_i = hypot(a_i, c)`. The leg is reachable iff |k_i| <= h_i; its margin is `1 - |k_i|/h_i`
/// (1 far from the limit, 0 at the reach limit, negative beyond).

#include <cstddef>

#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// One leg's IK result.
template <typename T>
struct LegSolution {
  T b_rad = T(0);       ///< base revolute angle b_i (valid only when reachable)
  T margin = T(-1);     ///< 1 - |k_i| / hypot(a_i, c); < 0 means unreachable
  bool reachable = false;  ///< |k_i| <= hypot(a_i, c) and the inputs were finite
};

/// Leg constraint residual F_i(b) = n . S_i(b) - s/2 (metres; zero on the solution).
template <typename T>
inline T leg_constraint(const Geometry<T>& g, const Vec3<T>& n, T s_m, std::size_t i, T b_rad) {
  return dot(n, spherical_centre(g, i, b_rad)) - T(0.5) * s_m;
}

/// dF_i/db = n . dS_i/db (metres per radian). On the solution it equals
/// -branch * sqrt(h_i^2 - k_i^2), so it vanishes exactly at the reach limit.
template <typename T>
inline T leg_constraint_db(const Geometry<T>& g, const Vec3<T>& n, std::size_t i, T b_rad) {
  return dot(n, spherical_centre_db(g, i, b_rad));
}

/// Closed-form IK of leg i for mid-plane normal n (unit) and thrust s.
template <typename T>
inline LegSolution<T> solve_leg(const Geometry<T>& g, const Vec3<T>& n, T s_m, std::size_t i) {
  LegSolution<T> out;
  const T ner = dot(n, leg_radial<T>(i));
  const T a = g.link_m * ner;
  const T c = g.link_m * n.z();
  const T k = T(0.5) * s_m - g.base_radius_m * ner;
  const T h = std::hypot(a, c);
  if (!(h > T(0)) || !std::isfinite(h) || !std::isfinite(k)) {
    return out;
  }
  const T ratio = k / h;
  out.margin = T(1) - std::abs(ratio);
  out.reachable = out.margin >= T(0);
  out.b_rad = std::atan2(c, a) + branch_sign(g) * std::acos(clamp(ratio, T(-1), T(1)));
  return out;
}

}  // namespace laprob::wrist
