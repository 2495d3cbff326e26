// The Receiver: sequence acceptance, and each rejection reason, each counted on its own.

#include <gtest/gtest.h>

#include <cstdint>
#include <ostream>
#include <random>
#include <vector>

#include "laprob/protocol/protocol.hpp"
#include "protocol_test_util.hpp"

namespace laprob::protocol {

// For readable failures (found by argument-dependent lookup, so not in the anonymous namespace).
std::ostream& operator<<(std::ostream& os, const RxCounters& c);
std::ostream& operator<<(std::ostream& os, const RxCounters& c) {
  return os << "{accepted " << c.accepted << ", other_node " << c.other_node << ", unknown_id "
            << c.unknown_id << ", wrong_direction " << c.wrong_direction << ", wrong_dlc "
            << c.wrong_dlc << ", bad_crc " << c.bad_crc << ", out_of_range " << c.out_of_range
            << ", repeated " << c.repeated << ", wrong_sequence " << c.wrong_sequence
            << ", lost_frames " << c.lost_frames << "}";
}

namespace {

CanFrame setpoint_frame(std::uint8_t node, std::uint8_t counter, double pitch = 0.1) {
  CanFrame f;
  Setpoint<double> sp{pitch, -0.05, 0.0065, 0.2};
  EXPECT_EQ(pack(sp, node, counter, f).status, PackStatus::kOk);
  return f;
}

TEST(Receiver, AcceptsInSequenceIncludingWrap) {
  Receiver rx{Role::kNode, 1, E2eConfig{1}};
  Transmitter tx{Role::kHost, 1};
  for (int k = 0; k < 50; ++k) {
    CanFrame f;
    Setpoint<float> sp{0.01f * static_cast<float>(k % 10), 0.0f, 0.006f, 0.0f};
    ASSERT_TRUE(tx.encode(sp, f).frame_written());
    const RxResult r = rx.receive(f);
    ASSERT_EQ(r.status, RxStatus::kOk) << "frame " << k << " counter " << int{e2e_counter_of(f)};
    EXPECT_TRUE(r.accepted());
    EXPECT_TRUE(r.authentic);
    EXPECT_EQ(r.msg, MsgId::kSetpoint);
    EXPECT_EQ(r.node_id, 1);
    EXPECT_EQ(r.lost_frames, 0);
    Setpoint<float> out;
    ASSERT_TRUE(unpack(f, out));
    EXPECT_EQ(out.pitch_rad, detail::dequantize<float>(kSetpointSignals[2], (k % 10) * 50));
  }
  RxCounters expect;
  expect.accepted = 50;
  EXPECT_EQ(rx.counters(), expect);
}

TEST(Receiver, ExplicitWrapFifteenToZero) {
  Receiver rx{Role::kNode, 2, E2eConfig{1}};
  EXPECT_TRUE(rx.receive(setpoint_frame(2, 14)).accepted());
  EXPECT_TRUE(rx.receive(setpoint_frame(2, 15)).accepted());
  EXPECT_TRUE(rx.receive(setpoint_frame(2, 0)).accepted());
  EXPECT_TRUE(rx.receive(setpoint_frame(2, 1)).accepted());
  EXPECT_EQ(rx.counters().accepted, 4u);
}

TEST(Receiver, RejectsRepeatedCounter) {
  Receiver rx{Role::kNode, 1};
  const CanFrame f = setpoint_frame(1, 5);
  EXPECT_TRUE(rx.receive(f).accepted());
  const RxResult r = rx.receive(f);
  EXPECT_EQ(r.status, RxStatus::kRepeated);
  EXPECT_TRUE(r.authentic);
  // Same counter with new data is stale too.
  EXPECT_EQ(rx.receive(setpoint_frame(1, 5, 0.3)).status, RxStatus::kRepeated);
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 6)).accepted());
  EXPECT_EQ(rx.counters().repeated, 2u);
  EXPECT_EQ(rx.counters().accepted, 2u);
}

