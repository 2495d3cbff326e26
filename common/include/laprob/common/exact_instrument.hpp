#pragma once
/// @file
/// The exact macro-micro instrument: the VLRI's shaft (phi, psi, rho, gamma; paper sect. III)
/// carrying the real 3-RSR parallel wrist (design.md sect. 4) instead of the paper's two serial
/// revolutes about a fixed centre, with its forward kinematics, its exact inverse kinematics
/// (closed-form seed + a few Newton steps, design.md sect. 2, last paragraph) and the tip error a
/// host would make without the correction.
///
/// ## How the wrist sits on the instrument (frames)
///
/// - Frame {4} is the VLRI's (vlri::frame_pose(q, 4), alpha and beta unused): origin o4 on the
///   shaft, `rho` from the trocar, z4 = u the shaft direction into the body, x4/y4 rolled by
///   gamma. The arm's end effector is `EE = o4 - L z4` with orientation 0_4R (eqs. 14-16),
///   L = Config::shaft_length_m.
/// - Wrist base frame {b} (the frame of laprob::wrist: origin at the base centre, z along the
///   shaft, legs at azimuths 90/210/330 deg from x_b): origin `B = o4 - c z4`, i.e. on the shaft
///   at `L - c` from the end effector, c = Config::base_offset_m; z_b = z4; x_b, y_b are x4, y4
///   turned about z4 by zeta = Config::base_rotation_rad: `4_bR = RotZ(zeta)`. Defaults: zeta = 0
///   (x_b = x4, leg 1 on y4) and c = home thrust / 2 = 3.225 mm, which puts o4 on the wrist's
///   mid-plane centre at home: the instantaneous centre of the platform's rotation, so the
///   fixed-centre model is exact to first order in the bend there.
/// - The platform (task x = (w_x, w_y, s) in {b}, zero torsion, wrist::platform_pose): centre
///   `B + 0_bR s n`, tool axis `z_p = 2 n_z n - e_z` (in {b}). The gripper extends from the
///   platform centre along z_p by `L_t = Config::wrist.tool_length_m` (the wrist model's own
///   tool length): tip `B + 0_bR (s n + L_t z_p)` = `B + 0_bR wrist::tip_position(g, x)`.
/// - Tool frame G: the VLRI's convention, the tool points along -Y_G. It is fixed to the
///   platform so that at w = 0 it equals the VLRI's frame G at alpha = beta = 0, for any zeta:
///   `0_GR = 0_4R RotZ(zeta) R(w) RotZ(zeta)^T C`, `C = 4_6R(alpha = beta = 0)` = columns
///   (-y4, -z4, x4). Hence -Y_G = 0_bR z_p (the tool axis), and the roll about it is set by the
///   zero-torsion platform and gamma.
///
/// ## (alpha, beta) -> (w_x, w_y): the tool direction of both models agrees exactly
///
/// The VLRI's tool direction in {4} is `t = -4_6R(alpha, beta) e_y
/// = (-sin(alpha) cos(beta), -sin(beta), cos(alpha) cos(beta))`. A zero-torsion tilt w = theta k
/// (k a unit vector in the base plane) turns e_z into `z_p = R(w) e_z
/// = (sin(theta) k_y, -sin(theta) k_x, cos(theta))`: a bend theta about an axis in the base plane
/// tilts the tool by theta. Asking `RotZ(zeta) z_p = t` gives, with t_b = RotZ(zeta)^T t,
/// `theta = atan2(hypot(t_b,x, t_b,y), t_b,z) = acos(cos(alpha) cos(beta))` and
/// `w = (theta / sin(theta)) (-t_b,y, t_b,x)`; for zeta = 0:
/// `w_x = (theta/sin(theta)) sin(beta)`, `w_y = -(theta/sin(theta)) sin(alpha) cos(beta)`,
/// to first order `w_x = beta`, `w_y = -alpha`. This is exact for every bend below 180 deg
/// (task_from_vlri / vlri_from_task). What the two models still disagree on:
/// - the tip position: the platform centre moves with bend and thrust (`s n`, not a point on a
///   sphere about a fixed centre). With the fixed centre on the mid-plane centre of thrust s
///   (o4' = B + (s/2) z4, tool length d' = s/2 + L_t: vlri_config) the fixed-centre platform
///   centre is `cos(theta/2)` times the real one: an error of `s (1 - cos(theta/2))` along n,
///   0.49 mm at 45 deg, 1.5 mm at 80 deg for s = 6.45 mm;
/// - the roll about the tool axis: the VLRI's gimbal (alpha then beta) has torsion relative to
///   the zero-torsion platform (second order in the bend, about alpha beta / 2).
/// Only the shaft can absorb both: the exact IK moves phi, psi, rho and gamma as well as w.
///
/// ## Inverse kinematics
///
/// The instrument has 7 joints (phi, psi, rho, gamma, w_x, w_y, s) for a 6-DOF tip pose. By
/// default the thrust is fixed to the commanded value and the other six are solved exactly.
/// Optionally (Redundancy::enabled) the thrust is the redundant axis: when the fixed-thrust
/// solution has rho below Redundancy::rho_comfort_m, the thrust is retracted (never below
/// Redundancy::min_thrust_m) so that rho = rho_comfort_m, the smallest change of the thrust that
/// keeps rho there (an active-set solve: the 7th equation is either `s = s_cmd` or
/// `rho = rho_comfort`; s is continuous in the target).
/// Each solve: a closed-form seed (or the previous cycle's solution) and Newton steps on the
/// exact model with its analytic 6x7 geometric Jacobian (the active 7th equation fixes s or rho,
/// so each step is a 6x6 LU solve with that column dropped), until the tip is
/// on target to Tolerances (default 1e-10 m, 1e-10 rad); then roll wrapping, the shaft's ranges
/// and guards (vlri), the wrist's task range and its monitors (wrist::inverse_kinematics_checked).
/// Every failure is typed; on failure `out` is left untouched (never NaN).
///
/// Measured (default Config, s = home, bends up to 80 deg, tests/common/test_exact_instrument.cpp):
/// from the zero-torsion seed (the default) at most 3 steps (mean 2.1), from the VLRI seed at most
/// 5; warm-started along a 1 kHz trajectory 2 steps; 1.2-2.2 us per solve on these machines
/// (about 0.45 us of it the wrist IK and monitors). Worst case per call, with the redundancy
/// switching and a failed warm start: 2 attempts x 4 phases x max_iterations steps.
/// The zero-torsion seed is the default because it has no gimbal lock (the VLRI's closed form
/// refuses |alpha| near 90 deg and, its roll carrying the gimbal's torsion, some rolls near
/// +-175 deg that the real instrument reaches); Seed::kVlri is the paper's.
///
/// Host side: fixed-size Eigen types, no I/O, no heap, no exceptions (compare_correction takes a
/// std::vector of targets).

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "laprob/common/vlri.hpp"
#include "laprob/wrist/wrist.hpp"

