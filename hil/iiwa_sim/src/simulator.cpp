// The robot side of FRI: one step = drain -> commands due -> integrate -> limits -> send -> release.

#include "laprob/iiwa_sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "laprob/common/arms/examples.hpp"

namespace laprob::iiwa_sim {

namespace {

using fri::SessionState;

constexpr std::size_t kInFlight = 64;
constexpr int kMaxDrainPerStep = 256;

ServoConfig servo_config(const Config& c) {
  ServoConfig s = c.servo;
  s.qd_max_rad_s = c.arm.qd_max_rad_s;
  s.q_min_rad = c.arm.q_min_rad;
  s.q_max_rad = c.arm.q_max_rad;
  return s;
}

Config sanitised(Config c) {
  c.send_period_ms = std::clamp(c.send_period_ms, 1, 10);
  c.receive_multiplier = std::max(c.receive_multiplier, 1);
  c.joint_count = std::clamp(c.joint_count, 1, iiwa7::kNumJoints);
  return c;
}

bool commanding(SessionState s) {
  return s == SessionState::kCommandingWait || s == SessionState::kCommandingActive;
}

fri::JointValues joint_values(const iiwa7::Joints& q, int n) {
  return fri::make_joint_values(q.data(), static_cast<std::size_t>(n));
}

bool same_table(const arms::Description& a, const arms::Description& b) {
  if (a.joint_count != b.joint_count || a.convention != b.convention) return false;
  for (int i = 0; i < a.joint_count; ++i) {
    const arms::DhJoint& x = a.joints[static_cast<std::size_t>(i)];
    const arms::DhJoint& y = b.joints[static_cast<std::size_t>(i)];
    if (x.type != y.type || std::abs(x.a_m - y.a_m) > 1e-9 || std::abs(x.alpha_rad - y.alpha_rad) > 1e-9 ||
        std::abs(x.d_m - y.d_m) > 1e-9 || std::abs(x.theta_rad - y.theta_rad) > 1e-9) {
      return false;
    }
  }
  return a.T_base_chain.isApprox(b.T_base_chain, 1e-12) && a.T_chain_flange.isApprox(b.T_chain_flange, 1e-12);
}

}  // namespace

Config with_arm(Config c, const arms::Description& d) {
  if (d.kind == arms::Kind::kRemoteCentre || d.joint_count < 6 || d.joint_count > iiwa7::kNumJoints) {
    throw std::invalid_argument("iiwa_sim: " + d.name + ": a serial arm of 6 or 7 joints only");
  }
  const int n = d.joint_count;
  bool start_fits = n == c.joint_count;
  for (int i = 0; i < n; ++i) {
    const arms::DhJoint& j = d.joints[static_cast<std::size_t>(i)];
    start_fits = start_fits && c.q_start_rad[i] >= j.min && c.q_start_rad[i] <= j.max;
  }
  // The slots beyond n: 0, never moved.
  c.arm.q_min_rad.setZero();
  c.arm.q_max_rad.setZero();
  c.arm.qd_max_rad_s.setOnes();
  iiwa7::Joints start = iiwa7::Joints::Zero();
  for (int i = 0; i < n; ++i) {
    const arms::DhJoint& j = d.joints[static_cast<std::size_t>(i)];
    c.arm.q_min_rad[i] = j.min;
    c.arm.q_max_rad[i] = j.max;
    c.arm.qd_max_rad_s[i] = j.max_speed;
    start[i] = start_fits ? c.q_start_rad[i] : d.home ? (*d.home)[i] : 0.5 * (j.min + j.max);
  }
  c.q_start_rad = start;
  c.joint_count = n;
  c.gravity_modelled = same_table(d, arms::iiwa7_r800(arms::Kind::kSerialDls));
  return c;
}

iiwa7::Joints default_start_pose_rad() {
  return (iiwa7::Joints() << 10.0, 30.0, -10.0, -70.0, 15.0, 50.0, 20.0).finished() *
         iiwa7::kDegToRad;
}

const char* to_string(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kCommandPositionLimit:
      return "command_position_limit";
    case StopReason::kCommandVelocityLimit:
      return "command_velocity_limit";
    case StopReason::kPositionLimit:
      return "position_limit";
    case StopReason::kVelocityLimit:
      return "velocity_limit";
    case StopReason::kExternal:
      return "external";
  }
  return "?";
}

