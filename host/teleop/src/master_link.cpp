#include "laprob/teleop/master_link.hpp"

#include <array>

namespace laprob::teleop {

MasterEncoder::MasterEncoder(std::uint32_t device_id, std::uint32_t first_sequence, const wire::Authenticator* auth,
                             std::uint64_t session)
    : device_id_(device_id), sequence_(first_sequence), auth_(auth), session_(session) {}

const wire::MasterDatagram& MasterEncoder::encode(const MasterReading& reading, std::uint64_t timestamp_ns) {
  wire::MasterPacket packet;
  packet.header.sequence = sequence_++;
  packet.header.device_id = device_id_;
  packet.header.timestamp_ns = timestamp_ns;
  packet.reading = reading;
  packet.session = session_;
  wire::encode_master(packet, auth_, datagram_);
  return datagram_;
}

namespace {
DecoderConfig with_session(DecoderConfig c, std::uint64_t session) {
  c.session = session;
  return c;
}
}  // namespace

MasterReceiver::MasterReceiver(const ReceiverConfig& config, const wire::Authenticator* auth)
    : config_(config), auth_(auth), session_(random_session_nonce()), decoder_(with_session(config.decoder, session_), auth) {}

bool MasterReceiver::open() { return socket_.open(config_.bind); }

std::size_t MasterReceiver::poll(double now_s) {
  // One byte more than the largest datagram: anything longer is seen as oversized.
  std::array<std::uint8_t, wire::kMaxDatagramSize + 1> buffer{};
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < config_.max_datagrams_per_poll; ++i) {
    std::size_t size = 0;
    Endpoint from;
    const NetStatus s = socket_.receive(buffer.data(), buffer.size(), size, from);
    if (s == NetStatus::kWouldBlock) break;
    if (s == NetStatus::kError) {
      ++socket_errors_;
      break;
    }
    if (config_.allowed_source &&
        (from.address != config_.allowed_source->address ||
         (config_.allowed_source->port != 0 && from.port != config_.allowed_source->port))) {
      decoder_.count_refused(wire::DecodeStatus::kWrongSource);
      continue;
    }
    MasterSample sample;
    // A truncated datagram keeps its real size, so the decoder refuses it as kWrongSize.
    const wire::DecodeStatus d = decoder_.decode(buffer.data(), size, now_s, sample);
    if (d == wire::DecodeStatus::kOk) {
      latest_ = sample;
      peer_ = from;
      ++accepted;
    } else if (d == wire::DecodeStatus::kWrongSession) {
      hello_peer_ = from;  // authentic, but without this session's nonce: tell it (send_status)
    }
  }
  return accepted;
}

NetStatus MasterReceiver::send_status(const wire::StatusPacket& status, std::uint64_t timestamp_ns) {
  if (!peer_ && !hello_peer_) return NetStatus::kError;
  wire::StatusPacket packet = status;
  packet.header.sequence = status_sequence_++;
  packet.header.device_id = config_.decoder.device_id.value_or(0);
  packet.header.timestamp_ns = timestamp_ns;
  packet.session = session_;
  wire::StatusDatagram datagram{};
  wire::encode_status(packet, auth_, datagram);
  NetStatus result = NetStatus::kError;
  if (peer_) result = socket_.send_to(datagram.data(), datagram.size(), *peer_);
  if (hello_peer_ && hello_peer_ != peer_) {
    const NetStatus hello = socket_.send_to(datagram.data(), datagram.size(), *hello_peer_);
    if (!peer_) result = hello;
  }
  hello_peer_.reset();
  return result;
}

MasterSender::MasterSender(const SenderConfig& config, const wire::Authenticator* auth)
    : config_(config), encoder_(config.device_id, config.first_sequence, auth), status_decoder_({}, auth) {}

bool MasterSender::open() { return socket_.open(config_.bind); }

NetStatus MasterSender::send(const MasterReading& reading, std::uint64_t timestamp_ns) {
  const wire::MasterDatagram& d = encoder_.encode(reading, timestamp_ns);
  return socket_.send_to(d.data(), d.size(), config_.target);
}

std::size_t MasterSender::poll_status() {
  std::array<std::uint8_t, wire::kMaxDatagramSize + 1> buffer{};
  std::size_t accepted = 0;
  for (int i = 0; i < 64; ++i) {
    std::size_t size = 0;
    Endpoint from;
    if (socket_.receive(buffer.data(), buffer.size(), size, from) != NetStatus::kOk) break;
    if (from != config_.target) continue;
    wire::StatusPacket packet;
    if (status_decoder_.decode(buffer.data(), size, packet) == wire::DecodeStatus::kOk) {
      latest_status_ = packet;
      encoder_.set_session(packet.session);  // a restarted daemon's new nonce from its first status on
      ++accepted;
    }
  }
  return accepted;
}

}  // namespace laprob::teleop
