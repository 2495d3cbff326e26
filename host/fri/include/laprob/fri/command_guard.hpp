#pragma once
/// @file
/// The command guard every joint-position command passes before it is encoded: position limits,
/// per-cycle velocity limits (iiwa7::guard_step), per-cycle acceleration limits, a braking bound
/// that keeps the arm able to stop before a position limit, and refusal of non-finite, missing or
/// far-off targets. Nothing is ever sent raw: a violation is clamped or the target refused (the
/// arm then holds, braking within the acceleration limit), and each is reported.

#include <cstdint>

#include "laprob/common/iiwa7.hpp"

namespace laprob::fri {

/// Limits of the guard. Defaults: the iiwa 7 R800 (design.md sect. 3).
struct GuardConfig {
  /// Position limits q_min_rad / q_max_rad and velocity limits qd_max_rad_s (R800 by default).
  iiwa7::Config arm;
  /// Acceleration limits, rad/s^2. KUKA publishes none for the R800: 10 rad/s^2 on every joint is
  /// this project's proposal (configuration, not a datasheet figure).
  iiwa7::Joints qdd_max_rad_s2 = iiwa7::Joints::Constant(10.0);
  /// A target farther than this from the last command on any joint is refused (a cycle moves at
  /// most qd_max * dt, about 3 mrad at 1 ms: a target 0.1 rad away is an upstream error).
  double refuse_distance_rad = 0.1;
};

/// What the guard did to one command. Masks: bit i is joint i+1.
struct GuardReport {
  std::uint8_t position_mask = 0;      ///< target outside [q_min, q_max]: clamped
  std::uint8_t velocity_mask = 0;      ///< step above qd_max * dt: clamped
  std::uint8_t acceleration_mask = 0;  ///< velocity change above qdd_max * dt: clamped
  std::uint8_t braking_mask = 0;       ///< velocity towards a limit too high to stop in time: cut
  bool refused_missing = false;        ///< no target given: held
  bool refused_non_finite = false;     ///< a NaN/inf target joint: held
  bool refused_distance = false;       ///< target beyond refuse_distance_rad: held
  bool invalid_period = false;         ///< dt not finite and > 0: held (no motion at all)
  bool seeded = false;                 ///< this command (re)started the guard from a position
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
};

/// Per-cycle joint-position guard. Holds the last command and its velocity (finite differences at
/// the nominal command period); owns no configuration (moteus style: const Config&).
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
  /// Counters since construction.
  const GuardCounters& counters() const noexcept { return counters_; }

 private:
  const GuardConfig* config_;
  bool seeded_ = false;
  iiwa7::Joints q_last_rad_ = iiwa7::Joints::Zero();
  iiwa7::Joints qd_last_rad_s_ = iiwa7::Joints::Zero();
  GuardCounters counters_;
};

}  // namespace laprob::fri
