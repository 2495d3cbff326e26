#pragma once
/// @file
/// The messages as plain structs, in physical SI units, templated on the scalar (float on the
/// firmware, double on the host) where they carry fixed-point values. Each struct names its table
/// entry (kMsgId) and lists its fields in table order with `visit`; codec.hpp checks at compile time
/// that the field count and names match message_table.hpp, so a struct cannot drift from the table.

#include <array>
#include <cstddef>
#include <cstdint>

#include "laprob/protocol/enums.hpp"
#include "laprob/protocol/ids.hpp"

namespace laprob::protocol {

/// Mode command, host -> node.
struct ModeCommand {
  static constexpr MsgId kMsgId = MsgId::kModeCommand;
  Command command = Command::kDisable;  ///< requested transition

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Command", self.command);
  }
};

/// Heartbeat, node -> host.
struct Heartbeat {
  static constexpr MsgId kMsgId = MsgId::kHeartbeat;
  WristState state = WristState::kBoot;  ///< node state
  FaultCode fault_code = FaultCode::kNone;  ///< lowest-numbered latched fault
  std::uint16_t fault_bits = 0;          ///< fault_bit(code) set for every latched fault
  std::uint8_t rx_reject_count = 0;      ///< rejected received frames, modulo 256
  std::uint8_t can_tec = 0;              ///< CAN transmit error counter (saturated at 255)
  std::uint8_t can_rec = 0;              ///< CAN receive error counter (saturated at 255)

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("State", self.state);
    f("FaultCode", self.fault_code);
    f("FaultBits", self.fault_bits);
    f("RxRejectCount", self.rx_reject_count);
    f("CanTec", self.can_tec);
    f("CanRec", self.can_rec);
  }
};

/// Wrist setpoint, host -> node.
template <typename T>
struct Setpoint {
  static constexpr MsgId kMsgId = MsgId::kSetpoint;
  T pitch_rad{};  ///< bend coordinate w_x
  T yaw_rad{};    ///< bend coordinate w_y
  T thrust_m{};   ///< thrust s
  T grip_rad{};   ///< gripper jaw opening angle

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Pitch", self.pitch_rad);
    f("Yaw", self.yaw_rad);
    f("Thrust", self.thrust_m);
    f("Grip", self.grip_rad);
  }
};

/// Measured wrist pose, node -> host.
template <typename T>
struct JointState {
  static constexpr MsgId kMsgId = MsgId::kJointState;
  T pitch_rad{};  ///< bend coordinate w_x
  T yaw_rad{};    ///< bend coordinate w_y
  T thrust_m{};   ///< thrust s
  T grip_rad{};   ///< gripper jaw opening angle

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Pitch", self.pitch_rad);
    f("Yaw", self.yaw_rad);
    f("Thrust", self.thrust_m);
    f("Grip", self.grip_rad);
  }
};

/// Estimated tip force, node -> host (wrist base frame, z along the shaft).
template <typename T>
struct TipForce {
  static constexpr MsgId kMsgId = MsgId::kTipForce;
  ForceStatus status = ForceStatus::kNotAvailable;  ///< quality of the estimate
  T fx_N{};  ///< force x
  T fy_N{};  ///< force y
  T fz_N{};  ///< force z

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Status", self.status);
    f("ForceX", self.fx_N);
    f("ForceY", self.fy_N);
    f("ForceZ", self.fz_N);
  }
};

/// Number of motors reported per node (three wrist legs, one gripper).
inline constexpr std::size_t kMotorCount = 4;

/// Motor positions from home, node -> host; index 0..2 legs 1..3, index 3 gripper.
template <typename T>
struct MotorPosition {
  static constexpr MsgId kMsgId = MsgId::kMotorPosition;
  std::array<T, kMotorCount> q_m{};  ///< positions

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Motor1Position", self.q_m[0]);
    f("Motor2Position", self.q_m[1]);
    f("Motor3Position", self.q_m[2]);
    f("GripMotorPosition", self.q_m[3]);
  }
};

/// Motor currents, node -> host; index 0..2 legs 1..3, index 3 gripper.
template <typename T>
struct MotorCurrent {
  static constexpr MsgId kMsgId = MsgId::kMotorCurrent;
  std::array<T, kMotorCount> i_A{};  ///< currents

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Motor1Current", self.i_A[0]);
    f("Motor2Current", self.i_A[1]);
    f("Motor3Current", self.i_A[2]);
    f("GripMotorCurrent", self.i_A[3]);
  }
};

/// Parameter write, host -> node (answered by ParamResponse, access kWrite).
struct ParamWrite {
  static constexpr MsgId kMsgId = MsgId::kParamWrite;
  std::uint8_t reserved = 0;  ///< must be 0
  std::uint8_t param_id = 0;  ///< ParamId as a raw byte (unknown IDs are answered, not dropped)
  float value = 0.0f;         ///< new value (SI unit of the parameter)

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Reserved", self.reserved);
    f("ParamId", self.param_id);
    f("Value", self.value);
  }
};

/// Parameter read request, host -> node (answered by ParamResponse, access kRead).
struct ParamReadRequest {
  static constexpr MsgId kMsgId = MsgId::kParamReadRequest;
  std::uint8_t param_id = 0;  ///< ParamId as a raw byte

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("ParamId", self.param_id);
  }
};

/// Parameter read response or write acknowledgement, node -> host.
struct ParamResponse {
  static constexpr MsgId kMsgId = MsgId::kParamResponse;
  ParamStatus status = ParamStatus::kOk;   ///< outcome
  std::uint8_t param_id = 0;               ///< parameter concerned
  float value = 0.0f;                      ///< value in effect after the request
  ParamAccess access = ParamAccess::kRead;  ///< what this answers

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("Status", self.status);
    f("ParamId", self.param_id);
    f("Value", self.value);
    f("Access", self.access);
  }
};

/// Version, node -> host.
struct Version {
  static constexpr MsgId kMsgId = MsgId::kVersion;
  std::uint8_t protocol_major = 0;  ///< node's kProtocolVersionMajor
  std::uint8_t protocol_minor = 0;  ///< node's kProtocolVersionMinor
  std::uint8_t firmware_major = 0;  ///< firmware version
  std::uint8_t firmware_minor = 0;  ///< firmware version
  std::uint8_t firmware_patch = 0;  ///< firmware version
  std::uint32_t git_hash = 0;       ///< first 6 hex digits of the git commit (24 bits)

  /// Calls f(signal_name, field) for each field in table order.
  template <typename Self, typename F>
  static constexpr void visit(Self& self, F&& f) {
    f("ProtocolMajor", self.protocol_major);
    f("ProtocolMinor", self.protocol_minor);
    f("FirmwareMajor", self.firmware_major);
    f("FirmwareMinor", self.firmware_minor);
    f("FirmwarePatch", self.firmware_patch);
    f("GitHash", self.git_hash);
  }
};

}  // namespace laprob::protocol
