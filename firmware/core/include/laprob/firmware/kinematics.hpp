#pragma once
/// The firmware's narrow view of the wrist model (laprob::wrist, float): motor coordinates in,
/// task coordinates out, and the statics. Motor coordinate x_i = q_i - motor_offset_m[i], where q
/// is the wrist model's motor position; the firmware works in x (0 at the lower hard stop) so that
/// float keeps sub-micrometre resolution.

#include <cstdint>

#include "laprob/firmware/fault.hpp"
#include "laprob/firmware/types.hpp"
#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/monitors.hpp"

namespace laprob::firmware {

/// Firmware task limits: the protocol's MaxBend / ThrustMin / ThrustMax defaults and the wrist
/// model's monitor thresholds (leg margin, crank gain, constraint measure).
inline wrist::Limits<float> default_wrist_limits() {
  wrist::Limits<float> l;
  l.max_bend_rad = 1.5708f;   // protocol MaxBend
  l.min_thrust_m = 5.7e-3f;   // protocol ThrustMin
  l.max_thrust_m = 7.2e-3f;   // protocol ThrustMax
  return l;
}

/// Wrist model parameters plus the run-time monitor thresholds.
struct KinematicsConfig {
  wrist::Geometry<float> geometry;     ///< the wrist's dimensions (design.md sect. 4)
  wrist::Limits<float> limits = default_wrist_limits();  ///< task range + singularity monitors
  MotorArray motor_offset_m{-3.8e-3f, -3.8e-3f, -3.8e-3f};  ///< q at x = 0 (lower hard stop)
  /// Relative singularity tolerance for inverting J_qx in float. J_qx mixes m/rad and m/m
  /// columns, so its row-Hadamard ratio is ~1e-4 even at home (cond(J_tq) <= 9 over the
  /// workspace); the wrist model's default 1000 eps (1.2e-4 in float) would refuse it.
  float jacobian_tolerance = 1.0e-6f;
};

/// Warm start and result of the FK: the leg angles pick the actuation roots.
struct ForwardSeed {
  MotorArray leg_angles_rad{0.5674f, 0.5674f, 0.5674f};  ///< b_i of the last solution (home ~32.5 deg)
};

/// Outcome of a kinematics call, already in the firmware's fault vocabulary.
enum class KinematicsStatus : uint8_t {
  kOk = 0,           ///< solved
  kInvalid = 1,      ///< NaN or outside the configured task range
  kUnreachable = 2,  ///< a leg cannot reach, or a motor target is beyond its stroke
  kSingular = 3,     ///< at or near a singularity
  kNotConverged = 4, ///< FK did not converge
};

/// The fault a refused setpoint latches.
inline Fault fault_for(KinematicsStatus s) {
  switch (s) {
    case KinematicsStatus::kOk: return Fault::kNone;
    case KinematicsStatus::kInvalid: return Fault::kInvalidSetpoint;
    case KinematicsStatus::kSingular: return Fault::kSingularSetpoint;
    default: return Fault::kUnreachableSetpoint;
  }
}

/// IK: pose -> motor coordinates, with the range check and the singularity monitors applied
/// (wrist::inverse_kinematics_checked).
KinematicsStatus kinematics_inverse(const KinematicsConfig& config, const TaskPose& pose,
                                    MotorArray& x_m);

/// FK (closed form, exact in the symmetric mode): motor coordinates -> pose. `seed` picks the
/// actuation roots and is updated on success; `pose` is written only on success.
KinematicsStatus kinematics_forward(const KinematicsConfig& config, const MotorArray& x_m,
                                    ForwardSeed& seed, TaskPose& pose);

/// Statics: tip force (force the tip exerts on its environment, base frame) from per-motor
/// external forces, `J_tx^T F = J_qx^T f_ext` (F = J_tq^-T f_ext), at `pose`.
KinematicsStatus kinematics_tip_force(const KinematicsConfig& config, const TaskPose& pose,
                                      const MotorArray& external_N, Vec3& tip_force_N);

/// Statics, the other way (used by the plant): per-motor loads `f = J_tq^T F_tip` at `pose`.
KinematicsStatus kinematics_motor_forces(const KinematicsConfig& config, const TaskPose& pose,
                                         const Vec3& tip_force_N, MotorArray& motor_N);

/// Tip position in the base frame at `pose` (for telemetry and tests).
KinematicsStatus kinematics_tip_position(const KinematicsConfig& config, const TaskPose& pose,
                                         Vec3& tip_m);

}  // namespace laprob::firmware
