#pragma once
/// @file
/// Task coordinates and the platform pose they define (design.md sect. 4).
///
/// Task x = (w_x, w_y, s): w = (w_x, w_y, 0) is the rotation vector of the platform tilt (zero
/// torsion), the bend is theta = |w|, the thrust s is the distance from the base centre to the
/// platform centre. The mid-plane is `n . y = s/2` with
/// `n = (sig w_y, -sig w_x, cos(theta/2))`, `sig = sin(theta/2)/theta` (-> 1/2 at theta = 0);
/// the platform is the base mirrored in it: `R = (I - 2 n n^T) diag(1,1,-1)` (the rotation by w),
/// `p = s n`, tool axis `z_p = R e_z = 2 n_z n - e_z`, tip `T = s n + L_t z_p`.
/// Everything is smooth through theta = 0 (no Euler angles, no division by theta).

#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/mat3.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// Task coordinates of the wrist.
template <typename T>
struct Task {
  T wx_rad = T(0);  ///< x component of the tilt rotation vector w
  T wy_rad = T(0);  ///< y component of the tilt rotation vector w
  T s_m = T(0);     ///< thrust: base centre to platform centre
};

/// Task from bend theta, bend azimuth psi (the direction the tool leans towards, measured from
/// e_x about e_z: z_p = (sin(theta) cos(psi), sin(theta) sin(psi), cos(theta))) and thrust s.
template <typename T>
inline Task<T> task_from_bend(T theta_rad, T azimuth_rad, T s_m) {
  Task<T> x;
  x.wx_rad = -theta_rad * std::sin(azimuth_rad);
  x.wy_rad = theta_rad * std::cos(azimuth_rad);
  x.s_m = s_m;
  return x;
}

/// Bend theta = |w|.
template <typename T>
inline T bend_rad(const Task<T>& x) {
  return std::hypot(x.wx_rad, x.wy_rad);
}

/// Bend azimuth psi (inverse of task_from_bend's); 0 at zero bend.
template <typename T>
inline T bend_azimuth_rad(const Task<T>& x) {
  return std::atan2(-x.wx_rad, x.wy_rad);
}

/// True when every coordinate is finite.
template <typename T>
inline bool is_finite(const Task<T>& x) {
  return std::isfinite(x.wx_rad) && std::isfinite(x.wy_rad) && std::isfinite(x.s_m);
}

/// The mid-plane normal n and its partial derivatives with respect to w_x and w_y
/// (n does not depend on s).
template <typename T>
struct MidPlane {
  Vec3<T> n;       ///< unit normal, n_z = cos(theta/2) > 0 for theta < pi
  Vec3<T> dn_dwx;  ///< dn/dw_x, per radian
  Vec3<T> dn_dwy;  ///< dn/dw_y, per radian
};

/// The mid-plane normal n(w).
template <typename T>
inline Vec3<T> mid_plane_normal(const Task<T>& x) {
  const T theta = bend_rad(x);
  const T sig = T(0.5) * sin_over_x(T(0.5) * theta);
  return Vec3<T>(sig * x.wy_rad, -sig * x.wx_rad, std::cos(T(0.5) * theta));
}

/// n(w) and its derivatives. With sig(theta) = sin(theta/2)/theta and
/// g(theta) = sig'(theta)/theta (both smooth; g(0) = -1/24):
/// `dn/dw_x = (g w_x w_y, -sig - g w_x^2, -sig w_x / 2)`,
/// `dn/dw_y = (sig + g w_y^2, -g w_x w_y, -sig w_y / 2)`.
template <typename T>
inline MidPlane<T> mid_plane(const Task<T>& x) {
  const T theta = bend_rad(x);
  const T half = T(0.5) * theta;
  const T sig = T(0.5) * sin_over_x(half);
  const T gg = sinc_derivative_over_x(half) / T(8);
  const T wx = x.wx_rad;
  const T wy = x.wy_rad;
  MidPlane<T> mp;
  mp.n = Vec3<T>(sig * wy, -sig * wx, std::cos(half));
  mp.dn_dwx = Vec3<T>(gg * wx * wy, -sig - gg * wx * wx, -T(0.5) * sig * wx);
  mp.dn_dwy = Vec3<T>(sig + gg * wy * wy, -gg * wx * wy, -T(0.5) * sig * wy);
  return mp;
}

