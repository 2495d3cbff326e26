// FRI wire codec: golden byte strings written by hand from the protobuf wire rules, round trips
// of every field, each decode error, and seeded fuzzing.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "laprob/fri/codec.hpp"
#include "laprob/fri/messages.hpp"

namespace {

using namespace laprob::fri;
using Bytes = std::vector<std::uint8_t>;

// ---- hand-written wire helpers (independent of the codec) -------------------------------------

void append(Bytes& b, std::initializer_list<int> bytes) {
  for (int v : bytes) {
    b.push_back(static_cast<std::uint8_t>(v));
  }
}
void append(Bytes& b, const Bytes& more) { b.insert(b.end(), more.begin(), more.end()); }

Bytes varint(std::uint64_t v) {
  Bytes b;
  while (v >= 0x80) {
    b.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  b.push_back(static_cast<std::uint8_t>(v));
  return b;
}

// Key byte(s) of a field: number << 3 | wire type.
Bytes key(std::uint32_t number, int wire_type) {
  return varint((static_cast<std::uint64_t>(number) << 3) | static_cast<std::uint64_t>(wire_type));
}

Bytes length_delimited(std::uint32_t number, const Bytes& content) {
  Bytes b = key(number, 2);
  append(b, varint(content.size()));
  append(b, content);
  return b;
}

// The seven joint values of the golden messages and their little-endian IEEE 754 bytes.
const double kJoints[7] = {0.0, 0.5, -0.5, 1.0, -1.0, 0.25, 2.0};
// JointValues content: seven times key 0x09 (field 1, fixed64) + 8 bytes.
const Bytes kJointValuesContent = {
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 0.0
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F,  // 0.5   = 0x3FE0000000000000
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0xBF,  // -0.5  = 0xBFE0000000000000
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,  // 1.0   = 0x3FF0000000000000
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0xBF,  // -1.0  = 0xBFF0000000000000
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xD0, 0x3F,  // 0.25  = 0x3FD0000000000000
    0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,  // 2.0   = 0x4000000000000000
};

// A monitoring message written out by hand:
//   header {messageIdentifier 0x245142, sequenceCounter 1, reflectedSequenceCounter 0}
//   robotInfo {numberOfJoints 7, safetyState NORMAL_OPERATION, driveState 7 x ACTIVE,
//              operationMode AUTOMATIC_MODE, controlMode POSITION_CONTROLMODE}
//   monitorData {measuredJointPosition kJoints}
//   connectionInfo {COMMANDING_ACTIVE, EXCELLENT, sendPeriod 1, receiveMultiplier 1}
//   ipoData {jointPosition kJoints, clientCommandMode POSITION, overlayType JOINT,
//            trackingPerformance 1.0}
Bytes golden_monitoring() {
  Bytes b;
  // #1 header: key 0x0A, length 9; 0x245142 = 2380098 as varint C2 A2 91 01
  // (0x42|0x80, 0x22|0x80, 0x11|0x80, 0x01).
  append(b, {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00});
  // #2 robotInfo: key 0x12, length 22 = 2 + 2 + 7 * 2 + 2 + 2.
  append(b, {0x12, 0x16, 0x08, 0x07, 0x10, 0x00});
  for (int i = 0; i < 7; ++i) {
    append(b, {0x28, 0x02});  // #5 driveState (varint key 5 << 3 = 0x28), ACTIVE = 2, unpacked
  }
  append(b, {0x30, 0x02, 0x38, 0x00});  // #6 operationMode AUTOMATIC 2, #7 controlMode POSITION 0
  // #3 monitorData: key 0x1A, length 65 = 0x41: #1 measuredJointPosition (0x0A, 63 = 0x3F).
  append(b, {0x1A, 0x41, 0x0A, 0x3F});
  append(b, kJointValuesContent);
  // #4 connectionInfo: key 0x22, length 8: sessionState 4, quality 3, sendPeriod 1, multiplier 1.
  append(b, {0x22, 0x08, 0x08, 0x04, 0x10, 0x03, 0x18, 0x01, 0x20, 0x01});
  // #5 ipoData: key 0x2A, length 78 = 0x4E: jointPosition (65), #10 clientCommandMode (key 0x50),
  // #11 overlayType (0x58), #12 trackingPerformance (0x61, fixed64) 1.0.
  append(b, {0x2A, 0x4E, 0x0A, 0x3F});
  append(b, kJointValuesContent);
  append(b, {0x50, 0x01, 0x58, 0x01, 0x61, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F});
  return b;
}

MonitoringMessage golden_monitoring_struct() {
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, 1, 0};
  RobotInfo ri;
  ri.number_of_joints = 7;
  ri.safety_state = SafetyState::kNormalOperation;
  ri.drive_state_count = 7;
  ri.drive_state.fill(DriveState::kActive);
  ri.operation_mode = OperationMode::kAutomaticMode;
  ri.control_mode = ControlMode::kPosition;
  m.robot_info = ri;
  MonitorData md;
  md.measured_joint_position = make_joint_values(kJoints, 7);
  m.monitor_data = md;
  ConnectionInfo ci;
  ci.session_state = SessionState::kCommandingActive;
  ci.quality = ConnectionQuality::kExcellent;
  ci.send_period_ms = 1;
  ci.receive_multiplier = 1;
  m.connection_info = ci;
  IpoData ipo;
  ipo.joint_position = make_joint_values(kJoints, 7);
  ipo.client_command_mode = ClientCommandMode::kPosition;
  ipo.overlay_type = OverlayType::kJoint;
  ipo.tracking_performance = 1.0;
  m.ipo_data = ipo;
  return m;
}

// A command message written out by hand: header {0x34001, sequenceCounter 5,
// reflectedSequenceCounter 1}, commandData {jointPosition kJoints}.
Bytes golden_command() {
  Bytes b;
  // #1 header, length 8; 0x34001 = 212993 as varint 81 80 0D (0x01|0x80, 0x00|0x80, 0x0D).
  append(b, {0x0A, 0x08, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05, 0x18, 0x01});
  // #2 commandData: key 0x12, length 65: #1 jointPosition (0x0A, 63).
  append(b, {0x12, 0x41, 0x0A, 0x3F});
  append(b, kJointValuesContent);
  return b;
}

CommandMessage golden_command_struct() {
  CommandMessage c;
  c.header = {kCommandMessageId, 5, 1};
  c.command_data = CommandData{};
  c.command_data->joint_position = make_joint_values(kJoints, 7);
  return c;
}

// ---- comparison ---------------------------------------------------------------------------------

template <std::size_t N>
void expect_eq(const DoubleArray<N>& a, const DoubleArray<N>& b, const char* what) {
  ASSERT_EQ(a.count, b.count) << what;
  for (std::size_t i = 0; i < a.count; ++i) {
    EXPECT_EQ(std::memcmp(&a.value[i], &b.value[i], sizeof(double)), 0) << what << "[" << i << "]";
  }
}

template <typename T>
void expect_opt(const std::optional<T>& a, const std::optional<T>& b, const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
}

void expect_eq(const std::optional<JointValues>& a, const std::optional<JointValues>& b,
               const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    expect_eq(*a, *b, what);
  }
}

