#include "laprob/daemon/kinematics.hpp"

#include <cmath>

namespace laprob::daemon {

Eigen::Isometry3d ee_to_tip(const exact::Config& cfg, const wrist::Task<double>& x) {
  exact::Joints q;
  q.rho_m = 0.1;  // any shaft pose: the chain from the mount frame on does not depend on it
  q.wx_rad = x.wx_rad;
  q.wy_rad = x.wy_rad;
  q.s_m = x.s_m;
  return exact::end_effector_pose(cfg, q).inverse() * exact::forward_kinematics(cfg, q);
}

vlri::Joints shaft_from_ee(const Eigen::Isometry3d& T_trocar_ee, double shaft_length_m) {
  const Eigen::Vector3d u = T_trocar_ee.linear().col(2);
  const Eigen::Vector3d o4 = T_trocar_ee.translation() + shaft_length_m * u;
  vlri::Joints q;
  q.rho_m = o4.dot(u);
  q.phi_rad = std::atan2(u.x(), u.z());
  q.psi_rad = std::atan2(-u.y(), std::hypot(u.x(), u.z()));
  const Eigen::Matrix3d R34 = vlri::rotation_0_3(q.phi_rad, q.psi_rad).transpose() * T_trocar_ee.linear();
  q.gamma_rad = std::atan2(R34(1, 0), R34(0, 0));
  return q;
}

namespace {

// Central differences of a flange FK (7 x 2 evaluations, step 1e-6 rad).
template <class FlangeFk>
Eigen::Matrix<double, 6, 7> tip_jacobian(const FlangeFk& fk, const Eigen::Isometry3d& T_flange_tip,
                                         const iiwa7::Joints& q) {
  constexpr double h = 1e-6;
  Eigen::Matrix<double, 6, 7> J;
  for (int i = 0; i < 7; ++i) {
    iiwa7::Joints qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Isometry3d Tp = fk(qp) * T_flange_tip;
    const Eigen::Isometry3d Tm = fk(qm) * T_flange_tip;
    J.block<3, 1>(0, i) = (Tp.translation() - Tm.translation()) / (2 * h);
    const Eigen::AngleAxisd d(Tp.linear() * Tm.linear().transpose());
    J.block<3, 1>(3, i) = d.axis() * d.angle() / (2 * h);
  }
  return J;
}

Eigen::Matrix<double, 6, 1> wrench_from(const Eigen::Matrix<double, 6, 7>& J, const Eigen::Isometry3d& T_base_trocar,
                                        const iiwa7::Joints& tau_ext_Nm, double damping) {
  const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + damping * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, 6, 1> w_base = A.ldlt().solve(J * tau_ext_Nm);
  // Into the trocar frame.
  const Eigen::Matrix3d R = T_base_trocar.linear().transpose();
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = R * w_base.head<3>();
  w.tail<3>() = R * w_base.tail<3>();
  return w;
}

}  // namespace

Eigen::Matrix<double, 6, 7> arm_tip_jacobian(const rcm::Config& cfg, const Eigen::Isometry3d& T_ee_tip,
                                             const iiwa7::Joints& q) {
  return tip_jacobian([&](const iiwa7::Joints& x) { return iiwa7::forward_kinematics(cfg.arm, x); },
                      cfg.T_flange_ee * T_ee_tip, q);
}

Eigen::Matrix<double, 6, 1> tip_wrench_from_joint_torques(const rcm::Config& cfg, const Eigen::Isometry3d& T_ee_tip,
                                                          const iiwa7::Joints& q, const iiwa7::Joints& tau_ext_Nm,
                                                          double damping) {
  return wrench_from(arm_tip_jacobian(cfg, T_ee_tip, q), cfg.T_base_trocar, tau_ext_Nm, damping);
}

Eigen::Matrix<double, 6, 7> arm_tip_jacobian(const arms::Mechanism& mechanism, const Eigen::Isometry3d& T_ee_tip,
                                             const iiwa7::Joints& q) {
  // A 6-axis arm: the 7th slot moves nothing (its column is 0).
  return tip_jacobian([&](const iiwa7::Joints& x) { return mechanism.flange_pose(arms::Joints(x.head(mechanism.joint_count()))); },
                      mechanism.mount().T_flange_ee * T_ee_tip, q);
}

Eigen::Matrix<double, 6, 1> tip_wrench_from_joint_torques(const arms::Mechanism& mechanism,
                                                          const Eigen::Isometry3d& T_ee_tip, const iiwa7::Joints& q,
                                                          const iiwa7::Joints& tau_ext_Nm, double damping) {
  return wrench_from(arm_tip_jacobian(mechanism, T_ee_tip, q), mechanism.mount().T_base_trocar, tau_ext_Nm, damping);
}

}  // namespace laprob::daemon
