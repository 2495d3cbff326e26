#pragma once
/// @file
/// End-to-end protection in the style of AUTOSAR E2E profile 1 (variant "both data-ID bytes"):
///
/// - byte 0 of a protected frame is CRC-8 SAE J1850 over: data-ID low byte, data-ID high byte, then
///   payload bytes 1..DLC-1 (so the counter and every signal are covered);
/// - the low nibble of byte 1 is a 4-bit rolling counter, +1 per frame of the stream, 15 -> 0;
/// - the data ID is `kProtocolVersionMajor << 11 | can_id`: it binds the CRC to the message, the node
///   and the protocol version, so a frame that arrives under another ID, or from a peer speaking
///   another major version, fails the CRC.
///
/// Differences from profile 1, on purpose: the counter uses all 16 values (profile 1 skips 15), and
/// after a too-far jump the checker adopts the new counter at once (profile 1 can wait for
/// SyncCounter more frames): the jumped frame itself is rejected, the next in-sequence one accepted.
/// Timeouts are the application's watchdog (parameter WatchdogTimeout), not the checker's.

#include <cstddef>
#include <cstdint>

#include "laprob/protocol/crc8.hpp"
#include "laprob/protocol/ids.hpp"
#include "laprob/protocol/version.hpp"

namespace laprob::protocol {

/// Number of counter values (4 bits).
inline constexpr std::uint8_t kE2eCounterModulo = 16;

/// E2E data ID of the frames with CAN ID `can_id`.
constexpr std::uint16_t e2e_data_id(std::uint32_t can_id) noexcept {
  return static_cast<std::uint16_t>((static_cast<std::uint32_t>(kProtocolVersionMajor) << 11) |
                                    (can_id & kMaxStandardId));
}

/// E2E CRC of a frame: over the data ID and bytes 1..dlc-1 of `data` (dlc in 1..8).
constexpr std::uint8_t e2e_crc(std::uint16_t data_id, const std::uint8_t* data,
                               std::uint8_t dlc) noexcept {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFu),
                                    static_cast<std::uint8_t>(data_id >> 8)};
  std::uint8_t reg = crc8_j1850_update(kCrc8J1850Init, id_bytes, 2);
  if (dlc > 1) {
    reg = crc8_j1850_update(reg, data + 1, static_cast<std::size_t>(dlc - 1));
  }
  return static_cast<std::uint8_t>(reg ^ kCrc8J1850XorOut);
}

/// Receiver-side E2E settings.
struct E2eConfig {
  /// Largest accepted counter step (1..15). 1 accepts only consecutive frames; 2 tolerates one lost
  /// frame. AUTOSAR's MaxDeltaCounter. Values outside 1..15 are treated as 1 and 15.
  std::uint8_t max_delta_counter = 2;
};

/// Result of checking one counter against a stream's history.
enum class SequenceStatus : std::uint8_t {
  kInitial,        ///< first frame since construction/reset: accepted, the stream is now synced
  kOk,             ///< step in 1..max_delta_counter: accepted (step - 1 frames were lost)
  kRepeated,       ///< same counter as the last accepted frame: stale, rejected
  kWrongSequence,  ///< step beyond max_delta_counter: rejected; the stream resyncs on it
};

/// Rolling-counter check of one message stream (one message class of one node). Fixed size.
class SequenceChecker {
 public:
  /// Checks `counter` (low 4 bits used) and updates the stream; `lost` receives the number of
  /// frames skipped when the result is kOk, else 0.
  constexpr SequenceStatus check(std::uint8_t counter, std::uint8_t max_delta,
                                 std::uint8_t& lost) noexcept {
    counter = static_cast<std::uint8_t>(counter & 0x0Fu);
    lost = 0;
    if (!synced_) {
      synced_ = true;
      last_ = counter;
      return SequenceStatus::kInitial;
    }
    const std::uint8_t limit = max_delta < 1 ? std::uint8_t{1} : (max_delta > 15 ? std::uint8_t{15} : max_delta);
    const auto delta = static_cast<std::uint8_t>((counter - last_) & 0x0F);
    if (delta == 0) {
      return SequenceStatus::kRepeated;
    }
    last_ = counter;
    if (delta > limit) {
      return SequenceStatus::kWrongSequence;
    }
    lost = static_cast<std::uint8_t>(delta - 1);
    return SequenceStatus::kOk;
  }

  /// Forgets the history: the next frame is accepted as kInitial. Call it when the peer is known to
  /// have restarted (its watchdog expired, a Version frame arrived after silence).
  constexpr void reset() noexcept {
    synced_ = false;
    last_ = 0;
  }

  /// True once a frame has been accepted since construction/reset.
  constexpr bool synced() const noexcept { return synced_; }

  /// Counter of the last accepted (or resynced-on) frame.
  constexpr std::uint8_t last_counter() const noexcept { return last_; }

 private:
  bool synced_ = false;
  std::uint8_t last_ = 0;
};

}  // namespace laprob::protocol