void expect_eq(const std::optional<TimeStamp>& a, const std::optional<TimeStamp>& b,
               const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_EQ(a->sec, b->sec) << what;
    EXPECT_EQ(a->nanosec, b->nanosec) << what;
  }
}

void expect_eq(const Transformation& a, const Transformation& b) {
  EXPECT_EQ(std::string(a.name.chars.data(), a.name.size), std::string(b.name.chars.data(), b.name.size));
  expect_eq(a.matrix, b.matrix, "matrix");
  expect_eq(a.timestamp, b.timestamp, "transformation timestamp");
}

void expect_eq(const std::optional<MessageEndOf>& a, const std::optional<MessageEndOf>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) {
    return;
  }
  EXPECT_EQ(a->message_length, b->message_length);
  ASSERT_EQ(a->message_checksum.has_value(), b->message_checksum.has_value());
  if (a->message_checksum) {
    EXPECT_EQ(a->message_checksum->crc32, b->message_checksum->crc32);
  }
}

void expect_eq(const MonitoringMessage& a, const MonitoringMessage& b) {
  EXPECT_EQ(a.header.message_identifier, b.header.message_identifier);
  EXPECT_EQ(a.header.sequence_counter, b.header.sequence_counter);
  EXPECT_EQ(a.header.reflected_sequence_counter, b.header.reflected_sequence_counter);
  ASSERT_EQ(a.robot_info.has_value(), b.robot_info.has_value());
  if (a.robot_info) {
    EXPECT_EQ(a.robot_info->number_of_joints, b.robot_info->number_of_joints);
    EXPECT_EQ(a.robot_info->safety_state, b.robot_info->safety_state);
    ASSERT_EQ(a.robot_info->drive_state_count, b.robot_info->drive_state_count);
    for (std::size_t i = 0; i < a.robot_info->drive_state_count; ++i) {
      EXPECT_EQ(a.robot_info->drive_state[i], b.robot_info->drive_state[i]);
    }
    EXPECT_EQ(a.robot_info->operation_mode, b.robot_info->operation_mode);
    EXPECT_EQ(a.robot_info->control_mode, b.robot_info->control_mode);
  }
  ASSERT_EQ(a.monitor_data.has_value(), b.monitor_data.has_value());
  if (a.monitor_data) {
    expect_eq(a.monitor_data->measured_joint_position, b.monitor_data->measured_joint_position, "mq");
    expect_eq(a.monitor_data->measured_torque, b.monitor_data->measured_torque, "mt");
    expect_eq(a.monitor_data->commanded_joint_position, b.monitor_data->commanded_joint_position, "cq");
    expect_eq(a.monitor_data->commanded_torque, b.monitor_data->commanded_torque, "ct");
    expect_eq(a.monitor_data->external_torque, b.monitor_data->external_torque, "et");
    expect_eq(a.monitor_data->timestamp, b.monitor_data->timestamp, "timestamp");
  }
  ASSERT_EQ(a.connection_info.has_value(), b.connection_info.has_value());
  if (a.connection_info) {
    EXPECT_EQ(a.connection_info->session_state, b.connection_info->session_state);
    EXPECT_EQ(a.connection_info->quality, b.connection_info->quality);
    EXPECT_EQ(a.connection_info->send_period_ms, b.connection_info->send_period_ms);
    EXPECT_EQ(a.connection_info->receive_multiplier, b.connection_info->receive_multiplier);
  }
  ASSERT_EQ(a.ipo_data.has_value(), b.ipo_data.has_value());
  if (a.ipo_data) {
    expect_eq(a.ipo_data->joint_position, b.ipo_data->joint_position, "ipo");
    EXPECT_EQ(a.ipo_data->client_command_mode, b.ipo_data->client_command_mode);
    EXPECT_EQ(a.ipo_data->overlay_type, b.ipo_data->overlay_type);
    EXPECT_EQ(a.ipo_data->tracking_performance, b.ipo_data->tracking_performance);
  }
  ASSERT_EQ(a.requested_transformations_count, b.requested_transformations_count);
  for (std::size_t i = 0; i < a.requested_transformations_count; ++i) {
    expect_eq(a.requested_transformations[i], b.requested_transformations[i]);
  }
  expect_eq(a.end_of_message_data, b.end_of_message_data);
}

