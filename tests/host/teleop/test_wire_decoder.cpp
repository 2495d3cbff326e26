// Master and status datagrams: layout, round trip, every malformed case, the replay window, the
// authentication seam, and random datagrams (never accepted, never a crash).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "laprob/teleop/decoder.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/teleop/wire.hpp"

namespace laprob::teleop {
namespace {

using wire::DecodeStatus;

MasterReading sample_reading() {
  MasterReading r;
  r.p_master_handle_m = Eigen::Vector3d(0.01, -0.02, 0.03);
  r.q_master_handle = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  r.gripper_rad = 0.5;
  r.buttons = buttons::kOperatorPresent | buttons::kCoag;
  return r;
}

wire::MasterDatagram make(std::uint32_t seq, std::uint64_t t_ns, const MasterReading& r = sample_reading(),
                          std::uint32_t device = 0) {
  wire::MasterPacket p;
  p.header.sequence = seq;
  p.header.timestamp_ns = t_ns;
  p.header.device_id = device;
  p.reading = r;
  wire::MasterDatagram d{};
  wire::encode_master(p, nullptr, d);
  return d;
}

DecodeStatus decode(MasterDecoder& dec, const wire::MasterDatagram& d) {
  MasterSample s;
  return dec.decode(d.data(), d.size(), 0.0, s);
}

void put_f64(wire::MasterDatagram& d, std::size_t off, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i) d[off + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bits >> (8 * i));
}

TEST(TeleopWire, LayoutIsLittleEndianAndFixed) {
  EXPECT_EQ(wire::kMasterDatagramSize, 136u);
  EXPECT_EQ(wire::kStatusDatagramSize, 168u);
  const wire::MasterDatagram d = make(0x01020304u, 0x1122334455667788ull);
  EXPECT_EQ(std::memcmp(d.data(), "LPMI", 4), 0);
  EXPECT_EQ(d[4], 2);  // version
  EXPECT_EQ(d[5], 0);  // auth none
  EXPECT_EQ(d[6], 80);
  EXPECT_EQ(d[7], 0);
  EXPECT_EQ(d[8], 0x04);
  EXPECT_EQ(d[11], 0x01);
  EXPECT_EQ(d[16], 0x88);
  EXPECT_EQ(d[23], 0x11);
  // gripper 0.5 = 0x3FE0000000000000, little-endian at 80.
  EXPECT_EQ(d[80 + 7], 0x3F);
  EXPECT_EQ(d[80 + 6], 0xE0);
  EXPECT_EQ(d[88], buttons::kOperatorPresent | buttons::kCoag);
  for (std::size_t i = 96; i < 104; ++i) EXPECT_EQ(d[i], 0) << i;  // session: none
  EXPECT_EQ(wire::offset::kMasterMac, 104u);
  for (std::size_t i = wire::offset::kMasterMac; i < d.size(); ++i) EXPECT_EQ(d[i], 0) << i;
  // The session nonce, u64 little-endian at 96 (master) and 128 (status, mac at 136).
  wire::MasterPacket p;
  p.session = 0x0102030405060708ull;
  wire::MasterDatagram m{};
  wire::encode_master(p, nullptr, m);
  EXPECT_EQ(m[96], 0x08);
  EXPECT_EQ(m[103], 0x01);
  wire::StatusPacket sp;
  sp.session = 0x0102030405060708ull;
  wire::StatusDatagram sd{};
  wire::encode_status(sp, nullptr, sd);
  EXPECT_EQ(sd[6], 112);
  EXPECT_EQ(sd[128], 0x08);
  EXPECT_EQ(sd[135], 0x01);
  EXPECT_EQ(wire::offset::kStatusMac, 136u);
}

TEST(TeleopWire, MasterRoundTrip) {
  const MasterReading r = sample_reading();
  const wire::MasterDatagram d = make(42, 123456789, r, 7);
  wire::MasterPacket p;
  ASSERT_EQ(wire::parse_master(d.data(), d.size(), nullptr, {}, p), DecodeStatus::kOk);
  EXPECT_EQ(p.header.sequence, 42u);
  EXPECT_EQ(p.header.device_id, 7u);
  EXPECT_EQ(p.header.timestamp_ns, 123456789u);
  EXPECT_EQ(p.reading.p_master_handle_m, r.p_master_handle_m);
  EXPECT_NEAR(p.reading.q_master_handle.angularDistance(r.q_master_handle), 0.0, 1e-12);
  EXPECT_EQ(p.reading.gripper_rad, r.gripper_rad);
  EXPECT_EQ(p.reading.buttons, r.buttons);
}

TEST(TeleopWire, StatusRoundTripAndDirectionsDoNotMix) {
  wire::StatusPacket s;
  s.header.sequence = 9;
  s.state = static_cast<std::uint8_t>(TeleopState::kAligning);
  s.reasons = 1u << static_cast<unsigned>(Reason::kMisaligned);
  s.echo_sequence = 77;
  s.misalignment_rad = 0.4;
  s.misalignment_rotvec_master_rad = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.p_trocar_tool_m = Eigen::Vector3d(0, 0, 0.112);
  s.q_trocar_tool = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()));
  wire::StatusDatagram d{};
  wire::encode_status(s, nullptr, d);
  EXPECT_EQ(std::memcmp(d.data(), "LPTS", 4), 0);
  wire::StatusPacket back;
  ASSERT_EQ(wire::parse_status(d.data(), d.size(), nullptr, back), DecodeStatus::kOk);
  EXPECT_EQ(back.state, s.state);
  EXPECT_EQ(back.reasons, s.reasons);
  EXPECT_EQ(back.echo_sequence, 77u);
  EXPECT_EQ(back.misalignment_rotvec_master_rad, s.misalignment_rotvec_master_rad);
  EXPECT_NEAR(back.q_trocar_tool.angularDistance(s.q_trocar_tool), 0.0, 1e-12);

  wire::MasterPacket p;
  EXPECT_EQ(wire::parse_master(d.data(), d.size(), nullptr, {}, p), DecodeStatus::kWrongSize);
  const wire::MasterDatagram m = make(1, 1);
  EXPECT_EQ(wire::parse_status(m.data(), m.size(), nullptr, back), DecodeStatus::kWrongSize);
  // Same size, other magic.
  wire::StatusDatagram forged = d;
  std::memcpy(forged.data(), "LPMI", 4);
  EXPECT_EQ(wire::parse_status(forged.data(), forged.size(), nullptr, back), DecodeStatus::kBadMagic);
  // A state number that does not exist.
  wire::StatusDatagram bad = d;
  bad[wire::offset::kStatusState] = 9;
  EXPECT_EQ(wire::parse_status(bad.data(), bad.size(), nullptr, back), DecodeStatus::kBadEnum);
}

