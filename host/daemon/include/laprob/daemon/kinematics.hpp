#pragma once
/// @file The daemon's estimates from measured joints: the tip pose (arm FK + the exact wrist), the
/// VLRI shaft joints of a measured end effector, and the tip wrench from external joint torques.
#include <Eigen/Geometry>

#include "laprob/common/arms/mechanism.hpp"
#include "laprob/common/exact_instrument.hpp"
#include "laprob/common/iiwa7.hpp"
#include "laprob/common/rcm_chain.hpp"
#include "laprob/common/vlri.hpp"

namespace laprob::daemon {

/// The tip frame G in the instrument's mount frame (ee) for wrist task x. The chain ee -> {4} is a
/// translation by L along the shaft, {4} -> G the wrist: independent of the shaft joints.
Eigen::Isometry3d ee_to_tip(const exact::Config& cfg, const wrist::Task<double>& x);

/// The shaft joints (phi, psi, rho, gamma; alpha = beta = 0) whose end effector (eqs. 14-16) is
/// nearest `T_trocar_ee`: u = z_ee, o4 = p_ee + L u, rho = o4 . u, gamma from 0_3R^T R_ee.
/// Exact when the shaft passes through the trocar point (zero RCM error).
vlri::Joints shaft_from_ee(const Eigen::Isometry3d& T_trocar_ee, double shaft_length_m);

/// Geometric Jacobian (v; omega) of the tip point in the base frame, by central differences of
/// the arm's forward kinematics (7 x 2 FK evaluations, step 1e-6 rad).
Eigen::Matrix<double, 6, 7> arm_tip_jacobian(const rcm::Config& cfg, const Eigen::Isometry3d& T_ee_tip,
                                             const iiwa7::Joints& q);

/// The tip wrench (force N, torque N m, trocar frame, at the tip) that explains the external joint
/// torques: tau_ext = J^T w, solved in the damped least-squares sense,
/// w = (J J^T + lambda I)^-1 J tau_ext (7 equations, 6 unknowns; lambda keeps it bounded near
/// singular arm poses). It sees every external force on the instrument, the trocar's included.
Eigen::Matrix<double, 6, 1> tip_wrench_from_joint_torques(const rcm::Config& cfg, const Eigen::Isometry3d& T_ee_tip,
                                                          const iiwa7::Joints& q, const iiwa7::Joints& tau_ext_Nm,
                                                          double damping);

/// The same through the driving mechanism (issue 9; the core's): its flange FK, tool mount and
/// trocar registration; 7 joint slots (the FRI arm's torques), a 6-axis arm's 7th column 0.
Eigen::Matrix<double, 6, 7> arm_tip_jacobian(const arms::Mechanism& mechanism, const Eigen::Isometry3d& T_ee_tip,
                                             const iiwa7::Joints& q);
Eigen::Matrix<double, 6, 1> tip_wrench_from_joint_torques(const arms::Mechanism& mechanism,
                                                          const Eigen::Isometry3d& T_ee_tip, const iiwa7::Joints& q,
                                                          const iiwa7::Joints& tau_ext_Nm, double damping);

}  // namespace laprob::daemon
