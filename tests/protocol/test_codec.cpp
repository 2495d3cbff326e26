// Pack/unpack: exact round trips on the grid, saturation and refusals, golden frames, Transmitter.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>

#include "laprob/protocol/protocol.hpp"
#include "protocol_test_util.hpp"

namespace laprob::protocol {
namespace {

using test::Type;

std::array<std::uint8_t, 8> bytes_of(const CanFrame& f) { return f.data; }

template <typename M>
void round_trip(std::uint64_t seed, int trials) {
  SCOPED_TRACE(test::type_name<M>());
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> node(kMinNodeId, kMaxNodeId);
  std::uniform_int_distribution<int> counter(0, 15);
  const MessageDef& m = message_def(M::kMsgId);
  for (int t = 0; t < trials; ++t) {
    M in{};
    test::randomize(in, rng);
    const auto n = static_cast<std::uint8_t>(node(rng));
    const auto c = static_cast<std::uint8_t>(counter(rng));
    CanFrame f;
    const PackResult r = pack(in, n, c, f);
    ASSERT_EQ(r.status, PackStatus::kOk);
    ASSERT_EQ(r.saturated_signals, 0u);
    ASSERT_EQ(f.id, make_can_id(M::kMsgId, n));
    ASSERT_EQ(f.dlc, m.dlc);
    ASSERT_FALSE(f.extended);
    ASSERT_FALSE(f.remote);
    for (std::size_t k = m.dlc; k < 8; ++k) {
      ASSERT_EQ(f.data[k], 0) << "bytes past the DLC are zero";
    }
    if (m.e2e) {
      ASSERT_EQ(e2e_counter_of(f), c);
    }
    ASSERT_EQ(check_frame(f).status, RxStatus::kOk);
    M out{};
    ASSERT_TRUE(unpack(f, out));
    ASSERT_EQ(test::snapshot(out), test::snapshot(in)) << "trial " << t;
    // And the frame is canonical: repacking the decoded message gives the same bytes.
    CanFrame again;
    ASSERT_EQ(pack(out, n, c, again).status, PackStatus::kOk);
    ASSERT_EQ(bytes_of(again), bytes_of(f));
  }
}

TEST(Codec, EveryMessageRoundTripsExactlyOnTheGridFloat) {
  std::uint64_t seed = 1;
  test::for_each_message_type<float>([&](auto t) {
    round_trip<typename decltype(t)::type>(seed++, 3000);
  });
}

TEST(Codec, EveryMessageRoundTripsExactlyOnTheGridDouble) {
  std::uint64_t seed = 100;
  test::for_each_message_type<double>([&](auto t) {
    round_trip<typename decltype(t)::type>(seed++, 3000);
  });
}

template <typename T>
void every_raw_value_of_every_scaled_signal() {
  // Exhaustive over the grid: each scaled signal, every raw value (at most 2^16 each).
  test::for_each_message_type<T>([](auto t) {
    using M = typename decltype(t)::type;
    const MessageDef& m = message_def(M::kMsgId);
    std::uint8_t index = test::first_data_signal(m);
    M probe{};
    M::visit(probe, [&](const char* name, auto& field) {
      using V = std::remove_reference_t<decltype(field)>;
      const SignalDef& s = m.signals[index];
      const std::uint8_t this_index = index++;
      if constexpr (std::is_floating_point_v<V>) {
        if (s.kind != SignalKind::kScaled) {
          return;
        }
        for (std::int32_t raw = s.raw_min; raw <= s.raw_max; ++raw) {
          const V v = detail::dequantize<V>(s, raw);
          bool sat = false;
          ASSERT_EQ(detail::quantize(s, v, sat), raw) << m.name << "." << name;
          ASSERT_FALSE(sat);
        }
        (void)this_index;
      }
    });
  });
}

TEST(Codec, QuantizeInvertsDequantizeOnEveryGridPointFloat) { every_raw_value_of_every_scaled_signal<float>(); }
TEST(Codec, QuantizeInvertsDequantizeOnEveryGridPointDouble) { every_raw_value_of_every_scaled_signal<double>(); }

TEST(Codec, RoundsToTheNearestStep) {
  Setpoint<double> sp{0.10009, -0.10011, 0.0065004, 0.5011};
  CanFrame f;
  ASSERT_EQ(pack(sp, 1, 0, f).status, PackStatus::kOk);
  Setpoint<double> out;
  ASSERT_TRUE(unpack(f, out));
  EXPECT_NEAR(out.pitch_rad, 0.1000, 1e-12);
  EXPECT_NEAR(out.yaw_rad, -0.1002, 1e-12);
  EXPECT_NEAR(out.thrust_m, 0.006500, 1e-12);
  EXPECT_NEAR(out.grip_rad, 0.502, 1e-12);
}

// For every scaled signal of every message: beyond max, below min, +-infinity saturate and flag
// (only that signal's bit), land exactly on the limit; NaN refuses and leaves the frame alone.
template <typename M>
void saturation_of(const char* label) {
  SCOPED_TRACE(label);
  using T = double;
  const MessageDef& m = message_def(M::kMsgId);
  for (std::uint8_t target = test::first_data_signal(m); target < m.signal_count; ++target) {
    const SignalDef& s = m.signals[target];
    if (s.kind != SignalKind::kScaled) {
      continue;
    }
    struct Case {
      double value;
      bool saturates;
      double expect;
    };
    const double inf = std::numeric_limits<double>::infinity();
    const Case cases[] = {
        {s.max + 10 * s.scale, true, s.max},
        {s.min - 10 * s.scale, true, s.min},
        {s.max + 0.6 * s.scale, true, s.max},
        {s.min - 0.6 * s.scale, true, s.min},
        {s.max + 0.4 * s.scale, false, s.max},  // within half a step: rounds, not flagged
        {s.min - 0.4 * s.scale, false, s.min},
        {inf, true, s.max},
        {-inf, true, s.min},
        {1e300, true, s.max},
    };
    for (const Case& c : cases) {
      M msg{};
      std::mt19937_64 rng(target);
      test::randomize(msg, rng);
      std::uint8_t i = test::first_data_signal(m);
      M::visit(msg, [&](const char*, auto& field) {
        using V = std::remove_reference_t<decltype(field)>;
        if constexpr (std::is_floating_point_v<V>) {
          if (i == target) {
            field = static_cast<V>(c.value);
          }
        }
        ++i;
      });
      CanFrame f;
      const PackResult r = pack(msg, 1, 0, f);
      EXPECT_EQ(r.status, c.saturates ? PackStatus::kSaturated : PackStatus::kOk)
          << s.name << " value " << c.value;
      EXPECT_EQ(r.saturated_signals, c.saturates ? (1u << target) : 0u) << s.name;
      ASSERT_TRUE(r.frame_written());
      EXPECT_EQ(check_frame(f).status, RxStatus::kOk) << "a saturated frame is still valid";
      M out{};
      ASSERT_TRUE(unpack(f, out));
      i = test::first_data_signal(m);
      M::visit(out, [&](const char*, auto& field) {
        using V = std::remove_reference_t<decltype(field)>;
        if constexpr (std::is_floating_point_v<V>) {
          if (i == target) {
            EXPECT_NEAR(static_cast<T>(field), c.expect, 1e-12) << s.name;
          }
        }
        ++i;
      });
    }
    // NaN: refused, frame untouched.
    M msg{};
    std::uint8_t i = test::first_data_signal(m);
    M::visit(msg, [&](const char*, auto& field) {
      using V = std::remove_reference_t<decltype(field)>;
      if constexpr (std::is_floating_point_v<V>) {
        if (i == target) {
          field = std::numeric_limits<V>::quiet_NaN();
        }
      }
      ++i;
    });
    CanFrame f;
    f.id = 0x5A5;
    f.dlc = 3;
    f.data.fill(0xA5);
    const PackResult r = pack(msg, 1, 0, f);
    EXPECT_EQ(r.status, PackStatus::kNotANumber) << s.name;
    EXPECT_FALSE(r.frame_written());
    EXPECT_EQ(f.id, 0x5A5u);
    EXPECT_EQ(f.dlc, 3);
    for (std::uint8_t b : f.data) {
      EXPECT_EQ(b, 0xA5);
    }
  }
}

TEST(Codec, OutOfRangeSaturatesAndFlagsNaNIsRefused) {
  saturation_of<Setpoint<double>>("Setpoint");
  saturation_of<JointState<double>>("JointState");
  saturation_of<TipForce<double>>("TipForce");
  saturation_of<MotorPosition<double>>("MotorPosition");
  saturation_of<MotorCurrent<double>>("MotorCurrent");
}

TEST(Codec, FloatSaturationAndNaN) {
  Setpoint<float> sp{2.0f, -2.0f, 0.02f, 0.0f};
  CanFrame f;
  const PackResult r = pack(sp, 1, 0, f);
  EXPECT_EQ(r.status, PackStatus::kSaturated);
  EXPECT_EQ(r.saturated_signals, 0b11100u);  // pitch, yaw, thrust (signals 2, 3, 4)
  Setpoint<float> out;
  ASSERT_TRUE(unpack(f, out));
  EXPECT_EQ(out.pitch_rad, detail::dequantize<float>(kSetpointSignals[2], 7854));
  EXPECT_EQ(out.yaw_rad, detail::dequantize<float>(kSetpointSignals[3], -7854));
  EXPECT_EQ(out.thrust_m, detail::dequantize<float>(kSetpointSignals[4], 16000));
  sp.grip_rad = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(pack(sp, 1, 0, f).status, PackStatus::kNotANumber);
}

TEST(Codec, MultipleSaturatedSignalsAreAllFlagged) {
  TipForce<double> tf;
  tf.status = ForceStatus::kValid;
  tf.fx_N = 40.0;
  tf.fy_N = 1.0;
  tf.fz_N = -40.0;
  CanFrame f;
  const PackResult r = pack(tf, 3, 0, f);
  EXPECT_EQ(r.status, PackStatus::kSaturated);
  EXPECT_EQ(r.saturated_signals, (1u << 3) | (1u << 5));
}

TEST(Codec, IntegerAndFloat32Saturation) {
  ParamWrite pw;
  pw.reserved = 3;  // must be 0
  pw.param_id = 5;
  pw.value = 0.05f;
  CanFrame f;
  PackResult r = pack(pw, 1, 0, f);
  EXPECT_EQ(r.status, PackStatus::kSaturated);
  EXPECT_EQ(r.saturated_signals, 1u << 2);
  ParamWrite back;
  ASSERT_TRUE(unpack(f, back));
  EXPECT_EQ(back.reserved, 0);

  Version v;
  v.git_hash = 0x12345678u;  // more than 24 bits
  r = pack(v, 1, 0, f);
  EXPECT_EQ(r.status, PackStatus::kSaturated);
  Version vb;
  ASSERT_TRUE(unpack(f, vb));
  EXPECT_EQ(vb.git_hash, 0xFFFFFFu);

  pw.reserved = 0;
  pw.value = std::numeric_limits<float>::infinity();
  r = pack(pw, 1, 0, f);
  EXPECT_EQ(r.status, PackStatus::kSaturated);
  ASSERT_TRUE(unpack(f, back));
  EXPECT_EQ(back.value, std::numeric_limits<float>::max());
  EXPECT_EQ(check_frame(f).status, RxStatus::kOk);

  pw.value = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(pack(pw, 1, 0, f).status, PackStatus::kNotANumber);
}

TEST(Codec, InvalidEnumAndNodeAreRefused) {
  ModeCommand mc;
  mc.command = static_cast<Command>(0);
  CanFrame f;
  EXPECT_EQ(pack(mc, 1, 0, f).status, PackStatus::kInvalidEnum);
  mc.command = static_cast<Command>(9);
  EXPECT_EQ(pack(mc, 1, 0, f).status, PackStatus::kInvalidEnum);
  mc.command = Command::kEStop;
  EXPECT_EQ(pack(mc, 0, 0, f).status, PackStatus::kInvalidNode);
  EXPECT_EQ(pack(mc, 16, 0, f).status, PackStatus::kInvalidNode);
  EXPECT_EQ(pack(mc, 15, 0, f).status, PackStatus::kOk);
  Heartbeat hb;
  hb.state = static_cast<WristState>(6);
  EXPECT_EQ(pack(hb, 1, 0, f).status, PackStatus::kInvalidEnum);
}

// Golden frames, computed independently (Python, from the table's documented layout and the
// J1850 definition), so a non-C++ implementation can check itself against them too.
TEST(Codec, GoldenFrames) {
  CanFrame f;
  Setpoint<double> sp{0.1, -0.2, 0.0065, 0.5};
  ASSERT_EQ(pack(sp, 1, 3, f).status, PackStatus::kOk);
  EXPECT_EQ(f.id, 0x041u);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(bytes_of(f), (std::array<std::uint8_t, 8>{0x0a, 0x43, 0x1f, 0x60, 0xf0, 0x64, 0x99, 0x3e}));

  Heartbeat hb;
  hb.state = WristState::kEnabled;
  hb.rx_reject_count = 7;
  hb.can_tec = 1;
  hb.can_rec = 2;
  ASSERT_EQ(pack(hb, 2, 15, f).status, PackStatus::kOk);
  EXPECT_EQ(f.id, 0x022u);
  EXPECT_EQ(bytes_of(f), (std::array<std::uint8_t, 8>{0x3e, 0x3f, 0x00, 0x00, 0x00, 0x07, 0x01, 0x02}));

  ModeCommand mc;
  mc.command = Command::kEStop;
  ASSERT_EQ(pack(mc, 1, 0, f).status, PackStatus::kOk);
  EXPECT_EQ(f.id, 0x011u);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[0], 0xe2);
  EXPECT_EQ(f.data[1], 0x50);