void expect_eq(const CommandMessage& a, const CommandMessage& b) {
  EXPECT_EQ(a.header.message_identifier, b.header.message_identifier);
  EXPECT_EQ(a.header.sequence_counter, b.header.sequence_counter);
  EXPECT_EQ(a.header.reflected_sequence_counter, b.header.reflected_sequence_counter);
  ASSERT_EQ(a.command_data.has_value(), b.command_data.has_value());
  if (a.command_data) {
    expect_eq(a.command_data->joint_position, b.command_data->joint_position, "jp");
    expect_eq(a.command_data->joint_torque, b.command_data->joint_torque, "jt");
    ASSERT_EQ(a.command_data->cartesian_wrench_feed_forward.has_value(),
              b.command_data->cartesian_wrench_feed_forward.has_value());
    if (a.command_data->cartesian_wrench_feed_forward) {
      expect_eq(*a.command_data->cartesian_wrench_feed_forward,
                *b.command_data->cartesian_wrench_feed_forward, "wrench");
    }
    ASSERT_EQ(a.command_data->commanded_transformations_count,
              b.command_data->commanded_transformations_count);
    for (std::size_t i = 0; i < a.command_data->commanded_transformations_count; ++i) {
      expect_eq(a.command_data->commanded_transformations[i],
                b.command_data->commanded_transformations[i]);
    }
  }
  expect_eq(a.end_of_message_data, b.end_of_message_data);
}

Transformation make_transformation(const char* name, double base, bool with_time) {
  Transformation t;
  t.name.size = static_cast<std::uint8_t>(std::strlen(name));
  std::memcpy(t.name.chars.data(), name, t.name.size);
  t.matrix.count = 12;
  for (std::size_t i = 0; i < 12; ++i) {
    t.matrix.value[i] = base + 0.125 * static_cast<double>(i);
  }
  if (with_time) {
    t.timestamp = TimeStamp{4000000000u, 999999999u};
  }
  return t;
}

// Every field set, with extreme values (negative int32, enum maxima, large counters).
MonitoringMessage full_monitoring() {
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, 0xffffffffu, 0x80000000u};
  RobotInfo ri;
  ri.number_of_joints = -7;  // negative int32: 10-byte varint
  ri.safety_state = SafetyState::kSafetyStop2;
  ri.drive_state_count = 7;
  for (std::size_t i = 0; i < 7; ++i) {
    ri.drive_state[i] = static_cast<DriveState>(i % 3);
  }
  ri.operation_mode = OperationMode::kTestMode2;
  ri.control_mode = ControlMode::kNone;
  m.robot_info = ri;
  MonitorData md;
  const double q[7] = {-2.9, -1.2, 0.3, 1.5e-300, -0.0, 1e300, 2.96};
  md.measured_joint_position = make_joint_values(q, 7);
  md.measured_torque = make_joint_values(q, 6);
  md.commanded_joint_position = make_joint_values(q, 7);
  md.commanded_torque = make_joint_values(q, 1);
  md.external_torque = JointValues{};  // present, empty
  md.timestamp = TimeStamp{1700000000u, 0u};
  m.monitor_data = md;
  ConnectionInfo ci;
  ci.session_state = SessionState::kCommandingWait;
  ci.quality = ConnectionQuality::kFair;
  ci.send_period_ms = 10;
  ci.receive_multiplier = 300;
  m.connection_info = ci;
  IpoData ipo;
  ipo.joint_position = make_joint_values(q, 7);
  ipo.client_command_mode = ClientCommandMode::kTorque;
  ipo.overlay_type = OverlayType::kCartesian;
  ipo.tracking_performance = 0.75;
  m.ipo_data = ipo;
  m.requested_transformations_count = 5;
  for (std::size_t i = 0; i < 5; ++i) {
    m.requested_transformations[i] = make_transformation(i == 0 ? "tool_tcp" : "frame", static_cast<double>(i), i % 2 == 0);
  }
  MessageEndOf e;
  e.message_length = 123;
  e.message_checksum = Checksum{};
  e.message_checksum->crc32 = -2;
  m.end_of_message_data = e;
  return m;
}

