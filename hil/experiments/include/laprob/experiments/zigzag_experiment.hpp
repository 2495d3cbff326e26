#pragma once
/// @file Experiment B (paper sect. IV-B, Fig. 10): pins in a phantom touched in a zigzag that
/// mimics stitching. Two staggered rows of pin heads at one depth; the operator goes A0 B0 A1 B1 ...
/// (and back, for more passes), each move a minimum-jerk stroke with a small lift of the tip
/// between pins (a stitch's arc), a dwell on each pin, an aim error per pin and the hand's tremor;
/// the tool keeps its orientation (pointing down the trocar axis). Commanded (the daemon's tip
/// target) and executed (FK of the measured joints) paths are recorded at 1 kHz.
#include <string>
#include <vector>

#include "laprob/experiments/recording.hpp"
#include "laprob/experiments/setup.hpp"
#include "laprob/experiments/statistics.hpp"
#include "laprob/experiments/teleop_hand.hpp"

namespace laprob::experiments {

/// A pin head.
struct Pin {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::string name;  ///< "A0", "B0", ...
};

/// The pins of the phantom (file comment).
std::vector<Pin> phantom_pins(const ZigzagConfig& c);

/// One touch of a pin in the path.
struct Visit {
  std::size_t pin = 0;            ///< index into the pins
  double arrive_s = 0.0;          ///< the stroke to it ends
  double leave_s = 0.0;           ///< the dwell ends
  Eigen::Vector3d aim_m = Eigen::Vector3d::Zero();  ///< where the operator aimed
};

/// The seeded zigzag path (file comment).
class ZigzagTrajectory : public TipTrajectory {
 public:
  ZigzagTrajectory(const Eigen::Matrix3d& R_tool, const ZigzagConfig& config, const std::vector<Pin>& pins,
                   std::uint64_t seed);
  Eigen::Isometry3d at(double t_s) const override;
  double duration_s() const override { return duration_s_; }
  const std::vector<Visit>& visits() const { return visits_; }

 private:
  struct Stroke {
    double start_s, duration_s;
    Eigen::Vector3d from_m, to_m;
  };
  Eigen::Matrix3d R_tool_;
  double lift_m_;
  std::vector<Stroke> strokes_;
  std::vector<Visit> visits_;
  double duration_s_ = 0.0;
};

/// Closest approach to a pin during one visit.
struct VisitResult {
  std::size_t pin = 0;
  double commanded_m = 0.0;  ///< min |commanded - pin centre| over the visit (+-0.25 s)
  double executed_m = 0.0;   ///< min |executed - pin centre|
  bool hit = false;          ///< executed within the pin's radius
};

/// One run's outcome.
struct ZigzagResult {
  Variant variant;
  bool ok = false;
  std::string error;
  std::vector<Sample> samples;
  std::vector<Pin> pins;
  std::vector<VisitResult> visits;
  Vec3Stats error_m;             ///< executed - commanded per axis, same instant
  RunningStats error_norm_m;     ///< |executed - commanded| (rms: the tracking error)
  RunningStats path_deviation_m; ///< distance of the executed point to the commanded path (+-1 s)
  LagEstimate tip_lag;           ///< the executed tip's lag behind the commanded one
  LagReport lags;
  double path_length_m = 0.0;    ///< commanded
  std::uint64_t ik_refused = 0;
  std::uint64_t teleop_limited = 0;   ///< recorded cycles in which a teleop rate limit or guard acted
  std::string teleop_limited_by;      ///< the same per reason, "reason=cycles ..." (LimitCounter)
  std::uint64_t arm_guard_limited = 0;  ///< recorded cycles the FRI command guard clamped
  std::uint64_t arm_guard_refused = 0;  ///< ... and refused (the arm held: the run fails)
};

/// Runs experiment B for one variant.
ZigzagResult run_zigzag(const ExperimentSetup& setup, const Variant& variant, bool keep_samples);

}  // namespace laprob::experiments