Simulator::Simulator(const Config& config, fri::DatagramTransport* transport, std::int64_t start_ns)
    : config_(sanitised(config)),
      transport_(transport),
      plant_(servo_config(config_), config_.q_start_rad, start_ns),
      quality_(config_.quality),
      to_client_(config_.to_client, config_.seed),
      from_client_(config_.from_client, config_.seed ^ 0x5deece66dull),
      outbound_(kInFlight, fri::kMaxDatagramBytes),
      inbound_(kInFlight, fri::kMaxDatagramBytes),
      noise_rng_(config_.seed ^ 0xa5a5a5a5a5a5a5a5ull),
      next_send_ns_(start_ns),
      hold_rad_(config_.q_start_rad),
      ipo_active_rad_(config_.q_start_rad),
      records_(config_.record_capacity) {
  update_state();
}

double Simulator::period_s() const noexcept { return 1e-3 * config_.send_period_ms; }
std::int64_t Simulator::period_ns() const noexcept {
  return static_cast<std::int64_t>(config_.send_period_ms) * 1'000'000;
}

std::size_t Simulator::record_count() const noexcept { return record_size_; }

std::int64_t Simulator::next_event_ns() const noexcept {
  return std::min({next_send_ns_, outbound_.earliest_release_ns(), inbound_.earliest_release_ns()});
}

const CommandRecord& Simulator::record(std::size_t i) const noexcept {
  return records_[(record_head_ + i) % records_.size()];
}

// ---- session control (the robot application's calls) ----------------------------------------

void Simulator::reset_session_tracking() noexcept {
  quality_.reset();
  slots_ = {};
  slot_count_ = 0;
  messages_in_session_ = 0;
  sync_count_ = 0;
  have_last_command_ = false;
}

bool Simulator::open_session() noexcept {
  if (session_open_) {
    return false;
  }
  session_open_ = true;
  send_final_idle_ = false;
  state_.session = SessionState::kMonitoringWait;
  reset_session_tracking();
  return true;
}

bool Simulator::start_commanding() noexcept {
  if (!session_open_ || state_.safety != fri::SafetyState::kNormalOperation) {
    return false;
  }
  commanding_requested_ = true;
  return true;
}

void Simulator::stop_commanding() noexcept {
  commanding_requested_ = false;
  if (commanding(state_.session)) {
    state_.session = SessionState::kMonitoringReady;
    plant_.brake(config_.brake_decel_rad_s2);
    have_last_command_ = false;
  }
}

void Simulator::close_session() noexcept {
  if (commanding(state_.session)) {
    plant_.brake(config_.brake_decel_rad_s2);
  }
  commanding_requested_ = false;
  if (session_open_) {
    send_final_idle_ = true;
  }
  session_open_ = false;
  state_.session = SessionState::kIdle;
  have_last_command_ = false;
}

void Simulator::set_impairment(const ImpairmentConfig& to_client,
                               const ImpairmentConfig& from_client) noexcept {
  config_.to_client = to_client;
  config_.from_client = from_client;
  to_client_ = Impairment(to_client, config_.seed);
  from_client_ = Impairment(from_client, config_.seed ^ 0x5deece66dull);
}

bool Simulator::acknowledge_safety_stop() noexcept {
  if (state_.safety == fri::SafetyState::kNormalOperation ||
      state_.drives != fri::DriveState::kOff) {
    return false;
  }
  state_.safety = fri::SafetyState::kNormalOperation;
  state_.drives = fri::DriveState::kActive;
  hold_rad_ = plant_.q_rad();
  // Drives on again: hold where the brakes held the arm.
  plant_.command(plant_.time_ns(), hold_rad_, period_s());
  return true;
}

void Simulator::safety_stop(StopReason reason, int joint) noexcept {
  if (state_.safety != fri::SafetyState::kNormalOperation) {
    return;
  }
  state_.safety = fri::SafetyState::kSafetyStop1;
  state_.drives = fri::DriveState::kTransitioning;
  state_.stop_reason = reason;
  state_.stop_joint = joint;
  ++stats_.safety_stops;
  plant_.brake(config_.brake_decel_rad_s2);
  commanding_requested_ = false;
  have_last_command_ = false;
  if (commanding(state_.session)) {
    state_.session = SessionState::kMonitoringWait;
  }
}