  ParamWrite pw;
  pw.param_id = 5;
  pw.value = 0.05f;
  ASSERT_EQ(pack(pw, 1, 9, f).status, PackStatus::kOk);
  EXPECT_EQ(f.id, 0x101u);
  EXPECT_EQ(f.dlc, 7);
  EXPECT_EQ(bytes_of(f), (std::array<std::uint8_t, 8>{0xb8, 0x09, 0x05, 0xcd, 0xcc, 0x4c, 0x3d, 0x00}));
}

TEST(Codec, UnpackRefusesOtherMessagesAndLengths) {
  Setpoint<float> sp{0.1f, 0.2f, 0.006f, 0.1f};
  CanFrame f;
  ASSERT_TRUE(pack(sp, 1, 0, f).frame_written());
  JointState<float> js;
  EXPECT_FALSE(unpack(f, js));
  Setpoint<float> out;
  CanFrame g = f;
  g.dlc = 7;
  EXPECT_FALSE(unpack(g, out));
  g = f;
  g.extended = true;
  EXPECT_FALSE(unpack(g, out));
  g = f;
  g.id = 0x1041;
  EXPECT_FALSE(unpack(g, out));
  EXPECT_TRUE(unpack(f, out));
}

TEST(Transmitter, CountsPerStreamAndWraps) {
  Transmitter tx{Role::kHost, 4};
  Setpoint<double> sp{0.0, 0.0, 0.006, 0.0};
  ModeCommand mc;
  mc.command = Command::kEnable;
  CanFrame f;
  for (int k = 0; k < 40; ++k) {
    ASSERT_EQ(tx.next_counter(MsgId::kSetpoint), k % 16);
    ASSERT_EQ(tx.encode(sp, f).status, PackStatus::kOk);
    EXPECT_EQ(e2e_counter_of(f), k % 16);
    EXPECT_EQ(f.id, make_can_id(MsgId::kSetpoint, 4));
  }
  // Other streams have their own counter.
  EXPECT_EQ(tx.next_counter(MsgId::kModeCommand), 0);
  ASSERT_EQ(tx.encode(mc, f).status, PackStatus::kOk);
  EXPECT_EQ(e2e_counter_of(f), 0);
  // A refused frame does not consume a counter value.
  const std::uint8_t before = tx.next_counter(MsgId::kSetpoint);
  sp.pitch_rad = std::nan("");
  EXPECT_EQ(tx.encode(sp, f).status, PackStatus::kNotANumber);
  EXPECT_EQ(tx.next_counter(MsgId::kSetpoint), before);
  // A saturated frame does.
  sp.pitch_rad = 9.0;
  EXPECT_EQ(tx.encode(sp, f).status, PackStatus::kSaturated);
  EXPECT_EQ(tx.next_counter(MsgId::kSetpoint), (before + 1) % 16);
  tx.reset();
  EXPECT_EQ(tx.next_counter(MsgId::kSetpoint), 0);
}

TEST(Transmitter, RefusesTheOtherRolesMessages) {
  Transmitter host{Role::kHost, 1};
  Transmitter node{Role::kNode, 1};
  CanFrame f;
  EXPECT_EQ(host.encode(Heartbeat{}, f).status, PackStatus::kWrongDirection);
  EXPECT_EQ(node.encode(Setpoint<float>{}, f).status, PackStatus::kWrongDirection);
  EXPECT_TRUE(node.encode(Heartbeat{}, f).frame_written());
  EXPECT_TRUE(host.encode(ParamReadRequest{}, f).frame_written());
}

}  // namespace
}  // namespace laprob::protocol
