#pragma once
/// @file Settings of one host-to-node link, with units and the reason for each default.

#include <cstdint>

#include "laprob/protocol/e2e.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/wrist_link/setpoint_guard.hpp"

namespace laprob::wrist_link {

/// Settings of a WristLink. All times are on the clock the caller passes to update().
struct LinkConfig {
  /// The node driven (1..15).
  std::uint8_t node_id = protocol::kDefaultNodeId;
  /// No accepted Heartbeat for this long -> kNodeLost. 3.5 heartbeat periods (10 ms): one or two
  /// lost heartbeats are tolerated, a silent node is noticed within 35 ms.
  double heartbeat_timeout_s = 0.035;
  /// A gap of this length in the node's frames (its 1 kHz JointState stream included) makes the
  /// link forget the node's E2E counters, so that a restarted node (counters from 0) is accepted at
  /// once. 5 JointState periods.
  double silence_s = 0.005;
  /// Smallest spacing of ModeCommand frames (the protocol's budget, message_table.hpp: 20 ms).
  /// EStop is exempt: it is sent at the next update() whatever the spacing.
  double mode_command_spacing_s = 0.020;
  /// A Disable or ClearFault sent this long before a heartbeat showing Disabled explains the change;
  /// without one, Enabled/Fault/EStop -> Disabled means the node restarted.
  double command_explains_s = 0.100;
  /// Version frames arrive every 1 s on the node's own tick schedule; one arriving earlier than half
  /// a period, or more than this far off the schedule, comes from a restarted node.
  double version_phase_tolerance_s = 0.050;
  /// Refuse Enable unless this link saw a homing complete since the node (re)started.
  bool require_homing_before_enable = true;
  /// The host's receiver E2E settings (the node's frames).
  protocol::E2eConfig e2e;
  /// Workspace checked before any setpoint is sent.
  SetpointLimits limits = default_setpoint_limits();
};

}  // namespace laprob::wrist_link
