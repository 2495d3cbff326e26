#pragma once
/// @file
/// Tremor filter of the tip target: a critically damped second-order low-pass, built as two equal
/// first-order stages in cascade (a double real pole at the cutoff), on position and, through
/// slerp, on orientation. Each stage is the exact discretisation
/// `y_k = y_{k-1} + a (u_k - y_{k-1})`, `a = 1 - exp(-2 pi f_c T)`: no overshoot, unity DC gain.
///
/// At the default f_c = 6 Hz, T = 1 ms (the daemon's cycle), the gain is -0.24 dB at 1 Hz (0.973),
/// -3 dB at 3.86 Hz, -11.5 dB at 10 Hz (0.265), i.e. physiological tremor (8-12 Hz) is cut to about
/// a quarter while voluntary motion (< 2 Hz) passes; the price is a lag of 2 / (2 pi f_c) = 53 ms at
/// low frequency. The state is reset to the hold pose on engage and on clutch release, so the
/// filter never pulls the tool towards an old target.

#include <Eigen/Geometry>

namespace laprob::teleop {

/// Settings of the tremor filter.
struct TremorFilterConfig {
  bool enabled = true;
  double cutoff_Hz = 6.0;    ///< the double pole (each stage's -3 dB frequency)
  double period_s = 0.001;   ///< the cycle the filter runs at
};

/// The two stages' outputs (logged).
struct TremorFilterState {
  Eigen::Vector3d p_stage1_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_stage2_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_stage1 = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond q_stage2 = Eigen::Quaterniond::Identity();
};

/// Sets both stages to `pose` (no transient from it).
void reset_filter(TremorFilterState& state, const Eigen::Isometry3d& pose);

/// One cycle: filters `input` and returns the filtered pose.
Eigen::Isometry3d filter(const TremorFilterConfig& cfg, TremorFilterState& state, const Eigen::Isometry3d& input);

/// The per-stage smoothing factor a = 1 - exp(-2 pi f_c T).
double stage_factor(const TremorFilterConfig& cfg);

/// The filter's exact discrete-time magnitude response at `frequency_Hz` (1 when disabled).
double gain(const TremorFilterConfig& cfg, double frequency_Hz);

}  // namespace laprob::teleop
