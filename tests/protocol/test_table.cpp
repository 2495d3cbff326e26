// The message table and the parameter table: layout, ranges, IDs, and the structs against them.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "laprob/protocol/protocol.hpp"
#include "protocol_test_util.hpp"

namespace laprob::protocol {
namespace {

TEST(MessageTable, EveryEntryIsConsistent) {
  for (const MessageDef& m : kMessages) {
    EXPECT_TRUE(detail::message_is_consistent(m)) << m.name;
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      EXPECT_TRUE(detail::signal_is_consistent(m.signals[i], m.dlc))
          << m.name << "." << m.signals[i].name;
    }
  }
}

TEST(MessageTable, EveryMsgIdEnumeratorHasAnEntry) {
  const std::vector<MsgId> all = {MsgId::kModeCommand,   MsgId::kHeartbeat,
                                  MsgId::kSetpoint,      MsgId::kJointState,
                                  MsgId::kTipForce,      MsgId::kMotorPosition,
                                  MsgId::kMotorCurrent,  MsgId::kParamWrite,
                                  MsgId::kParamReadRequest, MsgId::kParamResponse,
                                  MsgId::kVersion};
  ASSERT_EQ(all.size(), kMessageCount);
  for (MsgId id : all) {
    ASSERT_NE(message_index(id), kNoMessage);
    EXPECT_EQ(message_def(id).id, id);
  }
  int mapped = 0;
  for (unsigned raw = 0; raw < 256; ++raw) {
    mapped += message_index(static_cast<std::uint8_t>(raw)) != kNoMessage ? 1 : 0;
  }
  EXPECT_EQ(mapped, kMessageCount);
}

TEST(MessageTable, SafetyRelevantFramesAreE2eProtected) {
  const std::set<MsgId> protected_ids = {
      MsgId::kModeCommand, MsgId::kHeartbeat,     MsgId::kSetpoint,     MsgId::kJointState,
      MsgId::kTipForce,    MsgId::kMotorPosition, MsgId::kMotorCurrent, MsgId::kParamWrite,
      MsgId::kParamResponse};
  for (const MessageDef& m : kMessages) {
    EXPECT_EQ(m.e2e, protected_ids.count(m.id) == 1) << m.name;
  }
}

TEST(MessageTable, DirectionsAndSchedule) {
  EXPECT_EQ(message_def(MsgId::kSetpoint).sender, Role::kHost);
  EXPECT_EQ(message_def(MsgId::kModeCommand).sender, Role::kHost);
  EXPECT_EQ(message_def(MsgId::kParamWrite).sender, Role::kHost);
  EXPECT_EQ(message_def(MsgId::kParamReadRequest).sender, Role::kHost);
  for (MsgId id : {MsgId::kHeartbeat, MsgId::kJointState, MsgId::kTipForce, MsgId::kMotorPosition,
                   MsgId::kMotorCurrent, MsgId::kParamResponse, MsgId::kVersion}) {
    EXPECT_EQ(message_def(id).sender, Role::kNode) << message_def(id).name;
  }
  // The control loop's frames run every 1 kHz cycle.
  for (MsgId id : {MsgId::kSetpoint, MsgId::kJointState, MsgId::kTipForce}) {
    EXPECT_EQ(message_def(id).period_us, 1000u);
    EXPECT_EQ(message_def(id).tx, TxKind::kCyclic);
  }
  EXPECT_EQ(message_def(MsgId::kHeartbeat).period_us, 10000u);
}

TEST(MessageTable, CanIdsAreUniqueAcrossAllNodesAndSplitBack) {
  std::set<std::uint32_t> ids;
  for (std::uint8_t node = kMinNodeId; node <= kMaxNodeId; ++node) {
    for (const MessageDef& m : kMessages) {
      const std::uint32_t id = make_can_id(m.id, node);
      EXPECT_LE(id, kMaxStandardId);
      EXPECT_TRUE(ids.insert(id).second) << m.name << " node " << int{node};
      const CanIdFields f = split_can_id(id);
      EXPECT_EQ(f.msg_id, static_cast<std::uint8_t>(m.id));
      EXPECT_EQ(f.node_id, node);
    }
  }
  EXPECT_FALSE(is_valid_node_id(0));
  EXPECT_FALSE(is_valid_node_id(16));
  EXPECT_EQ(make_can_id(MsgId::kSetpoint, 1), 0x041u);
  EXPECT_EQ(make_can_id(MsgId::kModeCommand, 15), 0x01Fu);
}

TEST(MessageTable, PriorityIsByMessageClassThenNode) {
  // Every node's mode command wins arbitration over every node's setpoint and telemetry.
  for (std::uint8_t a = kMinNodeId; a <= kMaxNodeId; ++a) {
    for (std::uint8_t b = kMinNodeId; b <= kMaxNodeId; ++b) {
      EXPECT_LT(make_can_id(MsgId::kModeCommand, a), make_can_id(MsgId::kSetpoint, b));
      EXPECT_LT(make_can_id(MsgId::kSetpoint, a), make_can_id(MsgId::kJointState, b));
    }
  }
}

TEST(MessageTable, ScaledSignalsStateResolutionRangeAndUnit) {
  for (const MessageDef& m : kMessages) {
    for (std::uint8_t i = 0; i < m.signal_count; ++i) {
      const SignalDef& s = m.signals[i];
      EXPECT_NE(std::string(s.comment), "") << m.name << "." << s.name;
      if (s.kind != SignalKind::kScaled) {
        continue;
      }
      EXPECT_NE(std::string(s.unit), "") << m.name << "." << s.name;
      EXPECT_GT(s.scale, 0.0);
      // The float copies are the nearest floats of the double values.
      EXPECT_EQ(s.scale_f, static_cast<float>(s.scale));
      EXPECT_EQ(s.offset_f, static_cast<float>(s.offset));
      // min/max are on the grid and inside the bits.
      EXPECT_NEAR(s.raw_min * s.scale + s.offset, s.min, 1e-12) << m.name << "." << s.name;
      EXPECT_NEAR(s.raw_max * s.scale + s.offset, s.max, 1e-12) << m.name << "." << s.name;
      const double lo = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0.0;
      const double hi = s.is_signed ? std::ldexp(1.0, s.length - 1) - 1 : std::ldexp(1.0, s.length) - 1;
      EXPECT_GE(s.raw_min, lo);
      EXPECT_LE(s.raw_max, hi);
    }
  }
}

TEST(MessageTable, DocumentedScalings) {
  const SignalDef* pitch = &message_def(MsgId::kSetpoint).signals[2];
  EXPECT_STREQ(pitch->name, "Pitch");
  EXPECT_DOUBLE_EQ(pitch->scale, 2e-4);
  EXPECT_GE(pitch->max, 1.5707963267948966);  // the wrist bends +-90 degrees
  const SignalDef* thrust = &message_def(MsgId::kSetpoint).signals[4];
  EXPECT_DOUBLE_EQ(thrust->scale, 1e-6);  // micrometres
  const SignalDef* fx = &message_def(MsgId::kTipForce).signals[3];
  EXPECT_DOUBLE_EQ(fx->scale, 1e-3);  // millinewtons
  EXPECT_EQ(fx->raw_min, -32768);
  EXPECT_EQ(fx->raw_max, 32767);
  const SignalDef* current = &message_def(MsgId::kMotorCurrent).signals[2];
  EXPECT_DOUBLE_EQ(current->scale, 2e-3);  // 2 mA
}

template <typename M>
void expect_fields_match(const char* label) {
  SCOPED_TRACE(label);
  EXPECT_TRUE(detail::fields_match_table<M>());
  const MessageDef& m = message_def(M::kMsgId);
  const std::vector<std::string> names = test::field_names<M>();
  ASSERT_EQ(names.size() + test::first_data_signal(m), m.signal_count);
  for (std::size_t k = 0; k < names.size(); ++k) {
    EXPECT_EQ(names[k], m.signals[k + test::first_data_signal(m)].name);
  }
}

TEST(MessageStructs, FieldsMatchTheTableInOrder) {
  test::for_each_message_type<float>([](auto t) {
    using M = typename decltype(t)::type;
    expect_fields_match<M>(test::type_name<M>().c_str());
  });
  test::for_each_message_type<double>([](auto t) {
    using M = typename decltype(t)::type;
    expect_fields_match<M>(test::type_name<M>().c_str());
  });
}

TEST(Enums, ValueTablesMatchTheEnumerators) {
  EXPECT_EQ(kCommandValues[0].value, static_cast<std::uint32_t>(Command::kDisable));
  EXPECT_EQ(kCommandValues[4].value, static_cast<std::uint32_t>(Command::kEStop));
  EXPECT_EQ(std::size(kWristStateValues), 6u);
  EXPECT_EQ(std::size(kFaultCodeValues), 16u);
  for (std::size_t i = 0; i < std::size(kFaultCodeValues); ++i) {
    EXPECT_EQ(kFaultCodeValues[i].value, i);  // contiguous, so FaultBits has one bit per code
  }
  EXPECT_EQ(fault_bit(FaultCode::kNone), 0);
  EXPECT_EQ(fault_bit(FaultCode::kCommandTimeout), 0x0002);
  EXPECT_EQ(fault_bit(FaultCode::kCommError), 0x8000);
}

TEST(Parameters, TableIsConsistent) {
  std::set<unsigned> ids;
  std::set<std::string> names;
  for (const ParamDef& p : kParameters) {
    EXPECT_TRUE(ids.insert(static_cast<unsigned>(p.id)).second) << p.name;
    EXPECT_TRUE(names.insert(p.name).second) << p.name;
    EXPECT_TRUE(detail::is_identifier(p.name)) << p.name;
    EXPECT_TRUE(detail::is_dbc_string(p.unit)) << p.name;
    EXPECT_TRUE(detail::is_dbc_string(p.comment)) << p.name;
    EXPECT_LE(p.min, p.default_value) << p.name;
    EXPECT_LE(p.default_value, p.max) << p.name;
    EXPECT_EQ(find_parameter(static_cast<std::uint8_t>(p.id)), &p);
  }
  EXPECT_EQ(find_parameter(0), nullptr);
  EXPECT_EQ(find_parameter(200), nullptr);
  // The ones the issue names: gains, limits, watchdog timeout.
  EXPECT_NE(find_parameter(static_cast<std::uint8_t>(ParamId::kPosKp)), nullptr);
  EXPECT_NE(find_parameter(static_cast<std::uint8_t>(ParamId::kCurrentLimit)), nullptr);
  EXPECT_NE(find_parameter(static_cast<std::uint8_t>(ParamId::kWatchdogTimeout)), nullptr);
}

TEST(Parameters, WriteChecks) {
  const auto id = [](ParamId p) { return static_cast<std::uint8_t>(p); };
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), 0.05f), ParamStatus::kOk);
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), 0.002f), ParamStatus::kOk);
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), 1.0f), ParamStatus::kOk);
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), 0.001f), ParamStatus::kOutOfRange);
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), 2.0f), ParamStatus::kOutOfRange);
  EXPECT_EQ(check_parameter_write(id(ParamId::kWatchdogTimeout), std::numeric_limits<float>::quiet_NaN()),
            ParamStatus::kNotFinite);
  EXPECT_EQ(check_parameter_write(id(ParamId::kPosKp), std::numeric_limits<float>::infinity()),
            ParamStatus::kNotFinite);
  EXPECT_EQ(check_parameter_write(id(ParamId::kPosKp), -std::numeric_limits<float>::infinity()),
            ParamStatus::kNotFinite);
  EXPECT_EQ(check_parameter_write(id(ParamId::kNodeId), 2.0f), ParamStatus::kReadOnly);
  EXPECT_EQ(check_parameter_write(0, 1.0f), ParamStatus::kUnknownParameter);
  EXPECT_EQ(check_parameter_write(255, 1.0f), ParamStatus::kUnknownParameter);
  static_assert(check_parameter_write(static_cast<std::uint8_t>(ParamId::kPosKp), 1.0f) ==
                ParamStatus::kOk);
}

}  // namespace
}  // namespace laprob::protocol
