// Decoding is total: any frame (any ID, any DLC 0..15 and beyond, any bytes, any flags) gives a
// status, never undefined behaviour (this test runs under ASan + UBSan where available); and any
// frame that is accepted decodes to values inside the table's ranges and is canonical (repacking
// it gives the same bytes).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <type_traits>

#include "laprob/protocol/protocol.hpp"

namespace laprob::protocol {
namespace {

template <typename M>
void check_accepted(const CanFrame& f, std::uint8_t node) {
  M msg{};
  ASSERT_TRUE(unpack(f, msg));
  const MessageDef& m = message_def(M::kMsgId);
  std::uint8_t i = m.e2e ? 2 : 0;
  M::visit(msg, [&](const char*, const auto& field) {
    using V = std::remove_cv_t<std::remove_reference_t<decltype(field)>>;
    const SignalDef& s = m.signals[i++];
    if constexpr (std::is_floating_point_v<V>) {
      ASSERT_TRUE(std::isfinite(field)) << s.name;
      if (s.kind == SignalKind::kScaled) {
        // float: the nearest float of the limit may lie a few ulps outside the double limit.
        const double tol = 1e-6 * (std::fabs(s.min) + std::fabs(s.max) + s.scale);
        ASSERT_GE(static_cast<double>(field), s.min - tol) << s.name;
        ASSERT_LE(static_cast<double>(field), s.max + tol) << s.name;
      }
    }
  });
  CanFrame again;
  const std::uint8_t counter = m.e2e ? e2e_counter_of(f) : 0;
  ASSERT_EQ(pack(msg, node, counter, again).status, PackStatus::kOk);
  ASSERT_EQ(again.id, f.id);
  ASSERT_EQ(again.dlc, f.dlc);
  for (std::uint8_t k = 0; k < f.dlc; ++k) {
    ASSERT_EQ(again.data[k], f.data[k]) << m.name << " byte " << int{k};
  }
}

void check_accepted_any(const CanFrame& f, MsgId id, std::uint8_t node) {
  switch (id) {
    case MsgId::kModeCommand: return check_accepted<ModeCommand>(f, node);
    case MsgId::kHeartbeat: return check_accepted<Heartbeat>(f, node);
    case MsgId::kSetpoint:
      check_accepted<Setpoint<float>>(f, node);
      return check_accepted<Setpoint<double>>(f, node);
    case MsgId::kJointState:
      check_accepted<JointState<float>>(f, node);
      return check_accepted<JointState<double>>(f, node);
    case MsgId::kTipForce:
      check_accepted<TipForce<float>>(f, node);
      return check_accepted<TipForce<double>>(f, node);
    case MsgId::kMotorPosition:
      check_accepted<MotorPosition<float>>(f, node);
      return check_accepted<MotorPosition<double>>(f, node);
    case MsgId::kMotorCurrent:
      check_accepted<MotorCurrent<float>>(f, node);
      return check_accepted<MotorCurrent<double>>(f, node);
    case MsgId::kParamWrite: return check_accepted<ParamWrite>(f, node);
    case MsgId::kParamReadRequest: return check_accepted<ParamReadRequest>(f, node);
    case MsgId::kParamResponse: return check_accepted<ParamResponse>(f, node);
    case MsgId::kVersion: return check_accepted<Version>(f, node);
  }
  FAIL() << "unhandled message";
}

bool is_known_status(RxStatus s) {
  return static_cast<unsigned>(s) <= static_cast<unsigned>(RxStatus::kWrongSequence);
}

TEST(Totality, EveryIdEveryDlcRandomBytes) {
  std::mt19937_64 rng(0xDEC0DE);
  std::uniform_int_distribution<int> byte(0, 255);
  Receiver node_rx{Role::kNode, 1};
  Receiver host_rx{Role::kHost, 1};
  std::uint64_t frames = 0;
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    for (unsigned dlc = 0; dlc <= 15; ++dlc) {
      for (int rep = 0; rep < 4; ++rep) {
        CanFrame f;
        f.id = id;
        f.dlc = static_cast<std::uint8_t>(dlc);
        for (auto& b : f.data) {
          b = static_cast<std::uint8_t>(byte(rng));
        }
        f.extended = rep == 3 && (id & 1u) != 0;
        f.remote = rep == 3 && (id & 2u) != 0;
        for (Receiver* rx : {&node_rx, &host_rx}) {
          const RxResult r = rx->receive(f);
          ASSERT_TRUE(is_known_status(r.status));
          if (r.accepted()) {
            check_accepted_any(f, r.msg, r.node_id);
          }
        }
        ++frames;
      }
    }
  }
  const RxCounters& c = node_rx.counters();
  EXPECT_EQ(c.accepted + c.other_node + c.rejected(), frames);
}

// Random payloads with a correct CRC and DLC reach the range and sequence checks.
TEST(Totality, ValidCrcRandomPayloads) {
  std::mt19937_64 rng(0xC0FFEE);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> node(kMinNodeId, kMaxNodeId);
  std::uint64_t accepted = 0;
  std::uint64_t out_of_range = 0;
  for (const MessageDef& m : kMessages) {
    const Role local = m.sender == Role::kHost ? Role::kNode : Role::kHost;
    for (int t = 0; t < 20000; ++t) {
      const auto n = static_cast<std::uint8_t>(node(rng));
      Receiver rx{local, n, E2eConfig{15}};
      CanFrame f;
      f.id = make_can_id(m.id, n);
      f.dlc = m.dlc;
      for (auto& b : f.data) {
        b = static_cast<std::uint8_t>(byte(rng));
      }
      if (m.e2e) {
        f.data[0] = e2e_crc(e2e_data_id(f.id), f.data.data(), f.dlc);
      }
      const RxResult r = rx.receive(f);
      ASSERT_TRUE(r.status == RxStatus::kOk || r.status == RxStatus::kOutOfRange)
          << m.name << " " << static_cast<int>(r.status);
      if (r.accepted()) {
        ++accepted;
        check_accepted_any(f, r.msg, r.node_id);
      } else {
        ++out_of_range;
      }
    }
  }
  // Both outcomes are exercised.
  EXPECT_GT(accepted, 0u);
  EXPECT_GT(out_of_range, 0u);
}

TEST(Totality, UnpackOfAnyFrameIsDefined) {
  // unpack itself checks only ID class and DLC; it must be defined for any bytes too.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int t = 0; t < 20000; ++t) {
    CanFrame f;
    f.id = make_can_id(MsgId::kParamResponse, 1);
    f.dlc = 8;
    for (auto& b : f.data) {
      b = static_cast<std::uint8_t>(byte(rng));
    }
    ParamResponse p;
    ASSERT_TRUE(unpack(f, p));
    Setpoint<float> sp;
    f.id = make_can_id(MsgId::kSetpoint, 1);
    ASSERT_TRUE(unpack(f, sp));
    ASSERT_TRUE(std::isfinite(sp.pitch_rad));
  }
}

}  // namespace
}  // namespace laprob::protocol
