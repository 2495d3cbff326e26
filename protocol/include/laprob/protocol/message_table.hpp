#pragma once
/// @file
/// THE message table: the single source of truth of the CAN message set. The codec packs and
/// unpacks from it, the receiver range-checks against it, bus_load.hpp budgets it, and
/// `laprob_gen_dbc` prints protocol/laprob.dbc from it (a test keeps the committed file equal).
///
/// Frame conventions:
/// - classic CAN, 11-bit IDs `msg_id << 4 | node_id` (ids.hpp), exact DLC per message;
/// - little-endian (Intel) bit numbering: signal bit k is bit k%8 of byte k/8;
/// - E2E-protected frames (e2e.hpp) carry the CRC-8 in byte 0 and the rolling counter in the low
///   nibble of byte 1, so their signals start at bit 12;
/// - every bit of every frame belongs to a signal (reserved bits are a signal that must be 0), so the
///   receiver can check every bit;
/// - fixed-point signals state their resolution (scale) and valid range; the valid range is what the
///   sender saturates to and what the receiver accepts.

#include <cstddef>
#include <cstdint>

#include "laprob/protocol/can_frame.hpp"
#include "laprob/protocol/enums.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/signal_def.hpp"

namespace laprob::protocol {

// ---------------------------------------------------------------------------------------------
// Signals, one array per message.

/// ModeCommand: host -> node, on demand.
inline constexpr SignalDef kModeCommandSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    enum_signal("Command", 12, 4, kCommandValues, "requested mode change"),
};

/// Heartbeat: node -> host, 100 Hz.
inline constexpr SignalDef kHeartbeatSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    enum_signal("State", 12, 4, kWristStateValues, "node state"),
    enum_signal("FaultCode", 16, 8, kFaultCodeValues, "lowest-numbered latched fault, None if none"),
    unsigned_signal("FaultBits", 24, 16, 0, 65535, "",
                    "bit code set for every latched fault code (bit 0 unused)"),
    unsigned_signal("RxRejectCount", 40, 8, 0, 255, "",
                    "frames the node's receiver rejected, modulo 256"),
    unsigned_signal("CanTec", 48, 8, 0, 255, "",
                    "CAN transmit error counter, saturated at 255"),
    unsigned_signal("CanRec", 56, 8, 0, 255, "", "CAN receive error counter, saturated at 255"),
};

/// Setpoint: host -> node, 1 kHz. Pitch and yaw are the wrist's bend coordinates, the rotation
/// vector w = (w_x, w_y) of design.md section 4 (bend = |w|); thrust is the distance s from the
/// base centre to the platform centre.
inline constexpr SignalDef kSetpointSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    scaled_signal("Pitch", 12, 14, true, 0.0002, 0.0, -1.5708, 1.5708, "rad",
                  "bend coordinate w_x, 0.2 mrad steps, +-pi/2"),
    scaled_signal("Yaw", 26, 14, true, 0.0002, 0.0, -1.5708, 1.5708, "rad",
                  "bend coordinate w_y, 0.2 mrad steps, +-pi/2"),
    scaled_signal("Thrust", 40, 14, false, 0.000001, 0.0, 0.0, 0.016, "m",
                  "thrust s (base to platform centre), 1 um steps"),
    scaled_signal("Grip", 54, 10, true, 0.002, 0.0, -0.5, 1.0, "rad",
                  "gripper jaw opening angle, 2 mrad steps, negative squeezes"),
};

/// JointState: node -> host, 1 kHz. Same layout as Setpoint, measured (forward kinematics of the
/// motor positions); the full raw range is valid so a measurement is never refused.
inline constexpr SignalDef kJointStateSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    scaled_signal("Pitch", 12, 14, true, 0.0002, 0.0, -1.6384, 1.6382, "rad",
                  "measured bend coordinate w_x, 0.2 mrad steps"),
    scaled_signal("Yaw", 26, 14, true, 0.0002, 0.0, -1.6384, 1.6382, "rad",
                  "measured bend coordinate w_y, 0.2 mrad steps"),
    scaled_signal("Thrust", 40, 14, false, 0.000001, 0.0, 0.0, 0.016383, "m",
                  "measured thrust s, 1 um steps"),
    scaled_signal("Grip", 54, 10, true, 0.002, 0.0, -1.024, 1.022, "rad",
                  "measured gripper jaw angle, 2 mrad steps"),
};

