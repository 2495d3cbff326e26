#pragma once
/// @file
/// Kinematics of the KUKA LBR iiwa 7 R800 (design.md sect. 3).
///
/// Standard DH, `T(i-1,i) = RotZ(q_i) * TransZ(d_i) * RotX(alpha_i)`, a = 0,
/// alpha = [-pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2, 0],
/// d = [d_bs, 0, d_se, 0, d_ew, 0, d_wf] = [0.34, 0, 0.40, 0, 0.40, 0, 0.126] m.
///
/// Closed-form inverse kinematics of the S-R-S arm with the arm angle psi (Shimizu 2008, Faria 2018):
/// the wrist centre fixes the elbow joint q4; the shoulder orientation is
/// `R03(psi) = As sin(psi) + Bs cos(psi) + Cs` with `As = [u]x R03o`, `Bs = -[u]x^2 R03o`,
/// `Cs = u u^T R03o`, u the unit shoulder->wrist vector and R03o the shoulder of the reference
/// ("virtual") arm with q3 = 0; the wrist orientation `R47 = R34^T R03^T R07` is affine in
/// (sin psi, cos psi) too. Joints 1, 3, 5, 7 are tan-type functions of psi, joints 2 and 6 cos-type,
/// joint 4 a constant. The global configuration GC = (gc2, gc4, gc6) picks the signs of q2, q4, q6.
///
/// Arm-angle convention: psi = 0 is the reference arm (q3 = 0: the elbow in the vertical plane
/// through the base z axis and the wrist centre); positive psi rotates the whole shoulder frame
/// {3} (and with it the elbow) about u, right-handed. The convention depends on gc4 (the reference
/// arm uses the q4 of that sign). It is undefined when the wrist centre lies on the base z axis
/// (Status::kSingular).
///
/// Pure functions over fixed-size Eigen types. No I/O, no heap, no exceptions: every failure is a
/// typed `Status`. SI units; names carry them (`_rad`, `_m`, `_rad_s`, `_s`).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>

