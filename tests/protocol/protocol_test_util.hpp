#pragma once
// Helpers shared by the protocol tests: random on-grid messages, field snapshots, type lists.

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "laprob/protocol/protocol.hpp"

namespace laprob::protocol::test {

/// Type tag.
template <typename M>
struct Type {
  using type = M;
};

/// Calls f(Type<M>{}) for every message struct (fixed-point ones with scalar T).
template <typename T, typename F>
void for_each_message_type(F&& f) {
  f(Type<ModeCommand>{});
  f(Type<Heartbeat>{});
  f(Type<Setpoint<T>>{});
  f(Type<JointState<T>>{});
  f(Type<TipForce<T>>{});
  f(Type<MotorPosition<T>>{});
  f(Type<MotorCurrent<T>>{});
  f(Type<ParamWrite>{});
  f(Type<ParamReadRequest>{});
  f(Type<ParamResponse>{});
  f(Type<Version>{});
}

/// Index of the first non-E2E signal of a message.
inline std::uint8_t first_data_signal(const MessageDef& m) { return m.e2e ? 2 : 0; }

/// Fills every field of `msg` with a random valid value on the representable grid.
template <typename M>
void randomize(M& msg, std::mt19937_64& rng) {
  const MessageDef& m = message_def(M::kMsgId);
  std::uint8_t i = first_data_signal(m);
  M::visit(msg, [&](const char*, auto& field) {
    using V = std::remove_reference_t<decltype(field)>;
    const SignalDef& s = m.signals[i++];
    if constexpr (std::is_floating_point_v<V>) {
      if (s.kind == SignalKind::kFloat32) {
        // Any finite float bit pattern (the parameter value is not fixed point).
        std::uniform_int_distribution<std::uint32_t> d;
        std::uint32_t bits = 0;
        do {
          bits = d(rng);
        } while ((bits & 0x7F800000u) == 0x7F800000u);
        float f = 0.0f;
        std::memcpy(&f, &bits, sizeof f);
        field = f;
      } else {
        std::uniform_int_distribution<std::int32_t> d(s.raw_min, s.raw_max);
        field = detail::dequantize<V>(s, d(rng));
      }
    } else if constexpr (std::is_enum_v<V>) {
      std::uniform_int_distribution<int> d(0, s.value_count - 1);
      field = static_cast<V>(s.values[d(rng)].value);
    } else {
      std::uniform_int_distribution<std::int64_t> d(s.raw_min, s.raw_max);
      field = static_cast<V>(d(rng));
    }
  });
}

/// The fields of `msg` as exact bit patterns (floats by their bits), in table order.
template <typename M>
std::vector<std::uint64_t> snapshot(const M& msg) {
  std::vector<std::uint64_t> out;
  M::visit(msg, [&](const char*, const auto& field) {
    using V = std::remove_cv_t<std::remove_reference_t<decltype(field)>>;
    std::uint64_t bits = 0;
    if constexpr (std::is_floating_point_v<V>) {
      std::memcpy(&bits, &field, sizeof field);
    } else {
      bits = static_cast<std::uint64_t>(field);
    }
    out.push_back(bits);
  });
  return out;
}

/// The field names of M in visit order.
template <typename M>
std::vector<std::string> field_names() {
  std::vector<std::string> out;
  M msg{};
  M::visit(msg, [&](const char* name, auto&) { out.emplace_back(name); });
  return out;
}

/// Short printable name of a message type.
template <typename M>
std::string type_name() {
  std::string n = message_def(M::kMsgId).name;
  if constexpr (std::is_same_v<M, Setpoint<float>> || std::is_same_v<M, JointState<float>> ||
                std::is_same_v<M, TipForce<float>> || std::is_same_v<M, MotorPosition<float>> ||
                std::is_same_v<M, MotorCurrent<float>>) {
    n += "<float>";
  } else if constexpr (std::is_same_v<M, Setpoint<double>> ||
                       std::is_same_v<M, JointState<double>> ||
                       std::is_same_v<M, TipForce<double>> ||
                       std::is_same_v<M, MotorPosition<double>> ||
                       std::is_same_v<M, MotorCurrent<double>>) {
    n += "<double>";
  }
  return n;
}

/// Sets signal `s` of a frame to raw bits `bits` and, for a protected message, recomputes the CRC.
inline void set_signal_bits(CanFrame& f, const MessageDef& m, const SignalDef& s, std::uint32_t bits) {
  std::uint64_t w = detail::load_word(f);
  detail::put_bits(w, s, bits);
  detail::store_word(w, f);
  if (m.e2e) {
    f.data[0] = e2e_crc(e2e_data_id(f.id), f.data.data(), m.dlc);
  }
}

}  // namespace laprob::protocol::test
