// The iiwa 7 R800 closed form behind the driving-mechanism interface.
#include <algorithm>
#include <cmath>

#include "laprob/common/arms/dh_chain.hpp"
#include "laprob/common/arms/examples.hpp"
#include "laprob/common/arms/iiwa7_closed_form.hpp"
#include "laprob/common/detail/chain_trig.hpp"

namespace laprob::arms {
namespace {

Status status_of(iiwa7::Status s) {
  switch (s) {
    case iiwa7::Status::kOk: return Status::kOk;
    case iiwa7::Status::kInvalidInput: return Status::kInvalidInput;
    case iiwa7::Status::kOutOfReach: return Status::kOutOfReach;
    case iiwa7::Status::kSingular: return Status::kSingular;
    case iiwa7::Status::kNoFeasibleArmAngle:
    case iiwa7::Status::kJointLimitViolated: return Status::kJointLimits;
    case iiwa7::Status::kDiscontinuous: return Status::kDiscontinuous;
  }
  return Status::kInvalidInput;
}

iiwa7::Joints to_iiwa(const Joints& q) {
  iiwa7::Joints j = iiwa7::Joints::Zero();
  for (int i = 0; i < std::min<int>(7, static_cast<int>(q.size())); ++i) j[i] = q[i];
  return j;
}

Joints from_iiwa(const iiwa7::Joints& q) {
  Joints j(7);
  for (int i = 0; i < 7; ++i) j[i] = q[i];
  return j;
}

// The closed form's geometry as a DH table (for the Jacobian), limits and speeds included.
Description table_of(const iiwa7::Config& c) {
  Description d = iiwa7_r800(Kind::kIiwa7ClosedForm);
  const double dd[7] = {c.d_bs_m, 0.0, c.d_se_m, 0.0, c.d_ew_m, 0.0, c.d_wf_m};
  for (std::size_t i = 0; i < 7; ++i) {
    d.joints[i].d_m = dd[i];
    d.joints[i].min = c.q_min_rad[static_cast<int>(i)];
    d.joints[i].max = c.q_max_rad[static_cast<int>(i)];
    d.joints[i].max_speed = c.qd_max_rad_s[static_cast<int>(i)];
  }
  d.limit_margin_rad = c.limit_margin_rad;
  return d;
}

}  // namespace

std::optional<Iiwa7ClosedForm> Iiwa7ClosedForm::create(const Description& d, const Mount& mount,
                                                       DescriptionCheck& check) noexcept {
  check = validate(d);
  if (!check.ok()) return std::nullopt;
  if (d.kind != Kind::kIiwa7ClosedForm) {
    check = DescriptionCheck{DescriptionError::kNotIiwaStructure, 0, 0.0};
    return std::nullopt;
  }
  iiwa7::Config c;
  c.d_bs_m = d.joints[0].d_m;
  c.d_se_m = d.joints[2].d_m;
  c.d_ew_m = d.joints[4].d_m;
  c.d_wf_m = d.joints[6].d_m;
  for (int i = 0; i < 7; ++i) {
    c.q_min_rad[i] = d.joints[static_cast<std::size_t>(i)].min;
    c.q_max_rad[i] = d.joints[static_cast<std::size_t>(i)].max;
    c.qd_max_rad_s[i] = d.joints[static_cast<std::size_t>(i)].max_speed;
  }
  c.limit_margin_rad = d.limit_margin_rad;
  Iiwa7ClosedForm m(c, mount);
  m.chain_.T_base_chain = d.T_base_chain;
  m.chain_.T_chain_flange = d.T_chain_flange;
  m.cache_inverses();
  return m;
}

Iiwa7ClosedForm::Iiwa7ClosedForm(const iiwa7::Config& config, const Mount& mount)
    : config_(config), mount_(mount), chain_(table_of(config)) {
  limits_.min = from_iiwa(config.q_min_rad);
  limits_.max = from_iiwa(config.q_max_rad);
  limits_.max_speed = from_iiwa(config.qd_max_rad_s);
  cache_inverses();
}

void Iiwa7ClosedForm::cache_inverses() noexcept {
  T_chain_base_ = chain_.T_base_chain.inverse(Eigen::Isometry);
  T_flange_chain_ = chain_.T_chain_flange.inverse(Eigen::Isometry);
  T_ee_flange_ = mount_.T_flange_ee.inverse(Eigen::Isometry);
  chain_is_base_ = chain_.T_base_chain.matrix() == Eigen::Matrix4d::Identity() &&
                   chain_.T_chain_flange.matrix() == Eigen::Matrix4d::Identity();
}

Result Iiwa7ClosedForm::solve(const Request& request, Solution& out) const noexcept {
  Result r;
  const auto bad = [](const std::optional<Joints>& j) { return j && (j->size() != 7 || !j->allFinite()); };
  if (bad(request.previous) || bad(request.seed)) {
    r.status = Status::kInvalidInput;
    r.closed_form = iiwa7::Status::kInvalidInput;
    return r;
  }
  const Eigen::Isometry3d T_base_flange = mount_.T_base_trocar * request.T_trocar_ee * T_ee_flange_;  // flange_for
  // The closed form works in DH frame 0 up to the last DH frame.
  const Eigen::Isometry3d target = chain_is_base_ ? T_base_flange : T_chain_base_ * T_base_flange * T_flange_chain_;
  iiwa7::SolveOptions opt;
  if (request.previous) {
    opt.previous_joints_rad = to_iiwa(*request.previous);
  } else if (request.seed) {
    opt.gc = iiwa7::global_config(to_iiwa(*request.seed));
  }
  const Eigen::Matrix3d R_chain_base = chain_.T_base_chain.linear().transpose();
  if (request.preference.elbow_direction) {
    opt.preferred_elbow_direction = R_chain_base * *request.preference.elbow_direction;
  }
  opt.preferred_arm_angle_rad = request.preference.arm_angle_rad;
  opt.max_arm_angle_step_rad = request.preference.max_step_rad;
  iiwa7::detail::JointTrig trig;  // of the returned joints: their forward kinematics below
  const iiwa7::SolveResult s = iiwa7::detail::solve(config_, target, opt, trig);
  r.closed_form = s.status;
  r.status = status_of(s.status);
  if (!r.ok()) return r;
  const Joints q = from_iiwa(s.q_rad);
  const Eigen::Isometry3d fk = iiwa7::detail::forward_kinematics(config_, trig);
  const Eigen::Isometry3d got = chain_is_base_ ? fk : chain_.T_base_chain * fk * chain_.T_chain_flange;
  const Vector6 e = pose_error(T_base_flange, got);
  r.position_residual_m = e.head<3>().norm();
  r.orientation_residual_rad = e.tail<3>().norm();
  out.q = q;
  out.T_base_flange = T_base_flange;
  // The trocar point's distance from the shaft line (frame-independent: taken in the base frame).
  const Eigen::Vector3d mount_point = got * mount_.T_flange_ee.translation();
  const Eigen::Vector3d shaft = got.linear() * mount_.T_flange_ee.linear().col(2);
  out.rcm_error_m = (mount_.T_base_trocar.translation() - mount_point).cross(shaft).norm();
  out.arm_angle_rad = s.arm_angle_rad;
  return r;
}

Eigen::Isometry3d Iiwa7ClosedForm::flange_pose(const Joints& q) const noexcept {
  return chain_.T_base_chain * iiwa7::forward_kinematics(config_, to_iiwa(q)) * chain_.T_chain_flange;
}

Jacobian Iiwa7ClosedForm::flange_jacobian(const Joints& q) const noexcept {
  ChainFrames f;
  forward(chain_, q, f);
  return arms::flange_jacobian(f);
}

}  // namespace laprob::arms
