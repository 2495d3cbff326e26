#include "laprob/firmware/kinematics.hpp"

#include <cmath>

#include "laprob/wrist/forward_kinematics.hpp"
#include "laprob/wrist/inverse_kinematics.hpp"
#include "laprob/wrist/jacobian.hpp"
#include "laprob/wrist/monitors.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/statics.hpp"

namespace laprob::firmware {
namespace {

using Task = wrist::Task<float>;
using V3 = wrist::Vec3<float>;

Task to_task(const TaskPose& p) {
  Task x;
  x.wx_rad = p.w_x_rad;
  x.wy_rad = p.w_y_rad;
  x.s_m = p.thrust_m;
  return x;
}

TaskPose to_pose(const Task& x) {
  TaskPose p;
  p.w_x_rad = x.wx_rad;
  p.w_y_rad = x.wy_rad;
  p.thrust_m = x.s_m;
  return p;
}

KinematicsStatus from_status(wrist::Status s) {
  switch (s) {
    case wrist::Status::kOk: return KinematicsStatus::kOk;
    case wrist::Status::kOutOfRange: return KinematicsStatus::kInvalid;
    case wrist::Status::kLegUnreachable: return KinematicsStatus::kUnreachable;
    case wrist::Status::kNotConverged: return KinematicsStatus::kNotConverged;
    default: return KinematicsStatus::kSingular;
  }
}

}  // namespace

KinematicsStatus kinematics_inverse(const KinematicsConfig& config, const TaskPose& pose,
                                    MotorArray& x_m) {
  wrist::IkSolution<float> sol;
  const wrist::Status st =
      wrist::inverse_kinematics_checked(config.geometry, config.limits, to_task(pose), sol);
  if (st != wrist::Status::kOk) return from_status(st);
  for (std::size_t i = 0; i < kMotorCount; ++i) x_m[i] = sol.q_m[i] - config.motor_offset_m[i];
  return KinematicsStatus::kOk;
}

KinematicsStatus kinematics_forward(const KinematicsConfig& config, const MotorArray& x_m,
                                    ForwardSeed& seed, TaskPose& pose) {
  V3 q;
  V3 b_prev;
  for (std::size_t i = 0; i < kMotorCount; ++i) {
    q[i] = x_m[i] + config.motor_offset_m[i];
    b_prev[i] = seed.leg_angles_rad[i];
  }
  Task x;
  V3 b;
  const wrist::Status st = wrist::forward_kinematics(config.geometry, q, b_prev, x, &b);
  if (st != wrist::Status::kOk) return from_status(st);
  for (std::size_t i = 0; i < kMotorCount; ++i) seed.leg_angles_rad[i] = b[i];
  pose = to_pose(x);
  return KinematicsStatus::kOk;
}

KinematicsStatus kinematics_tip_force(const KinematicsConfig& config, const TaskPose& pose,
                                      const MotorArray& external_N, Vec3& tip_force_N) {
  wrist::Jacobians<float> j;
  wrist::Status st =
      wrist::compute_jacobians(config.geometry, to_task(pose), j, config.jacobian_tolerance);
  if (st != wrist::Status::kOk) return from_status(st);
  const V3 f(external_N[0], external_N[1], external_N[2]);
  V3 F;
  st = wrist::tip_force_from_motor_forces(j, f, F);
  if (st != wrist::Status::kOk) return from_status(st);
  tip_force_N.x = F[0];
  tip_force_N.y = F[1];
  tip_force_N.z = F[2];
  return KinematicsStatus::kOk;
}

KinematicsStatus kinematics_motor_forces(const KinematicsConfig& config, const TaskPose& pose,
                                         const Vec3& tip_force_N, MotorArray& motor_N) {
  wrist::Jacobians<float> j;
  const wrist::Status st =
      wrist::compute_jacobians(config.geometry, to_task(pose), j, config.jacobian_tolerance);
  if (st != wrist::Status::kOk) return from_status(st);
  const V3 f = wrist::motor_forces_from_tip_force(j, V3(tip_force_N.x, tip_force_N.y, tip_force_N.z));
  for (std::size_t i = 0; i < kMotorCount; ++i) motor_N[i] = f[i];
  return KinematicsStatus::kOk;
}

KinematicsStatus kinematics_tip_position(const KinematicsConfig& config, const TaskPose& pose,
                                         Vec3& tip_m) {
  if (!std::isfinite(pose.w_x_rad) || !std::isfinite(pose.w_y_rad) || !std::isfinite(pose.thrust_m)) {
    return KinematicsStatus::kInvalid;
  }
  const V3 t = wrist::tip_position(config.geometry, to_task(pose));
  tip_m.x = t[0];
  tip_m.y = t[1];
  tip_m.z = t[2];
  return KinematicsStatus::kOk;
}

}  // namespace laprob::firmware