struct Malformed {
  const char* name;
  DecodeStatus expected;
  void (*mutate)(wire::MasterDatagram&);
};

TEST(TeleopDecoder, EveryMalformedCaseIsRefusedAndCounted) {
  const Malformed cases[] = {
      {"magic", DecodeStatus::kBadMagic, [](wire::MasterDatagram& d) { d[0] ^= 0xFF; }},
      {"version", DecodeStatus::kBadVersion, [](wire::MasterDatagram& d) { d[4] = 1; }},  // the layout before the nonce
      {"payload size", DecodeStatus::kBadPayloadSize, [](wire::MasterDatagram& d) { d[6] = 71; }},
      {"auth kind", DecodeStatus::kAuthKindMismatch, [](wire::MasterDatagram& d) { d[5] = 1; }},
      {"mac not zero", DecodeStatus::kAuthFailed, [](wire::MasterDatagram& d) { d[127] = 1; }},
      {"NaN position", DecodeStatus::kNonFinite,
       [](wire::MasterDatagram& d) { put_f64(d, 24, std::numeric_limits<double>::quiet_NaN()); }},
      {"inf quaternion", DecodeStatus::kNonFinite,
       [](wire::MasterDatagram& d) { put_f64(d, 56, std::numeric_limits<double>::infinity()); }},
      {"NaN gripper", DecodeStatus::kNonFinite,
       [](wire::MasterDatagram& d) { put_f64(d, 80, std::numeric_limits<double>::quiet_NaN()); }},
      {"zero quaternion", DecodeStatus::kNotUnitQuaternion,
       [](wire::MasterDatagram& d) {
         for (std::size_t i = 0; i < 4; ++i) put_f64(d, 48 + 8 * i, 0.0);
       }},
      {"quaternion norm 1.01", DecodeStatus::kNotUnitQuaternion,
       [](wire::MasterDatagram& d) {
         put_f64(d, 48, 1.01);
         for (std::size_t i = 1; i < 4; ++i) put_f64(d, 48 + 8 * i, 0.0);
       }},
      {"position 2 m", DecodeStatus::kPositionOutOfRange, [](wire::MasterDatagram& d) { put_f64(d, 40, 2.0); }},
      {"gripper 3 rad", DecodeStatus::kGripperOutOfRange, [](wire::MasterDatagram& d) { put_f64(d, 80, 3.0); }},
      {"unknown button", DecodeStatus::kUnknownButtons, [](wire::MasterDatagram& d) { d[88] |= 0x80; }},
      {"reserved", DecodeStatus::kReservedNonZero, [](wire::MasterDatagram& d) { d[93] = 1; }},
  };
  MasterDecoder dec({});
  std::uint32_t seq = 100;
  for (const Malformed& c : cases) {
    wire::MasterDatagram d = make(seq, seq);
    ++seq;
    c.mutate(d);
    EXPECT_EQ(decode(dec, d), c.expected) << c.name;
  }
  // Sizes: empty, one short, one long, null.
  const wire::MasterDatagram good = make(seq, seq);
  MasterSample s;
  EXPECT_EQ(dec.decode(good.data(), 0, 0.0, s), DecodeStatus::kWrongSize);
  EXPECT_EQ(dec.decode(good.data(), good.size() - 1, 0.0, s), DecodeStatus::kWrongSize);
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_EQ(dec.decode(longer.data(), longer.size(), 0.0, s), DecodeStatus::kWrongSize);
  EXPECT_EQ(dec.decode(nullptr, wire::kMasterDatagramSize, 0.0, s), DecodeStatus::kWrongSize);

  const DecoderState& st = dec.state();
  EXPECT_EQ(st.accepted(), 0u);
  EXPECT_EQ(st.received, std::size(cases) + 4);
  EXPECT_EQ(st.count(DecodeStatus::kWrongSize), 4u);
  EXPECT_EQ(st.count(DecodeStatus::kNonFinite), 3u);
  EXPECT_EQ(st.count(DecodeStatus::kNotUnitQuaternion), 2u);
  // None of them moved the replay window: the good one is accepted.
  EXPECT_EQ(decode(dec, good), DecodeStatus::kOk);
}

