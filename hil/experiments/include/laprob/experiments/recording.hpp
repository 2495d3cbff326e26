#pragma once
/// @file One 1 kHz sample of an experiment: commanded and executed tip, and the commands and
/// measurements of both subsystems (for the lag identification), plus CSV output.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "laprob/common/iiwa7.hpp"
#include "laprob/experiments/lockstep_rig.hpp"
#include "laprob/experiments/statistics.hpp"

namespace laprob::experiments {

/// One cycle's record.
struct Sample {
  double t_s = 0.0;                                   ///< time in the trajectory
  Eigen::Vector3d tip_cmd_m = Eigen::Vector3d::Zero();     ///< the daemon's tip target
  Eigen::Vector3d tip_exec_m = Eigen::Vector3d::Zero();    ///< FK of the measured arm and wrist, same instant
  Eigen::Vector3d tip_daemon_m = Eigen::Vector3d::Zero();  ///< the daemon's own measured tip
  double orientation_error_rad = 0.0;                 ///< target vs executed tool orientation
  iiwa7::Joints arm_ik_rad = iiwa7::Joints::Zero();   ///< the IK's arm joints
  iiwa7::Joints arm_sent_rad = iiwa7::Joints::Zero(); ///< what went to FRI (compensated or not)
  iiwa7::Joints arm_meas_rad = iiwa7::Joints::Zero(); ///< measured
  Eigen::Vector3d wrist_ik = Eigen::Vector3d::Zero();    ///< the IK's (w_x, w_y, s)
  Eigen::Vector3d wrist_sent = Eigen::Vector3d::Zero();  ///< the setpoint sent
  Eigen::Vector3d wrist_meas = Eigen::Vector3d::Zero();  ///< measured
  double gamma_cmd_rad = 0.0;                         ///< the IK's roll
};

/// The sample of the rig's last cycle at trajectory time t_s.
Sample sample_of(const LockstepRig& rig, double t_s);

/// Lags of the two subsystems: from the IK's output and from what was sent, to what was measured.
struct LagReport {
  LagEstimate arm_from_ik;      ///< arm joints: IK -> measured
  LagEstimate wrist_from_ik;    ///< wrist bend: IK -> measured
  LagEstimate arm_from_sent;    ///< arm joints: FRI command -> measured
  LagEstimate wrist_from_sent;  ///< wrist bend: CAN setpoint -> measured
};
/// Identifies the lags (estimate_lag, shifts up to max_lag_samples).
LagReport identify_lags(const std::vector<Sample>& samples, double period_s, int max_lag_samples);

/// Counts what limited the commands over a recording: the teleop pipeline's rate limits and guards
/// (reasons kRateLimitPosition and up), and the FRI command guard (clamped / refused commands).
class LimitCounter {
 public:
  /// Starts counting now.
  void start(const LockstepRig& rig);
  /// After each recorded cycle.
  void add(const LockstepRig& rig);
  std::uint64_t teleop_limited() const { return teleop_; }
  /// "reason=cycles" for each counted teleop reason that acted (teleop::to_string names), space-separated.
  std::string teleop_limited_by() const;
  std::uint64_t arm_limited(const LockstepRig& rig) const;
  std::uint64_t arm_refused(const LockstepRig& rig) const;

 private:
  std::uint64_t teleop_ = 0;
  std::array<std::uint64_t, teleop::kReasonCount> by_reason_{};  // cycles each counted reason acted in
  std::uint64_t limited0_ = 0;
  std::uint64_t refused0_ = 0;
};

/// Writes the samples as CSV (mm, deg), every `decimation`-th row; false on an I/O error.
bool write_samples_csv(const std::string& path, const std::vector<Sample>& samples, int decimation = 1);

}  // namespace laprob::experiments
