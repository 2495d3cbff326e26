#pragma once
/// @file
/// Link events and statistics of the FRI client (and, for latency, of the simulator): events as a
/// bit mask per cycle with a count each, a fixed-bin latency histogram, the quality history.

#include <array>
#include <cstddef>
#include <cstdint>

#include "laprob/fri/messages.hpp"

namespace laprob::fri {

/// Something the daemon must know about the link. Reported as a bit in a per-cycle EventMask.
enum class LinkEvent : std::uint8_t {
  kLinkUp = 0,           ///< first valid monitoring message (or first after kTimeout: see kLinkRestored)
  kSessionChanged,       ///< sessionState differs from the previous message's
  kCommandingStarted,    ///< sessionState became COMMANDING_ACTIVE
  kCommandingStopped,    ///< left COMMANDING_ACTIVE: another state, a timeout or IDLE
  kQualityBelowGood,     ///< quality fell below GOOD (from GOOD or better, or at link up)
  kQualityRecovered,     ///< quality back at GOOD or better
  kTimeout,              ///< no valid monitoring message within ClientConfig::timeout_ns (latched)
  kLinkRestored,         ///< a valid monitoring message after kTimeout
  kSequenceGap,          ///< sequenceCounter skipped values: monitoring messages lost
  kOutOfOrder,           ///< a message older than the newest seen; dropped
  kDecodeError,          ///< a datagram did not decode (DecodeCounters say why)
  kForeignSender,        ///< a datagram from an address other than ClientConfig::robot_address
  kSafetyStop,           ///< safetyState left NORMAL_OPERATION
  kSafetyCleared,        ///< safetyState back at NORMAL_OPERATION
  kGuardLimited,         ///< the command guard clamped the command (GuardReport)
  kGuardRefused,         ///< the command guard refused the target and held
  kStaleSkipped,         ///< several messages arrived in one cycle; only the newest was answered
  kSendFailed,           ///< the answer could not be sent
  kCount
};
/// Number of LinkEvent values.
inline constexpr int kLinkEventCount = static_cast<int>(LinkEvent::kCount);

/// Bit set of LinkEvents.
using EventMask = std::uint32_t;
/// The bit of one event.
constexpr EventMask event_bit(LinkEvent e) { return EventMask{1} << static_cast<unsigned>(e); }
/// Whether `mask` holds event `e`.
constexpr bool has_event(EventMask mask, LinkEvent e) { return (mask & event_bit(e)) != 0; }
/// Short name of an event ("commanding_stopped", ...); never null.
const char* to_string(LinkEvent event) noexcept;

/// Latency histogram: 1 us bins up to 4 ms, one overflow bin; exact min, max and mean.
class LatencyHistogram {
 public:
  /// Bin width.
  static constexpr std::int64_t kBinNs = 1000;
  /// Number of regular bins (0 .. 4 ms).
  static constexpr std::size_t kBins = 4000;

  /// Adds one sample (negative samples count as 0).
  void record(std::int64_t latency_ns) noexcept;
  /// Number of samples.
  std::uint64_t count() const noexcept { return count_; }
  /// Smallest sample, 0 without samples.
  std::int64_t min_ns() const noexcept { return count_ != 0 ? min_ns_ : 0; }
  /// Largest sample.
  std::int64_t max_ns() const noexcept { return max_ns_; }
  /// Mean.
  double mean_ns() const noexcept;
  /// Quantile q in [0, 1] (upper edge of the bin holding it; max_ns() in the overflow bin).
  std::int64_t quantile_ns(double q) const noexcept;
  /// Share of samples at or below `limit_ns` (bin resolution).
  double share_at_most(std::int64_t limit_ns) const noexcept;
  /// Forgets all samples.
  void clear() noexcept;

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

/// One change of the connection quality.
struct QualityChange {
  std::int64_t time_ns = 0;        ///< receive time of the message that carried it
  std::uint32_t sequence = 0;      ///< its sequenceCounter
  ConnectionQuality from = ConnectionQuality::kPoor;  ///< previous quality
  ConnectionQuality to = ConnectionQuality::kPoor;    ///< new quality
};

/// Quality history: messages per quality, and the last changes.
struct QualityHistory {
  /// Capacity of the change ring.
  static constexpr std::size_t kChanges = 32;
  std::array<std::uint64_t, kConnectionQualityCount> messages{};  ///< messages seen per quality
  std::array<QualityChange, kChanges> changes{};  ///< ring; the newest at (change_count-1) % kChanges
  std::uint64_t change_count = 0;                 ///< changes since start
  /// The i-th newest change (0 = newest); requires i < min(change_count, kChanges).
  const QualityChange& newest(std::size_t i) const noexcept {
    return changes[(change_count - 1 - i) % kChanges];
  }
};

/// Statistics of the client's link since construction.
struct LinkStatistics {
  std::uint64_t datagrams = 0;          ///< datagrams received
  std::uint64_t accepted = 0;           ///< valid, in-order monitoring messages processed
  std::uint64_t answers = 0;            ///< command messages sent
  std::uint64_t lost = 0;               ///< monitoring messages missing from the sequence (gaps)
  std::array<std::uint64_t, kLinkEventCount> events{};  ///< count of each LinkEvent
  std::array<std::uint64_t, kSessionStateCount> messages_per_state{};  ///< accepted per session state
  LatencyHistogram answer_latency;      ///< receive of a monitoring message -> its answer sent
  QualityHistory quality;               ///< quality of the accepted messages
  /// Count of one event.
  std::uint64_t count(LinkEvent e) const noexcept { return events[static_cast<std::size_t>(e)]; }
};

}  // namespace laprob::fri