namespace laprob::exact {

using Vector7 = Eigen::Matrix<double, 7, 1>;
/// Geometric Jacobian of the tip, rows (v_tip; omega) in the trocar frame, columns in the order of
/// Joints: (phi, psi, rho, gamma, w_x, w_y, s).
using Jacobian = Eigen::Matrix<double, 6, 7>;

/// The joints of the exact instrument: the VLRI's shaft joints and the real wrist's task.
struct Joints {
  double phi_rad = 0.0;    ///< pivot about the trocar (vlri joint 1)
  double psi_rad = 0.0;    ///< pivot out of that plane (vlri joint 2)
  double rho_m = 0.0;      ///< insertion: trocar to o4 (vlri joint 4, prismatic)
  double gamma_rad = 0.0;  ///< shaft roll (vlri joint 4, revolute)
  double wx_rad = 0.0;     ///< wrist tilt rotation vector, x in the wrist base frame
  double wy_rad = 0.0;     ///< wrist tilt rotation vector, y in the wrist base frame
  double s_m = 0.0;        ///< wrist thrust: base centre to platform centre
};

/// (phi, psi, rho, gamma, w_x, w_y, s).
Vector7 to_vector(const Joints& q);
/// Inverse of to_vector.
Joints from_vector(const Vector7& v);
/// The wrist's task (w_x, w_y, s).
wrist::Task<double> task(const Joints& q);
/// The shaft joints as VLRI joints (alpha = beta = 0).
vlri::Joints shaft(const Joints& q);

/// The geometry and ranges of the instrument.
struct Config {
  double shaft_length_m = 0.40;    ///< L: end effector to o4 along the shaft (as vlri::Config)
  double base_offset_m = 3.225e-3;  ///< c: the wrist base centre lies c before o4 (towards the
                                    ///< end effector); default: home thrust / 2
  double base_rotation_rad = 0.0;  ///< zeta: 4_bR = RotZ(zeta)
  wrist::Geometry<double> wrist;   ///< wrist dimensions; tool_length_m is the gripper length L_t
  wrist::Limits<double> wrist_limits;  ///< wrist task range and monitor thresholds
  vlri::Limits shaft_limits;       ///< phi, psi, rho, gamma ranges (alpha/beta entries unused)
  vlri::SingularityGuard singularity;  ///< rho and psi guards (alpha entry unused)
};

// ---------------------------------------------------------------------------------------------
// Frames and forward kinematics
// ---------------------------------------------------------------------------------------------

/// C = 4_6R(0, 0): the tool frame G in frame {4} at zero bend, columns (-y4, -z4, x4).
Eigen::Matrix3d tool_rotation_at_home();

/// Pose of the wrist base frame {b} in frame {4}: translation -c z4, rotation RotZ(zeta).
Eigen::Isometry3d base_in_frame4(const Config& cfg);

/// Pose of the wrist base frame {b} in the trocar frame.
Eigen::Isometry3d base_pose(const Config& cfg, const Joints& q);

/// Tool frame G in the wrist base frame for task x: position wrist::tip_position, orientation
/// `R(w) RotZ(zeta)^T C`.
Eigen::Isometry3d tip_in_base(const Config& cfg, const wrist::Task<double>& x);

/// Tip pose (frame G) in the trocar frame: the exact forward kinematics.
Eigen::Isometry3d forward_kinematics(const Config& cfg, const Joints& q);

/// End-effector (arm mount) pose in the trocar frame: eqs. (14)-(16) with L = shaft_length_m.
Eigen::Isometry3d end_effector_pose(const Config& cfg, const Joints& q);

/// Analytic geometric Jacobian of the tip (v_tip; omega) in the trocar frame.
Jacobian jacobian(const Config& cfg, const Joints& q);

// ---------------------------------------------------------------------------------------------
// The VLRI <-> real wrist mapping (file comment)
// ---------------------------------------------------------------------------------------------

/// The real wrist's task whose tool direction equals the VLRI's tool direction for (alpha, beta),
/// at thrust s.
wrist::Task<double> task_from_vlri(const Config& cfg, double alpha_rad, double beta_rad, double s_m);

/// The VLRI wrist angles whose tool direction equals that of task x (the inverse of
/// task_from_vlri for |alpha|, |beta| < 90 deg). False, outputs untouched, when x is not finite
/// or the tool axis is not ahead of the base plane (t_z = cos(alpha) cos(beta) <= 0: no
/// |alpha|, |beta| < 90 deg gives it).
bool vlri_from_task(const Config& cfg, const wrist::Task<double>& x, double& alpha_rad, double& beta_rad);

/// Distance from o4 to the wrist's mid-plane centre at thrust s along the shaft: s/2 - c.
double pivot_offset_m(const Config& cfg, double s_m);

/// The best fixed-centre (paper) model of the instrument at thrust s: the VLRI with its wrist
/// centre on the mid-plane centre o4' = o4 + (s/2 - c) z4, tool length d = s/2 + L_t and shaft
/// length L + s/2 - c (so its end effector is the exact instrument's). Its joints have
/// `rho_vlri = rho + pivot_offset_m(cfg, s)`; limits and guards are the instrument's.
vlri::Config vlri_config(const Config& cfg, double s_m);

// ---------------------------------------------------------------------------------------------
// Inverse kinematics
// ---------------------------------------------------------------------------------------------

/// Which closed form seeds a cold solve.
enum class Seed : std::uint8_t {
  /// The paper's VLRI closed form, eqs. (3)-(13), on vlri_config(cfg, s), then (alpha, beta) ->
  /// w by task_from_vlri. Refuses where the VLRI does (|alpha| near 90 deg: its gimbal lock).
  kVlri = 0,
  /// Eqs. (3)-(8) on the same fixed-centre model for the shaft direction, and a swing-twist
  /// split of the tool orientation into gamma and a zero-torsion tilt w: the orientation is
  /// exact, only the centre motion remains; no gimbal lock below a 180 deg bend.
  kZeroTorsion = 1,
};

/// A short, stable name for a seed model.
const char* to_string(Seed s);

/// The thrust as the redundant axis (file comment).
struct Redundancy {
  bool enabled = false;            ///< off: the thrust is always the commanded value
  double rho_comfort_m = 0.025;    ///< keep rho at least here (vlri limit: 0.02, guard 0.005)
  double min_thrust_m = 5.7e-3;    ///< never retract below this (design.md's all-bend range)
};

/// When a solve has converged.
struct Tolerances {
  double position_m = 1e-10;      ///< |tip - target|
  double orientation_rad = 1e-10;  ///< angle of R_target R_tip^T
};

/// Options of a solve.
struct SolveOptions {
  int max_iterations = 6;      ///< Newton steps per phase (a phase per active-set change)
  Tolerances tolerance;
  Seed seed = Seed::kZeroTorsion;  ///< cold-start model
  bool warm_start = true;      ///< start from `previous` when given
  bool fall_back_to_seed = true;  ///< a warm start that fails is retried from the seed
  Redundancy redundancy;
  bool check_wrist = true;     ///< run the wrist IK with its limits and monitors on the result
};

/// Which part refused.
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidTarget = 1,   ///< target not finite, rotation not orthonormal, or thrust not finite
  kSeedRefused = 2,     ///< the closed-form seed refused the target (`shaft` says why)
  kSingular = 3,        ///< the Newton system was singular (step not finite)
  kNotConverged = 4,    ///< max_iterations reached before the tolerance
  kShaftRefused = 5,    ///< the solution violates a shaft range or guard (`shaft` says which)
  kWristRefused = 6,    ///< the wrist task is out of range or a wrist monitor tripped (`wrist`)
};