void Simulator::abort_commanding() noexcept {
  state_.session = SessionState::kMonitoringWait;
  plant_.brake(config_.brake_decel_rad_s2);
  ++stats_.commanding_aborts;
  sync_count_ = 0;
  have_last_command_ = false;
}

// ---- receiving ---------------------------------------------------------------------------------

void Simulator::inject_datagram(const std::uint8_t* data, std::size_t size,
                                std::int64_t now_ns) noexcept {
  ++stats_.datagrams_received;
  handle_datagram(data, size, now_ns);
}

void Simulator::handle_datagram(const std::uint8_t* data, std::size_t size,
                                std::int64_t arrival_ns) noexcept {
  const fri::DecodeStatus status =
      size > fri::kMaxDatagramBytes ? fri::DecodeStatus::kOversized
                                    : fri::decode(data, size, &command_, config_.decode, nullptr);
  stats_.decode.count(status);
  if (status != fri::DecodeStatus::kOk) {
    return;
  }
  handle_command(arrival_ns);
}

void Simulator::note_answer(std::uint32_t reflected, std::int64_t arrival_ns) noexcept {
  const std::size_t send_index = reflected % kSendTimes;
  if (reflected != 0 && send_seqs_[send_index] == reflected) {
    stats_.answer_latency.record(arrival_ns - send_times_[send_index]);
  }
  const std::uint64_t open = std::min<std::uint64_t>(slot_count_, kSlots);
  for (std::uint64_t k = 0; k < open; ++k) {
    Slot& s = slots_[(slot_count_ - 1 - k) % kSlots];
    if (reflected < s.first || reflected > s.last) {
      continue;
    }
    if (s.answered) {
      return;  // a second answer to one slot
    }
    if (s.finalized || (s.closed_for_messages && arrival_ns > s.deadline_ns)) {
      ++stats_.answers_late;
      return;
    }
    s.answered = true;
    return;
  }
  ++stats_.commands_unmatched;
}

void Simulator::handle_command(std::int64_t arrival_ns) noexcept {
  const fri::CommandMessage& c = command_;
  ++stats_.commands_accepted;
  last_reflected_sequence_ = c.header.sequence_counter;

  CommandRecord rec;
  rec.arrival_ns = arrival_ns;
  rec.sequence = c.header.sequence_counter;
  rec.reflected = c.header.reflected_sequence_counter;
  rec.session = state_.session;
  if (c.command_data && c.command_data->joint_position &&
      c.command_data->joint_position->count == config_.joint_count) {
    rec.has_position = true;
    for (int i = 0; i < config_.joint_count; ++i) {
      rec.q_rad[i] = c.command_data->joint_position->value[static_cast<std::size_t>(i)];
    }
  }
  if (!records_.empty()) {
    records_[(record_head_ + record_size_) % records_.size()] = rec;
    if (record_size_ < records_.size()) {
      ++record_size_;
    } else {
      record_head_ = (record_head_ + 1) % records_.size();
    }
  }
  if (session_open_) {
    note_answer(rec.reflected, arrival_ns);
  }
  if (!rec.has_position || state_.safety != fri::SafetyState::kNormalOperation) {
    return;
  }

  if (state_.session == SessionState::kCommandingWait) {
    const double off = (rec.q_rad - hold_rad_).cwiseAbs().maxCoeff();
    sync_count_ = off <= config_.sync_tolerance_rad ? sync_count_ + 1 : 0;
    last_command_rad_ = rec.q_rad;
    last_command_reflected_ = rec.reflected;
    have_last_command_ = true;
    return;
  }
  if (state_.session != SessionState::kCommandingActive) {
    return;
  }

  // Executed commands: the robot's own checks.
  double duration_s = period_s() * config_.receive_multiplier;
  if (have_last_command_) {
    const auto steps = static_cast<std::int32_t>(rec.reflected - last_command_reflected_);
    if (steps <= 0) {
      ++stats_.commands_stale;  // an older (reordered) or repeated answer: not executed
      return;
    }
    duration_s = period_s() * steps;
  }
  ++stats_.active_commands;

  double excess = 0.0;
  int excess_joint = -1;
  for (int i = 0; i < config_.joint_count; ++i) {
    const double e = std::max(config_.arm.q_min_rad[i] - rec.q_rad[i],
                              rec.q_rad[i] - config_.arm.q_max_rad[i]);
    if (e > excess) {
      excess = e;
      excess_joint = i;
    }
  }
  stats_.max_command_limit_excess_rad = std::max(stats_.max_command_limit_excess_rad, excess);
  if (!rec.q_rad.allFinite() || excess > config_.position_tolerance_rad) {
    ++stats_.commands_outside_limits;
    safety_stop(StopReason::kCommandPositionLimit, excess_joint);
    return;
  }
  if (have_last_command_) {
    double ratio = 0.0;
    int ratio_joint = -1;
    for (int i = 0; i < config_.joint_count; ++i) {
      const double r =
          std::abs(rec.q_rad[i] - last_command_rad_[i]) / duration_s / config_.arm.qd_max_rad_s[i];
      if (r > ratio) {
        ratio = r;
        ratio_joint = i;
      }
    }
    stats_.max_command_speed_ratio = std::max(stats_.max_command_speed_ratio, ratio);
    if (ratio > 1.0 + config_.command_speed_tolerance) {
      ++stats_.commands_over_speed;
      safety_stop(StopReason::kCommandVelocityLimit, ratio_joint);
      return;
    }
  }
  plant_.command(arrival_ns, rec.q_rad, duration_s);
  last_command_rad_ = rec.q_rad;
  last_command_reflected_ = rec.reflected;
  have_last_command_ = true;
  state_.commanded_rad = rec.q_rad;
}