/// TipForce: node -> host, 1 kHz. Force the environment applies to the tool tip, wrist base frame
/// (z along the shaft), from the reaction force observer (design.md section 5).
inline constexpr SignalDef kTipForceSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    enum_signal("Status", 12, 4, kForceStatusValues, "quality of the estimate"),
    scaled_signal("ForceX", 16, 16, true, 0.001, 0.0, -32.768, 32.767, "N",
                  "tip force x, wrist base frame, 1 mN steps"),
    scaled_signal("ForceY", 32, 16, true, 0.001, 0.0, -32.768, 32.767, "N",
                  "tip force y, wrist base frame, 1 mN steps"),
    scaled_signal("ForceZ", 48, 16, true, 0.001, 0.0, -32.768, 32.767, "N",
                  "tip force z (along the shaft), wrist base frame, 1 mN steps"),
};

/// MotorPosition: node -> host, 100 Hz. Linear motor positions relative to their homed zero.
inline constexpr SignalDef kMotorPositionSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    scaled_signal("Motor1Position", 12, 13, true, 0.000002, 0.0, -0.008192, 0.00819, "m",
                  "leg 1 motor position from home, 2 um steps"),
    scaled_signal("Motor2Position", 25, 13, true, 0.000002, 0.0, -0.008192, 0.00819, "m",
                  "leg 2 motor position from home, 2 um steps"),
    scaled_signal("Motor3Position", 38, 13, true, 0.000002, 0.0, -0.008192, 0.00819, "m",
                  "leg 3 motor position from home, 2 um steps"),
    scaled_signal("GripMotorPosition", 51, 13, true, 0.000002, 0.0, -0.008192, 0.00819, "m",
                  "gripper motor position from home, 2 um steps"),
};

/// MotorCurrent: node -> host, 100 Hz. Measured motor currents (force-producing axis).
inline constexpr SignalDef kMotorCurrentSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    scaled_signal("Motor1Current", 12, 13, true, 0.002, 0.0, -8.192, 8.19, "A",
                  "leg 1 motor current, 2 mA steps"),
    scaled_signal("Motor2Current", 25, 13, true, 0.002, 0.0, -8.192, 8.19, "A",
                  "leg 2 motor current, 2 mA steps"),
    scaled_signal("Motor3Current", 38, 13, true, 0.002, 0.0, -8.192, 8.19, "A",
                  "leg 3 motor current, 2 mA steps"),
    scaled_signal("GripMotorCurrent", 51, 13, true, 0.002, 0.0, -8.192, 8.19, "A",
                  "gripper motor current, 2 mA steps"),
};

/// ParamWrite: host -> node, on demand; answered by a ParamResponse with Access = Write.
inline constexpr SignalDef kParamWriteSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    unsigned_signal("Reserved", 12, 4, 0, 0, "", "reserved, must be 0"),
    param_id_signal("ParamId", 16, "parameter to write (parameters.hpp)"),
    float32_signal("Value", 24, "", "new value, float32, SI unit of the parameter"),
};

/// ParamReadRequest: host -> node, on demand; answered by a ParamResponse with Access = Read.
inline constexpr SignalDef kParamReadRequestSignals[] = {
    param_id_signal("ParamId", 0, "parameter to read (parameters.hpp)"),
};

/// ParamResponse: node -> host, one per ParamWrite or ParamReadRequest.
inline constexpr SignalDef kParamResponseSignals[] = {
    e2e_crc_signal(),
    e2e_counter_signal(),
    enum_signal("Status", 12, 4, kParamStatusValues, "outcome"),
    param_id_signal("ParamId", 16, "parameter read or written"),
    float32_signal("Value", 24, "", "value in effect after the request, float32"),
    enum_signal("Access", 56, 8, kParamAccessValues, "what this answers"),
};

/// Version: node -> host, 1 Hz (and once right after boot).
inline constexpr SignalDef kVersionSignals[] = {
    unsigned_signal("ProtocolMajor", 0, 8, 0, 255, "", "kProtocolVersionMajor of the node"),
    unsigned_signal("ProtocolMinor", 8, 8, 0, 255, "", "kProtocolVersionMinor of the node"),
    unsigned_signal("FirmwareMajor", 16, 8, 0, 255, "", "firmware version, major"),
    unsigned_signal("FirmwareMinor", 24, 8, 0, 255, "", "firmware version, minor"),
    unsigned_signal("FirmwarePatch", 32, 8, 0, 255, "", "firmware version, patch"),
    unsigned_signal("GitHash", 40, 24, 0, 16777215, "",
                    "first 6 hex digits of the firmware's git commit"),
};

// ---------------------------------------------------------------------------------------------
// Messages.

