#include "laprob/common/rcm_chain.hpp"

namespace laprob::rcm {

Eigen::Isometry3d default_trocar_registration() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0.55, 0.0, 0.20);
  t.linear() = Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d default_tool_mount() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0.0, 0.0, 0.03);
  return t;
}

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInstrumentRefused: return "instrument refused the target";
    case Status::kArmRefused: return "arm refused the flange pose";
  }
  return "unknown";
}

Eigen::Isometry3d flange_for(const Config& cfg, const Eigen::Isometry3d& T_trocar_ee) {
  return cfg.T_base_trocar * T_trocar_ee * cfg.T_flange_ee.inverse();
}

Eigen::Isometry3d ee_from_arm(const Config& cfg, const iiwa7::Joints& q) {
  return cfg.T_base_trocar.inverse() * iiwa7::forward_kinematics(cfg.arm, q) * cfg.T_flange_ee;
}

double rcm_error_m(const Config& cfg, const iiwa7::Joints& q) {
  // In the base frame: the shaft is the line through the mount point along the mount's z axis.
  const Eigen::Isometry3d ee = iiwa7::forward_kinematics(cfg.arm, q) * cfg.T_flange_ee;
  return (cfg.T_base_trocar.translation() - ee.translation()).cross(ee.linear().col(2)).norm();
}

Eigen::Isometry3d tip_from_joints(const Config& cfg, const iiwa7::Joints& q, double alpha_rad, double beta_rad) {
  Eigen::Isometry3d frame4 = ee_from_arm(cfg, q);
  frame4.translation() += cfg.instrument.shaft_length_m * frame4.linear().col(2);  // L along the shaft
  return frame4 * vlri::tip_in_frame4(cfg.instrument, alpha_rad, beta_rad);
}

Result tip_to_joints(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip,
                     const std::optional<Solution>& previous, const ArmPreference& preference,
                     Solution& out) {
  Result r;
  Solution s;
  const std::optional<vlri::Joints> prev_instrument =
      previous ? std::optional<vlri::Joints>(previous->instrument) : std::nullopt;
  r.instrument = vlri::inverse_kinematics(cfg.instrument, T_trocar_tip, prev_instrument, s.instrument);
  if (r.instrument != vlri::Status::kOk) {
    r.status = Status::kInstrumentRefused;
    return r;
  }
  s.T_trocar_ee = vlri::end_effector_pose(cfg.instrument, s.instrument);
  s.T_base_flange = flange_for(cfg, s.T_trocar_ee);
  iiwa7::SolveOptions options;
  if (previous) {
    options.gc = previous->arm.gc;
    options.previous_joints_rad = previous->arm.q_rad;
    options.previous_arm_angle_rad = previous->arm.arm_angle_rad;
  }
  options.preferred_arm_angle_rad = preference.arm_angle_rad;
  options.preferred_elbow_direction = preference.elbow_direction;
  options.max_arm_angle_step_rad = preference.max_arm_angle_step_rad;
  s.arm = iiwa7::solve(cfg.arm, s.T_base_flange, options);
  r.arm = s.arm.status;
  if (r.arm != iiwa7::Status::kOk) {
    r.status = Status::kArmRefused;
    return r;
  }
  s.rcm_error_m = rcm_error_m(cfg, s.arm.q_rad);
  out = s;
  return r;
}

}  // namespace laprob::rcm
