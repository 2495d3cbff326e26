#pragma once
/// @file
/// The receiving end of one peer relationship: a node's receiver for the host's frames, or the host's
/// receiver for one node's frames. It holds one E2E sequence checker per message stream (fixed
/// size, no heap) and counts every rejection reason separately.
///
/// Checks, in order (the first failure is the frame's status and is counted):
/// identity (standard data frame, ID <= 0x7FF, known message class, node 1..15) -> kUnknownId;
/// node -> kOtherNode (ignored, counted apart, not a rejection); direction -> kWrongDirection;
/// DLC -> kWrongDlc; E2E CRC -> kBadCrc; signal ranges -> kOutOfRange;
/// E2E counter -> kRepeated / kWrongSequence.
///
/// Typical firmware use:
/// @code
///   Receiver rx{Role::kNode, node_id};
///   const RxResult r = rx.receive(frame);
///   if (r.accepted() && r.msg == MsgId::kSetpoint) { Setpoint<float> sp; unpack(frame, sp); ... }
/// @endcode
/// Policy note for ModeCommand: an authentic (r.authentic) EStop or Disable whose only fault is its
/// counter (kRepeated / kWrongSequence) moves the node to a safer state, so the firmware may honour
/// it; every other message must be dropped unless r.accepted().

#include <array>
#include <cstdint>
#include <limits>

#include "laprob/protocol/can_frame.hpp"
#include "laprob/protocol/codec.hpp"
#include "laprob/protocol/e2e.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/message_table.hpp"

namespace laprob::protocol {

/// Receive counters, one per outcome (saturating at 2^32 - 1).
struct RxCounters {
  std::uint32_t accepted = 0;         ///< frames accepted
  std::uint32_t other_node = 0;       ///< frames for/from another node (ignored, not rejected)
  std::uint32_t unknown_id = 0;       ///< rejected: kUnknownId
  std::uint32_t wrong_direction = 0;  ///< rejected: kWrongDirection
  std::uint32_t wrong_dlc = 0;        ///< rejected: kWrongDlc
  std::uint32_t bad_crc = 0;          ///< rejected: kBadCrc
  std::uint32_t out_of_range = 0;     ///< rejected: kOutOfRange
  std::uint32_t repeated = 0;         ///< rejected: kRepeated
  std::uint32_t wrong_sequence = 0;   ///< rejected: kWrongSequence
  std::uint32_t lost_frames = 0;      ///< frames missing within accepted counter steps (step - 1)

  /// Total of the rejection counters.
  constexpr std::uint64_t rejected() const noexcept {
    return std::uint64_t{unknown_id} + wrong_direction + wrong_dlc + bad_crc + out_of_range +
           repeated + wrong_sequence;
  }
};

/// Field-wise equality of two counter sets.
constexpr bool operator==(const RxCounters& a, const RxCounters& b) noexcept {
  return a.accepted == b.accepted && a.other_node == b.other_node && a.unknown_id == b.unknown_id &&
         a.wrong_direction == b.wrong_direction && a.wrong_dlc == b.wrong_dlc &&
         a.bad_crc == b.bad_crc && a.out_of_range == b.out_of_range && a.repeated == b.repeated &&
         a.wrong_sequence == b.wrong_sequence && a.lost_frames == b.lost_frames;
}

/// Field-wise inequality of two counter sets.
constexpr bool operator!=(const RxCounters& a, const RxCounters& b) noexcept { return !(a == b); }

/// Outcome of Receiver::receive().
struct RxResult {
  RxStatus status = RxStatus::kUnknownId;  ///< kOk or the reason
  MsgId msg = MsgId::kModeCommand;         ///< message class (meaningless if kUnknownId)
  std::uint8_t node_id = 0;                ///< node-ID field (meaningless if kUnknownId)
  std::uint8_t lost_frames = 0;            ///< frames skipped before this accepted one
  /// Identity, direction, DLC, CRC and ranges passed: only the counter check can have failed.
  bool authentic = false;

