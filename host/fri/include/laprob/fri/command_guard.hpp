#pragma once
/// @file
/// The command guard every joint-position command passes before it is encoded: position limits,
/// per-cycle velocity and acceleration limits, a braking bound that keeps the arm able to stop
/// before a position limit, and refusal of non-finite, missing or discontinuous targets. Nothing is
/// ever sent raw: a violation is limited or the target refused (the arm then holds, braking within
/// the acceleration limit), and each is reported.
///
/// Per joint the guard is a time-optimal velocity + acceleration limited tracker of the target
/// stream: it accelerates at most qdd_max * dt per cycle, never exceeds qd_max, and starts to brake
/// in time (the discrete stopping distance of v^2 / (2 a) + v dt / 2, exact on the cycle grid), so a
/// step target is reached in about the minimum time without overshoot, and a target that moves
/// within the limits passes through unchanged (the target's own velocity is fed forward).
///
/// Refusal is for discontinuities of the target stream, not for the lag the limits create: a target
/// is refused only when it is farther than refuse_distance_rad both from the last command and from
/// the last accepted target. A fast but continuous stream is therefore followed (rate-limited) and
/// converged on once it slows; a jump is refused, and stays refused while the stream stays away
/// (GuardReport::persistent after max_refusals_in_row commands: the caller must raise a fault).

#include <cstdint>

#include "laprob/common/iiwa7.hpp"

namespace laprob::fri {

/// Limits of the guard. Defaults: the iiwa 7 R800 (design.md sect. 3).
struct GuardConfig {
  /// Position limits q_min_rad / q_max_rad and velocity limits qd_max_rad_s (R800 by default; the
  /// daemon puts its driving mechanism's there, issue 9), for the first joint_count joints.
  iiwa7::Config arm;
  /// Joints the arm has (6 or 7; 1..7 accepted): the guard limits joints 1..joint_count; the slots
  /// beyond stay 0 in every command it returns (the LBR: 7; a 6-axis arm on the same link: 6).
  int joint_count = iiwa7::kNumJoints;
  /// Acceleration limits, rad/s^2. KUKA publishes none for the R800: 10 rad/s^2 on every joint is
  /// this project's proposal (configuration, not a datasheet figure).
  iiwa7::Joints qdd_max_rad_s2 = iiwa7::Joints::Constant(10.0);
  /// A target farther than this (largest joint) from the last command AND from the last accepted
  /// target is refused: a jump of the target stream (a cycle moves at most qd_max * dt, about 3 mrad
  /// at 1 ms: a target stream that jumps 0.1 rad is an upstream error). The guard's own lag behind a
  /// fast but continuous stream is not a jump.
  double refuse_distance_rad = 0.1;
  /// This many refused targets in a row make the refusal persistent (GuardReport::persistent): the
  /// daemon faults (arm.max_guard_refusals).
  int max_refusals_in_row = 10;
};

/// What the guard did to one command. Masks: bit i is joint i+1.
struct GuardReport {
  std::uint8_t position_mask = 0;      ///< target outside [q_min, q_max]: clamped
  std::uint8_t velocity_mask = 0;      ///< target farther than qd_max * dt: not reached this cycle
  /// Target not reached because of the acceleration limit: the velocity change it asks for is above
  /// qdd_max * dt, or the joint must already brake to stop on it.
  std::uint8_t acceleration_mask = 0;
  std::uint8_t braking_mask = 0;       ///< velocity towards a limit too high to stop in time: cut
  bool refused_missing = false;        ///< no target given: held
  bool refused_non_finite = false;     ///< a NaN/inf target joint: held
  bool refused_distance = false;       ///< target jumped beyond refuse_distance_rad: held
  bool invalid_period = false;         ///< dt not finite and > 0: held (no motion at all)
  bool seeded = false;                 ///< this command (re)started the guard from a position
  /// Refused targets in a row, this one included (0 when this one was accepted or none was given).
  std::uint32_t refused_in_row = 0;
  /// refused_in_row reached GuardConfig::max_refusals_in_row: the arm holds until the target
  /// stream comes back; the caller must report a fault.
  bool persistent = false;
  /// For refused_distance: the target's distance (largest joint) from the nearer of the last command
  /// and the last accepted target, rad; joint (0-based) of the largest distance to the last command.
  double jump_rad = 0.0;
  int jump_joint = -1;
  /// Largest |accepted target - command| after this command (the guard's lag), rad.
  double lag_rad = 0.0;
  /// Any clamping.
  bool limited() const noexcept {
    return (position_mask | velocity_mask | acceleration_mask | braking_mask) != 0;
  }
  /// Any refusal.
  bool refused() const noexcept {
    return refused_missing || refused_non_finite || refused_distance || invalid_period;
  }
};

/// Counts of guarded commands since construction.
struct GuardCounters {
  std::uint64_t commands = 0;      ///< commands through step()
  std::uint64_t seeds = 0;         ///< seed() calls
  std::uint64_t limited = 0;       ///< commands with any clamping
  std::uint64_t position = 0;      ///< commands with position_mask != 0
  std::uint64_t velocity = 0;      ///< ... velocity_mask
  std::uint64_t acceleration = 0;  ///< ... acceleration_mask
  std::uint64_t braking = 0;       ///< ... braking_mask
  std::uint64_t refused = 0;       ///< commands with any refusal
  std::uint64_t persistent = 0;    ///< commands with GuardReport::persistent
  double max_lag_rad = 0.0;        ///< largest GuardReport::lag_rad
};

/// Per-cycle joint-position guard. Holds the last command and its velocity (finite differences at
/// the nominal command period) and the last accepted target; owns no configuration (moteus style:
/// const Config&).
class CommandGuard {
 public:
  /// `config` must outlive the guard.
  explicit CommandGuard(const GuardConfig& config) : config_(&config) {}