TEST(Receiver, MaxDeltaIsConfigurableAndTooFarJumpsAreRejected) {
  Receiver rx{Role::kNode, 1, E2eConfig{3}};
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 0)).accepted());
  RxResult r = rx.receive(setpoint_frame(1, 3));  // step 3: two lost
  EXPECT_TRUE(r.accepted());
  EXPECT_EQ(r.lost_frames, 2);
  r = rx.receive(setpoint_frame(1, 7));  // step 4 > 3
  EXPECT_EQ(r.status, RxStatus::kWrongSequence);
  EXPECT_TRUE(r.authentic);
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 8)).accepted());  // resynced on 7
  EXPECT_EQ(rx.counters().wrong_sequence, 1u);
  EXPECT_EQ(rx.counters().lost_frames, 2u);
  EXPECT_EQ(rx.counters().accepted, 3u);

  Receiver strict{Role::kNode, 1, E2eConfig{1}};
  EXPECT_TRUE(strict.receive(setpoint_frame(1, 0)).accepted());
  EXPECT_EQ(strict.receive(setpoint_frame(1, 2)).status, RxStatus::kWrongSequence);
  strict.set_config(E2eConfig{2});
  EXPECT_TRUE(strict.receive(setpoint_frame(1, 4)).accepted());
}

TEST(Receiver, StreamsAreIndependent) {
  Receiver rx{Role::kNode, 1, E2eConfig{1}};
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 9)).accepted());
  ModeCommand mc;
  mc.command = Command::kEnable;
  CanFrame f;
  ASSERT_TRUE(pack(mc, 1, 0, f).frame_written());
  EXPECT_TRUE(rx.receive(f).accepted());  // its own stream: initial
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 10)).accepted());
  rx.reset_sequence(MsgId::kSetpoint);
  EXPECT_TRUE(rx.receive(setpoint_frame(1, 3)).accepted());
  rx.reset_sequences();
  EXPECT_TRUE(rx.receive(f).accepted());
}

// Every single-bit flip of each protected message's valid frame is rejected (all 64 positions of
// the 8-byte frames), and so is every double-bit flip (CRC-8 0x1D has Hamming distance 3 here).
TEST(Receiver, EverySingleAndDoubleBitFlipIsRejected) {
  std::mt19937_64 rng(64);
  test::for_each_message_type<float>([&](auto t) {
    using M = typename decltype(t)::type;
    const MessageDef& m = message_def(M::kMsgId);
    if (!m.e2e) {
      return;
    }
    SCOPED_TRACE(m.name);
    M msg{};
    test::randomize(msg, rng);
    CanFrame good;
    ASSERT_TRUE(pack(msg, 1, 6, good).frame_written());
    const Role receiver_role = m.sender == Role::kHost ? Role::kNode : Role::kHost;
    const unsigned bits = 8u * m.dlc;
    Receiver rx{receiver_role, 1};
    for (unsigned a = 0; a < bits; ++a) {
      CanFrame bad = good;
      bad.data[a / 8] = static_cast<std::uint8_t>(bad.data[a / 8] ^ (1u << (a % 8)));
      ASSERT_EQ(rx.receive(bad).status, RxStatus::kBadCrc) << "bit " << a;
      for (unsigned b = a + 1; b < bits; ++b) {
        CanFrame bad2 = bad;
        bad2.data[b / 8] = static_cast<std::uint8_t>(bad2.data[b / 8] ^ (1u << (b % 8)));
        ASSERT_EQ(rx.receive(bad2).status, RxStatus::kBadCrc) << "bits " << a << ", " << b;
      }
    }
    const unsigned singles = bits;
    const unsigned doubles = bits * (bits - 1) / 2;
    EXPECT_EQ(rx.counters().bad_crc, singles + doubles);
    EXPECT_EQ(rx.counters().accepted, 0u);
    EXPECT_EQ(rx.counters().rejected(), singles + doubles);
    // The good frame is still accepted afterwards: bad frames did not touch the sequence.
    EXPECT_TRUE(rx.receive(good).accepted());
    // A flip in any of the 11 ID bits never yields an accepted frame.
    for (unsigned k = 0; k < 11; ++k) {
      CanFrame bad = good;
      bad.id ^= 1u << k;
      Receiver fresh{receiver_role, split_can_id(bad.id).node_id};
      EXPECT_FALSE(fresh.receive(bad).accepted()) << "id bit " << k;
    }
  });
}

