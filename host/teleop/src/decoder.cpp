#include "laprob/teleop/decoder.hpp"

namespace laprob::teleop {

using wire::DecodeStatus;

DecodeStatus check_and_record(const SequenceWindowConfig& cfg, SequenceWindowState& state,
                              std::uint32_t sequence, std::uint64_t timestamp_ns) {
  const auto accept_fresh = [&]() {
    state.have_newest = true;
    state.newest = sequence;
    state.seen_bits = 1u;
    state.newest_timestamp_ns = timestamp_ns;
    state.jump_candidate.reset();
    return DecodeStatus::kOk;
  };
  if (!state.have_newest) return accept_fresh();

  // Modular distance: forward when below 2^31 (sequence numbers wrap).
  const std::uint32_t forward = sequence - state.newest;
  if (forward == 0) return DecodeStatus::kReplayed;
  if (forward < 0x80000000u) {
    if (cfg.require_monotonic_timestamp && timestamp_ns < state.newest_timestamp_ns) {
      return DecodeStatus::kTimestampBackwards;
    }
    if (forward > cfg.max_forward_jump) {
      // A restarted or long-silent sender: accept its second consecutive datagram.
      if (state.jump_candidate && sequence == *state.jump_candidate + 1u) return accept_fresh();
      state.jump_candidate = sequence;
      return DecodeStatus::kSequenceJump;
    }
    state.seen_bits = forward >= kSequenceWindowSize ? 1u : ((state.seen_bits << forward) | 1u);
    state.newest = sequence;
    state.newest_timestamp_ns = timestamp_ns;
    state.jump_candidate.reset();
    return DecodeStatus::kOk;
  }
  const std::uint32_t backward = state.newest - sequence;
  if (backward >= kSequenceWindowSize) {
    // A restarted sender counting from a low number again also lands here: resync as for a jump,
    // but only on a clock that went on (a replayed old pair carries old timestamps).
    const bool newer_clock = !cfg.require_monotonic_timestamp || timestamp_ns > state.newest_timestamp_ns;
    if (cfg.accept_sender_restart && newer_clock) {
      if (state.jump_candidate && sequence == *state.jump_candidate + 1u) return accept_fresh();
      state.jump_candidate = sequence;
    }
    return DecodeStatus::kOutOfWindow;
  }
  const std::uint64_t bit = std::uint64_t{1} << backward;
  if ((state.seen_bits & bit) != 0) return DecodeStatus::kReplayed;
  state.seen_bits |= bit;
  return DecodeStatus::kOutOfOrder;
}

MasterDecoder::MasterDecoder(const DecoderConfig& config, const wire::Authenticator* auth)
    : config_(config), auth_(auth) {}

DecodeStatus MasterDecoder::decode(const std::uint8_t* data, std::size_t size, double rx_time_s,
                                   MasterSample& out) {
  ++state_.received;
  wire::MasterPacket packet;
  DecodeStatus s = wire::parse_master(data, size, auth_, config_.limits, packet);
  if (s == DecodeStatus::kOk && config_.device_id && packet.header.device_id != *config_.device_id) {
    s = DecodeStatus::kWrongDevice;
  }
  if (s == DecodeStatus::kOk && config_.session && packet.session != *config_.session) {
    s = DecodeStatus::kWrongSession;
  }
  if (s == DecodeStatus::kOk) {
    s = check_and_record(config_.window, state_.window, packet.header.sequence, packet.header.timestamp_ns);
  }
  ++state_.counts[static_cast<std::size_t>(s)];
  if (s != DecodeStatus::kOk) return s;
  out.reading = packet.reading;
  out.sequence = packet.header.sequence;
  out.sender_time_ns = packet.header.timestamp_ns;
  out.rx_time_s = rx_time_s;
  return s;
}

void MasterDecoder::count_refused(DecodeStatus reason) {
  ++state_.received;
  ++state_.counts[static_cast<std::size_t>(reason)];
}

StatusDecoder::StatusDecoder(const SequenceWindowConfig& config, const wire::Authenticator* auth)
    : config_(config), auth_(auth) {}

DecodeStatus StatusDecoder::decode(const std::uint8_t* data, std::size_t size, wire::StatusPacket& out) {
  ++state_.received;
  wire::StatusPacket packet;
  DecodeStatus s = wire::parse_status(data, size, auth_, packet);
  if (s == DecodeStatus::kOk) {
    // A restarted daemon: another session on a clock that went on. Its sequence starts again.
    if (state_.window.have_newest && packet.session != session_ &&
        packet.header.timestamp_ns > state_.window.newest_timestamp_ns) {
      state_.window = SequenceWindowState{};
    }
    s = check_and_record(config_, state_.window, packet.header.sequence, packet.header.timestamp_ns);
  }
  ++state_.counts[static_cast<std::size_t>(s)];
  if (s == DecodeStatus::kOk) {
    out = packet;
    if (packet.session != session_) ++session_changes_;
    session_ = packet.session;
  }
  return s;
}

}  // namespace laprob::teleop
