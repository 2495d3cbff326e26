#pragma once
/// @file
/// The wrist's dimensions (design.md sect. 4) and the fixed leg layout.
///
/// Base frame: origin at the base centre, e_z along the shaft towards the platform. Leg i
/// (i = 0, 1, 2 here; legs 1..3 in design.md) sits at azimuth 90, 210, 330 deg with radial unit
/// vector e_r,i and tangential unit vector e_t,i. Its base revolute has axis u_i = e_t,i through
/// A_i = r_b e_r,i, so v_i = u_i x e_z = e_r,i, and the link's spherical centre is
/// `S_i = A_i + l (cos(b_i) e_r,i + sin(b_i) e_z)`. The platform is the base's mirror image in
/// the mid-plane.
///
/// The defaults are the proposed parameter set of design.md (a proposal: the firmware and host
/// load the real values from configuration).

#include <cstddef>
#include <cstdint>

#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Number of legs (and motors).
constexpr std::size_t kNumLegs = 3;

/// Dimensions of the 3-RSR / 3-PRR wrist. All lengths in metres, angles in radians.
template <typename T>
struct Geometry {
  T link_m = T(6e-3);            ///< l: base revolute to spherical centre (= spherical centre to
                                 ///< platform revolute, mirror image)
  T base_radius_m = T(0.9e-3);   ///< r_b: distance of the base revolute axes from the shaft axis
  std::int8_t branch = -1;       ///< leg IK branch: b = atan2(c, a) + branch * acos(k / hypot(a, c));
                                 ///< -1 gives home b ~ 33 deg. Any negative value means -1, else +1
  T crank_radius_m = T(4e-3);    ///< a_c: crank pin radius about the base revolute axis
  T crank_phase_rad = T(-0.61086523819801535);  ///< delta: crank pin angle g = b + delta (-35 deg)
  T slider_offset_m = T(4e-3);   ///< e: offset of the motor's slider line along v_i from the axis
  T rod_length_m = T(0.2);       ///< L_r: connecting rod, crank pin to slider
  T tool_length_m = T(6e-3);     ///< L_t: platform centre to tool tip along the tool axis z_p
  T home_thrust_m = T(6.45e-3);  ///< thrust s at the home pose (w = 0): mid of the scanned
                                 ///< 5.7..7.2 mm range; the motors' home positions follow from it
};

/// The sign applied to the acos term of the leg IK: -1 or +1.
template <typename T>
constexpr T branch_sign(const Geometry<T>& g) {
  return g.branch < 0 ? T(-1) : T(1);
}

/// cos of leg i's azimuth (90, 210, 330 deg).
template <typename T>
constexpr T leg_cos(std::size_t i) {
  return i == 0 ? T(0) : (i == 1 ? T(-0.86602540378443865) : T(0.86602540378443865));
}

/// sin of leg i's azimuth (90, 210, 330 deg).
template <typename T>
constexpr T leg_sin(std::size_t i) {
  return i == 0 ? T(1) : T(-0.5);
}

/// Leg i's azimuth, radians (pi/2, 7pi/6, 11pi/6).
template <typename T>
constexpr T leg_azimuth_rad(std::size_t i) {
  return i == 0 ? kPi<T> / T(2) : (i == 1 ? T(7) * kPi<T> / T(6) : T(11) * kPi<T> / T(6));
}

/// Radial unit vector e_r,i (= v_i = u_i x e_z).
template <typename T>
constexpr Vec3<T> leg_radial(std::size_t i) {
  return Vec3<T>(leg_cos<T>(i), leg_sin<T>(i), T(0));
}

/// Tangential unit vector e_t,i (= u_i, the base revolute axis).
template <typename T>
constexpr Vec3<T> leg_tangential(std::size_t i) {
  return Vec3<T>(-leg_sin<T>(i), leg_cos<T>(i), T(0));
}

/// The shaft axis e_z.
template <typename T>
constexpr Vec3<T> unit_z() {
  return Vec3<T>(T(0), T(0), T(1));
}

/// Base revolute point A_i = r_b e_r,i.
template <typename T>
constexpr Vec3<T> base_joint(const Geometry<T>& g, std::size_t i) {
  return leg_radial<T>(i) * g.base_radius_m;
}

/// Spherical centre S_i(b) = A_i + l (cos b e_r,i + sin b e_z).
template <typename T>
inline Vec3<T> spherical_centre(const Geometry<T>& g, std::size_t i, T b_rad) {
  const T r = g.base_radius_m + g.link_m * std::cos(b_rad);
  return Vec3<T>(r * leg_cos<T>(i), r * leg_sin<T>(i), g.link_m * std::sin(b_rad));
}

/// dS_i/db = l (-sin b e_r,i + cos b e_z).
template <typename T>
inline Vec3<T> spherical_centre_db(const Geometry<T>& g, std::size_t i, T b_rad) {
  const T r = -g.link_m * std::sin(b_rad);
  return Vec3<T>(r * leg_cos<T>(i), r * leg_sin<T>(i), g.link_m * std::cos(b_rad));
}

}  // namespace laprob::wrist