CommandMessage full_command() {
  CommandMessage c;
  c.header = {kCommandMessageId, 42, 0xfffffffeu};
  CommandData d;
  const double q[7] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
  d.joint_position = make_joint_values(q, 7);
  d.joint_torque = make_joint_values(q, 7);
  CartesianVector w;
  w.count = 6;
  for (std::size_t i = 0; i < 6; ++i) {
    w.value[i] = -3.0 + static_cast<double>(i);
  }
  d.cartesian_wrench_feed_forward = w;
  d.commanded_transformations_count = 2;
  d.commanded_transformations[0] = make_transformation("a", 1.0, true);
  d.commanded_transformations[1] = make_transformation(std::string(63, 'x').c_str(), -1.0, false);
  c.command_data = d;
  MessageEndOf e;
  e.message_length = 0;
  c.end_of_message_data = e;
  return c;
}

template <typename Message>
DecodeStatus decode_bytes(const Bytes& b, Message* m, const DecodeOptions& o = {}) {
  // An exact-size heap copy: AddressSanitizer sees any read past the end.
  std::vector<std::uint8_t> exact(b.begin(), b.end());
  return decode(exact.empty() ? nullptr : exact.data(), exact.size(), m, o);
}

template <typename Message>
Bytes encode_bytes(const Message& m, const EncodeOptions& o = {}) {
  std::uint8_t buffer[kMaxDatagramBytes];
  const EncodeResult r = encode(m, buffer, sizeof buffer, o);
  EXPECT_EQ(r.status, EncodeStatus::kOk);
  return Bytes(buffer, buffer + r.size);
}

// ---- golden ---------------------------------------------------------------------------------------

TEST(FriCodecGolden, MonitoringEncodesToHandWrittenBytes) {
  const Bytes expected = golden_monitoring();
  EXPECT_EQ(expected.size(), 192u);
  EXPECT_EQ(encode_bytes(golden_monitoring_struct()), expected);
}

TEST(FriCodecGolden, MonitoringDecodesFromHandWrittenBytes) {
  MonitoringMessage m;
  ASSERT_EQ(decode_bytes(golden_monitoring(), &m), DecodeStatus::kOk);
  expect_eq(m, golden_monitoring_struct());
}

TEST(FriCodecGolden, CommandEncodesToHandWrittenBytes) {
  const Bytes expected = golden_command();
  EXPECT_EQ(expected.size(), 77u);
  EXPECT_EQ(encode_bytes(golden_command_struct()), expected);
}

TEST(FriCodecGolden, CommandDecodesFromHandWrittenBytes) {
  CommandMessage c;
  ASSERT_EQ(decode_bytes(golden_command(), &c), DecodeStatus::kOk);
  expect_eq(c, golden_command_struct());
}

TEST(FriCodecGolden, Crc32CheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32_ieee(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
}

TEST(FriCodecGolden, SealedCommandAppendsLengthAndChecksum) {
  const Bytes body = golden_command();
  const std::uint32_t crc = crc32_ieee(body.data(), body.size());
  // #15 endOfMessageData (key 15 << 3 | 2 = 0x7A): #1 messageLength 77 (0x08 0x4D),
  // #2 messageChecksum (0x12) { #1 crc32 as int32: negative values sign-extended to 10 bytes }.
  const Bytes crc_varint = varint(static_cast<std::uint64_t>(
      static_cast<std::int64_t>(static_cast<std::int32_t>(crc))));
  Bytes checksum = {0x08};
  append(checksum, crc_varint);
  Bytes end_of = {0x08, 0x4D};
  append(end_of, length_delimited(2, checksum));
  Bytes expected = body;
  append(expected, {0x7A});
  append(expected, varint(end_of.size()));
  append(expected, end_of);

  EncodeOptions seal;
  seal.seal = true;
  EXPECT_EQ(encode_bytes(golden_command_struct(), seal), expected);
  DecodeOptions strict;
  strict.require_end_of_message = true;
  CommandMessage c;
  EXPECT_EQ(decode_bytes(expected, &c, strict), DecodeStatus::kOk);
  ASSERT_TRUE(c.end_of_message_data && c.end_of_message_data->message_length);
  EXPECT_EQ(*c.end_of_message_data->message_length, 77);
}

TEST(FriCodecGolden, RealisticMonitoringSizeMatchesTheFriFigure) {
  // Six joint arrays of 7 (5 in monitorData, 1 in ipoData) and all the small fields: design.md
  // sect. 7 gives ~471 bytes for the robot's message, ~79 for a position command.
  MonitoringMessage m = golden_monitoring_struct();
  m.header.sequence_counter = 123456;
  m.header.reflected_sequence_counter = 123455;
  m.monitor_data->measured_torque = make_joint_values(kJoints, 7);
  m.monitor_data->commanded_joint_position = make_joint_values(kJoints, 7);
  m.monitor_data->commanded_torque = make_joint_values(kJoints, 7);
  m.monitor_data->external_torque = make_joint_values(kJoints, 7);
  m.monitor_data->timestamp = TimeStamp{1700000000u, 999999999u};
  const std::size_t size = encode_bytes(m).size();
  EXPECT_GE(size, 460u);
  EXPECT_LE(size, 480u);
  CommandMessage c = golden_command_struct();
  c.header.sequence_counter = 123456;
  c.header.reflected_sequence_counter = 123455;
  const std::size_t csize = encode_bytes(c).size();
  EXPECT_GE(csize, 77u);
  EXPECT_LE(csize, 83u);
}

// ---- round trips ----------------------------------------------------------------------------------

TEST(FriCodecRoundTrip, EveryMonitoringField) {
  const MonitoringMessage m = full_monitoring();
  MonitoringMessage d;
  ASSERT_EQ(decode_bytes(encode_bytes(m), &d), DecodeStatus::kOk);
  expect_eq(d, m);
}

TEST(FriCodecRoundTrip, EveryCommandField) {
  const CommandMessage c = full_command();
  CommandMessage d;
  ASSERT_EQ(decode_bytes(encode_bytes(c), &d), DecodeStatus::kOk);
  expect_eq(d, c);
}

TEST(FriCodecRoundTrip, EmptyOptionalsStayAbsent) {
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, 3, 2};
  MonitoringMessage d;
  const Bytes b = encode_bytes(m);
  // Header only: 0A len 08 C2 A2 91 01 10 03 18 02.
  EXPECT_EQ(b, (Bytes{0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x03, 0x18, 0x02}));
  ASSERT_EQ(decode_bytes(b, &d), DecodeStatus::kOk);
  expect_eq(d, m);
  CommandMessage c;
  c.header = {kCommandMessageId, 0, 0};
  CommandMessage dc;
  ASSERT_EQ(decode_bytes(encode_bytes(c), &dc), DecodeStatus::kOk);
  EXPECT_FALSE(dc.command_data.has_value());
}