TEST(TeleopDecoder, AcceptedQuaternionIsNormalised) {
  MasterReading r = sample_reading();
  r.q_master_handle.coeffs() *= 1.0005;  // within the 1e-3 tolerance
  MasterDecoder dec({});
  MasterSample s;
  const wire::MasterDatagram d = make(1, 1, r);
  ASSERT_EQ(dec.decode(d.data(), d.size(), 2.5, s), DecodeStatus::kOk);
  EXPECT_NEAR(s.reading.q_master_handle.norm(), 1.0, 1e-15);
  EXPECT_EQ(s.rx_time_s, 2.5);
  EXPECT_EQ(s.sequence, 1u);
}

TEST(TeleopDecoder, ReplayWindow) {
  MasterDecoder dec({});
  EXPECT_EQ(decode(dec, make(1000, 1000)), DecodeStatus::kOk);
  EXPECT_EQ(decode(dec, make(1000, 1000)), DecodeStatus::kReplayed);     // the same again
  EXPECT_EQ(decode(dec, make(1002, 1002)), DecodeStatus::kOk);           // 1001 lost
  EXPECT_EQ(decode(dec, make(1001, 1001)), DecodeStatus::kOutOfOrder);   // late: stale for control
  EXPECT_EQ(decode(dec, make(1001, 1001)), DecodeStatus::kReplayed);     // and now seen
  EXPECT_EQ(decode(dec, make(1000, 1000)), DecodeStatus::kReplayed);
  EXPECT_EQ(decode(dec, make(1100, 1100)), DecodeStatus::kOk);
  EXPECT_EQ(decode(dec, make(1100 - 63, 1037)), DecodeStatus::kOutOfOrder);  // last slot of the window
  EXPECT_EQ(decode(dec, make(1100 - 64, 1036)), DecodeStatus::kOutOfWindow);
  EXPECT_EQ(decode(dec, make(1002, 1002)), DecodeStatus::kOutOfWindow);
  EXPECT_EQ(decode(dec, make(1101, 1099)), DecodeStatus::kTimestampBackwards);
  EXPECT_EQ(decode(dec, make(1101, 1101)), DecodeStatus::kOk);  // the refusal did not record it
  EXPECT_EQ(dec.state().accepted(), 4u);
  EXPECT_EQ(dec.state().count(DecodeStatus::kReplayed), 3u);
}

