// The FRI client cycle: receive -> reject -> session / quality / safety events -> answer by state.

#include "laprob/fri/client.hpp"

#include <algorithm>

namespace laprob::fri {

namespace {

// Datagrams drained per receive() at most (a flood cannot stall the daemon's cycle).
constexpr int kMaxDatagramsPerCycle = 64;

// A sequence number this far behind the newest is a restart of the robot's counter, not a late
// message.
constexpr std::int64_t kSequenceRestartDistance = 1000;

SessionState session_of(const MonitoringMessage& m) {
  return m.connection_info ? m.connection_info->session_state : SessionState::kIdle;
}

ConnectionQuality quality_of(const MonitoringMessage& m) {
  return m.connection_info ? m.connection_info->quality : ConnectionQuality::kPoor;
}

SafetyState safety_of(const MonitoringMessage& m) {
  return m.robot_info && m.robot_info->safety_state ? *m.robot_info->safety_state
                                                     : SafetyState::kNormalOperation;
}

bool at_least_good(ConnectionQuality q) { return q >= ConnectionQuality::kGood; }

}  // namespace

std::optional<iiwa7::Joints> to_joints(const std::optional<JointValues>& values, int joint_count) noexcept {
  if (!values || joint_count < 1 || joint_count > iiwa7::kNumJoints || values->count != joint_count) {
    return std::nullopt;
  }
  iiwa7::Joints q = iiwa7::Joints::Zero();
  for (int i = 0; i < joint_count; ++i) {
    q[i] = values->value[static_cast<std::size_t>(i)];
  }
  return q;
}

JointValues to_joint_values(const iiwa7::Joints& q, int joint_count) noexcept {
  return make_joint_values(q.data(), static_cast<std::size_t>(std::clamp(joint_count, 0, iiwa7::kNumJoints)));
}

Client::Client(const ClientConfig& config, DatagramTransport* transport)
    : config_(config), transport_(transport), guard_(config_.guard) {}

SessionState Client::session_state() const noexcept {
  return timed_out_ ? SessionState::kIdle : last_session_;
}

bool Client::commanding() const noexcept {
  return !timed_out_ && last_session_ == SessionState::kCommandingActive;
}

void Client::raise(LinkEvent e) noexcept {
  events_ |= event_bit(e);
  ++stats_.events[static_cast<std::size_t>(e)];
}

double Client::command_period_s() const noexcept {
  if (!message_.connection_info || !message_.connection_info->send_period_ms ||
      *message_.connection_info->send_period_ms == 0) {
    return config_.default_period_s;
  }
  const std::uint32_t multiplier =
      std::max<std::uint32_t>(1, message_.connection_info->receive_multiplier.value_or(1));
  return 1e-3 * static_cast<double>(*message_.connection_info->send_period_ms) *
         static_cast<double>(multiplier);
}

// scratch_ holds a valid, in-order message: make it the newest and raise its events.
void Client::accept(std::int64_t now_ns, const Endpoint& from) noexcept {
  const bool first = !have_message_;
  if (!first) {
    const auto gap = static_cast<std::int32_t>(scratch_.header.sequence_counter - last_sequence_);
    if (gap > 1) {
      stats_.lost += static_cast<std::uint64_t>(gap - 1);
      raise(LinkEvent::kSequenceGap);
    }
  }
  std::swap(message_, scratch_);
  have_message_ = true;
  last_sequence_ = message_.header.sequence_counter;
  last_rx_ns_ = now_ns;
  robot_endpoint_ = from;
  ++stats_.accepted;

  if (first) {
    raise(LinkEvent::kLinkUp);
  }
  if (timed_out_) {
    timed_out_ = false;
    raise(LinkEvent::kLinkRestored);
  }

  const SessionState session = session_of(message_);
  ++stats_.messages_per_state[static_cast<std::size_t>(session)];
  if (session != last_session_) {
    raise(LinkEvent::kSessionChanged);
    if (last_session_ == SessionState::kCommandingActive) {
      raise(LinkEvent::kCommandingStopped);
    }
    if (session == SessionState::kCommandingActive) {
      raise(LinkEvent::kCommandingStarted);
    }
  }
  if (session != SessionState::kCommandingActive && session != SessionState::kCommandingWait) {
    // Commanding must restart from COMMANDING_WAIT's echo (or a fresh seed): never from a stale
    // command of an earlier commanding phase.
    guard_.reset();
  }
  last_session_ = session;

  const ConnectionQuality quality = quality_of(message_);
  ++stats_.quality.messages[static_cast<std::size_t>(quality)];
  if (first || quality != last_quality_) {
    QualityChange& c = stats_.quality.changes[stats_.quality.change_count % QualityHistory::kChanges];
    c = QualityChange{now_ns, message_.header.sequence_counter, last_quality_, quality};
    ++stats_.quality.change_count;
    if (!at_least_good(quality) && (first || at_least_good(last_quality_))) {
      raise(LinkEvent::kQualityBelowGood);
    } else if (at_least_good(quality) && !first && !at_least_good(last_quality_)) {
      raise(LinkEvent::kQualityRecovered);
    }
  }
  last_quality_ = quality;

  const SafetyState safety = safety_of(message_);
  if (safety != last_safety_) {
    raise(safety == SafetyState::kNormalOperation ? LinkEvent::kSafetyCleared
                                                  : LinkEvent::kSafetyStop);
  } else if (first && safety != SafetyState::kNormalOperation) {
    raise(LinkEvent::kSafetyStop);
  }
  last_safety_ = safety;

  // The client cycle of the FRI SDK: IDLE answers nothing (not even an earlier message of this
  // drain); else every receiveMultiplier-th message.
  if (session == SessionState::kIdle) {
    answer_pending_ = false;
    send_counter_ = 0;
    return;
  }
  const std::uint32_t multiplier = std::max<std::uint32_t>(
      1, message_.connection_info ? message_.connection_info->receive_multiplier.value_or(1) : 1);
  if (++send_counter_ >= multiplier) {
    send_counter_ = 0;
    answer_pending_ = true;
  }
}

void Client::check_timeout(std::int64_t now_ns) noexcept {
  if (!have_message_ || timed_out_ || now_ns - last_rx_ns_ <= config_.timeout_ns) {
    return;
  }
  timed_out_ = true;
  raise(LinkEvent::kTimeout);
  if (last_session_ == SessionState::kCommandingActive) {
    raise(LinkEvent::kCommandingStopped);
  }
  last_session_ = SessionState::kIdle;
  answer_pending_ = false;
  send_counter_ = 0;
  guard_.reset();
}

RxResult Client::receive(std::int64_t now_ns) noexcept {
  events_ = 0;
  answer_pending_ = false;
  bool fresh = false;
  for (int n = 0; n < kMaxDatagramsPerCycle; ++n) {
    std::size_t size = 0;
    Endpoint from;
    const ReceiveStatus rs = transport_->receive(rx_buffer_, sizeof rx_buffer_, &size, &from);
    if (rs == ReceiveStatus::kWouldBlock) {
      break;
    }
    if (rs == ReceiveStatus::kError) {
      continue;
    }
    ++stats_.datagrams;
    if (config_.robot_address != 0 && from.address != config_.robot_address) {
      raise(LinkEvent::kForeignSender);
      continue;
    }
    // Oversized datagrams were stored cut: classify them without decoding.
    const DecodeStatus status =
        size > kMaxDatagramBytes ? DecodeStatus::kOversized
                                 : decode(rx_buffer_, size, &scratch_, config_.decode, nullptr);
    decode_counters_.count(status);
    if (status != DecodeStatus::kOk) {
      raise(LinkEvent::kDecodeError);
      continue;
    }
    if (have_message_) {
      const auto ahead = static_cast<std::int32_t>(scratch_.header.sequence_counter - last_sequence_);
      if (ahead <= 0 && -static_cast<std::int64_t>(ahead) < kSequenceRestartDistance) {
        raise(LinkEvent::kOutOfOrder);
        continue;
      }
    }
    if (fresh && answer_pending_) {
      raise(LinkEvent::kStaleSkipped);
    }
    accept(now_ns, from);
    fresh = true;
  }
  if (!fresh) {
    check_timeout(now_ns);
  }
  return fresh ? RxResult::kNewMessage : RxResult::kNoMessage;
}

TxResult Client::answer(const Command& command, std::int64_t now_ns) noexcept {
  if (!answer_pending_) {
    return have_message_ && session_state() == SessionState::kIdle && !timed_out_ ? TxResult::kIdle
                                                                                 : TxResult::kNotDue;
  }
  answer_pending_ = false;
  guard_report_ = GuardReport{};

  command_ = CommandMessage{};
  command_.header.message_identifier = kCommandMessageId;
  command_.header.sequence_counter = ++own_sequence_;
  command_.header.reflected_sequence_counter = message_.header.sequence_counter;

  const SessionState session = session_of(message_);
  const MonitorData* md = message_.monitor_data ? &*message_.monitor_data : nullptr;
  const std::optional<iiwa7::Joints> ipo =
      message_.ipo_data ? to_joints(message_.ipo_data->joint_position, joint_count()) : std::nullopt;
  const std::optional<iiwa7::Joints> measured =
      md != nullptr ? to_joints(md->measured_joint_position, joint_count()) : std::nullopt;
  const std::optional<iiwa7::Joints> commanded =
      md != nullptr ? to_joints(md->commanded_joint_position, joint_count()) : std::nullopt;

  if (session == SessionState::kCommandingWait) {
    // Echo the IPO position (through the guard's seed: clamped into the limits if it is not in).
    const std::optional<iiwa7::Joints> start = ipo ? ipo : measured;
    if (start) {
      guard_.seed(*start, &guard_report_);
      if (guard_.seeded()) {
        command_.command_data = CommandData{};
        command_.command_data->joint_position = to_joint_values(guard_.last_rad(), joint_count());
      }
    }
  } else if (session == SessionState::kCommandingActive) {
    bool seeded_now = false;
    if (!guard_.seeded()) {
      // Commanding found active without our COMMANDING_WAIT echo: continue from what the robot is
      // commanded to now, else its measured or IPO position. No jump.
      const std::optional<iiwa7::Joints> start = commanded ? commanded : measured ? measured : ipo;
      if (start) {
        guard_.seed(*start);
        seeded_now = true;
      }
    }
    if (guard_.seeded()) {
      const iiwa7::Joints* target =
          command.joint_position_rad ? &*command.joint_position_rad : nullptr;
      const iiwa7::Joints q = guard_.step(target, command_period_s(), &guard_report_);
      guard_report_.seeded = seeded_now;
      command_.command_data = CommandData{};
      command_.command_data->joint_position = to_joint_values(q, joint_count());
      if (guard_report_.limited()) {
        raise(LinkEvent::kGuardLimited);
      }
      if (guard_report_.refused()) {
        raise(LinkEvent::kGuardRefused);
      }
    }
  }
  // MONITORING_*: the header alone.

  EncodeOptions options;
  options.seal = config_.seal_commands;
  const EncodeResult enc = encode(command_, tx_buffer_, sizeof tx_buffer_, options);
  if (enc.status != EncodeStatus::kOk) {
    raise(LinkEvent::kSendFailed);
    return TxResult::kEncodeFailed;
  }
  if (transport_->send(tx_buffer_, enc.size, robot_endpoint_) != SendStatus::kSent) {
    raise(LinkEvent::kSendFailed);
    return TxResult::kSendFailed;
  }
  ++stats_.answers;
  stats_.answer_latency.record(now_ns - last_rx_ns_);
  return TxResult::kSent;
}

CycleResult Client::update(const Command& command, std::int64_t now_ns) noexcept {
  CycleResult result;
  result.rx = receive(now_ns);
  result.tx = answer(command, now_ns);
  result.events = events_;
  return result;
}

}  // namespace laprob::fri