  /// True if the frame was accepted: unpack it and use it.
  constexpr bool accepted() const noexcept { return status == RxStatus::kOk; }
};

/// Receiver for the frames one peer sends to (or about) one node. Fixed size.
class Receiver {
 public:
  /// `local_role`: who this receiver belongs to (a node receives host frames, the host node frames);
  /// `node_id`: the node whose streams it checks (the node's own ID, or the host's peer).
  constexpr Receiver(Role local_role, std::uint8_t node_id, E2eConfig config = {}) noexcept
      : local_role_(local_role), node_id_(node_id), config_(config) {}

  /// Checks `frame`, updates the stream's sequence state and the counters.
  constexpr RxResult receive(const CanFrame& frame) noexcept {
    RxResult r;
    const FrameCheck c = check_frame(frame);
    if (c.status == RxStatus::kUnknownId) {
      bump(counters_.unknown_id);
      return r;
    }
    const MessageDef& m = kMessages[c.msg_index];
    r.msg = m.id;
    r.node_id = c.node_id;
    if (c.node_id != node_id_) {
      r.status = RxStatus::kOtherNode;
      bump(counters_.other_node);
      return r;
    }
    if (m.sender == local_role_) {
      r.status = RxStatus::kWrongDirection;
      bump(counters_.wrong_direction);
      return r;
    }
    r.status = c.status;
    switch (c.status) {
      case RxStatus::kWrongDlc:
        bump(counters_.wrong_dlc);
        return r;
      case RxStatus::kBadCrc:
        bump(counters_.bad_crc);
        return r;
      case RxStatus::kOutOfRange:
        bump(counters_.out_of_range);
        return r;
      default:
        break;
    }
    r.authentic = true;
    if (m.e2e) {
      std::uint8_t lost = 0;
      const SequenceStatus s =
          sequence_[c.msg_index].check(e2e_counter_of(frame), config_.max_delta_counter, lost);
      if (s == SequenceStatus::kRepeated) {
        r.status = RxStatus::kRepeated;
        bump(counters_.repeated);
        return r;
      }
      if (s == SequenceStatus::kWrongSequence) {
        r.status = RxStatus::kWrongSequence;
        bump(counters_.wrong_sequence);
        return r;
      }
      r.lost_frames = lost;
      add(counters_.lost_frames, lost);
    }
    r.status = RxStatus::kOk;
    bump(counters_.accepted);
    return r;
  }

  /// The counters since construction or clear_counters().
  constexpr const RxCounters& counters() const noexcept { return counters_; }

  /// Zeroes the counters.
  constexpr void clear_counters() noexcept { counters_ = RxCounters{}; }

  /// Forgets every stream's counter history (the next frame of each stream is accepted as its
  /// first). Call it when the peer is known to have restarted.
  constexpr void reset_sequences() noexcept {
    for (SequenceChecker& s : sequence_) {
      s.reset();
    }
  }

  /// Forgets the counter history of one stream.
  constexpr void reset_sequence(MsgId msg) noexcept { sequence_[message_index(msg)].reset(); }

  /// The node this receiver checks.
  constexpr std::uint8_t node_id() const noexcept { return node_id_; }

  /// The E2E settings in use.
  constexpr const E2eConfig& config() const noexcept { return config_; }

  /// Changes the E2E settings (e.g. after a parameter write of E2eMaxDeltaCounter).
  constexpr void set_config(const E2eConfig& config) noexcept { config_ = config; }

 private:
  static constexpr void bump(std::uint32_t& c) noexcept {
    if (c != std::numeric_limits<std::uint32_t>::max()) {
      ++c;
    }
  }
  static constexpr void add(std::uint32_t& c, std::uint32_t n) noexcept {
    c = (std::numeric_limits<std::uint32_t>::max() - c < n) ? std::numeric_limits<std::uint32_t>::max()
                                                            : c + n;
  }

  Role local_role_;
  std::uint8_t node_id_;
  E2eConfig config_;
  std::array<SequenceChecker, kMessageCount> sequence_{};
  RxCounters counters_{};
};

}  // namespace laprob::protocol
