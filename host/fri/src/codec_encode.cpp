// Encoding of the FRI messages: fields in ascending number order, as nanopb writes them.

#include <cstring>

#include "laprob/fri/codec.hpp"
#include "wire.hpp"

namespace laprob::fri {

namespace {

using wire::Writer;

// Field numbers (design.md sect. 7).
namespace field {
constexpr std::uint32_t kHeader = 1;
constexpr std::uint32_t kEndOfMessageData = 15;
// FRIMonitoringMessage
constexpr std::uint32_t kRobotInfo = 2;
constexpr std::uint32_t kMonitorData = 3;
constexpr std::uint32_t kConnectionInfo = 4;
constexpr std::uint32_t kIpoData = 5;
constexpr std::uint32_t kRequestedTransformations = 6;
// FRICommandMessage
constexpr std::uint32_t kCommandData = 2;
}  // namespace field

template <typename Enum>
std::int32_t enum_value(Enum e) {
  return static_cast<std::int32_t>(e);
}

template <std::size_t N>
bool valid(const DoubleArray<N>& a) {
  return a.count <= N;
}

template <std::size_t N>
void write_doubles(Writer& w, std::uint32_t number, const DoubleArray<N>& a) {
  for (std::size_t i = 0; i < a.count; ++i) {
    w.double_field(number, a.value[i]);
  }
}

// A submessage holding one repeated double field #1 (JointValues, CartesianVector).
template <std::size_t N>
void write_double_message(Writer& w, std::uint32_t number, const DoubleArray<N>& a) {
  const std::size_t at = w.begin_submessage(number);
  write_doubles(w, 1, a);
  w.end_submessage(at);
}

void write_header(Writer& w, const MessageHeader& h) {
  const std::size_t at = w.begin_submessage(field::kHeader);
  w.uint32_field(1, h.message_identifier);
  w.uint32_field(2, h.sequence_counter);
  w.uint32_field(3, h.reflected_sequence_counter);
  w.end_submessage(at);
}

void write_timestamp(Writer& w, std::uint32_t number, const TimeStamp& t) {
  const std::size_t at = w.begin_submessage(number);
  w.uint32_field(1, t.sec);
  w.uint32_field(2, t.nanosec);
  w.end_submessage(at);
}

bool valid(const Transformation& t) {
  return t.name.size <= kMaxTransformationNameChars && valid(t.matrix);
}

void write_transformation(Writer& w, std::uint32_t number, const Transformation& t) {
  const std::size_t at = w.begin_submessage(number);
  w.bytes_field(1, t.name.chars.data(), t.name.size);
  write_doubles(w, 2, t.matrix);
  if (t.timestamp) {
    write_timestamp(w, 3, *t.timestamp);
  }
  w.end_submessage(at);
}

void write_end_of(Writer& w, const MessageEndOf& e) {
  const std::size_t at = w.begin_submessage(field::kEndOfMessageData);
  if (e.message_length) {
    w.int32_field(1, *e.message_length);
  }
  if (e.message_checksum) {
    const std::size_t cs = w.begin_submessage(2);
    if (e.message_checksum->crc32) {
      w.int32_field(1, *e.message_checksum->crc32);
    }
    w.end_submessage(cs);
  }
  w.end_submessage(at);
}

// The end-of-message data: as given, or sealed over the bytes written so far.
void write_tail(Writer& w, const std::optional<MessageEndOf>& given, const EncodeOptions& options) {
  if (options.seal) {
    MessageEndOf sealed;
    sealed.message_length = static_cast<std::int32_t>(w.size());
    sealed.message_checksum = Checksum{};
    sealed.message_checksum->crc32 =
        static_cast<std::int32_t>(crc32_ieee(w.data(), w.size()));
    write_end_of(w, sealed);
  } else if (given) {
    write_end_of(w, *given);
  }
}

EncodeStatus check(const MonitoringMessage& m) {
  if (m.requested_transformations_count > kMaxTransformations) {
    return EncodeStatus::kTooManyValues;
  }
  for (std::size_t i = 0; i < m.requested_transformations_count; ++i) {
    if (!valid(m.requested_transformations[i].matrix)) {
      return EncodeStatus::kTooManyValues;
    }
    if (!valid(m.requested_transformations[i])) {
      return EncodeStatus::kInvalidValue;
    }
  }
  if (m.robot_info) {
    const RobotInfo& r = *m.robot_info;
    if (r.drive_state_count > kMaxJoints) {
      return EncodeStatus::kTooManyValues;
    }
    if ((r.safety_state && enum_value(*r.safety_state) > 3) ||
        (r.operation_mode && enum_value(*r.operation_mode) > 2) ||
        (r.control_mode && enum_value(*r.control_mode) > 3)) {
      return EncodeStatus::kInvalidValue;
    }
    for (std::size_t i = 0; i < r.drive_state_count; ++i) {
      if (enum_value(r.drive_state[i]) > 2) {
        return EncodeStatus::kInvalidValue;
      }
    }
  }
  if (m.monitor_data) {
    const MonitorData& d = *m.monitor_data;
    for (const auto* jv : {&d.measured_joint_position, &d.measured_torque,
                           &d.commanded_joint_position, &d.commanded_torque, &d.external_torque}) {
      if (*jv && !valid(**jv)) {
        return EncodeStatus::kTooManyValues;
      }
    }
  }
  if (m.connection_info) {
    if (enum_value(m.connection_info->session_state) > 4 ||
        enum_value(m.connection_info->quality) > 3) {
      return EncodeStatus::kInvalidValue;
    }
  }
  if (m.ipo_data) {
    const IpoData& p = *m.ipo_data;
    if (p.joint_position && !valid(*p.joint_position)) {
      return EncodeStatus::kTooManyValues;
    }
    if ((p.client_command_mode && enum_value(*p.client_command_mode) > 3) ||
        (p.overlay_type && enum_value(*p.overlay_type) > 2)) {
      return EncodeStatus::kInvalidValue;
    }
  }
  return EncodeStatus::kOk;
}

EncodeStatus check(const CommandMessage& m) {
  if (!m.command_data) {
    return EncodeStatus::kOk;
  }
  const CommandData& c = *m.command_data;
  if ((c.joint_position && !valid(*c.joint_position)) ||
      (c.joint_torque && !valid(*c.joint_torque)) ||
      (c.cartesian_wrench_feed_forward && !valid(*c.cartesian_wrench_feed_forward)) ||
      c.commanded_transformations_count > kMaxTransformations) {
    return EncodeStatus::kTooManyValues;
  }
  for (std::size_t i = 0; i < c.commanded_transformations_count; ++i) {
    if (!valid(c.commanded_transformations[i].matrix)) {
      return EncodeStatus::kTooManyValues;
    }
    if (!valid(c.commanded_transformations[i])) {
      return EncodeStatus::kInvalidValue;
    }
  }
  return EncodeStatus::kOk;
}

EncodeResult finish(const Writer& w) {
  if (w.overflow()) {
    return {EncodeStatus::kBufferTooSmall, 0};
  }
  return {EncodeStatus::kOk, w.size()};
}

}  // namespace

EncodeResult encode(const MonitoringMessage& m, std::uint8_t* buffer, std::size_t capacity,
                    const EncodeOptions& options) noexcept {
  const EncodeStatus status = check(m);
  if (status != EncodeStatus::kOk) {
    return {status, 0};
  }
  Writer w(buffer, capacity);
  write_header(w, m.header);
  if (m.robot_info) {
    const RobotInfo& r = *m.robot_info;
    const std::size_t at = w.begin_submessage(field::kRobotInfo);
    if (r.number_of_joints) {
      w.int32_field(1, *r.number_of_joints);
    }
    if (r.safety_state) {
      w.int32_field(2, enum_value(*r.safety_state));
    }
    for (std::size_t i = 0; i < r.drive_state_count; ++i) {
      w.int32_field(5, enum_value(r.drive_state[i]));
    }
    if (r.operation_mode) {
      w.int32_field(6, enum_value(*r.operation_mode));
    }
    if (r.control_mode) {
      w.int32_field(7, enum_value(*r.control_mode));
    }
    w.end_submessage(at);
  }
  if (m.monitor_data) {
    const MonitorData& d = *m.monitor_data;
    const std::size_t at = w.begin_submessage(field::kMonitorData);
    if (d.measured_joint_position) {
      write_double_message(w, 1, *d.measured_joint_position);
    }
    if (d.measured_torque) {
      write_double_message(w, 2, *d.measured_torque);
    }
    if (d.commanded_joint_position) {
      write_double_message(w, 3, *d.commanded_joint_position);
    }
    if (d.commanded_torque) {
      write_double_message(w, 4, *d.commanded_torque);
    }
    if (d.external_torque) {
      write_double_message(w, 5, *d.external_torque);
    }
    if (d.timestamp) {
      write_timestamp(w, 15, *d.timestamp);
    }
    w.end_submessage(at);
  }
  if (m.connection_info) {
    const ConnectionInfo& c = *m.connection_info;
    const std::size_t at = w.begin_submessage(field::kConnectionInfo);
    w.int32_field(1, enum_value(c.session_state));
    w.int32_field(2, enum_value(c.quality));
    if (c.send_period_ms) {
      w.uint32_field(3, *c.send_period_ms);
    }
    if (c.receive_multiplier) {
      w.uint32_field(4, *c.receive_multiplier);
    }
    w.end_submessage(at);
  }
  if (m.ipo_data) {
    const IpoData& p = *m.ipo_data;
    const std::size_t at = w.begin_submessage(field::kIpoData);
    if (p.joint_position) {
      write_double_message(w, 1, *p.joint_position);
    }
    if (p.client_command_mode) {
      w.int32_field(10, enum_value(*p.client_command_mode));
    }
    if (p.overlay_type) {
      w.int32_field(11, enum_value(*p.overlay_type));
    }
    if (p.tracking_performance) {
      w.double_field(12, *p.tracking_performance);
    }
    w.end_submessage(at);
  }
  for (std::size_t i = 0; i < m.requested_transformations_count; ++i) {
    write_transformation(w, field::kRequestedTransformations, m.requested_transformations[i]);
  }
  write_tail(w, m.end_of_message_data, options);
  return finish(w);
}

EncodeResult encode(const CommandMessage& m, std::uint8_t* buffer, std::size_t capacity,
                    const EncodeOptions& options) noexcept {
  const EncodeStatus status = check(m);
  if (status != EncodeStatus::kOk) {
    return {status, 0};
  }
  Writer w(buffer, capacity);
  write_header(w, m.header);
  if (m.command_data) {
    const CommandData& c = *m.command_data;
    const std::size_t at = w.begin_submessage(field::kCommandData);
    if (c.joint_position) {
      write_double_message(w, 1, *c.joint_position);
    }
    if (c.cartesian_wrench_feed_forward) {
      write_double_message(w, 2, *c.cartesian_wrench_feed_forward);
    }
    if (c.joint_torque) {
      write_double_message(w, 3, *c.joint_torque);
    }
    for (std::size_t i = 0; i < c.commanded_transformations_count; ++i) {
      write_transformation(w, 4, c.commanded_transformations[i]);
    }
    w.end_submessage(at);
  }
  write_tail(w, m.end_of_message_data, options);
  return finish(w);
}

}  // namespace laprob::fri