/// A short, stable, human-readable name for a status.
const char* to_string(Status s);

/// What a solve did.
struct Result {
  Status status = Status::kOk;
  vlri::Status shaft = vlri::Status::kOk;    ///< detail of kSeedRefused / kShaftRefused
  wrist::Status wrist = wrist::Status::kOk;  ///< detail of kWristRefused
  int iterations = 0;          ///< Newton steps taken, all phases and attempts
  int phases = 0;              ///< Newton phases run (1 unless the redundancy switched)
  double position_error_m = 0.0;      ///< final |tip - target|
  double orientation_error_rad = 0.0;  ///< final angle of R_target R_tip^T
  bool warm_started = false;   ///< the solution came from the previous cycle's
  bool fell_back = false;      ///< the warm start failed and the seed was used
  bool ok() const { return status == Status::kOk; }
};

/// One solved cycle.
struct Solution {
  Joints q;                           ///< the 7 joints
  bool thrust_adjusted = false;       ///< the redundancy retracted the thrust (s != commanded)
  wrist::IkSolution<double> wrist_ik;  ///< motor positions etc. (when check_wrist)
  wrist::Monitors<double> monitors;    ///< wrist monitors (when check_wrist)
};

/// The closed-form seed for target T at thrust s (no Newton, no wrist checks; the shaft's
/// ranges of the VLRI apply to kVlri only). `previous` keeps the roll continuous. Returns
/// kOk or why the VLRI refused; `out` untouched on failure.
vlri::Status closed_form(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip, double thrust_m,
                         Seed seed, const std::optional<Joints>& previous, Joints& out);

