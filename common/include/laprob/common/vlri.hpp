#pragma once
/// @file
/// The Virtual Laparoscopic Robotic Instrument (VLRI), paper sect. III.
///
/// A 6-joint virtual serial robot rooted at the trocar, frame {0}: two pivots (phi, psi), an
/// insertion rho and a roll gamma of the shaft, then two wrist revolutes (alpha, beta) about the
/// wrist centre. Modified DH (Craig), Table I of the paper (checked in design.md sect. 2):
///
/// | joint | a_{i-1} | alpha_{i-1} | d_i | theta_i       |
/// |-------|---------|-------------|-----|---------------|
/// | 1     | 0       | -pi/2       | 0   | -pi/2 + phi   |
/// | 2     | 0       | -pi/2       | 0   | -pi/2 + psi   |
/// | 3     | 0       | -pi/2       | 0   | 0             |
/// | 4     | 0       | 0           | rho | gamma         |
/// | 5     | 0       | pi/2        | 0   | pi/2 + alpha  |
/// | 6     | 0       | pi/2        | 0   | pi/2 + beta   |
///
/// The tool frame G has the orientation of {6}; the tool points along -Y6 and the tip is
/// `P_G = o6 - d Y6` (d = wrist centre to tip). Frame {4}'s z axis is the shaft direction into the
/// body; the arm's end effector sits on the shaft at `EE = -(L - rho) u` with orientation `0_4R`
/// (eqs. 14-16), L = end effector to wrist centre.
///
/// Pure functions over fixed-size Eigen types. No I/O, no heap, no exceptions: every failure is a
/// typed `Status`.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