// ---- arm ---------------------------------------------------------------------------------------

void Simulator::check_arm_limits() noexcept {
  const iiwa7::Joints& q = plant_.q_rad();
  const iiwa7::Joints& qd = plant_.qd_rad_s();
  double speed_ratio = 0.0;
  int speed_joint = -1;
  for (int i = 0; i < config_.joint_count; ++i) {
    const double r = std::abs(qd[i]) / config_.arm.qd_max_rad_s[i];
    if (r > speed_ratio) {
      speed_ratio = r;
      speed_joint = i;
    }
  }
  stats_.max_measured_speed_ratio = std::max(stats_.max_measured_speed_ratio, speed_ratio);
  if (state_.safety != fri::SafetyState::kNormalOperation) {
    return;
  }
  for (int i = 0; i < config_.joint_count; ++i) {
    if (q[i] < config_.arm.q_min_rad[i] - config_.position_tolerance_rad ||
        q[i] > config_.arm.q_max_rad[i] + config_.position_tolerance_rad) {
      safety_stop(StopReason::kPositionLimit, i);
      return;
    }
  }
  if (speed_ratio > 1.0 + config_.measured_speed_tolerance) {
    safety_stop(StopReason::kVelocityLimit, speed_joint);
  }
}

void Simulator::update_state() noexcept {
  state_.q_rad = plant_.q_rad();
  state_.qd_rad_s = plant_.qd_rad_s();
  if (state_.session != SessionState::kCommandingActive) {
    // Not commanding: the robot's own motion (hold, or braking) is the IPO and the command.
    hold_rad_ = plant_.reference_rad();
    state_.commanded_rad = plant_.reference_rad();
  }
  state_.ipo_rad = state_.session == SessionState::kCommandingActive ? ipo_active_rad_ : hold_rad_;
  state_.external_torque_Nm = tau_ext_;
  state_.sequence = sequence_;
  state_.quality_share = quality_.share();
}

// ---- sending -----------------------------------------------------------------------------------

void Simulator::finalize_slots(std::int64_t now_ns) noexcept {
  const std::uint64_t open = std::min<std::uint64_t>(slot_count_, kSlots);
  for (std::uint64_t k = open; k > 0; --k) {
    Slot& s = slots_[(slot_count_ - k) % kSlots];
    if (s.finalized || !s.closed_for_messages || s.deadline_ns > now_ns) {
      continue;
    }
    s.finalized = true;
    ++stats_.answer_slots;
    if (s.answered) {
      ++stats_.answers_in_time;
    } else {
      ++stats_.answers_missing;
    }
    quality_.record(s.answered);
  }
}

