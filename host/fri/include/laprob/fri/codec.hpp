#pragma once
/// @file
/// Encoder and decoder of the FRI 1.x messages (messages.hpp), byte-compatible with the robot
/// controller's proto2 / nanopb encoding: fields in ascending number order, keys
/// `field_number << 3 | wire_type`, integers and enums as varints (int32 negatives sign-extended to
/// 10 bytes), doubles as fixed64 little-endian, repeated doubles and repeated enums NOT packed (one
/// key per element, e.g. 0x09 + 8 bytes per JointValues.value), submessages length-delimited.
///
/// The decoder accepts what a proto2 parser must: fields in any order, unknown fields of any wire
/// type (varint, fixed64, length-delimited, groups, fixed32) skipped, packed encodings of repeated
/// numeric fields, repeated occurrences of a singular field (last value wins, submessages merge).
/// It never reads outside [data, data + size) and never allocates; every failure is a specific
/// DecodeStatus, counted by DecodeCounters.

#include <array>
#include <cstddef>
#include <cstdint>

#include "laprob/fri/messages.hpp"

namespace laprob::fri {

/// Outcome of a decode. Each comment names what triggers it.
enum class DecodeStatus : std::uint8_t {
  kOk = 0,                  ///< decoded; every required field present
  kEmpty,                   ///< size 0
  kOversized,               ///< size > kMaxDatagramBytes (1500)
  kTruncated,               ///< a field runs past the end of the datagram
  kNestedLengthOverrun,     ///< a field runs past the end of its enclosing submessage
  kVarintTooLong,           ///< a varint longer than 10 bytes, or a 10th byte above 1
  kInvalidWireType,         ///< wire type 6 or 7, or an unmatched end-group
  kInvalidFieldNumber,      ///< field number 0 (or a group end with another number)
  kWrongWireType,           ///< a known field with a wire type its type cannot have
  kValueOutOfRange,         ///< a uint32 above 2^32-1, an int32 outside its range
  kInvalidEnumValue,        ///< an enum value the schema does not define
  kTooManyValues,           ///< a repeated field beyond its capacity (7 joints, 12, 6, 5 entries)
  kStringTooLong,           ///< Transformation.name longer than 63 characters
  kMalformedPacked,         ///< a packed double run whose length is not a multiple of 8
  kNestingTooDeep,          ///< unknown groups nested deeper than 16
  kMissingRequiredField,    ///< header (or one of its fields), sessionState, quality, TimeStamp
                            ///< sec/nanosec or Transformation.name absent
  kWrongIdentifier,         ///< header.messageIdentifier is not the expected message's
  kMissingEndOfMessage,     ///< DecodeOptions::require_end_of_message and no complete MessageEndOf
  kLengthMismatch,          ///< DecodeOptions::verify_end_of_message: messageLength wrong
  kChecksumMismatch,        ///< DecodeOptions::verify_end_of_message: messageChecksum.crc32 wrong
};
/// Number of DecodeStatus values.
inline constexpr int kDecodeStatusCount = 20;

/// Short name of a decode status ("ok", "truncated", ...); never null.
const char* to_string(DecodeStatus status) noexcept;

/// How strict the decoder is about the optional end-of-message data.
struct DecodeOptions {
  /// Check messageLength and messageChecksum when the message carries them.
  bool verify_end_of_message = false;
  /// Refuse a message without endOfMessageData carrying both values (implies the check).
  bool require_end_of_message = false;
};

/// Per-status counts of decode outcomes.
struct DecodeCounters {
  std::array<std::uint64_t, kDecodeStatusCount> by_status{};  ///< indexed by DecodeStatus
  /// Adds one outcome.
  void count(DecodeStatus status) noexcept { ++by_status[static_cast<std::size_t>(status)]; }
  /// Count of one outcome.
  std::uint64_t operator[](DecodeStatus status) const noexcept {
    return by_status[static_cast<std::size_t>(status)];
  }
  /// Sum of all outcomes but kOk.
  std::uint64_t errors() const noexcept;
};

/// Decodes an FRIMonitoringMessage. `out` is reset first; on failure its contents are unspecified.
/// Expects header.messageIdentifier == kMonitoringMessageId. Counts the outcome when `counters`.
DecodeStatus decode(const std::uint8_t* data, std::size_t size, MonitoringMessage* out,
                    const DecodeOptions& options = {}, DecodeCounters* counters = nullptr) noexcept;

/// Decodes an FRICommandMessage (header.messageIdentifier == kCommandMessageId).
DecodeStatus decode(const std::uint8_t* data, std::size_t size, CommandMessage* out,
                    const DecodeOptions& options = {}, DecodeCounters* counters = nullptr) noexcept;

/// Outcome of an encode.
enum class EncodeStatus : std::uint8_t {
  kOk = 0,            ///< `size` bytes written
  kBufferTooSmall,    ///< the message does not fit into the buffer (nothing usable written)
  kTooManyValues,     ///< a count above its array's capacity
  kInvalidValue,      ///< an enum outside its range or a name longer than 63 characters
};

/// Short name of an encode status; never null.
const char* to_string(EncodeStatus status) noexcept;

/// Result of an encode.
struct EncodeResult {
  EncodeStatus status = EncodeStatus::kOk;  ///< kOk or why not
  std::size_t size = 0;                     ///< bytes written (kOk only)
};

/// How to encode.
struct EncodeOptions {
  /// Replace the message's endOfMessageData by one carrying messageLength and messageChecksum of
  /// the bytes before it (messages.hpp, MessageEndOf).
  bool seal = false;
};

/// Encodes an FRIMonitoringMessage into [buffer, buffer + capacity), as is (the identifier is not
/// forced).
EncodeResult encode(const MonitoringMessage& message, std::uint8_t* buffer, std::size_t capacity,
                    const EncodeOptions& options = {}) noexcept;

/// Encodes an FRICommandMessage.
EncodeResult encode(const CommandMessage& message, std::uint8_t* buffer, std::size_t capacity,
                    const EncodeOptions& options = {}) noexcept;

/// CRC-32 (IEEE 802.3, as zlib's crc32) of [data, data + size).
std::uint32_t crc32_ieee(const std::uint8_t* data, std::size_t size) noexcept;

}  // namespace laprob::fri
