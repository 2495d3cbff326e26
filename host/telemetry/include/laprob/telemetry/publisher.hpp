#pragma once
/// @file
/// The daemon's telemetry publisher: wraps one lcm::LCM, publishes each laprob type on its channel
/// (channels.hpp) with a per-channel decimation, and never throws or blocks on the control path.
///
/// Two send modes:
/// - kBackground (default): publish() encodes the message into a preallocated slot of a bounded
///   single-producer queue and returns; a sender thread wakes every sender_period (or early, when
///   the queue is half full) and hands the queued messages to LCM (for udpm:// one sendto each).
///   The control thread makes no system call (except that early wake-up). A full queue drops the
///   message and counts it.
/// - kDirect: publish() encodes and calls lcm publish in the caller (for tools, file:// logs, tests).
///
/// Construction throws (std::invalid_argument for a bad configuration, std::runtime_error when LCM
/// cannot be opened), so a daemon fails clearly at start; publish() is noexcept and reports through
/// its result and the counters. publish() must be called from one thread at a time (the control
/// loop); stats(), totals() and take_cost_max_s() may be called from any thread.
///
/// @code
///   laprob::telemetry::Publisher tlm{cfg};          // cfg.url from the daemon's configuration
///   laprob::lcmt_robot_state s{};  ... fill ...
///   tlm.publish(s);                                  // every cycle; decimated per channel
/// @endcode

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "laprob/telemetry/channels.hpp"

namespace lcm {
class LCM;
}

namespace laprob::telemetry {

/// LCM's default multicast group with TTL 0 (packets stay on this host).
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

/// One channel's settings.
struct ChannelConfig {
  std::string name;             ///< LCM channel name
  std::uint32_t decimation = 1;  ///< publish one of every N messages offered; 0 turns the channel off
};

/// Where publish() hands messages to LCM.
enum class SendMode : std::uint8_t {
  kBackground = 0,  ///< a sender thread publishes (control path: encode + enqueue only)
  kDirect = 1,      ///< the caller publishes
};

/// Default channel settings: default_channel_name() and default_decimation() of each channel.
std::array<ChannelConfig, kChannelCount> default_channel_configs();

/// Publisher settings.
struct PublisherConfig {
  std::string url = kDefaultUrl;            ///< LCM URL (udpm://..., memq://, file://...?mode=w)
  SendMode mode = SendMode::kBackground;    ///< see SendMode
  std::size_t queue_slots = 512;            ///< kBackground: queued messages at most
  std::size_t slot_bytes = 4096;            ///< largest encoded message (larger: encode failure)
  std::chrono::microseconds sender_period{1000};  ///< kBackground: the sender's polling period
  std::array<ChannelConfig, kChannelCount> channels = default_channel_configs();  ///< by index(Channel)
};

/// Sets `config.channels[c].decimation` from "key=N" (key: channel_key() or the default channel
/// name, e.g. "loop_stats=100" or "LAPROB_EVENT=1"); throws std::invalid_argument on a bad spec.
void apply_decimation_spec(PublisherConfig& config, std::string_view spec);

/// What publish() did with a message.
enum class PublishResult : std::uint8_t {
  kQueued = 0,         ///< kBackground: handed to the sender thread
  kSent = 1,           ///< kDirect: LCM accepted it
  kDecimated = 2,      ///< skipped by the channel's decimation
  kDisabled = 3,       ///< the channel is off (decimation 0)
  kDropped = 4,        ///< kBackground: queue full, dropped
  kEncodeFailed = 5,   ///< larger than slot_bytes
  kPublishFailed = 6,  ///< kDirect: LCM refused it (e.g. sendto failed)
};

/// Short stable name of a result.
const char* to_string(PublishResult r) noexcept;

/// Counters of one channel since construction.
struct ChannelStats {
  std::uint64_t offered = 0;           ///< publish() calls
  std::uint64_t decimated = 0;         ///< skipped by decimation (or channel off)
  std::uint64_t published = 0;         ///< accepted by LCM
  std::uint64_t dropped = 0;           ///< queue full
  std::uint64_t encode_failures = 0;   ///< too large
  std::uint64_t publish_failures = 0;  ///< LCM publish returned an error
  std::uint64_t bytes = 0;             ///< encoded bytes accepted by LCM
  double cost_mean_s = 0.0;            ///< time in publish() on the caller, mean over non-decimated calls
  double cost_max_s = 0.0;             ///< ... and its maximum
  double send_mean_s = 0.0;            ///< time in LCM's publish (sender thread or caller), mean
  double send_max_s = 0.0;             ///< ... and its maximum
};

/// Totals over all channels.
struct PublisherTotals {
  std::uint64_t published = 0;  ///< messages accepted by LCM
  std::uint64_t dropped = 0;    ///< queue full
  std::uint64_t failures = 0;   ///< encode + publish failures
  double cost_max_s = 0.0;      ///< longest publish() call on the caller
};

/// The telemetry publisher.
class Publisher {
 public:
  /// Opens LCM at config.url; in kBackground starts the sender thread. Throws std::invalid_argument
  /// (bad configuration) or std::runtime_error (LCM cannot be opened at the URL).
  explicit Publisher(PublisherConfig config = PublisherConfig{});
  /// Sends what is still queued, then stops the sender thread.
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;
  Publisher(Publisher&&) = delete;
  Publisher& operator=(Publisher&&) = delete;

  /// Publishes on the message type's channel (ChannelOf), subject to its decimation. Never throws.
  PublishResult publish(const lcmt_robot_state& m) noexcept;
  PublishResult publish(const lcmt_wrench_estimate& m) noexcept;  ///< @copydoc publish
  PublishResult publish(const lcmt_loop_stats& m) noexcept;       ///< @copydoc publish
  PublishResult publish(const lcmt_link_stats& m) noexcept;       ///< @copydoc publish
  PublishResult publish(const lcmt_master_state& m) noexcept;     ///< @copydoc publish
  PublishResult publish(const lcmt_event& m) noexcept;            ///< @copydoc publish

  /// Waits until the sender thread has published everything queued (kDirect: at once). False on
  /// timeout. Not for the control path.
  bool flush(std::chrono::milliseconds timeout = std::chrono::milliseconds(1000)) noexcept;

  /// Counters of one channel.
  ChannelStats stats(Channel c) const noexcept;
  /// Totals over all channels.
  PublisherTotals totals() const noexcept;
  /// Longest publish() call since the last take_cost_max_s() (for lcmt_loop_stats), and resets it.
  double take_cost_max_s() noexcept;

  /// The configuration in use.
  const PublisherConfig& config() const noexcept { return config_; }
  /// The LCM channel name of a channel.
  const std::string& channel_name(Channel c) const noexcept { return config_.channels[index(c)].name; }
  /// The LCM instance (memq:// subscribers in the same process subscribe and handle on it).
  lcm::LCM& lcm() noexcept;

 private:
  struct Counters;
  struct Queue;

  template <typename Msg>
  PublishResult publish_message(const Msg& m) noexcept;
  int send(Channel c, const std::uint8_t* data, std::size_t len) noexcept;
  void sender_main() noexcept;

  PublisherConfig config_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<Counters[]> counters_;
  std::unique_ptr<Queue> queue_;
  std::atomic<std::uint64_t> window_cost_max_ns_{0};
};

}  // namespace laprob::telemetry
