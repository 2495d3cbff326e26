#pragma once
/// @file
/// Slider-crank actuation of one leg (design.md sect. 4, an interpretation of the PRR chain).
///
/// In the leg's plane (coordinates along v_i = e_r,i and e_z, origin on the base revolute axis)
/// the crank pin sits at angle g = b + delta, radius a_c; the motor's slider runs along e_z on
/// the line at offset e along v_i; a rod of length L_r joins pin and slider, the slider below the
/// pin. With u = a_c cos g - e the slider height is `a_c sin g - sqrt(L_r^2 - u^2)` (design.md's q).
///
/// **Motor-position datum.** This model reports `q = a_c sin g + L_r - sqrt(L_r^2 - u^2)`, i.e.
/// design.md's q plus the constant L_r (the slider measured from the point L_r below the crank
/// axis), evaluated as `a_c sin g + u^2 / (L_r + sqrt(L_r^2 - u^2))`. The constant shift leaves
/// every derivative unchanged, but keeps q at millimetre magnitude, so a float q resolves ~1e-10 m
/// instead of the ~1.5e-8 m ulp of a ~0.2 m value. Stroke limits belong relative to the home
/// positions anyway (inverse_kinematics.hpp: home_motor_positions()).
///
/// `dq/db = a_c cos g - u a_c sin g / sqrt(L_r^2 - u^2)`. It vanishes at the dead centres, where
/// the crank is collinear with the rod (not perpendicular: perpendicular is where |dq/db| is
/// largest, ~ a_c).

#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/status.hpp"

namespace laprob::wrist {

/// Motor position of one leg and its derivative.
template <typename T>
struct CrankSolution {
  T q_m = T(0);              ///< motor position (datum: see the file comment)
  T dq_db_m_per_rad = T(0);  ///< dq/db
};

/// Actuation IK q(b) with dq/db. Returns kOutOfRange for a non-finite b, kCrankSingular when the
/// rod cannot reach the pin (|u| >= L_r); `out` is untouched on failure.
template <typename T>
inline Status motor_from_leg(const Geometry<T>& g, T b_rad, CrankSolution<T>& out) {
  if (!std::isfinite(b_rad)) {
    return Status::kOutOfRange;
  }
  const T ang = b_rad + g.crank_phase_rad;
  const T cg = std::cos(ang);
  const T sg = std::sin(ang);
  const T u = g.crank_radius_m * cg - g.slider_offset_m;
  const T rad = (g.rod_length_m - u) * (g.rod_length_m + u);
  if (!(rad > T(0))) {
    return Status::kCrankSingular;
  }
  const T root = std::sqrt(rad);
  out.q_m = g.crank_radius_m * sg + u * u / (g.rod_length_m + root);
  out.dq_db_m_per_rad = g.crank_radius_m * (cg - u * sg / root);
  return Status::kOk;
}

/// Actuation inverse b(q), closed form: `e cos g + Q sin g = K` with Q = q - L_r (the slider
/// height) and `K = (a_c^2 + e^2 + q^2 - 2 L_r q) / (2 a_c)`, so
/// `g = atan2(Q, e) +- acos(K / hypot(e, Q))`. Of the two roots (mirror crank configurations
/// about the line from the axis to the slider) the one whose b is nearest `b_prev_rad` (angle
/// wrapped) is returned, as `b_prev_rad` plus the wrapped difference, so b stays continuous.
/// Returns kOutOfRange for non-finite inputs, kCrankSingular when q is beyond a dead centre
/// (|K| > hypot(e, Q)) or no root has the slider below the pin; `b_rad` is untouched on failure.
template <typename T>
inline Status leg_from_motor(const Geometry<T>& g, T q_m, T b_prev_rad, T& b_rad) {
  if (!std::isfinite(q_m) || !std::isfinite(b_prev_rad)) {
    return Status::kOutOfRange;
  }
  const T ac = g.crank_radius_m;
  const T e = g.slider_offset_m;
  const T lr = g.rod_length_m;
  const T big_q = q_m - lr;
  const T k = (ac * ac + e * e + q_m * (q_m - T(2) * lr)) / (T(2) * ac);
  const T h = std::hypot(e, big_q);
  if (!(h > T(0))) {
    return Status::kCrankSingular;
  }
  const T ratio = k / h;
  if (!(std::abs(ratio) <= T(1))) {
    return Status::kCrankSingular;
  }
  const T phi = std::atan2(big_q, e);
  const T alpha = std::acos(ratio);
  const T g1 = phi + alpha;
  const T g2 = phi - alpha;
  // Both roots satisfy the rod-length equation; only those with the slider below the pin
  // (a_c sin g - Q = +sqrt(L_r^2 - u^2) > 0) belong to the modelled assembly.
  const bool ok1 = ac * std::sin(g1) - big_q > T(0);
  const bool ok2 = ac * std::sin(g2) - big_q > T(0);
  if (!ok1 && !ok2) {
    return Status::kCrankSingular;
  }
  const T d1 = wrap_angle(g1 - g.crank_phase_rad - b_prev_rad);
  const T d2 = wrap_angle(g2 - g.crank_phase_rad - b_prev_rad);
  const bool pick1 = ok1 && (!ok2 || std::abs(d1) <= std::abs(d2));
  b_rad = b_prev_rad + (pick1 ? d1 : d2);
  return Status::kOk;
}

/// dq/db alone (see motor_from_leg); 0 when the rod cannot reach the pin.
template <typename T>
inline T motor_gain(const Geometry<T>& g, T b_rad) {
  CrankSolution<T> c;
  return motor_from_leg(g, b_rad, c) == Status::kOk ? c.dq_db_m_per_rad : T(0);
}

}  // namespace laprob::wrist