/// Task coordinates from a mid-plane normal (any length, n_z > 0 required) and the thrust:
/// theta = 2 atan2(|n_xy|, n_z), w = (theta / sin(theta/2)) (-n_y, n_x). Returns false, leaving
/// `x` untouched, when n is not finite, zero or has n_z <= 0 (bend >= 180 deg).
template <typename T>
inline bool task_from_normal(const Vec3<T>& n_any, T s_m, Task<T>& x) {
  const T len = norm(n_any);
  if (!all_finite(n_any) || !std::isfinite(s_m) || !(len > T(0))) {
    return false;
  }
  const Vec3<T> n = n_any * (T(1) / len);
  if (!(n.z() > T(0))) {
    return false;
  }
  const T r = std::hypot(n.x(), n.y());
  const T theta = T(2) * std::atan2(r, n.z());
  const T inv_sig = T(2) / sin_over_x(T(0.5) * theta);
  x.wx_rad = -inv_sig * n.y();
  x.wy_rad = inv_sig * n.x();
  x.s_m = s_m;
  return true;
}

/// The platform pose in the base frame.
template <typename T>
struct PlatformPose {
  Vec3<T> n;      ///< mid-plane unit normal
  Mat3<T> R;      ///< platform orientation, (I - 2 n n^T) diag(1,1,-1) = rotation by w
  Vec3<T> p_m;    ///< platform centre s n
  Vec3<T> z_p;    ///< tool axis R e_z = 2 n_z n - e_z
  Vec3<T> tip_m;  ///< tool tip s n + L_t z_p
};

/// The mirror (Householder) matrix I - 2 n n^T.
template <typename T>
inline Mat3<T> mirror_matrix(const Vec3<T>& n) {
  Mat3<T> m = Mat3<T>::identity();
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      m.m[r][c] -= T(2) * n[r] * n[c];
    }
  }
  return m;
}

/// Mirror image of point y in the mid-plane n . y = s/2: y - 2 (n . y - s/2) n.
template <typename T>
inline Vec3<T> mirror_point(const Vec3<T>& n, T s_m, const Vec3<T>& y) {
  return y - n * (T(2) * (dot(n, y) - T(0.5) * s_m));
}

/// Tool axis z_p = 2 n_z n - e_z.
template <typename T>
inline Vec3<T> tool_axis(const Vec3<T>& n) {
  Vec3<T> z = n * (T(2) * n.z());
  z[2] -= T(1);
  return z;
}

/// The platform pose for task x.
template <typename T>
inline PlatformPose<T> platform_pose(const Geometry<T>& g, const Task<T>& x) {
  PlatformPose<T> pp;
  pp.n = mid_plane_normal(x);
  pp.R = mirror_matrix(pp.n) * Mat3<T>::diagonal(Vec3<T>(T(1), T(1), T(-1)));
  pp.p_m = pp.n * x.s_m;
  pp.z_p = tool_axis(pp.n);
  pp.tip_m = pp.p_m + pp.z_p * g.tool_length_m;
  return pp;
}

/// Tool tip position T(x) = s n + L_t z_p.
template <typename T>
inline Vec3<T> tip_position(const Geometry<T>& g, const Task<T>& x) {
  const Vec3<T> n = mid_plane_normal(x);
  return n * x.s_m + tool_axis(n) * g.tool_length_m;
}

/// Tip Jacobian J_tx = dT/dx (columns w_x, w_y, s; units m/rad, m/rad, 1):
/// `dT/dw_j = s dn_j + 2 L_t (dn_z,j n + n_z dn_j)`, `dT/ds = n`.
template <typename T>
inline Mat3<T> tip_task_jacobian(const Geometry<T>& g, const Task<T>& x) {
  const MidPlane<T> mp = mid_plane(x);
  const T lt2 = T(2) * g.tool_length_m;
  const Vec3<T> cx = mp.dn_dwx * (x.s_m + lt2 * mp.n.z()) + mp.n * (lt2 * mp.dn_dwx.z());
  const Vec3<T> cy = mp.dn_dwy * (x.s_m + lt2 * mp.n.z()) + mp.n * (lt2 * mp.dn_dwy.z());
  return Mat3<T>::from_cols(cx, cy, mp.n);
}

}  // namespace laprob::wrist
