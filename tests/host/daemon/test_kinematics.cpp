// The daemon's estimates: measured tip = exact FK, shaft joints from the end effector, the tip
// wrench from joint torques.
#include <gtest/gtest.h>

#include "laprob/daemon/kinematics.hpp"
#include "rig.hpp"

namespace laprob::daemon::test {
namespace {

TEST(DaemonKinematics, MeasuredTipChainEqualsExactForwardKinematics) {
  const Config cfg = sim_config();
  const exact::Config& ec = cfg.instrument.exact;
  exact::Joints q;
  q.phi_rad = 0.2;
  q.psi_rad = -0.15;
  q.rho_m = 0.12;
  q.gamma_rad = 0.7;
  q.wx_rad = 0.3;
  q.wy_rad = -0.2;
  q.s_m = 6.45e-3;
  const Eigen::Isometry3d ee = exact::end_effector_pose(ec, q);
  const Eigen::Isometry3d tip = ee * ee_to_tip(ec, exact::task(q));
  const Eigen::Isometry3d ref = exact::forward_kinematics(ec, q);
  EXPECT_LT((tip.translation() - ref.translation()).norm(), 1e-12);
  EXPECT_LT((tip.linear() - ref.linear()).norm(), 1e-12);
  const vlri::Joints s = shaft_from_ee(ee, ec.shaft_length_m);
  EXPECT_NEAR(s.phi_rad, q.phi_rad, 1e-12);
  EXPECT_NEAR(s.psi_rad, q.psi_rad, 1e-12);
  EXPECT_NEAR(s.rho_m, q.rho_m, 1e-12);
  EXPECT_NEAR(s.gamma_rad, q.gamma_rad, 1e-12);
}

TEST(DaemonKinematics, TipWrenchFromJointTorquesRecoversAnAppliedForce) {
  const Config cfg = sim_config();
  const iiwa7::Joints q = iiwa_sim::default_start_pose_rad();
  const Eigen::Isometry3d T_ee_tip = ee_to_tip(cfg.instrument.exact, {0.0, 0.0, 6.45e-3});
  const Eigen::Matrix<double, 6, 7> J = arm_tip_jacobian(cfg.rcm, T_ee_tip, q);
  Eigen::Matrix<double, 6, 1> w_base;
  w_base << 1.0, -2.0, 0.5, 0.0, 0.0, 0.0;  // 2.3 N at the tip, base frame
  const iiwa7::Joints tau = J.transpose() * w_base;
  const Eigen::Matrix<double, 6, 1> w = tip_wrench_from_joint_torques(cfg.rcm, T_ee_tip, q, tau, 1e-9);
  const Eigen::Vector3d f_trocar = cfg.rcm.T_base_trocar.linear().transpose() * w_base.head<3>();
  EXPECT_LT((w.head<3>() - f_trocar).norm(), 1e-4);
  EXPECT_LT(w.tail<3>().norm(), 1e-4);
}

}  // namespace
}  // namespace laprob::daemon::test
