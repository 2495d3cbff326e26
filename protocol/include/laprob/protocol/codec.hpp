#pragma once
/// @file
/// Pack and unpack messages, driven by message_table.hpp.
///
/// - pack(): physical struct -> frame. Values beyond a signal's [min, max] (by more than half a
///   step) are saturated to the limit and flagged (PackStatus::kSaturated plus a bit per signal);
///   NaN, or an enum value outside its table, is refused (no frame is written).
/// - unpack(): frame -> physical struct. It checks only that the frame is of that message; the
///   Receiver (receiver.hpp) does the E2E, DLC and range checks first.
/// - check_frame(): the stateless half of the receiver's checks (ID, DLC, CRC, every signal's range).
///
/// On the representable grid pack and unpack are exact inverses: unpack(pack(v)) == v bit for bit
/// for every v = raw * scale + offset computed in the same scalar type (float or double).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "laprob/protocol/can_frame.hpp"
#include "laprob/protocol/e2e.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/message_table.hpp"
#include "laprob/protocol/messages.hpp"
#include "laprob/protocol/signal_def.hpp"

namespace laprob::protocol {

/// Outcome of pack().
enum class PackStatus : std::uint8_t {
  kOk = 0,              ///< frame written, every value representable
  kSaturated = 1,       ///< frame written, at least one value saturated to its limit
  kNotANumber = 2,      ///< refused: a value was NaN; no frame written
  kInvalidEnum = 3,     ///< refused: an enum value is not in its table; no frame written
  kInvalidNode = 4,     ///< refused: node ID outside kMinNodeId..kMaxNodeId; no frame written
  kWrongDirection = 5,  ///< refused (Transmitter only): this role does not send this message
};

/// Result of pack(): the status and which signals were saturated.
struct PackResult {
  PackStatus status = PackStatus::kOk;  ///< outcome
  /// Bit i set: signal i of the message's table entry (E2E signals included) was saturated.
  std::uint32_t saturated_signals = 0;

