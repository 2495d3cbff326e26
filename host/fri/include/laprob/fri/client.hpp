#pragma once
/// @file
/// The FRI 1.x client (design.md sect. 7) over a DatagramTransport, driven by the daemon's loop:
///
///   poll(client.poll_fd())            // the daemon owns the timing
///   client.receive(now)               // drain, decode, newest message, session / quality events
///   ... compute the target from client.message() ...
///   client.answer(command, now)       // by session state: nothing (IDLE), header (MONITORING_*),
///                                     // IPO echo (COMMANDING_WAIT), guarded target (COMMANDING_ACTIVE)
///
/// or `update(command, now)` for both at once. Answers carry the client's own sequenceCounter and
/// reflectedSequenceCounter = the answered monitoring message's sequenceCounter; they go to the
/// sender of that message (the FRI client convention: the client binds port 30200 and answers to
/// the robot's address). Every answer is sent every receiveMultiplier-th message. No allocation
/// after construction.

#include <cstdint>
#include <optional>

#include "laprob/common/iiwa7.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/fri/command_guard.hpp"
#include "laprob/fri/link_statistics.hpp"
#include "laprob/fri/messages.hpp"
#include "laprob/fri/transport.hpp"

namespace laprob::fri {

/// Client settings.
struct ClientConfig {
  GuardConfig guard;                     ///< limits of the command guard (R800 by default)
  /// No valid monitoring message for this long is a timeout (kTimeout; commanding counts as
  /// stopped). 20 ms = 20 cycles at the fastest send period.
  std::int64_t timeout_ns = 20'000'000;
  /// Accept datagrams only from this IPv4 address (host order); 0 = from any.
  std::uint32_t robot_address = 0;
  DecodeOptions decode;                  ///< strictness about endOfMessageData
  bool seal_commands = false;            ///< append messageLength / messageChecksum to commands
  /// Command period used by the guard when a message carries no sendPeriod, s.
  double default_period_s = 0.001;
};

/// The daemon's command for one cycle.
struct Command {
  /// Joint targets, rad; used in COMMANDING_ACTIVE (absent: hold, braking within the limits).
  std::optional<iiwa7::Joints> joint_position_rad;
};

/// Result of receive().
enum class RxResult : std::uint8_t {
  kNoMessage,   ///< no new valid monitoring message this cycle
  kNewMessage,  ///< message() is new; answer_due() says whether answer() will send
};

/// Result of answer().
enum class TxResult : std::uint8_t {
  kSent,         ///< a command message went out
  kNotDue,       ///< nothing to answer (no new message, or not a receiveMultiplier-th one)
  kIdle,         ///< session IDLE: FRI sends nothing
  kSendFailed,   ///< the transport refused (kSendFailed event)
  kEncodeFailed, ///< encoding failed (cannot happen with 7 joints; counted as kSendFailed)
};

/// What one update() did.
struct CycleResult {
  RxResult rx = RxResult::kNoMessage;  ///< receive() outcome
  TxResult tx = TxResult::kNotDue;     ///< answer() outcome
  EventMask events = 0;                ///< events of this cycle
};

/// Joints of a JointValues with exactly `joint_count` entries (the arm's: 7 on the LBR, 6 on a
/// 6-axis arm), the slots beyond it 0; nullopt for any other count.
std::optional<iiwa7::Joints> to_joints(const std::optional<JointValues>& values,
                                       int joint_count = iiwa7::kNumJoints) noexcept;
/// JointValues of the first `joint_count` joints (clamped to 0..7).
JointValues to_joint_values(const iiwa7::Joints& q, int joint_count = iiwa7::kNumJoints) noexcept;

/// The FRI client. Not copyable or movable (the guard refers to the client's configuration).
class Client {
 public:
  /// `transport` must outlive the client.
  Client(const ClientConfig& config, DatagramTransport* transport);
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Drains the transport: decodes every pending datagram, keeps the newest valid in-order
  /// monitoring message, raises session / quality / safety / sequence events, checks the timeout.
  RxResult receive(std::int64_t now_ns) noexcept;

  /// Answers the newest message if due (see file comment). The guard runs on every command.
  TxResult answer(const Command& command, std::int64_t now_ns) noexcept;

  /// receive() then, on a new message, answer().
  CycleResult update(const Command& command, std::int64_t now_ns) noexcept;

  /// The newest accepted monitoring message (default-constructed before the first).
  const MonitoringMessage& message() const noexcept { return message_; }
  /// Whether any message was accepted yet.
  bool has_message() const noexcept { return have_message_; }
  /// Session state of the newest message (IDLE before the first and after a timeout).
  SessionState session_state() const noexcept;
  /// Quality of the newest message.
  ConnectionQuality quality() const noexcept { return last_quality_; }
  /// Whether the robot follows our commands (COMMANDING_ACTIVE and no timeout).
  bool commanding() const noexcept;
  /// Whether answer() will send for the newest message.
  bool answer_due() const noexcept { return answer_pending_; }
  /// Whether the link timed out and has not been restored.
  bool timed_out() const noexcept { return timed_out_; }
  /// Events since the last receive() (receive() clears them).
  EventMask events() const noexcept { return events_; }
  /// What the guard did to the last command (default when none).
  const GuardReport& guard_report() const noexcept { return guard_report_; }
  /// The guard's counters.
  const GuardCounters& guard_counters() const noexcept { return guard_.counters(); }
  /// The last joint positions sent (valid when the guard is seeded).
  const iiwa7::Joints& last_command_rad() const noexcept { return guard_.last_rad(); }
  /// Link statistics.
  const LinkStatistics& statistics() const noexcept { return stats_; }
  /// Decode outcomes of every datagram received.
  const DecodeCounters& decode_counters() const noexcept { return decode_counters_; }
  /// The robot's endpoint (sender of the newest accepted message).
  const Endpoint& robot_endpoint() const noexcept { return robot_endpoint_; }
  /// File descriptor to poll, -1 for an in-memory transport.
  int poll_fd() const noexcept { return transport_->poll_fd(); }
  /// Configuration.
  const ClientConfig& config() const noexcept { return config_; }
  /// Joints of the arm (config().guard.joint_count): what every JointValues carries.
  int joint_count() const noexcept { return config_.guard.joint_count; }

 private:
  void raise(LinkEvent e) noexcept;
  void accept(std::int64_t now_ns, const Endpoint& from) noexcept;
  void check_timeout(std::int64_t now_ns) noexcept;
  double command_period_s() const noexcept;

  ClientConfig config_;
  DatagramTransport* transport_;
  CommandGuard guard_;

  std::uint8_t rx_buffer_[kMaxDatagramBytes + 1] = {};
  std::uint8_t tx_buffer_[kMaxDatagramBytes] = {};
  MonitoringMessage message_;
  MonitoringMessage scratch_;
  CommandMessage command_;

  bool have_message_ = false;
  bool timed_out_ = false;
  bool answer_pending_ = false;
  std::uint32_t last_sequence_ = 0;
  std::int64_t last_rx_ns_ = 0;
  Endpoint robot_endpoint_;
  SessionState last_session_ = SessionState::kIdle;
  ConnectionQuality last_quality_ = ConnectionQuality::kPoor;
  SafetyState last_safety_ = SafetyState::kNormalOperation;
  std::uint32_t send_counter_ = 0;
  std::uint32_t own_sequence_ = 0;
  EventMask events_ = 0;
  GuardReport guard_report_;
  LinkStatistics stats_;
  DecodeCounters decode_counters_;
};

}  // namespace laprob::fri
