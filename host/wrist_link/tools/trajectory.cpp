#include "trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::wrist_client {

namespace {

constexpr double kPi = 3.14159265358979323846;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

protocol::Setpoint<double> sample(const TrajectoryConfig& c, double t_s) {
  protocol::Setpoint<double> sp;
  sp.thrust_m = c.thrust_center_m;
  if (!(t_s > 0.0 && t_s < c.duration_s)) return sp;
  const double fade = c.fade_s > 0.0 ? smoothstep(t_s / c.fade_s) * smoothstep((c.duration_s - t_s) / c.fade_s) : 1.0;
  const double w = 2.0 * kPi * c.frequency_hz;
  sp.pitch_rad = c.bend_amplitude_rad * fade * std::sin(w * t_s);
  sp.yaw_rad = c.bend_amplitude_rad * fade * (1.0 - std::cos(w * t_s));
  sp.thrust_m = c.thrust_center_m + c.thrust_amplitude_m * fade * std::sin(2.0 * w * t_s);
  return sp;
}

}  // namespace laprob::wrist_client