  /// True if the frame was written (and may be sent).
  constexpr bool frame_written() const noexcept {
    return status == PackStatus::kOk || status == PackStatus::kSaturated;
  }
};

/// Receive-side outcome, from check_frame() (stateless part) and Receiver::receive().
enum class RxStatus : std::uint8_t {
  kOk = 0,              ///< accepted
  kOtherNode = 1,       ///< valid ID for another node: ignored, not an error
  kUnknownId = 2,       ///< extended/remote frame, ID > 0x7FF, node 0, or no such message class
  kWrongDirection = 3,  ///< a message this role sends, not receives (duplicate node ID? echo?)
  kWrongDlc = 4,        ///< DLC differs from the message's length (includes DLC 9..15)
  kBadCrc = 5,          ///< E2E CRC mismatch (corrupted, wrong ID, wrong protocol version)
  kOutOfRange = 6,      ///< a signal outside its valid range (or a reserved bit set, NaN value)
  kRepeated = 7,        ///< E2E counter equal to the last accepted one: stale
  kWrongSequence = 8,   ///< E2E counter jumped beyond max_delta_counter
};

namespace detail {

inline constexpr std::uint32_t kFloat32ExponentMask = 0x7F800000u;

constexpr std::uint64_t load_word(const CanFrame& f) noexcept {
  std::uint64_t w = 0;
  for (unsigned i = 0; i < kMaxDlc; ++i) {
    w |= static_cast<std::uint64_t>(f.data[i]) << (8u * i);
  }
  return w;
}

constexpr void store_word(std::uint64_t w, CanFrame& f) noexcept {
  for (unsigned i = 0; i < kMaxDlc; ++i) {
    f.data[i] = static_cast<std::uint8_t>((w >> (8u * i)) & 0xFFu);
  }
}

constexpr std::uint64_t length_mask(std::uint8_t length) noexcept {
  return length >= 64 ? ~0ull : ((1ull << length) - 1ull);
}

constexpr std::uint32_t get_bits(std::uint64_t word, const SignalDef& s) noexcept {
  return static_cast<std::uint32_t>((word >> s.start_bit) & length_mask(s.length));
}

constexpr void put_bits(std::uint64_t& word, const SignalDef& s, std::uint32_t bits) noexcept {
  const std::uint64_t m = length_mask(s.length) << s.start_bit;
  word = (word & ~m) | ((static_cast<std::uint64_t>(bits) << s.start_bit) & m);
}

/// Two's complement value of the low `length` bits (length 1..32).
constexpr std::int32_t sign_extend(std::uint32_t bits, std::uint8_t length) noexcept {
  const std::int64_t v = static_cast<std::int64_t>(bits);
  const bool negative = ((bits >> (length - 1u)) & 1u) != 0;
  return static_cast<std::int32_t>(negative ? v - (std::int64_t{1} << length) : v);
}

/// Raw bit pattern of a (possibly negative) raw value.
constexpr std::uint32_t to_bits(std::int32_t raw, std::uint8_t length) noexcept {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(static_cast<std::int64_t>(raw)) &
                                    length_mask(length));
}

constexpr bool enum_contains(const SignalDef& s, std::uint32_t v) noexcept {
  for (std::uint8_t i = 0; i < s.value_count; ++i) {
    if (s.values[i].value == v) {
      return true;
    }
  }
  return false;
}

/// Whether the raw bits of signal `s` hold a valid value.
constexpr bool signal_bits_valid(const SignalDef& s, std::uint32_t bits) noexcept {
  switch (s.kind) {
    case SignalKind::kE2eCrc:
    case SignalKind::kE2eCounter:
    case SignalKind::kParamId:
      return true;
    case SignalKind::kScaled: {
      const std::int32_t raw = s.is_signed ? sign_extend(bits, s.length)
                                           : static_cast<std::int32_t>(bits);
      return raw >= s.raw_min && raw <= s.raw_max;
    }
    case SignalKind::kUnsigned:
      return bits >= static_cast<std::uint32_t>(s.raw_min) &&
             bits <= static_cast<std::uint32_t>(s.raw_max);
    case SignalKind::kEnum:
      return enum_contains(s, bits);
    case SignalKind::kFloat32:
      return (bits & kFloat32ExponentMask) != kFloat32ExponentMask;  // not NaN, not infinite
  }
  return false;
}

template <typename T>
constexpr T scale_as(const SignalDef& s) noexcept {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>, "float or double");
  if constexpr (std::is_same_v<T, float>) {
    return s.scale_f;
  } else {
    return s.scale;
  }
}

template <typename T>
constexpr T offset_as(const SignalDef& s) noexcept {
  if constexpr (std::is_same_v<T, float>) {
    return s.offset_f;
  } else {
    return s.offset;
  }
}

/// Nearest raw value of `value`, saturated to [raw_min, raw_max]; value must not be NaN.
template <typename T>
std::int32_t quantize(const SignalDef& s, T value, bool& saturated) noexcept {
  const T x = (value - offset_as<T>(s)) / scale_as<T>(s);
  const T lo = static_cast<T>(s.raw_min) - T(0.5);
  const T hi = static_cast<T>(s.raw_max) + T(0.5);
  if (x <= lo) {
    saturated = true;
    return s.raw_min;
  }
  if (x >= hi) {
    saturated = true;
    return s.raw_max;
  }
  // Round half away from zero; x is within (lo, hi), so the conversion cannot overflow.
  std::int32_t r = static_cast<std::int32_t>(x < T(0) ? x - T(0.5) : x + T(0.5));
  r = r < s.raw_min ? s.raw_min : (r > s.raw_max ? s.raw_max : r);
  return r;
}

template <typename T>
T dequantize(const SignalDef& s, std::int32_t raw) noexcept {
  return static_cast<T>(raw) * scale_as<T>(s) + offset_as<T>(s);
}

template <typename V>
constexpr bool field_fits(const SignalDef& s) noexcept {
  using F = std::remove_cv_t<std::remove_reference_t<V>>;
  if constexpr (std::is_same_v<F, float> || std::is_same_v<F, double>) {
    return s.kind == SignalKind::kScaled ||
           (s.kind == SignalKind::kFloat32 && std::is_same_v<F, float>);
  } else if constexpr (std::is_enum_v<F>) {
    return s.kind == SignalKind::kEnum &&
           static_cast<double>(std::numeric_limits<std::underlying_type_t<F>>::max()) >= s.max;
  } else if constexpr (std::is_integral_v<F> && std::is_unsigned_v<F> && !std::is_same_v<F, bool>) {
    return (s.kind == SignalKind::kUnsigned || s.kind == SignalKind::kParamId) &&
           static_cast<double>(std::numeric_limits<F>::max()) >= s.max;
  } else {
    return false;
  }
}

