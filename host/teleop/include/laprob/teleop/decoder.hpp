#pragma once
/// @file
/// Stateful decoding of the teleop datagrams: parse_master / parse_status (wire.hpp), then the
/// sequence checks (replay window, out-of-order, forward jumps, timestamp order). Every datagram
/// that is not accepted is counted by its reason. Never throws, never reads past `size`.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "laprob/teleop/master_reading.hpp"
#include "laprob/teleop/wire.hpp"

namespace laprob::teleop {

/// Replay protection in the style of IPsec/DTLS: the newest accepted sequence and a 64-bit bitmap
/// of the ones before it. Only strictly newer datagrams are accepted for control; older ones inside
/// the window are stale (kOutOfOrder) and marked, so a second copy is kReplayed. Older than the
/// window: kOutOfWindow. Authenticated, the sequence and the timestamp cannot be forged, so every
/// replay within the receiver's lifetime is refused: inside the window by the bitmap, behind it as
/// out of window, and a replayed "restart" or forward jump by its old timestamp. A replay of an
/// earlier receiver's session (whose window this one never saw) is refused before the window, by
/// its session nonce (DecoderConfig::session, kWrongSession).
struct SequenceWindowConfig {
  std::uint32_t max_forward_jump = 1000;  ///< larger jumps are refused once (1 s at 1 kHz), then resync
  bool require_monotonic_timestamp = true;  ///< a newer sequence may not carry an older timestamp
  /// A sender that restarted counts from a low number again: accept two consecutive datagrams far
  /// behind the window as a new session, provided (with require_monotonic_timestamp) both carry a
  /// timestamp newer than the newest accepted one. A restarted console on the same machine keeps
  /// its monotonic clock, so it resyncs; a recorded pair replayed later carries old timestamps, so
  /// (with the mac making the timestamp unforgeable) it is refused as out of window.
  bool accept_sender_restart = true;
};

/// The window's state (logged).
struct SequenceWindowState {
  bool have_newest = false;
  std::uint32_t newest = 0;                   ///< newest accepted sequence
  std::uint64_t seen_bits = 0;                ///< bit i: newest - i was seen (bit 0 = newest)
  std::uint64_t newest_timestamp_ns = 0;      ///< its timestamp
  std::optional<std::uint32_t> jump_candidate;  ///< the last refused jump: its successor resyncs
};
inline constexpr std::uint32_t kSequenceWindowSize = 64;

/// Checks a sequence number and, when accepted (kOk), records it. Call only for datagrams whose
/// content has been validated (so garbage never moves the window).
wire::DecodeStatus check_and_record(const SequenceWindowConfig& cfg, SequenceWindowState& state,
                                    std::uint32_t sequence, std::uint64_t timestamp_ns);

/// Configuration of a master-datagram decoder.
struct DecoderConfig {
  wire::ValueLimits limits;
  SequenceWindowConfig window;
  std::optional<std::uint32_t> device_id;  ///< accept only this device (none: any)
  /// The receiver's session nonce (wire.hpp): an authentic, valid datagram carrying another one
  /// (recorded in an earlier session, or sent before the console learnt the nonce) is refused as
  /// kWrongSession and leaves the window as it was. MasterReceiver always sets it (its own random
  /// nonce); none: not checked (a decoder outside any session).
  std::optional<std::uint64_t> session;
};

/// Counters and window of a decoder (logged).
struct DecoderState {
  SequenceWindowState window;
  std::array<std::uint64_t, wire::kDecodeStatusCount> counts{};  ///< per DecodeStatus (kOk = accepted)
  std::uint64_t received = 0;                                     ///< datagrams offered

  std::uint64_t accepted() const { return counts[0]; }
  std::uint64_t dropped() const { return received - counts[0]; }
  std::uint64_t count(wire::DecodeStatus s) const { return counts[static_cast<std::size_t>(s)]; }
};

/// Decodes master datagrams for one link.
class MasterDecoder {
 public:
  /// `auth` (may be nullptr: no authentication) must outlive the decoder.
  explicit MasterDecoder(const DecoderConfig& config, const wire::Authenticator* auth = nullptr);

  /// Decodes one datagram received at `rx_time_s`; on kOk fills `out`.
  wire::DecodeStatus decode(const std::uint8_t* data, std::size_t size, double rx_time_s, MasterSample& out);

  /// Counts a datagram refused before decoding (e.g. kWrongSource by the receiver).
  void count_refused(wire::DecodeStatus reason);

  const DecoderConfig& config() const { return config_; }
  const DecoderState& state() const { return state_; }

 private:
  DecoderConfig config_;
  const wire::Authenticator* auth_;
  DecoderState state_;
};

/// Decodes status datagrams (console side), with the same sequence checks. It follows the daemon's
/// session: a status carrying another session nonce with a timestamp newer than the newest accepted
/// one is a restarted daemon (same clock, sequence from 0 again), so the window starts afresh with
/// it; a recorded status of an earlier session carries an older timestamp and meets the window.
class StatusDecoder {
 public:
  explicit StatusDecoder(const SequenceWindowConfig& config = {}, const wire::Authenticator* auth = nullptr);
  wire::DecodeStatus decode(const std::uint8_t* data, std::size_t size, wire::StatusPacket& out);
  const DecoderState& state() const { return state_; }
  /// The session nonce of the newest accepted status (wire::kNoSession before the first).
  std::uint64_t session() const { return session_; }
  /// How often an accepted status brought another session nonce than the one before (the first included).
  std::uint64_t session_changes() const { return session_changes_; }

 private:
  SequenceWindowConfig config_;
  const wire::Authenticator* auth_;
  DecoderState state_;
  std::uint64_t session_ = wire::kNoSession;
  std::uint64_t session_changes_ = 0;
};

}  // namespace laprob::teleop
