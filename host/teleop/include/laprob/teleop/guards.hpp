#pragma once
/// @file
/// The guards of the tip target, in the order the pipeline applies them after the tremor filter:
/// workspace (box, cone, insertion depth) -> rate limit -> instrument (singularities, joint ranges).
///
/// - Workspace walls clamp: the target slides along a wall. They are relative to the last target:
///   a target already outside a wall (e.g. engaged there) may move back in but never further out,
///   so no guard ever pulls the tool on its own.
/// - The rate limit bounds the step from the last target per cycle (position and angle).
/// - The instrument guard refuses to enter: when the candidate has no in-range, non-singular
///   inverse kinematics (vlri::inverse_kinematics with the teleop's margins), or its wrist bend
///   exceeds the bend limit (what the wrist accepts), the target stops at the last safe point of
///   the segment from the last target (bisection), i.e. at the guard. Like the walls, the bend
///   limit is widened to the last target's bend: a tool bent beyond it may unbend, never bend more.

#include <Eigen/Geometry>
#include <optional>

#include "laprob/common/vlri.hpp"
#include "laprob/teleop/teleop_state.hpp"

namespace laprob::teleop {

/// The allowed region of the tip target, in the trocar frame.
struct Workspace {
  Eigen::Vector3d box_min_m{-0.08, -0.08, 0.0};   ///< tip position, per axis
  Eigen::Vector3d box_max_m{0.08, 0.08, 0.27};
  double cone_half_angle_rad = 1.0471975511965976;  ///< 60 deg: shaft (trocar -> wrist centre) about +z
  double insertion_min_m = 0.03;                    ///< trocar to wrist centre (rho)
  double insertion_max_m = 0.25;
};

/// Clamps `candidate` into the workspace, with every wall widened to include `last` (see above).
/// The orientation is kept; position moves. Sets the reason of each wall that acted.
Eigen::Isometry3d apply_workspace(const Workspace& ws, double tool_length_m, const Eigen::Isometry3d& last,
                                  const Eigen::Isometry3d& candidate, ReasonSet& reasons);

/// Limits the step from `from` to `to` to `max_step_m` and `max_step_rad`.
Eigen::Isometry3d rate_limit(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double max_step_m,
                             double max_step_rad, ReasonSet& reasons);

/// Interpolates two poses: position linearly, orientation by slerp (t in [0, 1]).
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t);

/// The reason that stands for a refusal of the instrument's inverse kinematics.
Reason reason_for(vlri::Status s);

/// The wrist's bend: the angle between the shaft axis z4 and the tool axis, whose z4 component is
/// cos(alpha) cos(beta) (vlri FK), so acos(cos(alpha) cos(beta)). It is the real wrist's
/// hypot(w_x, w_y) for the same tool direction (exact::task_from_vlri), what the wrist's setpoint
/// guard bounds by its MaxBend.
double bend_rad(const vlri::Joints& q);

/// The instrument guard's answer.
struct InstrumentGuardResult {
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();  ///< the accepted target
  vlri::Joints joints;                                       ///< its inverse kinematics (if ok)
  bool joints_valid = false;                                 ///< false only when `last` itself is refused
  vlri::Status refused = vlri::Status::kOk;                  ///< the candidate's IK refusal (kOk: none)
  bool bend_refused = false;                                 ///< the candidate bends beyond the limit
};

/// Accepts `candidate` if the instrument can reach it; otherwise stops at the last reachable point of
/// the segment from `last` (`bisection_steps` halvings), or holds `last` when the whole segment is
/// refused. Sets the reason of the candidate's refusal. `last_joints`: the inverse kinematics of
/// `last` (the pipeline keeps them with its target; also the roll-continuity seed), or empty when
/// not known, and then `last` is solved here.
InstrumentGuardResult apply_instrument_guard(const vlri::Config& instrument, int bisection_steps,
                                             const Eigen::Isometry3d& last,
                                             const std::optional<vlri::Joints>& last_joints,
                                             const Eigen::Isometry3d& candidate, ReasonSet& reasons);

/// The same with a bend limit: a candidate whose bend_rad exceeds max(max_bend_rad, the last
/// target's bend) is refused too (Reason::kBendLimit) and the target stops at the bend limit.
InstrumentGuardResult apply_instrument_guard(const vlri::Config& instrument, double max_bend_rad,
                                             int bisection_steps, const Eigen::Isometry3d& last,
                                             const std::optional<vlri::Joints>& last_joints,
                                             const Eigen::Isometry3d& candidate, ReasonSet& reasons);

}  // namespace laprob::teleop