TEST(TeleopDecoder, WrapAroundForwardJumpAndRestart) {
  MasterDecoder dec({});
  std::uint64_t t = 1;
  for (std::uint32_t s : {0xFFFFFFFDu, 0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u}) EXPECT_EQ(decode(dec, make(s, t++)), DecodeStatus::kOk) << s;
  // A forward jump beyond max_forward_jump (1000) is refused once; its successor resyncs.
  EXPECT_EQ(decode(dec, make(5000, t++)), DecodeStatus::kSequenceJump);
  EXPECT_EQ(decode(dec, make(5001, t++)), DecodeStatus::kOk);
  EXPECT_EQ(decode(dec, make(5000, t)), DecodeStatus::kOutOfOrder);
  // A restarted sender (counting from 0 again, with a new clock) resyncs on its second datagram.
  EXPECT_EQ(decode(dec, make(0, 10)), DecodeStatus::kOutOfWindow);
  EXPECT_EQ(decode(dec, make(1, 11)), DecodeStatus::kOk);
  EXPECT_EQ(decode(dec, make(2, 12)), DecodeStatus::kOk);

  DecoderConfig strict;
  strict.window.accept_sender_restart = false;
  MasterDecoder s(strict);
  EXPECT_EQ(decode(s, make(5000, 100)), DecodeStatus::kOk);
  for (std::uint32_t i = 0; i < 10; ++i) EXPECT_EQ(decode(s, make(i, 200 + i)), DecodeStatus::kOutOfWindow);
}

TEST(TeleopDecoder, DeviceFilter) {
  DecoderConfig c;
  c.device_id = 2;
  MasterDecoder dec(c);
  EXPECT_EQ(decode(dec, make(1, 1, sample_reading(), 1)), DecodeStatus::kWrongDevice);
  EXPECT_EQ(decode(dec, make(2, 2, sample_reading(), 2)), DecodeStatus::kOk);
}

/// A toy keyed checksum standing in for libsodium: proves that authentication plugs in without
/// any change to header, payload or decoder.
class ToyAuthenticator final : public wire::Authenticator {
 public:
  explicit ToyAuthenticator(std::uint8_t key) : key_(key) {}
  wire::AuthKind kind() const override { return wire::AuthKind::kTest; }
  void sign(const std::uint8_t* m, std::size_t n, std::uint8_t* mac) const override {
    std::uint8_t acc[wire::kMacSize] = {};
    for (std::size_t i = 0; i < n; ++i) {
      acc[i % wire::kMacSize] = static_cast<std::uint8_t>(acc[i % wire::kMacSize] * 31u + m[i] + key_);
    }
    std::memcpy(mac, acc, wire::kMacSize);
  }
  bool verify(const std::uint8_t* m, std::size_t n, const std::uint8_t* mac) const override {
    std::uint8_t expected[wire::kMacSize];
    sign(m, n, expected);
    std::uint8_t diff = 0;
    for (std::size_t i = 0; i < wire::kMacSize; ++i) diff = static_cast<std::uint8_t>(diff | (expected[i] ^ mac[i]));
    return diff == 0;
  }

 private:
  std::uint8_t key_;
};

TEST(TeleopDecoder, AuthenticationSeam) {
  const ToyAuthenticator key(0x5A), other(0x33);
  MasterEncoder signer(0, 1, &key);
  MasterDecoder dec({}, &key);
  MasterSample s;
  const wire::MasterDatagram d = signer.encode(sample_reading(), 1);
  EXPECT_EQ(d[5], static_cast<std::uint8_t>(wire::AuthKind::kTest));
  EXPECT_EQ(dec.decode(d.data(), d.size(), 0.0, s), DecodeStatus::kOk);

  wire::MasterDatagram tampered = signer.encode(sample_reading(), 2);
  tampered[30] ^= 0x01;  // one bit of the position
  EXPECT_EQ(dec.decode(tampered.data(), tampered.size(), 0.0, s), DecodeStatus::kAuthFailed);

  MasterEncoder wrong_key(0, 10, &other);
  const wire::MasterDatagram w = wrong_key.encode(sample_reading(), 3);
  EXPECT_EQ(dec.decode(w.data(), w.size(), 0.0, s), DecodeStatus::kAuthFailed);

  const wire::MasterDatagram plain = make(20, 4);
  EXPECT_EQ(dec.decode(plain.data(), plain.size(), 0.0, s), DecodeStatus::kAuthKindMismatch);
  MasterDecoder unauthenticated({});
  const wire::MasterDatagram signed_again = signer.encode(sample_reading(), 5);
  EXPECT_EQ(unauthenticated.decode(signed_again.data(), signed_again.size(), 0.0, s),
            DecodeStatus::kAuthKindMismatch);
}