TEST(Receiver, RejectsWrongDlc) {
  Receiver rx{Role::kNode, 1};
  const CanFrame good = setpoint_frame(1, 0);
  for (std::uint8_t dlc = 0; dlc <= 15; ++dlc) {
    if (dlc == 8) {
      continue;
    }
    CanFrame f = good;
    f.dlc = dlc;
    EXPECT_EQ(rx.receive(f).status, RxStatus::kWrongDlc) << int{dlc};
  }
  CanFrame f = good;
  f.dlc = 255;
  EXPECT_EQ(rx.receive(f).status, RxStatus::kWrongDlc);
  EXPECT_EQ(rx.counters().wrong_dlc, 16u);
  // A short message with the long DLC is wrong as well.
  ModeCommand mc;
  mc.command = Command::kHome;
  CanFrame m;
  ASSERT_TRUE(pack(mc, 1, 0, m).frame_written());
  m.dlc = 8;
  EXPECT_EQ(rx.receive(m).status, RxStatus::kWrongDlc);
  EXPECT_TRUE(rx.receive(good).accepted());
}

TEST(Receiver, RejectsUnknownIds) {
  Receiver rx{Role::kNode, 1};
  const CanFrame good = setpoint_frame(1, 0);
  std::vector<CanFrame> bad;
  CanFrame f = good;
  f.id = (0x03u << 4) | 1u;  // no message class 3
  bad.push_back(f);
  f.id = (0x7Fu << 4) | 1u;
  bad.push_back(f);
  f.id = make_can_id(MsgId::kSetpoint, 0) & ~0xFu;  // node 0 is reserved
  bad.push_back(f);
  f = good;
  f.extended = true;
  bad.push_back(f);
  f = good;
  f.remote = true;
  bad.push_back(f);
  f = good;
  f.id = 0x800u | good.id;  // beyond 11 bits
  bad.push_back(f);
  f.id = 0xFFFFFFFFu;
  bad.push_back(f);
  for (const CanFrame& b : bad) {
    EXPECT_EQ(rx.receive(b).status, RxStatus::kUnknownId) << std::hex << b.id;
  }
  EXPECT_EQ(rx.counters().unknown_id, bad.size());
}

TEST(Receiver, IgnoresOtherNodesAndRejectsOwnDirection) {
  Receiver rx{Role::kNode, 1};
  const RxResult r = rx.receive(setpoint_frame(2, 0));
  EXPECT_EQ(r.status, RxStatus::kOtherNode);
  EXPECT_EQ(r.node_id, 2);
  EXPECT_EQ(rx.counters().other_node, 1u);
  EXPECT_EQ(rx.counters().rejected(), 0u);
  // Another node's broken frame is not our rejection either.
  CanFrame f = setpoint_frame(2, 1);
  f.data[3] ^= 0x10;
  EXPECT_EQ(rx.receive(f).status, RxStatus::kOtherNode);
  // A heartbeat with our own node ID: somebody else uses our ID (or we hear our own echo).
  CanFrame hb;
  ASSERT_TRUE(pack(Heartbeat{}, 1, 0, hb).frame_written());
  EXPECT_EQ(rx.receive(hb).status, RxStatus::kWrongDirection);
  EXPECT_EQ(rx.counters().wrong_direction, 1u);
  // The host's receiver takes it.
  Receiver host{Role::kHost, 1};
  EXPECT_TRUE(host.receive(hb).accepted());
  EXPECT_EQ(host.receive(setpoint_frame(1, 0)).status, RxStatus::kWrongDirection);
}