namespace laprob::vlri {

/// The six virtual joints, in the paper's order.
struct Joints {
  double phi_rad = 0.0;    ///< joint 1: pivot about the trocar (in the x-z plane of {0})
  double psi_rad = 0.0;    ///< joint 2: pivot out of that plane
  double rho_m = 0.0;      ///< joint 4 (prismatic): insertion, trocar to wrist centre
  double gamma_rad = 0.0;  ///< joint 4 (revolute): roll of the shaft
  double alpha_rad = 0.0;  ///< joint 5: wrist pitch
  double beta_rad = 0.0;   ///< joint 6: wrist yaw
};

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Jacobian = Eigen::Matrix<double, 6, 6>;

/// (phi, psi, rho, gamma, alpha, beta) as a vector, the Jacobian's column order.
Vector6 to_vector(const Joints& q);
/// Inverse of to_vector.
Joints from_vector(const Vector6& v);

/// Joint ranges. The wrist and roll ranges are the paper's (sect. III-C); the pivot and insertion
/// ranges are the installation's (how far the shaft may tilt in the trocar, how deep it may go).
struct Limits {
  double phi_max_rad = 1.3962634015954636;     ///< |phi| <= 80 deg
  double psi_max_rad = 1.3962634015954636;     ///< |psi| <= 80 deg
  double rho_min_m = 0.02;                      ///< the wrist is out of the cannula
  double rho_max_m = 0.30;                      ///< the end effector stays outside the body
  double gamma_max_rad = 3.0543261909900767;    ///< |gamma| <= 175 deg (paper)
  double alpha_max_rad = 1.5707963267948966;    ///< |alpha| < 90 deg (paper)
  double beta_max_rad = 1.5707963267948966;     ///< |beta| < 90 deg (paper)
};

/// How close to the three singularities of eq. (20) a target may come.
struct SingularityGuard {
  double rho_min_m = 0.005;            ///< refuse rho below this (rho = 0: two DOF lost)
  double psi_margin_rad = 0.0349065850398866;    ///< refuse |psi| > 90 deg - 2 deg
  double alpha_margin_rad = 0.0349065850398866;  ///< refuse |alpha| > 90 deg - 2 deg
};

/// Instrument geometry and ranges.
struct Config {
  double tool_length_m = 0.012;   ///< d: wrist centre to tip (thrust + gripper), eq. (4)
  double shaft_length_m = 0.40;   ///< L: end effector (arm mount point) to wrist centre, eq. (15)
  Limits limits;
  SingularityGuard singularity;
};

/// Why a target was refused. Numbered; kOk is 0.
enum class Status : std::uint8_t {
  kOk = 0,
  kNonFinite = 1,           ///< the target holds NaN or infinity
  kNotARotation = 2,        ///< the target's rotation is not orthonormal
  kRhoNearZero = 3,         ///< singularity.rho_min_m: wrist centre too close to the trocar
  kPsiNearSingular = 4,     ///< singularity.psi_margin_rad: |psi| near 90 deg
  kAlphaNearSingular = 5,   ///< singularity.alpha_margin_rad: |alpha| near 90 deg
  kPhiOutOfRange = 6,       ///< limits.phi_max_rad
  kPsiOutOfRange = 7,       ///< limits.psi_max_rad
  kRhoOutOfRange = 8,       ///< limits.rho_min_m / rho_max_m
  kGammaOutOfRange = 9,     ///< limits.gamma_max_rad
  kAlphaOutOfRange = 10,    ///< limits.alpha_max_rad
  kBetaOutOfRange = 11,     ///< limits.beta_max_rad
};

/// A short, stable, human-readable name for a status.
const char* to_string(Status s);

/// Signed distances to the three singular configurations of eq. (20).
struct SingularityMargins {
  double rho_m = 0.0;      ///< rho (singular at 0)
  double cos_psi = 0.0;    ///< cos(psi) (singular at 0, psi = +-90 deg)
  double cos_alpha = 0.0;  ///< cos(alpha) (singular at 0, alpha = +-90 deg)
};

/// The margins of a joint vector.
SingularityMargins singularity_margins(const Joints& q);

/// The first guard of `cfg` that `q` violates, or kOk.
Status check_singularity(const Config& cfg, const Joints& q);

/// The first range of `cfg` that `q` violates, or kOk.
Status check_limits(const Config& cfg, const Joints& q);

/// Pose of frame {i} in the trocar frame {0}, i = 0..6 (index 0 is the identity).
Eigen::Isometry3d frame_pose(const Joints& q, int i);

/// Rotation of frame {3} in {0}; it depends on phi and psi only.
Eigen::Matrix3d rotation_0_3(double phi_rad, double psi_rad);

/// Wrist centre (origin of {4}, {5} and {6}) in {0}.
Eigen::Vector3d wrist_centre(const Joints& q);

/// Tip pose (frame G) in frame {4}: the wrist's two revolutes and the tool offset, `4_6T * 6_GT`.
Eigen::Isometry3d tip_in_frame4(const Config& cfg, double alpha_rad, double beta_rad);

/// Tip pose (frame G) in the trocar frame: forward kinematics, eqs. (1)-(5).
Eigen::Isometry3d forward_kinematics(const Config& cfg, const Joints& q);

/// End-effector (arm mount point) pose in the trocar frame, eqs. (14)-(16):
/// position `-(L - rho) u`, orientation `0_4R`.
Eigen::Isometry3d end_effector_pose(const Config& cfg, const Joints& q);

/// Inverse kinematics, eqs. (3)-(13). `previous`, when given, keeps the roll continuous: of the
/// gamma + 2 k pi that lie in range, the one nearest the previous gamma is taken. On failure `out`
/// is left unchanged.
Status inverse_kinematics(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip,
                          const std::optional<Joints>& previous, Joints& out);

/// The analytic geometric Jacobian of eq. (18): twist (v; w) of the wrist centre in {0} per joint
/// rate (phi, psi, rho, gamma, alpha, beta).
Jacobian jacobian_wrist_centre(const Joints& q);

/// The geometric Jacobian of the tip: (v_tip; w) in {0}.
Jacobian jacobian_tip(const Config& cfg, const Joints& q);

/// det J of eq. (19): -rho^2 cos(psi) cos(alpha).
double jacobian_determinant(const Joints& q);

}  // namespace laprob::vlri