TEST(FriCodecRoundTrip, SealedMessagesVerify) {
  EncodeOptions seal;
  seal.seal = true;
  DecodeOptions strict;
  strict.require_end_of_message = true;
  MonitoringMessage m = full_monitoring();
  MonitoringMessage d;
  ASSERT_EQ(decode_bytes(encode_bytes(m, seal), &d, strict), DecodeStatus::kOk);
  ASSERT_TRUE(d.end_of_message_data && d.end_of_message_data->message_length);
  CommandMessage c = full_command();
  CommandMessage dc;
  ASSERT_EQ(decode_bytes(encode_bytes(c, seal), &dc, strict), DecodeStatus::kOk);
}

// ---- what a proto2 parser must accept -------------------------------------------------------------

TEST(FriCodecAccepts, FieldsInAnyOrderAndUnknownFieldsOfEveryWireType) {
  // Unknown fields: #9 varint, #10 fixed64, #11 length-delimited, #12 group (with a nested
  // varint), #13 fixed32; at the top level and inside the header and JointValues.
  Bytes unknown;
  append(unknown, key(9, 0));
  append(unknown, varint(300));
  append(unknown, key(10, 1));
  append(unknown, {1, 2, 3, 4, 5, 6, 7, 8});
  append(unknown, length_delimited(11, Bytes{0xde, 0xad}));
  append(unknown, key(12, 3));
  append(unknown, key(1, 0));
  append(unknown, varint(5));
  append(unknown, key(12, 4));
  append(unknown, key(13, 5));
  append(unknown, {9, 9, 9, 9});

  Bytes header = unknown;
  append(header, {0x18, 0x00, 0x10, 0x05});  // reflected first, then sequence
  append(header, {0x08, 0x81, 0x80, 0x0D});  // identifier last
  Bytes joints = unknown;
  append(joints, kJointValuesContent);
  Bytes data = length_delimited(1, joints);
  Bytes b = length_delimited(2, data);  // commandData before the header
  append(b, unknown);
  append(b, length_delimited(1, header));
  CommandMessage c;
  ASSERT_EQ(decode_bytes(b, &c), DecodeStatus::kOk);
  EXPECT_EQ(c.header.sequence_counter, 5u);
  ASSERT_TRUE(c.command_data && c.command_data->joint_position);
  expect_eq(*c.command_data->joint_position, make_joint_values(kJoints, 7), "joints");
}

TEST(FriCodecAccepts, PackedRepeatedDoublesAndEnums) {
  // JointValues.value packed: key 0x0A, length 56, then 7 raw doubles.
  Bytes packed;
  for (std::size_t i = 0; i < kJointValuesContent.size(); i += 9) {
    packed.insert(packed.end(), kJointValuesContent.begin() + static_cast<long>(i) + 1,
                  kJointValuesContent.begin() + static_cast<long>(i) + 9);
  }
  Bytes b = {0x0A, 0x08, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05, 0x18, 0x01};
  append(b, length_delimited(2, length_delimited(1, length_delimited(1, packed))));
  CommandMessage c;
  ASSERT_EQ(decode_bytes(b, &c), DecodeStatus::kOk);
  expect_eq(*c.command_data->joint_position, make_joint_values(kJoints, 7), "packed");

  // driveState packed: #5 length-delimited with seven varints.
  Bytes m = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
  append(m, length_delimited(2, length_delimited(5, Bytes{2, 2, 1, 1, 0, 0, 2})));
  MonitoringMessage d;
  ASSERT_EQ(decode_bytes(m, &d), DecodeStatus::kOk);
  ASSERT_EQ(d.robot_info->drive_state_count, 7);
  EXPECT_EQ(d.robot_info->drive_state[2], DriveState::kTransitioning);
}