TEST(Receiver, RejectsOutOfRangeValuesWithValidCrc) {
  Receiver rx{Role::kNode, 1, E2eConfig{15}};
  const MessageDef& sp = message_def(MsgId::kSetpoint);
  std::uint8_t counter = 0;
  const auto next = [&](CanFrame f) {
    test::set_signal_bits(f, message_def(static_cast<MsgId>(split_can_id(f.id).msg_id)),
                          message_def(static_cast<MsgId>(split_can_id(f.id).msg_id)).signals[1],
                          counter++ & 0x0Fu);
    return f;
  };
  // Thrust raw 16001..16383 is beyond the setpoint's 16 mm.
  CanFrame f = setpoint_frame(1, 0);
  test::set_signal_bits(f, sp, sp.signals[4], 16001);
  EXPECT_EQ(check_frame(f).status, RxStatus::kOutOfRange);
  EXPECT_EQ(rx.receive(next(f)).status, RxStatus::kOutOfRange);
  // Pitch beyond +-pi/2 (raw 7855).
  f = setpoint_frame(1, 0);
  test::set_signal_bits(f, sp, sp.signals[2], 7855);
  EXPECT_EQ(rx.receive(next(f)).status, RxStatus::kOutOfRange);
  f = setpoint_frame(1, 0);
  test::set_signal_bits(f, sp, sp.signals[3], detail::to_bits(-7855, 14));
  EXPECT_EQ(rx.receive(next(f)).status, RxStatus::kOutOfRange);
  // Command 0 and 6..15 are not commands.
  const MessageDef& mcd = message_def(MsgId::kModeCommand);
  ModeCommand mc;
  mc.command = Command::kEnable;
  CanFrame m;
  ASSERT_TRUE(pack(mc, 1, 0, m).frame_written());
  for (std::uint32_t bad : {0u, 6u, 15u}) {
    CanFrame b = m;
    test::set_signal_bits(b, mcd, mcd.signals[2], bad);
    EXPECT_EQ(rx.receive(next(b)).status, RxStatus::kOutOfRange) << bad;
  }
  // ParamWrite: reserved bits set, NaN or infinite value.
  const MessageDef& pwd = message_def(MsgId::kParamWrite);
  ParamWrite pw;
  pw.param_id = 1;
  pw.value = 1.0f;
  CanFrame p;
  ASSERT_TRUE(pack(pw, 1, 0, p).frame_written());
  CanFrame b = p;
  test::set_signal_bits(b, pwd, pwd.signals[2], 1);
  EXPECT_EQ(rx.receive(next(b)).status, RxStatus::kOutOfRange);
  for (std::uint32_t bits : {0x7FC00000u, 0x7F800000u, 0xFF800000u, 0x7F800001u}) {
    b = p;
    test::set_signal_bits(b, pwd, pwd.signals[4], bits);
    EXPECT_EQ(rx.receive(next(b)).status, RxStatus::kOutOfRange) << std::hex << bits;
  }
  EXPECT_EQ(rx.counters().out_of_range, 11u);
  EXPECT_EQ(rx.counters().rejected(), 11u);
  EXPECT_EQ(rx.counters().accepted, 0u);
  // A valid write of an unknown parameter is accepted: the node answers it with a status.
  pw.param_id = 200;
  ASSERT_TRUE(pack(pw, 1, 0, p).frame_written());
  EXPECT_TRUE(rx.receive(p).accepted());
}

TEST(Receiver, WrongProtocolVersionFailsTheCrc) {
  Receiver rx{Role::kNode, 1};
  CanFrame f = setpoint_frame(1, 0);
  const std::uint16_t v2_id = static_cast<std::uint16_t>((2u << 11) | f.id);
  f.data[0] = e2e_crc(v2_id, f.data.data(), f.dlc);
  EXPECT_EQ(rx.receive(f).status, RxStatus::kBadCrc);
}

