#pragma once
/// @file
/// The vocabulary of the message table: what a message and a signal are. The table itself is in
/// message_table.hpp; the codec, the receiver, the bus-load budget and the DBC generator all read it.

#include <cstddef>
#include <cstdint>

#include "laprob/protocol/ids.hpp"

namespace laprob::protocol {

/// How a signal's raw bits map to a value.
enum class SignalKind : std::uint8_t {
  kE2eCrc,      ///< E2E CRC-8 byte (bits 0..7 of every protected frame)
  kE2eCounter,  ///< E2E 4-bit rolling counter (bits 8..11 of every protected frame)
  kScaled,      ///< fixed point: value = raw * scale + offset, raw in [raw_min, raw_max]
  kUnsigned,    ///< plain unsigned integer in [min, max]
  kEnum,        ///< one of the listed values (anything else is out of range)
  kFloat32,     ///< IEEE-754 binary32 bit pattern; NaN and infinities are out of range
  kParamId,     ///< parameter ID (uint8); any value decodes, unknown IDs are answered with a status
};

/// How a message is sent.
enum class TxKind : std::uint8_t {
  kCyclic,  ///< every period_us
  kEvent,   ///< on demand; period_us is the smallest spacing the sender keeps (the budget assumes it)
};

/// One named value of an enumerated signal (becomes a DBC VAL_ entry).
struct EnumValue {
  std::uint32_t value = 0;   ///< raw value on the wire
  const char* name = "";     ///< identifier, CamelCase
  const char* comment = "";  ///< one line of documentation
};

/// One signal of a message: the bits it occupies and how to read them. Little endian (Intel,
/// DBC `@1`), start_bit is the bit number of the least significant bit, bit n = byte n/8, bit n%8.
struct SignalDef {
  const char* name = "";                 ///< DBC signal name, CamelCase identifier
  std::uint8_t start_bit = 0;            ///< LSB position, 0..63
  std::uint8_t length = 0;               ///< bits, 1..32
  bool is_signed = false;                ///< two's complement raw value
  SignalKind kind = SignalKind::kUnsigned;  ///< interpretation of the raw bits
  double scale = 1.0;                    ///< physical units per raw count (the resolution)
  double offset = 0.0;                   ///< physical value at raw 0
  double min = 0.0;                      ///< smallest valid physical value (on the grid)
  double max = 0.0;                      ///< largest valid physical value (on the grid)
  const char* unit = "";                 ///< SI unit of the physical value ("" if none)
  const char* comment = "";              ///< one line of documentation (no double quotes)
  const EnumValue* values = nullptr;     ///< kEnum only: the valid values
  std::uint8_t value_count = 0;          ///< kEnum only: number of valid values
  // Derived by the builders below, so that the codec needs no double arithmetic at run time.
  std::int32_t raw_min = 0;              ///< smallest valid raw value
  std::int32_t raw_max = 0;              ///< largest valid raw value
  float scale_f = 1.0f;                  ///< scale as float (firmware instantiation)
  float offset_f = 0.0f;                 ///< offset as float (firmware instantiation)
};

/// One message: identity, framing, schedule and signals.
struct MessageDef {
  MsgId id = MsgId::kModeCommand;        ///< message class (high 7 bits of the CAN ID)
  const char* name = "";                 ///< DBC message name (prefixed with the node, e.g. Wrist1_)
  Role sender = Role::kHost;             ///< who sends it
  std::uint8_t dlc = 0;                  ///< exact payload length, bytes; any other DLC is rejected
  TxKind tx = TxKind::kCyclic;           ///< cyclic or event
  std::uint32_t period_us = 0;           ///< cycle time, or the smallest spacing of an event message
  bool e2e = false;                      ///< protected by CRC-8 + counter (bytes 0 and 1)
  const SignalDef* signals = nullptr;    ///< the signals, E2E CRC and counter first if e2e
  std::uint8_t signal_count = 0;         ///< number of signals
  const char* comment = "";              ///< one line of documentation
};

namespace detail {

constexpr std::int32_t round_half_away(double x) noexcept {
  return x >= 0.0 ? static_cast<std::int32_t>(x + 0.5) : -static_cast<std::int32_t>(-x + 0.5);
}

template <typename T, std::size_t N>
constexpr std::uint8_t count_of(const T (&)[N]) noexcept {
  static_assert(N < 256, "table too long");
  return static_cast<std::uint8_t>(N);
}

}  // namespace detail

/// The E2E CRC-8 signal (byte 0).
constexpr SignalDef e2e_crc_signal() noexcept {
  SignalDef s;
  s.name = "E2eCrc";
  s.start_bit = 0;
  s.length = 8;
  s.kind = SignalKind::kE2eCrc;
  s.max = 255.0;
  s.raw_max = 255;
  s.comment = "E2E CRC-8 SAE J1850 over the data ID (low byte, high byte) and bytes 1..DLC-1";
  return s;
}

/// The E2E rolling counter (low nibble of byte 1).
constexpr SignalDef e2e_counter_signal() noexcept {
  SignalDef s;
  s.name = "E2eCounter";
  s.start_bit = 8;
  s.length = 4;
  s.kind = SignalKind::kE2eCounter;
  s.max = 15.0;
  s.raw_max = 15;
  s.comment = "E2E rolling counter, +1 per frame of this stream, 15 wraps to 0";
  return s;
}

/// A fixed-point signal: value = raw * scale + offset; min and max must lie on the grid.
constexpr SignalDef scaled_signal(const char* name, std::uint8_t start_bit, std::uint8_t length,
                                  bool is_signed, double scale, double offset, double min,
                                  double max, const char* unit, const char* comment) noexcept {
  SignalDef s;
  s.name = name;
  s.start_bit = start_bit;
  s.length = length;
  s.is_signed = is_signed;
  s.kind = SignalKind::kScaled;
  s.scale = scale;
  s.offset = offset;
  s.min = min;
  s.max = max;
  s.unit = unit;
  s.comment = comment;
  s.raw_min = detail::round_half_away((min - offset) / scale);
  s.raw_max = detail::round_half_away((max - offset) / scale);
  s.scale_f = static_cast<float>(scale);
  s.offset_f = static_cast<float>(offset);
  return s;
}

/// A plain unsigned integer signal with valid range [min, max].
constexpr SignalDef unsigned_signal(const char* name, std::uint8_t start_bit, std::uint8_t length,
                                    std::int32_t min, std::int32_t max, const char* unit,
                                    const char* comment) noexcept {
  SignalDef s;
  s.name = name;
  s.start_bit = start_bit;
  s.length = length;
  s.kind = SignalKind::kUnsigned;
  s.min = static_cast<double>(min);
  s.max = static_cast<double>(max);
  s.unit = unit;
  s.comment = comment;
  s.raw_min = min;
  s.raw_max = max;
  return s;
}

/// An enumerated signal; only the listed values are valid.
template <std::size_t N>
constexpr SignalDef enum_signal(const char* name, std::uint8_t start_bit, std::uint8_t length,
                                const EnumValue (&values)[N], const char* comment) noexcept {
  SignalDef s;
  s.name = name;
  s.start_bit = start_bit;
  s.length = length;
  s.kind = SignalKind::kEnum;
  s.comment = comment;
  s.values = values;
  s.value_count = detail::count_of(values);
  std::uint32_t lo = values[0].value;
  std::uint32_t hi = values[0].value;
  for (std::size_t i = 1; i < N; ++i) {
    lo = values[i].value < lo ? values[i].value : lo;
    hi = values[i].value > hi ? values[i].value : hi;
  }
  s.min = static_cast<double>(lo);
  s.max = static_cast<double>(hi);
  s.raw_min = static_cast<std::int32_t>(lo);
  s.raw_max = static_cast<std::int32_t>(hi);
  return s;
}

/// A 32-bit IEEE float signal (the parameter value); its range is the parameter table's business.
constexpr SignalDef float32_signal(const char* name, std::uint8_t start_bit, const char* unit,
                                   const char* comment) noexcept {
  SignalDef s;
  s.name = name;
  s.start_bit = start_bit;
  s.length = 32;
  s.is_signed = true;
  s.kind = SignalKind::kFloat32;
  s.unit = unit;
  s.comment = comment;
  return s;
}

/// The 8-bit parameter-ID signal (names come from the parameter table).
constexpr SignalDef param_id_signal(const char* name, std::uint8_t start_bit,
                                    const char* comment) noexcept {
  SignalDef s;
  s.name = name;
  s.start_bit = start_bit;
  s.length = 8;
  s.kind = SignalKind::kParamId;
  s.max = 255.0;
  s.raw_max = 255;
  s.comment = comment;
  return s;
}

}  // namespace laprob::protocol
