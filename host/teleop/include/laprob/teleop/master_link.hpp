#pragma once
/// @file
/// The master link over UDP: the daemon's receiver (datagrams -> decoder -> the newest accepted
/// sample; status back to the console) and the console's sender (readings -> datagrams; status in).
/// Both are non-blocking and driven by the caller's clock: poll fd() and call poll().
/// The link timeout itself is the pipeline's (Config::link_timeout_s, from MasterSample::rx_time_s).

#include <cstddef>
#include <cstdint>
#include <optional>

#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/decoder.hpp"
#include "laprob/teleop/master_reading.hpp"
#include "laprob/teleop/udp.hpp"
#include "laprob/teleop/wire.hpp"

namespace laprob::teleop {

/// The default master port on 127.0.0.1 (proposal; configuration).
inline constexpr std::uint16_t kDefaultMasterPort = 47110;

/// Numbers datagrams and encodes them: one per sender.
class MasterEncoder {
 public:
  explicit MasterEncoder(std::uint32_t device_id = 0, std::uint32_t first_sequence = 0,
                         const wire::Authenticator* auth = nullptr, std::uint64_t session = wire::kNoSession);
  /// Encodes `reading` with the next sequence number and the current session nonce.
  const wire::MasterDatagram& encode(const MasterReading& reading, std::uint64_t timestamp_ns);
  std::uint32_t next_sequence() const { return sequence_; }
  /// The receiver's session nonce written into every datagram (learnt from its status).
  void set_session(std::uint64_t session) { session_ = session; }
  std::uint64_t session() const { return session_; }

 private:
  std::uint32_t device_id_;
  std::uint32_t sequence_;
  const wire::Authenticator* auth_;
  std::uint64_t session_;
  wire::MasterDatagram datagram_{};
};

/// Where the daemon listens and whom it accepts.
struct ReceiverConfig {
  Endpoint bind{0x7f000001u, kDefaultMasterPort};  ///< 127.0.0.1:47110; the socket binds this address only
  std::optional<Endpoint> allowed_source;          ///< only this peer (port 0: any port of it)
  AuthConfig auth;                                 ///< what the shell builds the Authenticator from
  DecoderConfig decoder;
  std::size_t max_datagrams_per_poll = 64;         ///< bounds one poll's work
};

/// The daemon's end of the master link. Each receiver is one session: it draws a random session
/// nonce (random_session_nonce) when constructed, sends it in every status, and accepts only master
/// datagrams that carry it (config.decoder.session is overridden with it). An authentic datagram
/// with another nonce (a console that has none yet or knows a previous daemon's) is refused as
/// kWrongSession, never moves the robot, but gets the status sent to its source at the next
/// send_status, so the console learns the nonce: that is the start-up and resync handshake.
class MasterReceiver {
 public:
  /// `auth` (nullptr: none) must outlive the receiver; it verifies master datagrams and signs the
  /// status (config.auth is not read here: make_authenticator(config.auth) builds `auth`).
  /// Throws std::runtime_error if libsodium cannot be initialised (no session nonce).
  explicit MasterReceiver(const ReceiverConfig& config, const wire::Authenticator* auth = nullptr);
  /// Opens the socket. False with error() on failure.
  bool open();
  int fd() const { return socket_.fd(); }
  Endpoint local() const { return socket_.local(); }
  const std::string& error() const { return socket_.error(); }

  /// Drains pending datagrams (at most max_datagrams_per_poll) stamped with `now_s`. Returns the
  /// number accepted; the newest accepted sample is latest().
  std::size_t poll(double now_s);
  /// The newest accepted sample so far (its rx_time_s says how fresh it is).
  const std::optional<MasterSample>& latest() const { return latest_; }
  /// The source of the newest accepted datagram: where status goes.
  const std::optional<Endpoint>& peer() const { return peer_; }

  /// The source of the newest authentic datagram refused as kWrongSession, not yet answered.
  const std::optional<Endpoint>& hello_peer() const { return hello_peer_; }
  /// True when send_status has somewhere to send: peer() or hello_peer().
  bool has_status_peer() const { return peer_.has_value() || hello_peer_.has_value(); }
  /// This session's nonce (never wire::kNoSession).
  std::uint64_t session() const { return session_; }

  /// Sends a status datagram (numbered by this receiver, carrying session()) to peer(), and to
  /// hello_peer() when that is another address (then forgets it). The result of the peer's send
  /// (else of the hello's); kError when there is neither.
  NetStatus send_status(const wire::StatusPacket& status, std::uint64_t timestamp_ns);

  const DecoderState& decoder_state() const { return decoder_.state(); }
  /// The kind of authentication required of master datagrams (kNone without an Authenticator).
  wire::AuthKind auth_kind() const { return auth_ != nullptr ? auth_->kind() : wire::AuthKind::kNone; }
  /// Socket errors seen by poll().
  std::uint64_t socket_errors() const { return socket_errors_; }

 private:
  ReceiverConfig config_;
  const wire::Authenticator* auth_;
  std::uint64_t session_;
  UdpSocket socket_;
  MasterDecoder decoder_;
  std::optional<MasterSample> latest_;
  std::optional<Endpoint> peer_;
  std::optional<Endpoint> hello_peer_;
  std::uint32_t status_sequence_ = 0;
  std::uint64_t socket_errors_ = 0;
};

/// The console's end: where it sends, from where.
struct SenderConfig {
  Endpoint target{0x7f000001u, kDefaultMasterPort};  ///< the daemon
  Endpoint bind{0x7f000001u, 0};                     ///< local address (ephemeral port)
  std::uint32_t device_id = 0;
  std::uint32_t first_sequence = 0;
};

/// The console's end of the master link. Until a verified status has told it the daemon's session
/// nonce it sends wire::kNoSession, which the daemon refuses (no motion) but answers with a status;
/// from then on every datagram carries the nonce of the newest accepted status, so a restarted
/// daemon (new nonce) is followed as soon as its first status is accepted.
class MasterSender {
 public:
  explicit MasterSender(const SenderConfig& config, const wire::Authenticator* auth = nullptr);
  bool open();
  int fd() const { return socket_.fd(); }
  Endpoint local() const { return socket_.local(); }
  const std::string& error() const { return socket_.error(); }

  /// Encodes and sends one reading.
  NetStatus send(const MasterReading& reading, std::uint64_t timestamp_ns);
  std::uint32_t next_sequence() const { return encoder_.next_sequence(); }
  /// The daemon's session nonce the datagrams carry (wire::kNoSession until a status was accepted).
  std::uint64_t session() const { return encoder_.session(); }

  /// Drains status datagrams from the daemon (only from the target address) and takes the session
  /// nonce of the accepted ones. Returns the number accepted.
  std::size_t poll_status();
  const std::optional<wire::StatusPacket>& latest_status() const { return latest_status_; }
  const DecoderState& status_decoder_state() const { return status_decoder_.state(); }
  const StatusDecoder& status_decoder() const { return status_decoder_; }

 private:
  SenderConfig config_;
  UdpSocket socket_;
  MasterEncoder encoder_;
  StatusDecoder status_decoder_;
  std::optional<wire::StatusPacket> latest_status_;
};

}  // namespace laprob::teleop