/// Exact inverse kinematics (file comment) for the tip target at the commanded thrust.
/// `previous`: last cycle's solution (warm start, roll continuity, redundancy state).
Result solve(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip, double thrust_m,
             const std::optional<Solution>& previous, const SolveOptions& options, Solution& out);

// ---------------------------------------------------------------------------------------------
// Tip error with and without the correction
// ---------------------------------------------------------------------------------------------

/// Position and orientation distance between two tip poses.
struct TipError {
  double position_m = 0.0;
  double orientation_rad = 0.0;  ///< angle of Ra Rb^T
};

/// |pa - pb| and the angle of Ra Rb^T.
TipError tip_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// Mean and maximum of a set of tip errors.
struct ErrorStats {
  std::size_t count = 0;
  double mean_position_m = 0.0;
  double max_position_m = 0.0;
  double mean_orientation_rad = 0.0;
  double max_orientation_rad = 0.0;
  void add(const TipError& e);  ///< accumulates (mean kept as a running mean)
};

/// Over a set of targets at thrust s: the tip error of commanding each closed form uncorrected to
/// the real instrument (exact FK of the seed vs target), and of the corrected solve.
struct CorrectionReport {
  ErrorStats vlri_seed;          ///< Seed::kVlri, uncorrected
  ErrorStats zero_torsion_seed;  ///< Seed::kZeroTorsion, uncorrected
  ErrorStats corrected;          ///< solve() from a cold start with `options`
  std::size_t vlri_seed_refused = 0;  ///< targets the VLRI closed form refused (e.g. its gamma,
                                      ///< which carries the gimbal's torsion, out of range)
  std::size_t zero_torsion_seed_refused = 0;  ///< targets the zero-torsion closed form refused
  std::size_t solve_failed = 0;  ///< targets the corrected solve refused
  int max_iterations = 0;        ///< most Newton steps any corrected solve took
  double mean_iterations = 0.0;
};

/// Builds the report (cold solves: no previous solution).
CorrectionReport compare_correction(const Config& cfg, const std::vector<Eigen::Isometry3d>& targets,
                                    double thrust_m, const SolveOptions& options);

}  // namespace laprob::exact