bool plausible(const MasterSample& s, const wire::ValueLimits& l) {
  const MasterReading& r = s.reading;
  return r.p_master_handle_m.allFinite() && r.p_master_handle_m.cwiseAbs().maxCoeff() <= l.max_abs_position_m &&
         std::abs(r.q_master_handle.norm() - 1.0) < 1e-12 && std::isfinite(r.gripper_rad) &&
         r.gripper_rad >= l.gripper_min_rad && r.gripper_rad <= l.gripper_max_rad &&
         (r.buttons & ~buttons::kKnownMask) == 0;
}

TEST(TeleopDecoder, RandomDatagramsAreNeverAccepted) {
  std::mt19937_64 rng(20240601);
  MasterDecoder dec({});
  std::vector<std::uint8_t> buf(300);
  constexpr int kTrials = 20000;
  for (int i = 0; i < kTrials; ++i) {
    const std::size_t n = i % 4 == 0 ? wire::kMasterDatagramSize : static_cast<std::size_t>(rng() % buf.size());
    for (std::size_t k = 0; k < n; ++k) buf[k] = static_cast<std::uint8_t>(rng());
    MasterSample s;
    EXPECT_NE(dec.decode(buf.data(), n, 0.0, s), DecodeStatus::kOk);
  }
  EXPECT_EQ(dec.state().accepted(), 0u);
  EXPECT_EQ(dec.state().received, static_cast<std::uint64_t>(kTrials));
  std::uint64_t sum = 0;
  for (std::uint64_t c : dec.state().counts) sum += c;
  EXPECT_EQ(sum, dec.state().received);
}

TEST(TeleopDecoder, RandomPayloadsBehindAValidHeaderAreAcceptedOnlyWhenPlausible) {
  // Valid envelope, random payload bytes: whatever is accepted satisfies every invariant.
  std::mt19937_64 rng(7);
  MasterDecoder dec({});
  std::uint64_t accepted = 0;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    wire::MasterDatagram d = make(i + 1, i + 1);
    for (std::size_t k = wire::offset::kMasterPosition; k < wire::offset::kMasterMac; ++k) {
      // Mostly keep the valid bytes, sometimes randomise one field's bytes.
      if (rng() % 16 == 0) d[k] = static_cast<std::uint8_t>(rng());
    }
    MasterSample s;
    if (dec.decode(d.data(), d.size(), 0.0, s) == DecodeStatus::kOk) {
      ++accepted;
      EXPECT_TRUE(plausible(s, dec.config().limits)) << i;
    }
  }
  EXPECT_GT(accepted, 0u);
  EXPECT_LT(accepted, 20000u);
}

TEST(TeleopDecoder, BitFlipsOfValidDatagramsNeverCrashAndNeverGoBackwards) {
  std::mt19937_64 rng(99);
  MasterDecoder dec({});
  std::vector<wire::MasterDatagram> history;
  std::optional<std::uint32_t> last_accepted;
  for (std::uint32_t i = 0; i < 5000; ++i) history.push_back(make(i + 1, i + 1));
  for (int trial = 0; trial < 30000; ++trial) {
    wire::MasterDatagram d = history[rng() % history.size()];  // replay of any recorded datagram
    const int flips = static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f) d[rng() % d.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    MasterSample s;
    if (dec.decode(d.data(), d.size(), 0.0, s) == DecodeStatus::kOk) {
      EXPECT_TRUE(plausible(s, dec.config().limits));
      if (last_accepted && s.sequence - *last_accepted > 0x80000000u) {
        // Only a resync after a refused jump/restart may go "back"; then two consecutive were seen.
        EXPECT_GT(dec.state().count(DecodeStatus::kOutOfWindow) + dec.state().count(DecodeStatus::kSequenceJump), 0u);
      }
      last_accepted = s.sequence;
    }
  }
  EXPECT_EQ(dec.state().received, 30000u);
  EXPECT_GT(dec.state().count(DecodeStatus::kReplayed) + dec.state().count(DecodeStatus::kOutOfOrder) +
                dec.state().count(DecodeStatus::kOutOfWindow),
            0u);
}

TEST(TeleopDecoder, StatusDecoderAppliesTheWindowToo) {
  StatusDecoder dec;
  wire::StatusPacket s;
  s.header.sequence = 5;
  wire::StatusDatagram d{};
  wire::encode_status(s, nullptr, d);
  wire::StatusPacket out;
  EXPECT_EQ(dec.decode(d.data(), d.size(), out), DecodeStatus::kOk);
  EXPECT_EQ(dec.decode(d.data(), d.size(), out), DecodeStatus::kReplayed);
}

}  // namespace
}  // namespace laprob::teleop