  /// Restarts from position q_rad at rest (commanding starts from the measured / IPO position; no
  /// jump). q_rad is clamped into the position limits (reported in *report when given).
  void seed(const iiwa7::Joints& q_rad, GuardReport* report = nullptr) noexcept;

  /// Forgets the last command: step() refuses until the next seed().
  void reset() noexcept { seeded_ = false; }

  /// Whether a start position is known.
  bool seeded() const noexcept { return seeded_; }

  /// Guards one command: `target_rad` (nullptr = none: hold) after `dt_s` (the nominal command
  /// period, send period * receive multiplier). Returns the joints to send; *report says what was
  /// done. Without a seed it returns the zero vector with invalid_period set: the caller must seed.
  iiwa7::Joints step(const iiwa7::Joints* target_rad, double dt_s, GuardReport* report) noexcept;

  /// Last command sent.
  const iiwa7::Joints& last_rad() const noexcept { return q_last_rad_; }
  /// Velocity of the last command (finite difference).
  const iiwa7::Joints& last_velocity_rad_s() const noexcept { return qd_last_rad_s_; }
  /// Last accepted target (the seed position after a seed).
  const iiwa7::Joints& last_target_rad() const noexcept { return target_last_rad_; }
  /// Counters since construction.
  const GuardCounters& counters() const noexcept { return counters_; }

 private:
  const GuardConfig* config_;
  bool seeded_ = false;
  iiwa7::Joints q_last_rad_ = iiwa7::Joints::Zero();
  iiwa7::Joints qd_last_rad_s_ = iiwa7::Joints::Zero();
  iiwa7::Joints target_last_rad_ = iiwa7::Joints::Zero();
  /// target_last_rad_ was the previous command's target: its finite difference is the stream's
  /// velocity (false after a seed or a refusal: the next target is taken as at rest).
  bool target_continuous_ = false;
  std::uint32_t refused_in_row_ = 0;
  GuardCounters counters_;
};

}  // namespace laprob::fri
