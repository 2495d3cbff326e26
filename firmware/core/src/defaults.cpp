#include "laprob/firmware/can_interface.hpp"
#include "laprob/firmware/controller.hpp"
#include "laprob/protocol/parameters.hpp"

namespace laprob::firmware {

ControllerConfig default_controller_config() {
  ControllerConfig c;
  // Motor coordinate x = q - offset puts the lower hard stop at x = 0. Over the scanned workspace
  // (|w| <= 90 deg, s = 5.7..7.2 mm) the proposal wrist needs q = -3.40..+3.28 mm; the stops sit
  // at q = -3.8 / +3.8 mm (7.6 mm stroke), the soft limits 0.2 mm inside them.
  c.kinematics = KinematicsConfig{};
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    c.limits.stroke_min_m[m] = 0.2e-3f;
    c.limits.stroke_max_m[m] = 7.4e-3f;
    c.homing.stop_position_m[m] = 0.0f;
  }
  c.homing.home_pose.w_x_rad = 0.0f;
  c.homing.home_pose.w_y_rad = 0.0f;
  c.homing.home_pose.thrust_m = c.kinematics.geometry.home_thrust_m;
  // The protocol's parameter table is the one source of the tunable defaults: apply each through
  // the same path a ParamWrite takes (tests/firmware checks every one is accepted).
  CanInterfaceConfig can;
  for (const protocol::ParamDef& p : protocol::kParameters) {
    if (p.writable) (void)write_parameter(c, can, static_cast<uint8_t>(p.id), p.default_value);
  }
  return c;
}

}  // namespace laprob::firmware
