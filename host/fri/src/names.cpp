// Names of the FRI enums and codec statuses, CRC-32, small helpers.

#include <algorithm>
#include <array>

#include "laprob/fri/codec.hpp"
#include "laprob/fri/messages.hpp"

namespace laprob::fri {

namespace {

template <std::size_t N>
const char* lookup(const std::array<const char*, N>& names, std::size_t index) {
  return index < N ? names[index] : "?";
}

// Table of the reflected IEEE polynomial 0xedb88320, built at compile time.
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) {
      c = (c & 1u) != 0 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

static_assert(static_cast<int>(DecodeStatus::kChecksumMismatch) + 1 == kDecodeStatusCount,
              "kDecodeStatusCount must follow the last DecodeStatus");
static_assert(static_cast<int>(SessionState::kCommandingActive) + 1 == kSessionStateCount);
static_assert(static_cast<int>(ConnectionQuality::kExcellent) + 1 == kConnectionQualityCount);

}  // namespace

const char* to_string(SessionState value) noexcept {
  static constexpr std::array<const char*, 5> kNames = {
      "IDLE", "MONITORING_WAIT", "MONITORING_READY", "COMMANDING_WAIT", "COMMANDING_ACTIVE"};
  return lookup(kNames, static_cast<std::size_t>(value));
}

const char* to_string(ConnectionQuality value) noexcept {
  static constexpr std::array<const char*, 4> kNames = {"POOR", "FAIR", "GOOD", "EXCELLENT"};
  return lookup(kNames, static_cast<std::size_t>(value));
}

const char* to_string(SafetyState value) noexcept {
  static constexpr std::array<const char*, 4> kNames = {
      "NORMAL_OPERATION", "SAFETY_STOP_LEVEL_0", "SAFETY_STOP_LEVEL_1", "SAFETY_STOP_LEVEL_2"};
  return lookup(kNames, static_cast<std::size_t>(value));
}

const char* to_string(DriveState value) noexcept {
  static constexpr std::array<const char*, 3> kNames = {"OFF", "TRANSITIONING", "ACTIVE"};
  return lookup(kNames, static_cast<std::size_t>(value));
}

const char* to_string(DecodeStatus status) noexcept {
  static constexpr std::array<const char*, kDecodeStatusCount> kNames = {{
      "ok",
      "empty",
      "oversized",
      "truncated",
      "nested_length_overrun",
      "varint_too_long",
      "invalid_wire_type",
      "invalid_field_number",
      "wrong_wire_type",
      "value_out_of_range",
      "invalid_enum_value",
      "too_many_values",
      "string_too_long",
      "malformed_packed",
      "nesting_too_deep",
      "missing_required_field",
      "wrong_identifier",
      "missing_end_of_message",
      "length_mismatch",
      "checksum_mismatch",
  }};
  static_assert(kNames.back() != nullptr, "one name per DecodeStatus");
  return lookup(kNames, static_cast<std::size_t>(status));
}

const char* to_string(EncodeStatus status) noexcept {
  static constexpr std::array<const char*, 4> kNames = {"ok", "buffer_too_small", "too_many_values",
                                                        "invalid_value"};
  return lookup(kNames, static_cast<std::size_t>(status));
}

std::uint64_t DecodeCounters::errors() const noexcept {
  std::uint64_t sum = 0;
  for (std::size_t i = 1; i < by_status.size(); ++i) {
    sum += by_status[i];
  }
  return sum;
}

std::uint32_t crc32_ieee(const std::uint8_t* data, std::size_t size) noexcept {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) {
    c = kCrcTable[(c ^ data[i]) & 0xffu] ^ (c >> 8);
  }
  return c ^ 0xffffffffu;
}

JointValues make_joint_values(const double* values, std::size_t count) noexcept {
  JointValues out;
  const std::size_t n = std::min(count, kMaxJoints);
  for (std::size_t i = 0; i < n; ++i) {
    out.value[i] = values[i];
  }
  out.count = static_cast<std::uint8_t>(n);
  return out;
}

}  // namespace laprob::fri
