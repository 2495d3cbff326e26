#pragma once
/// @file The host's guard on every setpoint: nothing outside the protocol's ranges (or the node's
/// configured workspace) is ever put on the bus. The codec would saturate such a value silently;
/// the guard refuses it instead, so the caller learns that its command was not sent.

#include <cstdint>

#include "laprob/protocol/messages.hpp"

namespace laprob::wrist_link {

/// The node's workspace as the host believes it is configured (the node's parameters MaxBend,
/// ThrustMin/Max, GripMin/Max). Defaults: the parameter table's defaults.
struct SetpointLimits {
  double max_bend_rad = 0.0;  ///< largest hypot(pitch, yaw) (parameter MaxBend)
  double min_thrust_m = 0.0;  ///< parameter ThrustMin
  double max_thrust_m = 0.0;  ///< parameter ThrustMax
  double min_grip_rad = 0.0;  ///< parameter GripMin
  double max_grip_rad = 0.0;  ///< parameter GripMax
};

/// SetpointLimits with the defaults of protocol/parameters.hpp.
SetpointLimits default_setpoint_limits();

/// Verdict of check_setpoint().
enum class SetpointCheck : std::uint8_t {
  kOk = 0,              ///< may be sent
  kNotFinite = 1,       ///< a field is NaN or infinite
  kOutsideProtocol = 2, ///< a field is outside the Setpoint signal's [min, max] (message_table.hpp)
  kOutsideWorkspace = 3,  ///< inside the protocol's ranges but outside `limits` (bend, thrust, grip)
};

/// Short stable name, e.g. "outside-protocol".
const char* to_string(SetpointCheck check);

/// Checks `sp` against the protocol's signal ranges, then against `limits`. `field` (optional)
/// receives the name of the first offending signal ("Pitch", "Yaw", "Thrust", "Grip", "Bend").
SetpointCheck check_setpoint(const protocol::Setpoint<double>& sp, const SetpointLimits& limits,
                             const char** field = nullptr);

}  // namespace laprob::wrist_link