namespace laprob::iiwa7 {

/// Number of joints of the arm.
inline constexpr int kNumJoints = 7;

/// Joint vector (A1..A7), rad, rad/s, ... depending on the name it is stored under.
using Joints = Eigen::Matrix<double, 7, 1>;

/// Degrees to radians factor.
inline constexpr double kDegToRad = 0.017453292519943295;

/// R800 position limits, +-(170, 120, 170, 120, 170, 120, 175) deg, as the positive bound in rad.
inline Joints r800_position_limits_rad() {
  return (Joints() << 170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0).finished() * kDegToRad;
}

/// R800 velocity limits, (98, 98, 100, 130, 140, 180, 180) deg/s, in rad/s.
inline Joints r800_velocity_limits_rad_s() {
  return (Joints() << 98.0, 98.0, 100.0, 130.0, 140.0, 180.0, 180.0).finished() * kDegToRad;
}

/// Geometry and limits of the arm; the defaults are the LBR iiwa 7 R800.
///
/// Position limits must satisfy -pi <= q_min_rad < q_max_rad <= pi per joint.
struct Config {
  double d_bs_m = 0.34;   ///< base to shoulder (axis 2), along base z
  double d_se_m = 0.40;   ///< shoulder to elbow (axis 4)
  double d_ew_m = 0.40;   ///< elbow to wrist centre (axis 6)
  double d_wf_m = 0.126;  ///< wrist centre to flange
  Joints q_min_rad = -r800_position_limits_rad();  ///< lower position limits
  Joints q_max_rad = r800_position_limits_rad();   ///< upper position limits
  Joints qd_max_rad_s = r800_velocity_limits_rad_s();  ///< velocity limits (symmetric)
  /// Soft margin `solve` keeps from the position limits of joints 1, 2, 3, 5, 6, 7 when the arm
  /// angle allows it (joint 4 does not depend on the arm angle and is only held to its hard limits).
  double limit_margin_rad = 5.0 * kDegToRad;
};

/// Outcome of a kinematic query.
enum class Status : std::uint8_t {
  kOk = 0,              ///< success; joints (if any) are within the position limits
  kInvalidInput,        ///< non-finite input, non-orthonormal rotation, GC entry not +-1
  kOutOfReach,          ///< wrist centre farther from (or nearer to) the shoulder than the arm allows
  kSingular,            ///< wrist centre on the base z axis or at the shoulder (reference plane /
                        ///< shoulder-wrist direction undefined), or q2 or q6 at 0 (axes aligned)
  kNoFeasibleArmAngle,  ///< reachable, but no arm angle keeps every joint within its limits
  kJointLimitViolated,  ///< the joints for the requested arm angle violate a position limit
  kDiscontinuous,       ///< the continuous branch ended: the nearest solution is a jump away from
                        ///< the previous one (SolveOptions::max_arm_angle_jump_rad / max_joint_jump_rad)
};

/// Human-readable name of a status ("ok", "out_of_reach", ...); never null.
const char* to_string(Status status) noexcept;

/// Global configuration: the signs of q2, q4, q6, each +1 or -1.
struct GlobalConfig {
  int gc2 = 1;  ///< sign of q2
  int gc4 = 1;  ///< sign of q4
  int gc6 = 1;  ///< sign of q6
};

/// Component-wise equality of two global configurations.
inline bool operator==(const GlobalConfig& a, const GlobalConfig& b) {
  return a.gc2 == b.gc2 && a.gc4 == b.gc4 && a.gc6 == b.gc6;
}
/// Negation of operator==.
inline bool operator!=(const GlobalConfig& a, const GlobalConfig& b) { return !(a == b); }

/// Global configuration of a joint vector; a joint at exactly 0 counts as +1.
GlobalConfig global_config(const Joints& q_rad) noexcept;

/// Wraps an angle to [-pi, pi).
double wrap_angle_rad(double angle_rad) noexcept;

/// Forward kinematics: the pose of the flange in the base frame.
Eigen::Isometry3d forward_kinematics(const Config& config, const Joints& q_rad) noexcept;

/// Position of the elbow (origin of frames 3 and 4, on axis 4) in the base frame.
Eigen::Vector3d elbow_position_m(const Config& config, const Joints& q_rad) noexcept;

/// Position of the wrist centre (origin of frames 5 and 6) in the base frame.
Eigen::Vector3d wrist_position_m(const Config& config, const Joints& q_rad) noexcept;

/// Shape of one joint as a function of the arm angle.
enum class JointFunctionKind : std::uint8_t {
  kTan,       ///< q = atan2(num . w, den . w), w = (sin psi, cos psi, 1)
  kCos,       ///< q = sign * acos(arg . w)
  kConstant,  ///< q = constant_rad (the elbow, joint 4)
};

/// One joint as a function of the arm angle; coefficient vectors are ordered (sin, cos, 1).
struct JointFunction {
  JointFunctionKind kind = JointFunctionKind::kConstant;  ///< which formula applies
  Eigen::Vector3d num = Eigen::Vector3d::Zero();  ///< kTan: numerator (sine side)
  Eigen::Vector3d den = Eigen::Vector3d::Zero();  ///< kTan: denominator (cosine side)
  Eigen::Vector3d arg = Eigen::Vector3d::Zero();  ///< kCos: argument of acos
  int sign = 1;               ///< kCos: the GC sign of the joint
  double constant_rad = 0.0;  ///< kConstant: the value
  /// Value of the joint at the arm angle with sine `sin_psi` and cosine `cos_psi` (the plain
  /// formula; `joints_at_arm_angle` evaluates cos-type joints more accurately near 0 and pi).
  double value_rad(double sin_psi, double cos_psi) const noexcept;
};

/// The arm-angle parametrisation of all solutions of one flange pose with one GC.
struct ArmAngleParametrisation {
  Status status = Status::kInvalidInput;  ///< kOk or why there is no parametrisation
  GlobalConfig gc;                        ///< the GC it was built for
  std::array<JointFunction, kNumJoints> joint{};  ///< q1..q7 as functions of psi
  Eigen::Matrix3d shoulder_a = Eigen::Matrix3d::Zero();  ///< As of R03 = As sin + Bs cos + Cs
  Eigen::Matrix3d shoulder_b = Eigen::Matrix3d::Zero();  ///< Bs
  Eigen::Matrix3d shoulder_c = Eigen::Matrix3d::Zero();  ///< Cs
  Eigen::Vector3d shoulder_wrist_unit = Eigen::Vector3d::UnitZ();  ///< u
  double shoulder_wrist_m = 0.0;  ///< |x_sw|
};

/// Builds the arm-angle parametrisation of a flange pose for a global configuration.
/// Status: kOk, kInvalidInput, kOutOfReach, kSingular. Does not look at joint limits.
ArmAngleParametrisation parametrise(const Config& config, const Eigen::Isometry3d& flange_pose,
                                    GlobalConfig gc) noexcept;

/// Joints at one arm angle, and whether they are usable.
struct ArmAngleJoints {
  Status status = Status::kInvalidInput;  ///< kOk, kSingular (q2 or q6 within
                                          ///< kSingularSinTolerance of 0), or the param's status
  Joints q_rad = Joints::Zero();          ///< the joints (filled whenever a parametrisation exists)
};

/// |sin q2| or |sin q6| below this marks the configuration singular (q1/q3 or q5/q7 coupled).
inline constexpr double kSingularSinTolerance = 1e-8;

/// Joints of a parametrisation at arm angle psi_rad. Ignores the joint limits.
ArmAngleJoints joints_at_arm_angle(const ArmAngleParametrisation& param, double psi_rad) noexcept;

/// Closed-form IK at a given arm angle: parametrise + joints_at_arm_angle + a limit check
/// (kJointLimitViolated, joints still filled).
ArmAngleJoints ik_at_arm_angle(const Config& config, const Eigen::Isometry3d& flange_pose,
                               GlobalConfig gc, double psi_rad) noexcept;

/// Arm angle, in a given parametrisation, whose shoulder orientation R03 is closest (Frobenius)
/// to that of the joints q_rad. Exact (the arm angle of q) when q is a solution of the
/// parametrised pose; continuous in the physical elbow placement even near the base axis.
double closest_arm_angle_rad(const ArmAngleParametrisation& param, const Joints& q_rad) noexcept;

/// Arm angle that points the elbow (as seen from the shoulder-wrist line) most nearly along
/// `direction` (base frame). Empty when direction is (anti)parallel to the shoulder-wrist line,
/// zero, non-finite, or the arm is stretched.
std::optional<double> arm_angle_towards_rad(const ArmAngleParametrisation& param,
                                            const Eigen::Vector3d& direction) noexcept;

/// Arm angle of a joint vector, with its status.
struct ArmAngle {
  Status status = Status::kInvalidInput;  ///< kOk, or why the arm angle is undefined
  double psi_rad = 0.0;                   ///< in [-pi, pi)
};

/// Arm angle of a joint vector (the inverse of the parametrisation, for its own GC): seeds
/// continuity from measured joints. kSingular when the wrist centre is on the base z axis.
ArmAngle arm_angle(const Config& config, const Joints& q_rad) noexcept;

/// One arc of arm angles [lo_rad, hi_rad]; lo_rad in [-pi, pi), hi_rad in [lo_rad, lo_rad + 2 pi]
/// (hi_rad > pi when the arc wraps through +-pi).
struct ArmAngleInterval {
  double lo_rad = 0.0;  ///< start of the arc (counter-clockwise)
  double hi_rad = 0.0;  ///< end of the arc, not wrapped
  /// Arc length.
  double width_rad() const noexcept { return hi_rad - lo_rad; }
  /// Whether psi (any real) lies on the arc, boundaries included (to 1e-12 rad).
  bool contains(double psi_rad) const noexcept;
};

/// The feasible arm angles: disjoint arcs sorted by lo_rad, in a fixed-capacity array.
struct ArmAngleIntervals {
  /// Capacity; the closed-form boundaries (<= 24) bound the count by 12.
  static constexpr int kCapacity = 16;
  std::array<ArmAngleInterval, kCapacity> interval{};  ///< the first `count` are valid
  int count = 0;             ///< number of arcs
  bool full_circle = false;  ///< every arm angle is feasible (then count == 1, [-pi, pi])
  /// No feasible arm angle.
  bool empty() const noexcept { return count == 0; }
  /// Whether psi (any real) is feasible.
  bool contains(double psi_rad) const noexcept;
  /// Index of the arc containing psi, or -1.
  int find(double psi_rad) const noexcept;
  /// The feasible arm angle nearest to psi on the circle (psi itself if feasible), in [-pi, pi);
  /// empty when there is none.
  std::optional<double> nearest(double psi_rad) const noexcept;
};

/// Feasible arm angles of a parametrisation, in closed form: for each joint, the arm angles at
/// which it meets a limit (roots of a sin + b cos + c = 0), then the arcs between consecutive
/// roots where all joints are within [q_min + margin, q_max - margin] (joint 4: hard limits).
/// Empty for a parametrisation whose status is not kOk.
ArmAngleIntervals feasible_arm_angle_intervals(const Config& config,
                                               const ArmAngleParametrisation& param,
                                               double margin_rad = 0.0) noexcept;

/// Smallest distance of any joint to its nearest position limit (negative when violated).
double limit_distance_rad(const Config& config, const Joints& q_rad) noexcept;

/// Whether every joint is within [q_min + margin, q_max - margin].
bool within_limits(const Config& config, const Joints& q_rad, double margin_rad = 0.0) noexcept;

/// Inputs of the selection policy besides the target pose.
struct SolveOptions {
  /// Global configuration; default: that of previous_joints_rad, else (+1, +1, +1).
  std::optional<GlobalConfig> gc;
  /// Arm angle of the previous call, for continuity (used when previous_joints_rad is absent).
  std::optional<double> previous_arm_angle_rad;
  /// Previous (commanded) joints, for continuity; the seed is closest_arm_angle_rad of them.
  std::optional<Joints> previous_joints_rad;
  /// Preferred arm angle (in this target's parametrisation).
  std::optional<double> preferred_arm_angle_rad;
  /// Preferred elbow direction in the base frame (e.g. away from the staff); wins over
  /// preferred_arm_angle_rad when both are given and it is not degenerate.
  std::optional<Eigen::Vector3d> preferred_elbow_direction;
  /// With a previous arm angle, the most the arm angle moves towards the preferred one per call.
  double max_arm_angle_step_rad = 1e-3;
  /// With a continuity seed outside every feasible arc (its own arc has ended): refuse
  /// (kDiscontinuous) when the nearest feasible arm angle is further than this; that is a branch
  /// switch. Moving along the seed's own arc is continuous and allowed.
  double max_arm_angle_jump_rad = 0.2;
  /// With previous joints: refuse (kDiscontinuous) rather than move any joint by more than this.
  double max_joint_jump_rad = 0.5;
};

/// Outcome of `solve`.
struct SolveResult {
  Status status = Status::kInvalidInput;  ///< kOk: q_rad is within the position limits
  Joints q_rad = Joints::Zero();          ///< the joints (valid only with kOk)
  double arm_angle_rad = 0.0;             ///< chosen arm angle, [-pi, pi)
  GlobalConfig gc;                        ///< GC used
  double min_limit_distance_rad = 0.0;    ///< limit_distance_rad(q_rad), all 7 joints
  bool margin_met = false;                ///< every joint at least limit_margin_rad from its limits
  double arm_angle_step_rad = 0.0;        ///< chosen minus continuity seed (0 without a seed)
};

/// IK with a selection policy. With a continuity seed (previous joints, else previous arm angle):
/// stays on the feasible arc containing (else nearest to) the seed; keeps the seed if every joint
/// is limit_margin_rad inside its limits, else moves to the nearest arm angle that is; moves
/// towards the preferred arm angle by at most max_arm_angle_step_rad per call inside that margin
/// arc; when no arm angle of the arc meets the margin, climbs from the seed to the local maximum
/// of the smallest distance to the limits on the arc (a seed at last cycle's maximum stays on it;
/// no jump to another maximum of the arc). Without a seed: the margin-feasible arm angle nearest
/// the preferred one, or (no preference, or margin unattainable) the arm angle maximising the
/// smallest distance to the limits. Never returns kOk with joints outside the limits.
/// Per-cycle cost: a seed that keeps the margin is evaluated in closed form without the
/// feasible-interval computation; only when it does not are the intervals (or, with the margin
/// unattainable, the limit roots nearest to the seed) computed.
SolveResult solve(const Config& config, const Eigen::Isometry3d& flange_pose,
                  const SolveOptions& options = {}) noexcept;

/// Joints clamped to the position limits, and which were clamped.
struct ClampResult {
  Joints q_rad = Joints::Zero();  ///< clamped joints
  std::uint8_t clamped_mask = 0;  ///< bit i set: joint i+1 was outside its limits
};

/// Clamps each joint into [q_min, q_max].
ClampResult clamp_to_position_limits(const Config& config, const Joints& q_rad) noexcept;

/// Outcome of the per-cycle command guard.
struct StepGuardResult {
  Joints q_rad = Joints::Zero();            ///< the joints to command
  std::uint8_t velocity_limited_mask = 0;   ///< bit i: joint i+1's step was clamped to qd_max*dt
  std::uint8_t position_limited_mask = 0;   ///< bit i: joint i+1's target was outside its limits
  bool position_limit_hit = false;          ///< position_limited_mask != 0
  bool invalid_input = false;  ///< dt_s not finite and > 0, or a non-finite joint (held)
};

/// Per-cycle command guard: clamps the new joints into the position limits, then limits each
/// joint's step from q_prev_rad to qd_max_rad_s * dt_s. When q_prev_rad is inside the limits the
/// result is too. Invalid dt_s holds q_prev_rad (every velocity bit set); a non-finite new joint
/// holds that joint.
StepGuardResult guard_step(const Config& config, const Joints& q_prev_rad, const Joints& q_new_rad,
                           double dt_s) noexcept;

}  // namespace laprob::iiwa7
