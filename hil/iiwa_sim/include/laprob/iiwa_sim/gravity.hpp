#pragma once
/// @file
/// Static joint torques of the iiwa 7 R800 under gravity, with a payload at the flange.
///
/// Kinematics: the joint frames of the public URDF (iiwa_stack `iiwa_description/urdf/iiwa7.xacro`),
/// whose joint angles are the DH angles of iiwa7.hpp. Link masses and centres of mass are that
/// URDF's (it reuses the iiwa 14 estimates: 4, 4, 3, 2.7, 1.7, 1.8, 0.3 kg for links 1..7, 17.5 kg
/// in all, where KUKA gives ~22 kg for the moving links of the real R800; the torques are
/// therefore approximations of the real arm's, good to perhaps 20 %). The base is vertical
/// (gravity along -z of the base frame).
///
/// torque_Nm(q) is the torque each drive must apply to hold q static, tau = dV/dq, V the potential
/// energy (positive tau turns the joint positively about its axis).

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "laprob/common/iiwa7.hpp"

namespace laprob::iiwa_sim {

/// One rigid link: mass and centre of mass in its own (URDF) frame.
struct LinkInertia {
  double mass_kg = 0.0;                                  ///< mass
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();       ///< centre of mass, link frame
};

/// The payload at the flange (instrument, wrist, adapter).
struct Payload {
  double mass_kg = 1.0;  ///< default: a laparoscopic wrist + instrument (proposal; configure it)
  Eigen::Vector3d com_flange_m{0.0, 0.0, 0.10};  ///< centre of mass in the flange frame
};

/// Masses and geometry of the gravity model.
struct GravityConfig {
  /// Links 1..7 (iiwa7.xacro inertials).
  std::array<LinkInertia, 7> links = {{
      {4.0, {0.0, -0.03, 0.12}},
      {4.0, {0.0003, 0.059, 0.042}},
      {3.0, {0.0, 0.03, 0.13}},
      {2.7, {0.0, 0.067, 0.034}},
      {1.7, {0.0001, 0.021, 0.076}},
      {1.8, {0.0, 0.0006, 0.0004}},
      {0.3, {0.0, 0.0, 0.02}},
  }};
  Payload payload;                 ///< at the flange
  double gravity_m_s2 = 9.80665;   ///< standard gravity, along -z of the base
};

/// Poses of the URDF joint frames (joint i's frame = link i's frame) and the flange.
struct LinkFrames {
  std::array<Eigen::Isometry3d, 7> link;  ///< base -> link i (i = 0..6 for joints 1..7)
  Eigen::Isometry3d flange;               ///< base -> flange (link 7 + 0.045 m along z)
};

/// Frames of the URDF chain at q_rad.
LinkFrames link_frames(const iiwa7::Joints& q_rad) noexcept;

/// Potential energy of the links and payload, J (zero at base height).
double potential_energy_J(const GravityConfig& config, const iiwa7::Joints& q_rad) noexcept;

/// Holding torques, Nm (see file comment).
iiwa7::Joints gravity_torque_Nm(const GravityConfig& config, const iiwa7::Joints& q_rad) noexcept;

}  // namespace laprob::iiwa_sim
