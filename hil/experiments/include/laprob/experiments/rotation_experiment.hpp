#pragma once
/// @file Experiment A (paper sect. IV-A, Table II): the tip is held at a fixed point of the trocar
/// frame while the operator turns the tool through pitch, yaw and roll; the executed tip (forward
/// kinematics of the measured arm joints and the measured wrist, one instant) is recorded at 1 kHz
/// and its mean and standard deviation per axis compared with the commanded point.
///
/// The operator's angular trajectory (RotationTrajectory): the tool orientation is that of the
/// instrument with its shaft along the trocar axis, rolled by gamma, with the wrist bent by
/// w = (w_x, w_y) (exact::forward_kinematics); (w_x, w_y, gamma) follow overlapping minimum-jerk
/// submovements between seeded waypoints (bend in [min_bend_fraction, 1] x max_bend at any azimuth,
/// roll in [min_roll, max_roll]), durations from the peak rate, blending into each other or pausing: smooth,
/// all three axes at once, covering the wrist's range. The tip position is held exactly (the
/// paper: "the translational trajectory is fixed"); the hand's orientation tremor is on top.
#include <string>
#include <vector>

#include "laprob/common/exact_instrument.hpp"
#include "laprob/experiments/hand.hpp"
#include "laprob/experiments/recording.hpp"
#include "laprob/experiments/setup.hpp"
#include "laprob/experiments/statistics.hpp"
#include "laprob/experiments/teleop_hand.hpp"

namespace laprob::experiments {

/// The seeded angular trajectory about a fixed tip (file comment).
class RotationTrajectory : public TipTrajectory {
 public:
  RotationTrajectory(const exact::Config& instrument, double thrust_m, const RotationConfig& config, std::uint64_t seed);
  Eigen::Isometry3d at(double t_s) const override;
  double duration_s() const override { return config_.duration_s; }
  /// (w_x, w_y, gamma) at t_s.
  Eigen::Vector3d angles_at(double t_s) const;
  std::size_t submovements() const { return motion_.size(); }

 private:
  exact::Config instrument_;
  double thrust_m_;
  RotationConfig config_;
  Submovements motion_;
};

/// What the operator's trajectory covered.
struct Coverage {
  double max_bend_rad = 0.0;       ///< largest |w| commanded
  double min_roll_rad = 0.0;       ///< roll range commanded
  double max_roll_rad = 0.0;
  double mean_rate_rad_s = 0.0;    ///< mean angular speed of the intended tool orientation
  double peak_rate_rad_s = 0.0;    ///< its peak
  std::size_t submovements = 0;
};
Coverage coverage_of(const RotationTrajectory& t, double period_s);

/// One run's outcome.
struct RotationResult {
  Variant variant;
  bool ok = false;
  std::string error;                 ///< why not ok
  std::vector<Sample> samples;       ///< 1 kHz over the trajectory (kept when asked)
  Vec3Stats exec_m;                  ///< executed tip (Table II)
  Vec3Stats cmd_m;                   ///< the daemon's tip target
  Vec3Stats daemon_m;                ///< the daemon's own measured tip
  RunningStats error_m;              ///< |executed - commanded|
  RunningStats orientation_error_rad;
  LagReport lags;
  Coverage coverage;
  std::uint64_t ik_refused = 0;
  std::uint64_t teleop_limited = 0;   ///< recorded cycles in which a teleop rate limit or guard acted
  std::string teleop_limited_by;      ///< the same per reason, "reason=cycles ..." (LimitCounter)
  std::uint64_t arm_guard_limited = 0;  ///< recorded cycles the FRI command guard clamped
  std::uint64_t arm_guard_refused = 0;  ///< ... and refused (the arm held: the run fails)
  double setup_s = 0.0;              ///< simulated time from enable to the start of the recording
};

/// Runs experiment A for one variant (keep_samples: keep the 1 kHz record in the result).
RotationResult run_rotation(const ExperimentSetup& setup, const Variant& variant, bool keep_samples);

}  // namespace laprob::experiments
