#pragma once
/// @file
/// The remote-centre-of-motion chain: a tip target in the trocar frame -> the virtual-instrument
/// joints (paper sect. III) -> the arm's flange pose (eqs. 14-16 and the tool mount) -> the seven
/// joints of the KUKA LBR iiwa 7 R800 (closed form with the arm angle).
///
/// Frames: `base` is the arm's base, `trocar` the registered trocar frame {0} (its z axis points
/// into the patient), `flange` the arm's flange, `ee` the instrument's mount frame on the shaft
/// (the VLRI end effector, z along the shaft towards the tip), `tip` the tool frame G.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "laprob/common/iiwa7.hpp"
#include "laprob/common/vlri.hpp"

namespace laprob::rcm {

/// A representative installation: trocar 0.55 m in front of the arm, 0.20 m above its base,
/// z pointing down into the patient. Chosen by a scan: it reaches about 96 % of the poses with the
/// shaft within 30 deg of the trocar axis, 50-250 mm deep, any roll and wrist bend.
Eigen::Isometry3d default_trocar_registration();

/// A representative mount: the shaft continues the flange's z axis, the mount point 30 mm past it.
Eigen::Isometry3d default_tool_mount();

/// The parameters of the chain.
struct Config {
  Eigen::Isometry3d T_base_trocar = default_trocar_registration();  ///< trocar registration
  Eigen::Isometry3d T_flange_ee = default_tool_mount();             ///< tool mount
  vlri::Config instrument;                                           ///< d, L, ranges, guards
  iiwa7::Config arm;                                                 ///< R800 geometry and limits
};

/// Which stage refused the target.
enum class Status : std::uint8_t {
  kOk = 0,
  kInstrumentRefused = 1,  ///< the virtual instrument has no in-range, non-singular solution
  kArmRefused = 2,         ///< the arm cannot put its flange there within its limits
};

/// A short, stable, human-readable name for a status.
const char* to_string(Status s);

/// One solved cycle: everything a controller needs, and the continuity state for the next cycle.
struct Solution {
  vlri::Joints instrument;            ///< (phi, psi, rho, gamma, alpha, beta)
  Eigen::Isometry3d T_trocar_ee = Eigen::Isometry3d::Identity();    ///< eqs. (14)-(16)
  Eigen::Isometry3d T_base_flange = Eigen::Isometry3d::Identity();  ///< arm target
  iiwa7::SolveResult arm;             ///< the 7 joints, arm angle, global configuration
  double rcm_error_m = 0.0;           ///< trocar point to shaft line, from FK of `arm.q`
};

/// The outcome of a solve: the stage that refused, and its own reason.
struct Result {
  Status status = Status::kOk;
  vlri::Status instrument = vlri::Status::kOk;
  iiwa7::Status arm = iiwa7::Status::kOk;
  bool ok() const { return status == Status::kOk; }
};

/// Preferences for the arm's redundancy (the elbow's self-motion, e.g. away from the staff).
struct ArmPreference {
  std::optional<double> arm_angle_rad;            ///< preferred arm angle
  std::optional<Eigen::Vector3d> elbow_direction;  ///< preferred elbow direction, base frame
  double max_arm_angle_step_rad = 1e-3;           ///< how fast the elbow moves towards it per call
};

/// Solves the chain for one tip target. `previous` (last cycle's solution) keeps roll, arm angle and
/// global configuration continuous. On failure `out` is left unchanged.
Result tip_to_joints(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip,
                     const std::optional<Solution>& previous, const ArmPreference& preference,
                     Solution& out);

/// The flange pose that puts the instrument's mount frame at `T_trocar_ee`.
Eigen::Isometry3d flange_for(const Config& cfg, const Eigen::Isometry3d& T_trocar_ee);

/// The instrument's mount frame in the trocar frame, from forward kinematics of the arm.
Eigen::Isometry3d ee_from_arm(const Config& cfg, const iiwa7::Joints& q);

/// Distance from the trocar point to the shaft line, from forward kinematics of the arm.
double rcm_error_m(const Config& cfg, const iiwa7::Joints& q);

/// Tip pose in the trocar frame from the arm's joints and the wrist's two angles: what the robot
/// actually does, independent of the virtual instrument's inverse kinematics.
Eigen::Isometry3d tip_from_joints(const Config& cfg, const iiwa7::Joints& q, double alpha_rad, double beta_rad);

}  // namespace laprob::rcm
