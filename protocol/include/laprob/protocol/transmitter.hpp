#pragma once
/// @file
/// The sending end: packs messages for one node and keeps one E2E counter per message stream.
///
/// @code
///   Transmitter tx{Role::kHost, node_id};
///   CanFrame f;
///   const PackResult r = tx.encode(Setpoint<double>{pitch, yaw, thrust, grip}, f);
///   if (r.frame_written()) { send(f); }   // r.status == kSaturated: sent, but a value was clipped
/// @endcode

#include <array>
#include <cstdint>

#include "laprob/protocol/can_frame.hpp"
#include "laprob/protocol/codec.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/message_table.hpp"

namespace laprob::protocol {

/// Packs the messages one role sends to (or about) one node. Fixed size.
class Transmitter {
 public:
  /// `local_role`: who sends (host or node); `node_id`: the node addressed / this node.
  constexpr Transmitter(Role local_role, std::uint8_t node_id) noexcept
      : local_role_(local_role), node_id_(node_id) {}

  /// Packs `msg` with the stream's next counter; the counter advances only if a frame was written.
  /// Refuses (kWrongDirection) messages the other role sends.
  template <typename M>
  PackResult encode(const M& msg, CanFrame& out) noexcept {
    constexpr std::uint8_t index = message_index(M::kMsgId);
    if (kMessages[index].sender != local_role_) {
      PackResult r;
      r.status = PackStatus::kWrongDirection;
      return r;
    }
    const PackResult r = pack(msg, node_id_, counters_[index], out);
    if (r.frame_written()) {
      counters_[index] = static_cast<std::uint8_t>((counters_[index] + 1u) & 0x0Fu);
    }
    return r;
  }

  /// Counter the next frame of `msg` will carry.
  constexpr std::uint8_t next_counter(MsgId msg) const noexcept {
    return counters_[message_index(msg)];
  }

  /// Restarts every stream's counter at 0.
  constexpr void reset() noexcept { counters_ = {}; }

  /// The node addressed (host) or this node's ID (node).
  constexpr std::uint8_t node_id() const noexcept { return node_id_; }

 private:
  Role local_role_;
  std::uint8_t node_id_;
  std::array<std::uint8_t, kMessageCount> counters_{};
};

}  // namespace laprob::protocol