/// True if M's fields are, in order, the non-E2E signals of its table entry, by name and by kind.
template <typename M>
constexpr bool fields_match_table() noexcept {
  const MessageDef& m = message_def(M::kMsgId);
  M msg{};
  std::uint8_t i = m.e2e ? 2 : 0;
  bool ok = true;
  M::visit(msg, [&](const char* name, auto& field) {
    if (i >= m.signal_count || !str_equal(name, m.signals[i].name) ||
        !field_fits<decltype(field)>(m.signals[i])) {
      ok = false;
    }
    ++i;
  });
  return ok && i == m.signal_count;
}

struct Encoder {
  const SignalDef* signals;
  std::uint8_t index;
  std::uint64_t word;
  PackStatus status;
  std::uint32_t saturated;

  template <typename V>
  void operator()(const char* /*name*/, const V& v) noexcept {
    const SignalDef& s = signals[index];
    bool sat = false;
    if constexpr (std::is_floating_point_v<V>) {
      if (std::isnan(v)) {
        status = PackStatus::kNotANumber;
      } else if (s.kind == SignalKind::kFloat32) {
        float f = static_cast<float>(v);
        if (std::isinf(f)) {
          f = f > 0.0f ? std::numeric_limits<float>::max() : -std::numeric_limits<float>::max();
          sat = true;
        }
        std::uint32_t bits = 0;
        std::memcpy(&bits, &f, sizeof bits);
        put_bits(word, s, bits);
      } else {
        put_bits(word, s, to_bits(quantize(s, v, sat), s.length));
      }
    } else if constexpr (std::is_enum_v<V>) {
      const auto bits = static_cast<std::uint32_t>(v);
      if (!enum_contains(s, bits)) {
        if (status != PackStatus::kNotANumber) {
          status = PackStatus::kInvalidEnum;
        }
      } else {
        put_bits(word, s, bits);
      }
    } else {
      auto bits = static_cast<std::uint32_t>(v);
      if (bits < static_cast<std::uint32_t>(s.raw_min)) {
        bits = static_cast<std::uint32_t>(s.raw_min);
        sat = true;
      } else if (bits > static_cast<std::uint32_t>(s.raw_max)) {
        bits = static_cast<std::uint32_t>(s.raw_max);
        sat = true;
      }
      put_bits(word, s, bits);
    }
    if (sat) {
      saturated |= 1u << index;
    }
    ++index;
  }
};

struct Decoder {
  const SignalDef* signals;
  std::uint8_t index;
  std::uint64_t word;

  template <typename V>
  void operator()(const char* /*name*/, V& v) noexcept {
    const SignalDef& s = signals[index];
    const std::uint32_t bits = get_bits(word, s);
    if constexpr (std::is_floating_point_v<V>) {
      if (s.kind == SignalKind::kFloat32) {
        float f = 0.0f;
        std::memcpy(&f, &bits, sizeof f);
        v = static_cast<V>(f);
      } else {
        const std::int32_t raw = s.is_signed ? sign_extend(bits, s.length)
                                             : static_cast<std::int32_t>(bits);
        v = dequantize<V>(s, raw);
      }
    } else if constexpr (std::is_enum_v<V>) {
      v = static_cast<V>(static_cast<std::underlying_type_t<V>>(bits));
    } else {
      v = static_cast<V>(bits);
    }
    ++index;
  }
};

}  // namespace detail