void Simulator::update_session(std::int64_t) noexcept {
  state_.quality = quality_.quality();
  const bool good = state_.quality >= fri::ConnectionQuality::kGood;
  switch (state_.session) {
    case SessionState::kIdle:
      break;
    case SessionState::kMonitoringWait:
      if (good) {
        state_.session = SessionState::kMonitoringReady;
      }
      break;
    case SessionState::kMonitoringReady:
      if (!good) {
        state_.session = SessionState::kMonitoringWait;
      } else if ((commanding_requested_ || config_.auto_command) &&
                 state_.safety == fri::SafetyState::kNormalOperation &&
                 state_.drives == fri::DriveState::kActive && plant_.at_rest()) {
        commanding_requested_ = false;
        state_.session = SessionState::kCommandingWait;
        sync_count_ = 0;
        have_last_command_ = false;
      }
      break;
    case SessionState::kCommandingWait:
      if (!good) {
        abort_commanding();
      } else if (sync_count_ >= config_.commanding_wait_cycles) {
        state_.session = SessionState::kCommandingActive;
        ipo_active_rad_ = hold_rad_;
        state_.commanded_rad = hold_rad_;
        ++stats_.commanding_starts;
      }
      break;
    case SessionState::kCommandingActive:
      if (!good) {
        abort_commanding();
      }
      break;
  }
}