TEST(Receiver, CountsEachReasonSeparately) {
  Receiver rx{Role::kNode, 3, E2eConfig{2}};
  CanFrame f = setpoint_frame(3, 0);
  rx.receive(f);                                    // accepted (initial)
  rx.receive(f);                                    // repeated
  rx.receive(setpoint_frame(3, 2));                 // accepted, one lost
  rx.receive(setpoint_frame(3, 9));                 // wrong sequence
  CanFrame c = setpoint_frame(3, 10);
  c.data[5] ^= 0x01;
  rx.receive(c);                                    // bad CRC
  c = setpoint_frame(3, 10);
  c.dlc = 15;
  rx.receive(c);                                    // wrong DLC
  c.id = 0x031;
  rx.receive(c);                                    // unknown ID (class 3)
  rx.receive(setpoint_frame(4, 0));                 // other node
  CanFrame hb;
  pack(Heartbeat{}, 3, 0, hb);
  rx.receive(hb);                                   // wrong direction
  c = setpoint_frame(3, 10);
  test::set_signal_bits(c, message_def(MsgId::kSetpoint),
                        message_def(MsgId::kSetpoint).signals[5], 501);
  rx.receive(c);                                    // out of range (grip raw 501 > 1.0 rad)
  rx.receive(setpoint_frame(3, 10));                // accepted
  RxCounters expect;
  expect.accepted = 3;
  expect.repeated = 1;
  expect.lost_frames = 1;
  expect.wrong_sequence = 1;
  expect.bad_crc = 1;
  expect.wrong_dlc = 1;
  expect.unknown_id = 1;
  expect.other_node = 1;
  expect.wrong_direction = 1;
  expect.out_of_range = 1;
  EXPECT_EQ(rx.counters(), expect);
  EXPECT_EQ(rx.counters().rejected(), 7u);
  rx.clear_counters();
  EXPECT_EQ(rx.counters(), RxCounters{});
}

TEST(Receiver, UnprotectedMessagesHaveNoSequence) {
  Receiver host{Role::kHost, 1};
  Version v;
  v.protocol_major = kProtocolVersionMajor;
  CanFrame f;
  ASSERT_TRUE(pack(v, 1, 0, f).frame_written());
  EXPECT_TRUE(host.receive(f).accepted());
  EXPECT_TRUE(host.receive(f).accepted());  // a repeated version frame is fine
  Receiver node{Role::kNode, 1};
  ParamReadRequest req;
  req.param_id = 5;
  ASSERT_TRUE(pack(req, 1, 0, f).frame_written());
  EXPECT_EQ(f.dlc, 1);
  EXPECT_TRUE(node.receive(f).accepted());
}

TEST(Receiver, AuthenticEStopIsVisibleEvenWhenStale) {
  Receiver rx{Role::kNode, 1};
  ModeCommand mc;
  mc.command = Command::kEStop;
  CanFrame f;
  ASSERT_TRUE(pack(mc, 1, 4, f).frame_written());
  EXPECT_TRUE(rx.receive(f).accepted());
  const RxResult r = rx.receive(f);  // the host repeats the same frame
  EXPECT_EQ(r.status, RxStatus::kRepeated);
  EXPECT_TRUE(r.authentic);
  EXPECT_EQ(r.msg, MsgId::kModeCommand);
  ModeCommand out;
  ASSERT_TRUE(unpack(f, out));
  EXPECT_EQ(out.command, Command::kEStop);
  // A corrupted one is not authentic.
  f.data[1] ^= 0x80;
  EXPECT_FALSE(rx.receive(f).authentic);
}

TEST(Receiver, IsConstexprUsable) {
  constexpr auto run = [] {
    Receiver rx{Role::kHost, 1};
    CanFrame f;
    f.id = make_can_id(MsgId::kVersion, 1);
    f.dlc = 8;
    return rx.receive(f).status;
  };
  static_assert(run() == RxStatus::kOk);
  SUCCEED();
}

}  // namespace
}  // namespace laprob::protocol
