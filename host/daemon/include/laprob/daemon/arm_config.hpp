#pragma once
/// @file
/// The YAML description of the driving mechanism (issue 9; config/arms/*.yaml) read into
/// arms::Description:
///
///   name: ur5e
///   kind: serial_dls                 # iiwa7_closed_form | serial_dls | remote_centre
///   dh_convention: standard          # standard | modified (Craig)
///   joints:                          # j1, j2, ... in order; 6 or 7 (serial), 4 (remote centre)
///     j1: {type: revolute, a_m: 0.0, alpha_deg: 90.0, d_m: 0.1625, theta_deg: 0.0,
///          min_deg: -360.0, max_deg: 360.0, max_speed_deg_s: 180.0}
///     j3: {type: prismatic, ..., min_m: 0.0, max_m: 0.24, max_speed_m_s: 0.2}
///   base: {position_m: [...], rpy_deg: [...]}     # optional: base -> DH frame 0
///   flange: {position_m: [...], rpy_deg: [...]}   # optional: last DH frame -> flange
///   home_deg: [...]                  # optional: cold-start seed (revolute joints only)
///   limit_margin_deg: 5.0            # iiwa7_closed_form: soft margin from the limits
///   dls: {tolerance_m, tolerance_rad, max_iterations, cold_start_max_iterations, damping_m,
///         max_step_deg, max_step_m, max_joint_jump_deg, limit_weight_rad2, posture_weight,
///         elbow_weight_rad_per_m, elbow_frame}       # optional, serial_dls
///   remote_centre:                   # remote_centre only
///     trocar: {...}                  # the trocar frame {0} (the remote centre) in the base
///     tool_mount: {...}              # the instrument's mount frame on the flange
///     map: {j1: {virtual: phi, scale: -1.0, offset_deg: 0.0},
///           j3: {virtual: insertion, scale: 1.0, offset_m: 0.4318}, ...}
///     rho_min_m: 0.005               # eq. (20) guards
///     psi_margin_deg: 2.0
///     rcm_tolerance_m: 1.0e-9
///
/// Every key is range-checked; arms::validate runs on the result; every error is a config::Error
/// naming the file, line and key.
#include <string>

#include "laprob/common/arms/description.hpp"
#include "laprob/config/reader.hpp"

namespace laprob::daemon {

/// Reads a description from a section that holds one (the layout above), or from the file named
/// by its only key `file:` (relative paths resolved against `base_dir`).
arms::Description read_arm_description(config::Section s, const std::string& base_dir = ".");

/// Loads a description file (e.g. config/arms/ur5e.yaml); unknown keys are errors.
arms::Description load_arm_description(const std::string& path);

/// The daemon file's `mechanism:` section (config.hpp, mechanism.hpp): a description, inline (the layout above)
/// or `file: <path>` (relative to the directory of `source`, the daemon file), with, beside
/// `file:`, an optional `kind:` that overrides the file's (e.g. serial_dls: the generic solver on
/// the iiwa's own table). The daemon's arm link is FRI: the mechanism must have 6 or 7 joints
/// (a 6-axis arm's JointValues carry 6 values).
arms::Description read_mechanism(config::Section s, const std::string& source);

}  // namespace laprob::daemon