TEST(FriCodecAccepts, RepeatedSingularFieldLastWinsSubmessagesMerge) {
  Bytes b = {0x0A, 0x08, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05, 0x18, 0x01};
  append(b, {0x0A, 0x02, 0x10, 0x09});  // a second header: sequenceCounter 9 (merged)
  CommandMessage c;
  ASSERT_EQ(decode_bytes(b, &c), DecodeStatus::kOk);
  EXPECT_EQ(c.header.sequence_counter, 9u);
  EXPECT_EQ(c.header.reflected_sequence_counter, 1u);
}

// ---- each error, with its code ----------------------------------------------------------------------

struct ErrorCase {
  const char* name;
  Bytes bytes;
  DecodeStatus expected;
  bool monitoring;  // else command
  DecodeOptions options;
};

std::vector<ErrorCase> error_cases() {
  std::vector<ErrorCase> cases;
  const Bytes mon = golden_monitoring();
  const Bytes cmd = golden_command();
  const Bytes header_only = {0x0A, 0x08, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05, 0x18, 0x01};

  cases.push_back({"empty", {}, DecodeStatus::kEmpty, true, {}});
  cases.push_back({"oversized", Bytes(1501, 0), DecodeStatus::kOversized, true, {}});
  cases.push_back({"truncated inside a double", Bytes(mon.begin(), mon.begin() + 100),
                   DecodeStatus::kTruncated, true, {}});
  cases.push_back({"truncated after the first key", Bytes(cmd.begin(), cmd.begin() + 1),
                   DecodeStatus::kTruncated, false, {}});
  cases.push_back({"command sent to the monitoring decoder", cmd, DecodeStatus::kWrongIdentifier,
                   true, {}});
  cases.push_back({"monitoring sent to the command decoder", mon, DecodeStatus::kWrongIdentifier,
                   false, {}});
  {
    Bytes b = cmd;
    b[5] = 0x0E;  // identifier 0x38001
    cases.push_back({"unknown identifier", b, DecodeStatus::kWrongIdentifier, false, {}});
  }
  {
    Bytes b = header_only;
    append(b, {0x0F});  // field 1, wire type 7
    cases.push_back({"wire type 7", b, DecodeStatus::kInvalidWireType, false, {}});
    Bytes g = header_only;
    append(g, {0x0C});  // end-group without a start
    cases.push_back({"stray end-group", g, DecodeStatus::kInvalidWireType, false, {}});
    Bytes z = header_only;
    append(z, {0x00, 0x00});  // field number 0
    cases.push_back({"field number 0", z, DecodeStatus::kInvalidFieldNumber, false, {}});
    Bytes mism = header_only;
    append(mism, {0x63, 0x08, 0x01, 0x6C});  // group 12 closed as group 13
    cases.push_back({"mismatched end-group", mism, DecodeStatus::kInvalidFieldNumber, false, {}});
  }
  {
    // header.messageIdentifier as fixed64 (wire type 1) instead of varint.
    Bytes b = {0x0A, 0x09, 0x09, 1, 0, 0, 0, 0, 0, 0, 0};
    cases.push_back({"identifier with wire type 1", b, DecodeStatus::kWrongWireType, false, {}});
    Bytes v = header_only;
    append(v, length_delimited(2, length_delimited(1, Bytes{0x08, 0x01})));  // value as varint
    cases.push_back({"joint value with wire type 0", v, DecodeStatus::kWrongWireType, false, {}});
    Bytes s = header_only;
    append(s, {0x10, 0x01});  // commandData (#2) as a varint
    cases.push_back({"submessage with wire type 0", s, DecodeStatus::kWrongWireType, false, {}});
  }
  {
    Bytes b = header_only;
    append(b, {0x48, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01});
    cases.push_back({"11-byte varint", b, DecodeStatus::kVarintTooLong, false, {}});
    Bytes t = header_only;
    append(t, {0x48, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x02});
    cases.push_back({"10th varint byte above 1", t, DecodeStatus::kVarintTooLong, false, {}});
  }
  {
    // The header claims 3 bytes, its identifier varint runs on past them (the datagram goes on).
    Bytes b = {0x0A, 0x03, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    cases.push_back({"varint past its submessage", b, DecodeStatus::kNestedLengthOverrun, true, {}});
    // monitorData (65 bytes) holds a JointValues claiming 0x50 bytes.
    Bytes j = mon;
    j[38] = 0x50;  // the JointValues length byte inside monitorData
    cases.push_back({"submessage longer than its parent", j, DecodeStatus::kNestedLengthOverrun,
                     true, {}});
  }
  {
    Bytes b = {0x0A, 0x0C, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x80, 0x80, 0x80, 0x80, 0x20, 0x18, 0x01};
    cases.push_back({"uint32 above 2^32-1", b, DecodeStatus::kValueOutOfRange, false, {}});
    Bytes n = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    append(n, length_delimited(2, Bytes{0x08, 0x80, 0x80, 0x80, 0x80, 0x10}));  // int32 2^32
    cases.push_back({"int32 out of range", n, DecodeStatus::kValueOutOfRange, true, {}});
  }
  {
    Bytes b = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    append(b, length_delimited(4, Bytes{0x08, 0x07, 0x10, 0x00}));  // sessionState 7
    cases.push_back({"session state 7", b, DecodeStatus::kInvalidEnumValue, true, {}});
    Bytes q = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    append(q, length_delimited(2, Bytes{0x10, 0x04}));  // safetyState 4
    cases.push_back({"safety state 4", q, DecodeStatus::kInvalidEnumValue, true, {}});
  }
  {
    Bytes joints = kJointValuesContent;
    append(joints, {0x09, 0, 0, 0, 0, 0, 0, 0, 0});  // an 8th joint
    Bytes b = header_only;
    append(b, length_delimited(2, length_delimited(1, joints)));
    cases.push_back({"eight joints", b, DecodeStatus::kTooManyValues, false, {}});
  }
  {
    Bytes b = header_only;  // no header at all
    Bytes only_data = length_delimited(2, length_delimited(1, kJointValuesContent));
    cases.push_back({"no header", only_data, DecodeStatus::kMissingRequiredField, false, {}});
    Bytes h = {0x0A, 0x06, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05};  // no reflectedSequenceCounter
    cases.push_back({"header without reflected counter", h, DecodeStatus::kMissingRequiredField,
                     false, {}});
    Bytes c = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    append(c, length_delimited(4, Bytes{0x08, 0x02}));  // connectionInfo without quality
    cases.push_back({"connection info without quality", c, DecodeStatus::kMissingRequiredField,
                     true, {}});
    (void)b;
  }
  {
    Bytes name = length_delimited(1, Bytes(64, 'n'));
    Bytes b = {0x0A, 0x09, 0x08, 0xC2, 0xA2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00};
    append(b, length_delimited(6, name));
    cases.push_back({"transformation name of 64", b, DecodeStatus::kStringTooLong, true, {}});
  }
  {
    Bytes b = header_only;
    append(b, length_delimited(2, length_delimited(1, length_delimited(1, Bytes(9, 0)))));
    cases.push_back({"packed run of 9 bytes", b, DecodeStatus::kMalformedPacked, false, {}});
  }
  {
    Bytes b = header_only;
    for (int i = 0; i < 17; ++i) {
      append(b, key(20, 3));
    }
    for (int i = 0; i < 17; ++i) {
      append(b, key(20, 4));
    }
    cases.push_back({"17 nested groups", b, DecodeStatus::kNestingTooDeep, false, {}});
  }
  {
    DecodeOptions verify;
    verify.verify_end_of_message = true;
    Bytes wrong_length = cmd;
    append(wrong_length, length_delimited(15, Bytes{0x08, 0x4C}));  // says 76, is 77
    cases.push_back({"wrong message length", wrong_length, DecodeStatus::kLengthMismatch, false,
                     verify});
    Bytes wrong_crc = cmd;
    append(wrong_crc, length_delimited(15, Bytes{0x08, 0x4D, 0x12, 0x02, 0x08, 0x05}));
    cases.push_back({"wrong checksum", wrong_crc, DecodeStatus::kChecksumMismatch, false, verify});
    DecodeOptions require;
    require.require_end_of_message = true;
    cases.push_back({"end of message required", cmd, DecodeStatus::kMissingEndOfMessage, false,
                     require});
  }
  return cases;
}

TEST(FriCodecErrors, EachMalformedDatagramGetsItsCode) {
  DecodeCounters counters;
  for (const ErrorCase& c : error_cases()) {
    std::vector<std::uint8_t> exact(c.bytes.begin(), c.bytes.end());
    DecodeStatus s;
    if (c.monitoring) {
      MonitoringMessage m;
      s = decode(exact.empty() ? nullptr : exact.data(), exact.size(), &m, c.options, &counters);
    } else {
      CommandMessage m;
      s = decode(exact.empty() ? nullptr : exact.data(), exact.size(), &m, c.options, &counters);
    }
    EXPECT_EQ(s, c.expected) << c.name << ": got " << to_string(s) << ", want "
                             << to_string(c.expected);
  }
  EXPECT_EQ(counters[DecodeStatus::kOk], 0u);
  EXPECT_EQ(counters.errors(), error_cases().size());
  EXPECT_EQ(counters[DecodeStatus::kWrongIdentifier], 3u);
  EXPECT_EQ(counters[DecodeStatus::kNestedLengthOverrun], 2u);
}

TEST(FriCodecErrors, EncoderRefusesWhatItCannotWrite) {
  std::uint8_t buffer[kMaxDatagramBytes + 16];
  MonitoringMessage m = full_monitoring();
  m.monitor_data->measured_joint_position->count = 8;
  EXPECT_EQ(encode(m, buffer, kMaxDatagramBytes).status, EncodeStatus::kTooManyValues);
  m = full_monitoring();
  m.connection_info->session_state = static_cast<SessionState>(5);
  EXPECT_EQ(encode(m, buffer, kMaxDatagramBytes).status, EncodeStatus::kInvalidValue);
  m = full_monitoring();
  m.requested_transformations[0].name.size = 64;
  EXPECT_EQ(encode(m, buffer, kMaxDatagramBytes).status, EncodeStatus::kInvalidValue);

  // Every capacity short of the size fails, and nothing is written past the capacity.
  const Bytes full = encode_bytes(full_monitoring());
  for (std::size_t cap = 0; cap < full.size(); ++cap) {
    std::memset(buffer, 0xA5, sizeof buffer);
    EXPECT_EQ(encode(full_monitoring(), buffer, cap).status, EncodeStatus::kBufferTooSmall) << cap;
    for (std::size_t i = cap; i < sizeof buffer; ++i) {
      ASSERT_EQ(buffer[i], 0xA5) << "wrote past capacity " << cap;
    }
  }
  EXPECT_EQ(encode(full_monitoring(), buffer, full.size()).status, EncodeStatus::kOk);
}

// ---- fuzzing ---------------------------------------------------------------------------------------

bool valid_status(DecodeStatus s) { return static_cast<int>(s) < kDecodeStatusCount; }

TEST(FriCodecFuzz, HundredThousandRandomAndMutatedInputsNeverCrash) {
  std::mt19937_64 rng(20240611);
  const Bytes seeds[] = {golden_monitoring(), golden_command(), encode_bytes(full_monitoring()),
                         encode_bytes(full_command())};
  DecodeCounters counters;
  int ok = 0;
  for (int n = 0; n < 100000; ++n) {
    Bytes b;
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0) {
      b.resize(rng() % 1600);
      for (auto& x : b) {
        x = static_cast<std::uint8_t>(rng());
      }
    } else {
      b = seeds[rng() % 4];
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !b.empty(); ++e) {
        const std::size_t at = rng() % b.size();
        switch (rng() % 4) {
          case 0:
            b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
            break;
          case 1:
            b[at] = static_cast<std::uint8_t>(rng());
            break;
          case 2:
            b.insert(b.begin() + static_cast<long>(at), static_cast<std::uint8_t>(rng()));
            break;
          default:
            b.erase(b.begin() + static_cast<long>(at));
            break;
        }
      }
      if (kind == 3) {
        b.resize(rng() % (b.size() + 1));
      }
    }
    std::vector<std::uint8_t> exact(b.begin(), b.end());
    MonitoringMessage m;
    CommandMessage c;
    const DecodeStatus sm =
        decode(exact.empty() ? nullptr : exact.data(), exact.size(), &m, {}, &counters);
    const DecodeStatus sc =
        decode(exact.empty() ? nullptr : exact.data(), exact.size(), &c, {}, &counters);
    ASSERT_TRUE(valid_status(sm));
    ASSERT_TRUE(valid_status(sc));
    ok += (sm == DecodeStatus::kOk) + (sc == DecodeStatus::kOk);
  }
  // Most inputs are garbage; the mutations keep some valid.
  EXPECT_GT(counters.errors(), 150000u);
  EXPECT_GT(ok, 0);
  // Not every code must show up, but the common ones must.
  EXPECT_GT(counters[DecodeStatus::kTruncated], 0u);
  EXPECT_GT(counters[DecodeStatus::kNestedLengthOverrun], 0u);
  EXPECT_GT(counters[DecodeStatus::kWrongWireType], 0u);
  EXPECT_GT(counters[DecodeStatus::kWrongIdentifier], 0u);
}

