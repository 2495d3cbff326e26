#pragma once
/// @file
/// Joint-position servo of the simulated arm, per joint:
///
///   command (arrival t_a) --transport delay tau--> interpolator --r(t)--> 2nd-order servo --> q(t)
///
/// - The interpolator moves the reference r linearly from where it is to the new goal over one
///   command period (as the robot's interpolator spreads an FRI command over its cycle), never
///   faster than qd_max.
/// - The servo: q'' = wn^2 (r - q) - 2 zeta wn q'. Critically damped by default, so it never
///   overshoots its reference in position or speed.
/// - Defaults: f_n = 20 Hz (wn = 125.7 rad/s), zeta = 1 -> -3 dB bandwidth 0.644 f_n = 12.9 Hz;
///   tau = 2 ms. A ramp then lags by tau + T (interpolation) + 2 zeta / wn = 2 + 1 + 15.9 =
///   18.9 ms at T = 1 ms: the order of a position-controlled LBR (10-20 Hz, a few ms).
/// - Braking (a stop or the end of commanding): the reference decelerates at a fixed rate to rest.
/// Integration: semi-implicit Euler at 0.1 ms.

#include <array>
#include <cstdint>

#include "laprob/common/iiwa7.hpp"

namespace laprob::iiwa_sim {

/// Servo parameters.
struct ServoConfig {
  double natural_frequency_hz = 20.0;  ///< f_n of the 2nd-order servo
  double damping_ratio = 1.0;          ///< zeta
  double transport_delay_s = 0.002;    ///< command arrival -> reference (controller latency)
  double step_s = 1e-4;                ///< integration step
  iiwa7::Joints qd_max_rad_s = iiwa7::r800_velocity_limits_rad_s();  ///< interpolator speed cap
  iiwa7::Joints q_min_rad = -iiwa7::r800_position_limits_rad();  ///< braking stops here at the latest
  iiwa7::Joints q_max_rad = iiwa7::r800_position_limits_rad();   ///< (the limit switches)
};

/// Lag of a ramp behind its commands (delay + interpolation + servo), s.
double ramp_lag_s(const ServoConfig& config, double command_period_s) noexcept;

/// The servo of all 7 joints. Time in ns on the caller's clock.
class ServoPlant {
 public:
  /// At rest at q0_rad, time start_ns.
  ServoPlant(const ServoConfig& config, const iiwa7::Joints& q0_rad, std::int64_t start_ns);

  /// A new goal that arrived at arrival_ns, to be reached over duration_s after the delay (it
  /// also releases a freeze()). Goals beyond the queue's capacity (64 in flight) are dropped
  /// (false).
  bool command(std::int64_t arrival_ns, const iiwa7::Joints& goal_rad, double duration_s) noexcept;

  /// Brakes the reference to rest at decel_rad_s2 (per joint), dropping queued goals; it then
  /// holds where it stopped until the next command().
  void brake(double decel_rad_s2) noexcept;

  /// Freezes the arm where it is (drives off: the brakes hold it).
  void freeze() noexcept;

  /// Integrates up to now_ns (in whole steps).
  void advance_to(std::int64_t now_ns) noexcept;

  /// Measured position.
  const iiwa7::Joints& q_rad() const noexcept { return q_; }
  /// Measured velocity.
  const iiwa7::Joints& qd_rad_s() const noexcept { return qd_; }
  /// Interpolated reference.
  const iiwa7::Joints& reference_rad() const noexcept { return r_; }
  /// Reference velocity.
  const iiwa7::Joints& reference_velocity_rad_s() const noexcept { return rv_; }
  /// Whether braking is in progress.
  bool braking() const noexcept { return braking_; }
  /// Whether reference and arm are at rest (|velocity| < 1e-4 rad/s, braking over).
  bool at_rest() const noexcept;
  /// Time integrated to.
  std::int64_t time_ns() const noexcept { return t_ns_; }
  /// Configuration.
  const ServoConfig& config() const noexcept { return config_; }

 private:
  struct Pending {
    std::int64_t effective_ns = 0;
    iiwa7::Joints goal = iiwa7::Joints::Zero();
    double duration_s = 0.0;
  };
  void start_segment(const Pending& p) noexcept;
  void substep(double h) noexcept;

  ServoConfig config_;
  double wn_;
  std::int64_t step_ns_;
  std::int64_t t_ns_;
  iiwa7::Joints q_;
  iiwa7::Joints qd_ = iiwa7::Joints::Zero();
  iiwa7::Joints r_;
  iiwa7::Joints rv_ = iiwa7::Joints::Zero();
  iiwa7::Joints goal_;
  iiwa7::Joints segment_speed_ = iiwa7::Joints::Zero();
  bool braking_ = false;
  bool frozen_ = false;
  double brake_decel_ = 0.0;
  static constexpr std::size_t kQueue = 64;
  std::array<Pending, kQueue> queue_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace laprob::iiwa_sim