/// The message table, in ID order.
inline constexpr MessageDef kMessages[] = {
    {MsgId::kModeCommand, "ModeCommand", Role::kHost, 2, TxKind::kEvent, 20000, true,
     kModeCommandSignals, detail::count_of(kModeCommandSignals),
     "mode command: enable, disable, home, clear fault, e-stop"},
    {MsgId::kHeartbeat, "Heartbeat", Role::kNode, 8, TxKind::kCyclic, 10000, true,
     kHeartbeatSignals, detail::count_of(kHeartbeatSignals), "node state and faults"},
    {MsgId::kSetpoint, "Setpoint", Role::kHost, 8, TxKind::kCyclic, 1000, true, kSetpointSignals,
     detail::count_of(kSetpointSignals), "wrist target, every control cycle"},
    {MsgId::kJointState, "JointState", Role::kNode, 8, TxKind::kCyclic, 1000, true,
     kJointStateSignals, detail::count_of(kJointStateSignals), "measured wrist pose"},
    {MsgId::kTipForce, "TipForce", Role::kNode, 8, TxKind::kCyclic, 1000, true, kTipForceSignals,
     detail::count_of(kTipForceSignals), "estimated tip force"},
    {MsgId::kMotorPosition, "MotorPosition", Role::kNode, 8, TxKind::kCyclic, 10000, true,
     kMotorPositionSignals, detail::count_of(kMotorPositionSignals), "motor positions"},
    {MsgId::kMotorCurrent, "MotorCurrent", Role::kNode, 8, TxKind::kCyclic, 10000, true,
     kMotorCurrentSignals, detail::count_of(kMotorCurrentSignals), "motor currents"},
    {MsgId::kParamWrite, "ParamWrite", Role::kHost, 7, TxKind::kEvent, 50000, true,
     kParamWriteSignals, detail::count_of(kParamWriteSignals),
     "write one parameter, answered by a ParamResponse"},
    {MsgId::kParamReadRequest, "ParamReadRequest", Role::kHost, 1, TxKind::kEvent, 50000, false,
     kParamReadRequestSignals, detail::count_of(kParamReadRequestSignals),
     "read one parameter, answered by a ParamResponse"},
    {MsgId::kParamResponse, "ParamResponse", Role::kNode, 8, TxKind::kEvent, 25000, true,
     kParamResponseSignals, detail::count_of(kParamResponseSignals),
     "read response or write acknowledgement, one per request"},
    {MsgId::kVersion, "Version", Role::kNode, 8, TxKind::kCyclic, 1000000, false, kVersionSignals,
     detail::count_of(kVersionSignals), "protocol and firmware version"},
};

/// Number of messages in the table.
inline constexpr std::uint8_t kMessageCount = detail::count_of(kMessages);

/// Marks an unused slot of the ID-to-index map.
inline constexpr std::uint8_t kNoMessage = 0xFF;

namespace detail {

struct MsgIndexMap {
  std::uint8_t index[1u << kMsgIdBits] = {};
};

constexpr MsgIndexMap make_msg_index_map() noexcept {
  MsgIndexMap m;
  for (std::uint8_t& v : m.index) {
    v = kNoMessage;
  }
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    m.index[static_cast<std::uint8_t>(kMessages[i].id) & ((1u << kMsgIdBits) - 1u)] = i;
  }
  return m;
}

inline constexpr MsgIndexMap kMsgIndexMap = make_msg_index_map();

}  // namespace detail

/// Index into kMessages of raw message-class field `msg_id`, or kNoMessage.
constexpr std::uint8_t message_index(std::uint8_t msg_id) noexcept {
  return msg_id < (1u << kMsgIdBits) ? detail::kMsgIndexMap.index[msg_id] : kNoMessage;
}

/// Index into kMessages of `msg` (every MsgId enumerator is in the table).
constexpr std::uint8_t message_index(MsgId msg) noexcept {
  return message_index(static_cast<std::uint8_t>(msg));
}

/// The table entry of `msg`.
constexpr const MessageDef& message_def(MsgId msg) noexcept {
  return kMessages[message_index(msg)];
}

// ---------------------------------------------------------------------------------------------
// Compile-time checks of the table (the test suite repeats them with messages that say which entry).

