#pragma once
// The client's test trajectory: a circle of constant bend in (pitch, yaw) with a thrust oscillation,
// faded in and out so that it starts and ends at the home pose (no step for the wrist to follow).

#include "laprob/protocol/messages.hpp"

namespace laprob::wrist_client {

/// Trajectory settings.
struct TrajectoryConfig {
  double duration_s = 3.0;             ///< total length
  double bend_amplitude_rad = 0.349066;  ///< 20 deg circle radius in (pitch, yaw)
  double frequency_hz = 0.5;           ///< circle frequency (thrust at twice it)
  double fade_s = 0.5;                 ///< fade-in and fade-out time
  double thrust_center_m = 6.45e-3;    ///< the firmware's home thrust
  double thrust_amplitude_m = 0.4e-3;  ///< thrust oscillation amplitude
};

/// Setpoint (grip 0) at time `t_s` from the trajectory's start; the home pose outside [0, duration].
protocol::Setpoint<double> sample(const TrajectoryConfig& config, double t_s);

}  // namespace laprob::wrist_client