void Simulator::build_message(std::int64_t send_ns) noexcept {
  fri::MonitoringMessage& m = message_;
  m = fri::MonitoringMessage{};
  m.header.message_identifier = fri::kMonitoringMessageId;
  m.header.sequence_counter = sequence_;
  m.header.reflected_sequence_counter = last_reflected_sequence_;

  fri::RobotInfo ri;
  const int n = config_.joint_count;
  ri.number_of_joints = n;
  ri.safety_state = state_.safety;
  ri.drive_state_count = static_cast<std::uint8_t>(n);
  ri.drive_state.fill(state_.drives);
  ri.operation_mode = fri::OperationMode::kAutomaticMode;
  ri.control_mode = fri::ControlMode::kPosition;
  m.robot_info = ri;

  // Gravity: the iiwa's model, else not modelled (with_arm): zero.
  const iiwa7::Joints gravity =
      config_.gravity_modelled ? gravity_torque_Nm(config_.gravity, state_.q_rad) : iiwa7::Joints::Zero();
  iiwa7::Joints measured = gravity + tau_ext_;
  if (config_.torque_noise_Nm > 0.0) {
    for (int i = 0; i < n; ++i) {
      measured[i] += config_.torque_noise_Nm * (2.0 * noise_rng_.uniform() - 1.0);
    }
  }
  state_.torque_Nm = measured;

  fri::MonitorData md;
  md.measured_joint_position = joint_values(state_.q_rad, n);
  md.measured_torque = joint_values(measured, n);
  md.commanded_joint_position = joint_values(state_.commanded_rad, n);
  md.commanded_torque = joint_values(config_.gravity_modelled ? gravity_torque_Nm(config_.gravity, plant_.reference_rad())
                                                                : iiwa7::Joints::Zero(),
                                     n);
  md.external_torque = joint_values(tau_ext_, n);
  const std::int64_t stamp = std::max<std::int64_t>(0, send_ns + config_.timestamp_offset_ns);
  md.timestamp = fri::TimeStamp{static_cast<std::uint32_t>(stamp / 1'000'000'000),
                                static_cast<std::uint32_t>(stamp % 1'000'000'000)};
  m.monitor_data = md;

  fri::ConnectionInfo ci;
  ci.session_state = state_.session;
  ci.quality = state_.quality;
  ci.send_period_ms = static_cast<std::uint32_t>(config_.send_period_ms);
  ci.receive_multiplier = static_cast<std::uint32_t>(config_.receive_multiplier);
  m.connection_info = ci;

  fri::IpoData ipo;
  ipo.joint_position = joint_values(state_.ipo_rad, n);
  ipo.client_command_mode = fri::ClientCommandMode::kPosition;
  ipo.overlay_type = commanding(state_.session) ? fri::OverlayType::kJoint : fri::OverlayType::kNone;
  double tracking = 1.0;
  if (state_.session == SessionState::kCommandingActive) {
    const double error = (plant_.reference_rad() - state_.q_rad).cwiseAbs().maxCoeff();
    tracking = 1.0 - std::clamp(error / 0.05, 0.0, 1.0);
  }
  ipo.tracking_performance = tracking;
  m.ipo_data = ipo;
}

void Simulator::send_monitoring(std::int64_t send_ns, std::int64_t now_ns) noexcept {
  if (!session_open_ && !send_final_idle_) {
    return;  // no session: silence
  }
  finalize_slots(send_ns);
  if (session_open_) {
    update_session(send_ns);
  }
  update_state();
  ++sequence_;
  state_.sequence = sequence_;

  if (session_open_) {
    const auto m = static_cast<std::uint64_t>(config_.receive_multiplier);
    const std::uint64_t index = messages_in_session_ % m;
    if (index == 0) {
      Slot& s = slots_[slot_count_ % kSlots];
      s = Slot{};
      s.first = sequence_;
      s.last = sequence_;
      ++slot_count_;
    }
    Slot& s = slots_[(slot_count_ - 1) % kSlots];
    s.last = sequence_;
    if (index == m - 1) {
      s.closed_for_messages = true;
      s.deadline_ns = send_ns + period_ns();
    }
    ++messages_in_session_;
  }
  // The round trip runs from when the message really left (the step may come late), the answer
  // deadline from the schedule.
  send_times_[sequence_ % kSendTimes] = std::max(send_ns, now_ns);
  send_seqs_[sequence_ % kSendTimes] = sequence_;

  build_message(send_ns);
  ++stats_.messages_per_state[static_cast<std::size_t>(state_.session)];
  send_final_idle_ = false;

  fri::EncodeOptions options;
  options.seal = config_.seal_messages;
  const fri::EncodeResult enc = fri::encode(message_, buffer_, sizeof buffer_, options);
  if (enc.status != fri::EncodeStatus::kOk) {
    ++stats_.send_failures;
    return;
  }
  std::int64_t release = now_ns;
  if (!to_client_.admit(now_ns, &release)) {
    ++stats_.monitoring_dropped;
    return;
  }
  if (!outbound_.push(release, buffer_, enc.size)) {
    ++stats_.send_failures;
  }
}

void Simulator::step(std::int64_t now_ns) noexcept {
  // 1. Drain the transport into the inbound impairment.
  for (int n = 0; n < kMaxDrainPerStep; ++n) {
    std::size_t size = 0;
    fri::Endpoint from;
    const fri::ReceiveStatus rs = transport_->receive(buffer_, sizeof buffer_, &size, &from);
    if (rs == fri::ReceiveStatus::kWouldBlock) {
      break;
    }
    if (rs == fri::ReceiveStatus::kError) {
      continue;
    }
    ++stats_.datagrams_received;
    std::int64_t release = now_ns;
    if (!from_client_.admit(now_ns, &release)) {
      ++stats_.datagrams_dropped;
      continue;
    }
    if (size > fri::kMaxDatagramBytes || (release <= now_ns && inbound_.size() == 0)) {
      handle_datagram(buffer_, size, now_ns);
    } else if (!inbound_.push(release, buffer_, size)) {
      ++stats_.datagrams_dropped;
    }
  }
  // 2. Commands whose delay is over.
  std::size_t size = 0;
  std::int64_t release = 0;
  while (inbound_.pop_due(now_ns, buffer_, &size, &release)) {
    handle_datagram(buffer_, size, release);
  }
  // 3. The arm.
  plant_.advance_to(now_ns);
  check_arm_limits();
  if (state_.safety != fri::SafetyState::kNormalOperation &&
      state_.drives == fri::DriveState::kTransitioning && plant_.at_rest()) {
    state_.drives = fri::DriveState::kOff;
    plant_.freeze();
  }
  update_state();
  // 4. The send instant.
  if (next_send_ns_ <= now_ns) {
    const std::int64_t behind = (now_ns - next_send_ns_) / period_ns();
    if (behind > 0) {
      stats_.send_overruns += static_cast<std::uint64_t>(behind);
      next_send_ns_ += behind * period_ns();
    }
    send_monitoring(next_send_ns_, now_ns);
    next_send_ns_ += period_ns();
  }
  // 5. Release what is due.
  while (outbound_.pop_due(now_ns, buffer_, &size, nullptr)) {
    if (transport_->send(buffer_, size, config_.client) == fri::SendStatus::kSent) {
      ++stats_.monitoring_sent;
    } else {
      ++stats_.send_failures;
    }
  }
}

}  // namespace laprob::iiwa_sim