namespace detail {

constexpr bool str_equal(const char* a, const char* b) noexcept {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

constexpr bool is_identifier(const char* s) noexcept {
  // (No nullptr comparisons here: GCC's sanitizers make them non-constant; the builders never
  // leave a string null.)
  if (*s == '\0' || (*s >= '0' && *s <= '9')) {
    return false;
  }
  std::size_t n = 0;
  for (; *s != '\0'; ++s, ++n) {
    const char c = *s;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_';
    if (!ok) {
      return false;
    }
  }
  return n <= 24;  // DBC names are <= 32 characters, including the "WristNN_" prefix.
}

constexpr bool is_dbc_string(const char* s) noexcept {
  for (; *s != '\0'; ++s) {
    if (*s == '"' || *s == '\\' || *s == '\n' || *s == '\r') {
      return false;
    }
  }
  return true;
}

constexpr double abs_of(double x) noexcept { return x < 0.0 ? -x : x; }

constexpr bool signal_is_consistent(const SignalDef& s, std::uint8_t dlc) noexcept {
  if (!is_identifier(s.name) || !is_dbc_string(s.unit) || !is_dbc_string(s.comment)) {
    return false;
  }
  if (s.length < 1 || s.length > 32 || s.start_bit + s.length > 8 * dlc) {
    return false;
  }
  // Raw range representable in the signal's bits.
  const double raw_lo = s.is_signed ? -static_cast<double>(1ull << (s.length - 1)) : 0.0;
  const double raw_hi = s.is_signed ? static_cast<double>((1ull << (s.length - 1)) - 1)
                                    : static_cast<double>((1ull << s.length) - 1);
  switch (s.kind) {
    case SignalKind::kE2eCrc:
      return s.start_bit == 0 && s.length == 8 && !s.is_signed;
    case SignalKind::kE2eCounter:
      return s.start_bit == 8 && s.length == 4 && !s.is_signed;
    case SignalKind::kFloat32:
      return s.length == 32;
    case SignalKind::kParamId:
      return s.length == 8 && !s.is_signed;
    case SignalKind::kEnum:
      if (s.value_count == 0 || s.is_signed) {
        return false;
      }
      for (std::uint8_t i = 0; i < s.value_count; ++i) {
        if (static_cast<double>(s.values[i].value) > raw_hi || !is_identifier(s.values[i].name) ||
            !is_dbc_string(s.values[i].comment)) {
          return false;
        }
        for (std::uint8_t j = 0; j < i; ++j) {
          if (s.values[j].value == s.values[i].value || str_equal(s.values[j].name, s.values[i].name)) {
            return false;
          }
        }
      }
      return true;
    case SignalKind::kUnsigned:
      return !s.is_signed && s.raw_min >= 0 && s.raw_min <= s.raw_max &&
             static_cast<double>(s.raw_max) <= raw_hi;
    case SignalKind::kScaled: {
      if (!(s.scale > 0.0) || !(s.min <= s.max)) {
        return false;
      }
      if (static_cast<double>(s.raw_min) < raw_lo || static_cast<double>(s.raw_max) > raw_hi) {
        return false;
      }
      // min and max lie on the grid, so saturation lands exactly on them.
      const double tol = 1e-9 * s.scale;
      return abs_of(static_cast<double>(s.raw_min) * s.scale + s.offset - s.min) <= tol &&
             abs_of(static_cast<double>(s.raw_max) * s.scale + s.offset - s.max) <= tol;
    }
  }
  return false;
}

constexpr bool message_is_consistent(const MessageDef& m) noexcept {
  if (!is_identifier(m.name) || !is_dbc_string(m.comment) || m.dlc < 1 || m.dlc > kMaxDlc ||
      m.signal_count == 0 || m.period_us == 0) {
    return false;
  }
  if (static_cast<unsigned>(m.id) >= (1u << kMsgIdBits) || static_cast<unsigned>(m.id) == 0) {
    return false;
  }
  std::uint64_t used = 0;
  for (std::uint8_t i = 0; i < m.signal_count; ++i) {
    const SignalDef& s = m.signals[i];
    if (!signal_is_consistent(s, m.dlc)) {
      return false;
    }
    const bool is_e2e_signal = s.kind == SignalKind::kE2eCrc || s.kind == SignalKind::kE2eCounter;
    if (m.e2e) {
      // CRC first, counter second, nothing else E2E.
      if ((i == 0) != (s.kind == SignalKind::kE2eCrc) ||
          (i == 1) != (s.kind == SignalKind::kE2eCounter)) {
        return false;
      }
    } else if (is_e2e_signal) {
      return false;
    }
    const std::uint64_t mask = ((s.length == 64 ? 0ull : (1ull << s.length)) - 1ull) << s.start_bit;
    if ((used & mask) != 0) {
      return false;  // overlap
    }
    used |= mask;
    for (std::uint8_t j = 0; j < i; ++j) {
      if (str_equal(m.signals[j].name, s.name)) {
        return false;
      }
    }
  }
  // Every bit of the payload is a signal.
  const std::uint64_t all = m.dlc == 8 ? ~0ull : ((1ull << (8 * m.dlc)) - 1ull);
  return used == all;
}

constexpr bool message_table_is_consistent() noexcept {
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    if (!message_is_consistent(kMessages[i])) {
      return false;
    }
    for (std::uint8_t j = 0; j < i; ++j) {
      if (kMessages[j].id == kMessages[i].id || str_equal(kMessages[j].name, kMessages[i].name) ||
          !(kMessages[j].id < kMessages[i].id)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace detail

static_assert(detail::message_table_is_consistent(),
              "message table: bad signal layout, range, name or ordering");
static_assert(message_index(MsgId::kVersion) == kMessageCount - 1, "every MsgId is in the table");

}  // namespace laprob::protocol
