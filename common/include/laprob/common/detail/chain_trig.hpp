#pragma once
/// @file
/// Internal: the stages of rcm::tip_to_joints hand each other the sines and cosines of the joints
/// they return, so that each is evaluated once per cycle: the virtual-instrument IK gives those of
/// phi, psi and gamma (the end-effector pose is built from them), the iiwa solve those of its seven
/// joints (the RCM error is the forward kinematics of the mount point and shaft axis with them).
///
/// They are the sines and cosines of the returned joints: where a stage computes a joint as
/// atan2(y, x), it hands on (y, x) / |(y, x)|, the sine and cosine of that joint to rounding (a few
/// ulp, like laprob::detail::fast_sincos); where it does not, it evaluates fast_sincos of the
/// returned value. tests/common/test_rcm_chain.cpp checks both against libm's sin and cos of the
/// returned joints. Not part of the public API.

#include <Eigen/Geometry>
#include <array>

#include "laprob/common/detail/fast_math.hpp"
#include "laprob/common/iiwa7.hpp"
#include "laprob/common/vlri.hpp"

namespace laprob::vlri::detail {

/// Sines and cosines of phi, psi and gamma of a virtual-instrument solution.
struct ShaftTrig {
  double sin_phi = 0.0, cos_phi = 1.0;
  double sin_psi = 0.0, cos_psi = 1.0;
  double sin_gamma = 0.0, cos_gamma = 1.0;
};

/// vlri::inverse_kinematics (same results, same statuses) that also returns the sines and
/// cosines of phi, psi and gamma of `out` (only with kOk). `previous` may be null.
Status inverse_kinematics(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip, const Joints* previous,
                          Joints& out, ShaftTrig& trig);

/// vlri::end_effector_pose from rho and the sines and cosines of phi, psi and gamma.
LAPROB_ALWAYS_INLINE Eigen::Isometry3d end_effector_pose(const Config& cfg, double rho_m, const ShaftTrig& trig) {
  const double sf = trig.sin_phi, cf = trig.cos_phi, sp = trig.sin_psi, cp = trig.cos_psi;
  const double cg = trig.cos_gamma, sg = trig.sin_gamma;
  // 0_4R = 0_3R RotZ(gamma); z4 = z3 = u, the shaft direction rho_vec / |rho_vec|. The columns of
  // 0_3R: (sf sp, cp, cf sp), (-cf, 0, sf), u = (sf cp, -sp, cf cp).
  const double k = -(cfg.shaft_length_m - rho_m);
  Eigen::Isometry3d t;
  double* m = t.matrix().data();  // column-major 4x4
  m[0] = cg * (sf * sp) + sg * -cf;
  m[1] = cg * cp;
  m[2] = cg * (cf * sp) + sg * sf;
  m[3] = 0.0;
  m[4] = cg * -cf - sg * (sf * sp);
  m[5] = -(sg * cp);
  m[6] = cg * sf - sg * (cf * sp);
  m[7] = 0.0;
  m[8] = sf * cp;
  m[9] = -sp;
  m[10] = cf * cp;
  m[11] = 0.0;
  m[12] = k * m[8];
  m[13] = k * m[9];
  m[14] = k * m[10];
  m[15] = 1.0;
  return t;
}

}  // namespace laprob::vlri::detail

namespace laprob::iiwa7::detail {

/// Sines and cosines of the seven joints.
struct JointTrig {
  std::array<double, kNumJoints> s, c;  // sine, cosine of joint i + 1
};

/// fast_sincos of each joint.
JointTrig joint_trig(const Joints& q_rad) noexcept;

/// iiwa7::solve (same results, same statuses) that also returns the sines and cosines of the
/// returned joints (only with kOk).
SolveResult solve(const Config& config, const Eigen::Isometry3d& flange_pose, const SolveOptions& options,
                  JointTrig& trig) noexcept;

/// The flange pose (iiwa7::forward_kinematics) from the sines and cosines of the joints.
Eigen::Isometry3d forward_kinematics(const Config& config, const JointTrig& trig) noexcept;

/// Forward kinematics of a point and a direction given in the flange frame: T(q) p and R(q) w in
/// the base frame, transformed joint by joint through the DH transforms of iiwa7.hpp (what
/// forward_kinematics(config, trig) applied to them gives, without forming the flange pose).
LAPROB_ALWAYS_INLINE void flange_to_base(const Config& config, const JointTrig& trig, const Eigen::Vector3d& point_flange,
                                         const Eigen::Vector3d& direction_flange, Eigen::Vector3d& point_base,
                                         Eigen::Vector3d& direction_base) noexcept {
  using ::laprob::detail::V2d;
  // d_i of the DH table; d_i = 0 for the even joints (A2, A4, A6).
  const std::array<double, kNumJoints> d = {config.d_bs_m, 0.0, config.d_se_m, 0.0, config.d_ew_m, 0.0, config.d_wf_m};
  // sin(alpha_i) of the DH table (alpha_i = -+pi/2 but alpha_7 = 0).
  constexpr std::array<double, kNumJoints> kSinAlpha = {-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 0.0};
  // Lanes: (point, direction).
  V2d x = {point_flange.x(), direction_flange.x()};
  V2d y = {point_flange.y(), direction_flange.y()};
  V2d z = {point_flange.z(), direction_flange.z()};
  // From frame 7 down to the base: v_{i-1} = RotZ(q_i) (TransZ(d_i) (RotX(alpha_i) v_i)), with
  // RotX(+-pi/2) (x, y, z) = (x, -+z, +-y) and alpha_7 = 0; the direction is not translated.
  for (int i = kNumJoints - 1; i >= 0; --i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    if (kSinAlpha[ui] > 0.0) {
      const V2d t = y;
      y = -z;
      z = t;
    } else if (kSinAlpha[ui] < 0.0) {
      const V2d t = y;
      y = z;
      z = -t;
    }
    z += V2d{d[ui], 0.0};
    const double s = trig.s[ui], c = trig.c[ui];
    const V2d xr = c * x - s * y;
    y = s * x + c * y;
    x = xr;
  }
  point_base = Eigen::Vector3d(x[0], y[0], z[0]);
  direction_base = Eigen::Vector3d(x[1], y[1], z[1]);
}

}  // namespace laprob::iiwa7::detail