/// Packs `msg` for node `node_id` with E2E counter `counter` (low 4 bits; ignored by unprotected
/// messages) into `out` (ID, DLC, data; unused bytes zero). On refusal `out` is left unchanged.
template <typename M>
PackResult pack(const M& msg, std::uint8_t node_id, std::uint8_t counter, CanFrame& out) noexcept {
  static_assert(detail::fields_match_table<M>(),
                "message struct fields differ from message_table.hpp (names, order or kinds)");
  constexpr std::uint8_t index = message_index(M::kMsgId);
  const MessageDef& m = kMessages[index];
  PackResult result;
  if (!is_valid_node_id(node_id)) {
    result.status = PackStatus::kInvalidNode;
    return result;
  }
  detail::Encoder enc{m.signals, static_cast<std::uint8_t>(m.e2e ? 2 : 0), 0, PackStatus::kOk, 0};
  M::visit(msg, enc);
  if (enc.status != PackStatus::kOk) {
    result.status = enc.status;
    return result;
  }
  if (m.e2e) {
    detail::put_bits(enc.word, m.signals[1], static_cast<std::uint32_t>(counter & 0x0Fu));
  }
  out.id = make_can_id(M::kMsgId, node_id);
  out.dlc = m.dlc;
  out.extended = false;
  out.remote = false;
  detail::store_word(enc.word, out);
  if (m.e2e) {
    out.data[0] = e2e_crc(e2e_data_id(out.id), out.data.data(), m.dlc);
  }
  result.saturated_signals = enc.saturated;
  result.status = enc.saturated != 0 ? PackStatus::kSaturated : PackStatus::kOk;
  return result;
}

/// Unpacks `frame` into `out` if it is a standard frame of M's message class with M's DLC (returns
/// false and leaves `out` unchanged otherwise). Does not check CRC, counter or ranges: pass the
/// frame through a Receiver first.
template <typename M>
bool unpack(const CanFrame& frame, M& out) noexcept {
  static_assert(detail::fields_match_table<M>(),
                "message struct fields differ from message_table.hpp (names, order or kinds)");
  constexpr std::uint8_t index = message_index(M::kMsgId);
  const MessageDef& m = kMessages[index];
  if (frame.extended || frame.remote || frame.id > kMaxStandardId ||
      split_can_id(frame.id).msg_id != static_cast<std::uint8_t>(M::kMsgId) || frame.dlc != m.dlc) {
    return false;
  }
  detail::Decoder dec{m.signals, static_cast<std::uint8_t>(m.e2e ? 2 : 0), detail::load_word(frame)};
  M::visit(out, dec);
  return true;
}

/// E2E counter of a protected frame (low nibble of byte 1).
constexpr std::uint8_t e2e_counter_of(const CanFrame& frame) noexcept {
  return static_cast<std::uint8_t>(frame.data[1] & 0x0Fu);
}

/// Result of check_frame().
struct FrameCheck {
  RxStatus status = RxStatus::kUnknownId;  ///< kOk, kUnknownId, kWrongDlc, kBadCrc or kOutOfRange
  std::uint8_t msg_index = kNoMessage;     ///< index into kMessages (valid unless kUnknownId)
  std::uint8_t node_id = 0;                ///< node-ID field (valid unless kUnknownId)
};

/// The stateless checks, in order: identity (standard data frame, ID <= 0x7FF, known message class,
/// node 1..15), exact DLC, E2E CRC (protected messages), every signal's range. Total: defined for
/// every field value of `frame`.
constexpr FrameCheck check_frame(const CanFrame& frame) noexcept {
  FrameCheck c;
  if (frame.extended || frame.remote || frame.id > kMaxStandardId) {
    return c;
  }
  const CanIdFields f = split_can_id(frame.id);
  const std::uint8_t index = message_index(f.msg_id);
  if (index == kNoMessage || !is_valid_node_id(f.node_id)) {
    return c;
  }
  c.msg_index = index;
  c.node_id = f.node_id;
  const MessageDef& m = kMessages[index];
  if (frame.dlc != m.dlc) {
    c.status = RxStatus::kWrongDlc;
    return c;
  }
  if (m.e2e && frame.data[0] != e2e_crc(e2e_data_id(frame.id), frame.data.data(), m.dlc)) {
    c.status = RxStatus::kBadCrc;
    return c;
  }
  const std::uint64_t word = detail::load_word(frame);
  for (std::uint8_t i = 0; i < m.signal_count; ++i) {
    if (!detail::signal_bits_valid(m.signals[i], detail::get_bits(word, m.signals[i]))) {
      c.status = RxStatus::kOutOfRange;
      return c;
    }
  }
  c.status = RxStatus::kOk;
  return c;
}

}  // namespace laprob::protocol
