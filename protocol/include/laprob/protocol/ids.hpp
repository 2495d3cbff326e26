#pragma once
/// @file
/// CAN identifiers: which message, which node.
///
/// Layout of the 11-bit standard ID (the choice, and why):
///
///     id = msg_id << 4 | node_id        msg_id: 7 bits (0..127), node_id: 4 bits (1..15)
///
/// The message class is in the high bits, so arbitration orders frames by message class first and by
/// node second: every node's mode command (e-stop) wins over every node's telemetry, and every
/// setpoint wins over every measurement. ODrive's `node << 5 | cmd` puts the node first, which lets
/// node 1's telemetry delay node 2's e-stop; for a bus shared by several wrists/tools that is the
/// wrong priority. Node 0 is reserved (never sent, rejected as an unknown ID) so that an erased or
/// unconfigured node ID cannot alias a real node; 15 nodes are far more than one bus can carry at
/// 1 kHz (see bus_load.hpp).

#include <cstdint>

namespace laprob::protocol {

/// Message class: the high 7 bits of the CAN ID. Lower value = higher bus priority.
enum class MsgId : std::uint8_t {
  kModeCommand = 0x01,       ///< host -> node: enable / disable / home / clear fault / e-stop
  kHeartbeat = 0x02,         ///< node -> host: state, faults, counters
  kSetpoint = 0x04,          ///< host -> node: pitch, yaw, thrust, grip target
  kJointState = 0x05,        ///< node -> host: measured pitch, yaw, thrust, grip
  kTipForce = 0x06,          ///< node -> host: estimated tip force
  kMotorPosition = 0x08,     ///< node -> host: motor positions
  kMotorCurrent = 0x09,      ///< node -> host: motor currents
  kParamWrite = 0x10,        ///< host -> node: write one parameter
  kParamReadRequest = 0x11,  ///< host -> node: ask for one parameter
  kParamResponse = 0x12,     ///< node -> host: read response or write acknowledgement
  kVersion = 0x20,           ///< node -> host: protocol and firmware version
};

/// Who sends a message (and so, who receives it: the other one).
enum class Role : std::uint8_t {
  kHost = 0,  ///< the host daemon
  kNode = 1,  ///< a wrist (or tool) node
};

/// Width of the node-ID field of the CAN ID, bits.
inline constexpr unsigned kNodeIdBits = 4;
/// Width of the message-class field of the CAN ID, bits.
inline constexpr unsigned kMsgIdBits = 7;
/// Smallest valid node ID (0 is reserved).
inline constexpr std::uint8_t kMinNodeId = 1;
/// Largest valid node ID.
inline constexpr std::uint8_t kMaxNodeId = 15;
/// The node ID a factory-fresh wrist uses, and the one the committed DBC file is generated for.
inline constexpr std::uint8_t kDefaultNodeId = 1;
/// Largest 11-bit standard ID.
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;

/// True if `node_id` may be used on the bus.
constexpr bool is_valid_node_id(std::uint8_t node_id) noexcept {
  return node_id >= kMinNodeId && node_id <= kMaxNodeId;
}

/// The CAN ID of message `msg` to or from node `node_id` (node_id must be valid).
constexpr std::uint32_t make_can_id(MsgId msg, std::uint8_t node_id) noexcept {
  return (static_cast<std::uint32_t>(msg) << kNodeIdBits) |
         (static_cast<std::uint32_t>(node_id) & ((1u << kNodeIdBits) - 1u));
}

/// The two fields of an 11-bit CAN ID, not validated.
struct CanIdFields {
  std::uint8_t msg_id = 0;   ///< raw message-class field (may name no message)
  std::uint8_t node_id = 0;  ///< raw node-ID field (may be 0)
};

/// Splits an 11-bit CAN ID into its fields (bits above bit 10 are ignored).
constexpr CanIdFields split_can_id(std::uint32_t can_id) noexcept {
  return CanIdFields{
      static_cast<std::uint8_t>((can_id >> kNodeIdBits) & ((1u << kMsgIdBits) - 1u)),
      static_cast<std::uint8_t>(can_id & ((1u << kNodeIdBits) - 1u))};
}

}  // namespace laprob::protocol
