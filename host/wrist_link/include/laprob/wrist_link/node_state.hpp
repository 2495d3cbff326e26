#pragma once
/// @file What the host knows about one wrist node: the newest accepted frame of each node stream,
/// each stamped with the host time (update() clock) and the transport's receive time.

#include <cstdint>

#include "laprob/protocol/enums.hpp"
#include "laprob/protocol/messages.hpp"

namespace laprob::wrist_link {

/// A decoded node frame and when it came.
template <typename M>
struct Stamped {
  M value{};                 ///< the message
  bool valid = false;        ///< at least one accepted since the link started (or the node restarted)
  std::int64_t host_ns = 0;  ///< update() time at which it was received
  std::int64_t rx_ns = 0;    ///< transport receive timestamp (CLOCK_REALTIME)
  std::uint32_t count = 0;   ///< accepted frames of this stream
};

/// Bus state as the host's own transport reports it.
enum class HostBusState : std::uint8_t {
  kActive = 0,        ///< no error reported, or back to error active
  kWarning = 1,       ///< error warning (TEC/REC >= 96)
  kPassive = 2,       ///< error passive (TEC/REC >= 128)
  kBusOff = 3,        ///< the host's controller is bus-off
  kInterfaceDown = 4, ///< the interface is down or gone (ENETDOWN / ENODEV)
};

/// Short stable name, e.g. "bus-off".
const char* to_string(HostBusState state);

/// The node as the host sees it.
struct NodeState {
  bool online = false;   ///< accepted heartbeats within LinkConfig::heartbeat_timeout_s
  bool ever_seen = false;  ///< at least one heartbeat since the link started
  /// The host's belief that the node is homed: a homing completed (Homing -> Disabled, then a
  /// valid measured pose) and no restart or encoder fault since.
  bool homed = false;
  std::uint32_t restarts = 0;   ///< node restarts detected
  std::uint32_t losses = 0;     ///< kNodeLost events
  HostBusState bus = HostBusState::kActive;  ///< the host's own bus state
  Stamped<protocol::Heartbeat> heartbeat;               ///< state, faults, node counters
  Stamped<protocol::JointState<double>> joint;          ///< measured pitch, yaw, thrust, grip
  Stamped<protocol::TipForce<double>> tip_force;        ///< estimated tip force
  Stamped<protocol::MotorPosition<double>> motor_position;  ///< motor positions from home
  Stamped<protocol::MotorCurrent<double>> motor_current;    ///< motor currents
  Stamped<protocol::Version> version;                   ///< protocol and firmware version
  Stamped<protocol::ParamResponse> param_response;      ///< last parameter answer

  /// Node state from the last heartbeat (kBoot before any).
  protocol::WristState mode() const { return heartbeat.value.state; }
  /// Lowest-numbered latched fault from the last heartbeat.
  protocol::FaultCode fault() const { return heartbeat.value.fault_code; }
};

}  // namespace laprob::wrist_link