TEST(FriCodecFuzz, EveryTruncationOfASealedMessageIsAnError) {
  EncodeOptions seal;
  seal.seal = true;
  DecodeOptions strict;
  strict.require_end_of_message = true;
  const Bytes full = encode_bytes(full_monitoring(), seal);
  for (std::size_t len = 0; len < full.size(); ++len) {
    MonitoringMessage m;
    const DecodeStatus s = decode_bytes(Bytes(full.begin(), full.begin() + static_cast<long>(len)), &m, strict);
    EXPECT_NE(s, DecodeStatus::kOk) << len;
  }
  MonitoringMessage m;
  EXPECT_EQ(decode_bytes(full, &m, strict), DecodeStatus::kOk);
}

TEST(FriCodecFuzz, ATruncationThatDecodesIsAFieldBoundary) {
  // Without endOfMessageData a cut between top-level fields is a valid, shorter message: then
  // re-encoding it must give exactly the prefix (the codec is canonical); every other cut fails.
  const Bytes full = encode_bytes(full_monitoring());
  int valid_prefixes = 0;
  for (std::size_t len = 0; len < full.size(); ++len) {
    const Bytes prefix(full.begin(), full.begin() + static_cast<long>(len));
    MonitoringMessage m;
    if (decode_bytes(prefix, &m) == DecodeStatus::kOk) {
      ++valid_prefixes;
      EXPECT_EQ(encode_bytes(m), prefix) << len;
    }
  }
  // header | +robotInfo | +monitorData | +connectionInfo | +ipoData | +1..5 transformations:
  // ten top-level boundaries before the endOfMessageData.
  EXPECT_EQ(valid_prefixes, 10);
}

}  // namespace
