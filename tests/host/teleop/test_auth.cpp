// Authentication of the master link: HMAC-SHA-512-256 against published vectors, every bit of a
// signed datagram protected, both directions signed, the key file's rules (mode, size, format,
// kind of file), and thousands of forged and replayed datagrams through the real receiver on
// loopback UDP: none accepted, each refusal counted under its reason, exactly.

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <tuple>
#include <random>
#include <string>
#include <vector>

#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/decoder.hpp"
#include "laprob/teleop/master_link.hpp"
#include "laprob/teleop/udp.hpp"
#include "laprob/teleop/wire.hpp"

namespace laprob::teleop {
namespace {

namespace fs = std::filesystem;
using wire::DecodeStatus;

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return out;
}

AuthKey key_of(const std::vector<std::uint8_t>& bytes) {
  AuthKey k;
  std::copy(bytes.begin(), bytes.end(), k.bytes.begin());  // HMAC pads a short key with zeros
  return k;
}

AuthKey seeded_key(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  AuthKey k;
  for (std::uint8_t& b : k.bytes) b = static_cast<std::uint8_t>(rng());
  return k;
}

MasterReading reading_at(double x_m) {
  MasterReading r;
  r.p_master_handle_m = Eigen::Vector3d(x_m, -0.01, 0.02);
  r.q_master_handle = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.0, 1.0, 0.0)));
  r.gripper_rad = 0.3;
  r.buttons = buttons::kOperatorPresent;
  return r;
}

/// A scratch directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "laprob-auth-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name, const std::string& content, mode_t mode) const {
    const std::string p = (path_ / name).string();
    {
      std::ofstream f(p, std::ios::binary);
      f << content;
    }
    EXPECT_EQ(::chmod(p.c_str(), mode), 0);
    return p;
  }
  fs::path path() const { return path_; }

 private:
  fs::path path_;
};

std::string raw_key_text(std::uint64_t seed) {
  const AuthKey k = seeded_key(seed);
  return std::string(reinterpret_cast<const char*>(k.bytes.data()), k.bytes.size());
}

// --- HMAC-SHA-512-256 ------------------------------------------------------------------------

TEST(TeleopAuth, HmacSha512_256MatchesTheRfc4231VectorsTruncatedTo32Bytes) {
  // RFC 4231 test cases 1, 2 and 3 (HMAC-SHA-512), first 32 bytes: HMAC-SHA-512-256 as libsodium's
  // crypto_auth defines it. The RFC keys are shorter than 32 bytes; HMAC pads keys with zeros.
  struct Vector {
    std::vector<std::uint8_t> key;
    std::string message;
    std::string mac_hex;
  };
  const std::vector<Vector> vectors = {
      {std::vector<std::uint8_t>(20, 0x0b), "Hi There", "87aa7cdea5ef619d4ff0b4241a1d6cb02379f4e2ce4ec2787ad0b30545e17cde"},
      {{'J', 'e', 'f', 'e'}, "what do ya want for nothing?",
       "164b7a7bfcf819e2e395fbe73b56e0a387bd64222e831fd610270cd7ea250554"},
      {std::vector<std::uint8_t>(20, 0xaa), std::string(50, '\xdd'),
       "fa73b0089d56a284efb0f0756c890be9b1b5dbdd8ee81a3655f83e33b2279d39"},
  };
  for (const Vector& v : vectors) {
    const HmacSha512_256 auth(key_of(v.key));
    std::uint8_t mac[wire::kMacSize];
    const auto* m = reinterpret_cast<const std::uint8_t*>(v.message.data());
    auth.sign(m, v.message.size(), mac);
    EXPECT_EQ(std::vector<std::uint8_t>(mac, mac + wire::kMacSize), from_hex(v.mac_hex)) << v.message;
    EXPECT_TRUE(auth.verify(m, v.message.size(), mac));
  }
  EXPECT_EQ(HmacSha512_256(seeded_key(1)).kind(), wire::AuthKind::kHmacSha512_256);
}

TEST(TeleopAuth, EveryBitOfASignedMasterDatagramIsProtected) {
  const HmacSha512_256 auth(seeded_key(11));
  MasterEncoder enc(0, 100, &auth);
  const wire::MasterDatagram good = enc.encode(reading_at(0.01), 5000);
  EXPECT_EQ(good[wire::offset::kAuthKind], static_cast<std::uint8_t>(wire::AuthKind::kHmacSha512_256));
  {
    MasterDecoder dec({}, &auth);
    MasterSample s;
    ASSERT_EQ(dec.decode(good.data(), good.size(), 0.0, s), DecodeStatus::kOk);
  }
  // Flip each of the 1088 bits once: header, payload and the tag itself. A fresh decoder each time,
  // so only the bytes decide; the envelope's own checks come first where they apply.
  int refused = 0;
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      wire::MasterDatagram d = good;
      d[byte] = static_cast<std::uint8_t>(d[byte] ^ (1u << bit));
      MasterDecoder dec({}, &auth);
      MasterSample s;
      const DecodeStatus st = dec.decode(d.data(), d.size(), 0.0, s);
      DecodeStatus expected = DecodeStatus::kAuthFailed;
      if (byte < wire::offset::kVersion) expected = DecodeStatus::kBadMagic;
      else if (byte == wire::offset::kVersion) expected = DecodeStatus::kBadVersion;
      else if (byte == wire::offset::kAuthKind) expected = DecodeStatus::kAuthKindMismatch;
      else if (byte < wire::offset::kSequence) expected = DecodeStatus::kBadPayloadSize;
      EXPECT_EQ(st, expected) << "byte " << byte << " bit " << bit;
      refused += st != DecodeStatus::kOk ? 1 : 0;
    }
  }
  EXPECT_EQ(refused, static_cast<int>(8 * good.size()));
  EXPECT_EQ(refused, 1088);
}

TEST(TeleopAuth, StatusDatagramsAreSignedAndVerifiedWithTheSameKey) {
  const HmacSha512_256 auth(seeded_key(3)), other(seeded_key(4));
  wire::StatusPacket st;
  st.header.sequence = 7;
  st.header.timestamp_ns = 70;
  st.state = 2;
  st.following = true;
  st.echo_sequence = 99;
  st.misalignment_rad = 0.01;
  wire::StatusDatagram d{};
  wire::encode_status(st, &auth, d);
  EXPECT_EQ(d[wire::offset::kAuthKind], static_cast<std::uint8_t>(wire::AuthKind::kHmacSha512_256));
  wire::StatusPacket out;
  EXPECT_EQ(StatusDecoder({}, &auth).decode(d.data(), d.size(), out), DecodeStatus::kOk);
  EXPECT_EQ(out.echo_sequence, 99u);
  EXPECT_EQ(StatusDecoder({}, &other).decode(d.data(), d.size(), out), DecodeStatus::kAuthFailed);
  EXPECT_EQ(StatusDecoder({}, nullptr).decode(d.data(), d.size(), out), DecodeStatus::kAuthKindMismatch);
  wire::StatusDatagram plain{};
  wire::encode_status(st, nullptr, plain);
  EXPECT_EQ(StatusDecoder({}, &auth).decode(plain.data(), plain.size(), out), DecodeStatus::kAuthKindMismatch);
  // A status datagram is never a master datagram, even with the right key (the magic is signed).
  MasterDecoder master({}, &auth);
  MasterSample s;
  EXPECT_NE(master.decode(d.data(), wire::kMasterDatagramSize, 0.0, s), DecodeStatus::kOk);
}

// --- Sequence, restart, replay of a recorded pair ----------------------------------------------

TEST(TeleopAuth, ARestartedConsoleResyncsButARecordedPairReplayedLaterDoesNot) {
  const HmacSha512_256 auth(seeded_key(21));
  MasterDecoder dec({}, &auth);
  MasterSample s;
  // Session 1: sequences 0..999 at 1 ms.
  MasterEncoder session1(0, 0, &auth);
  std::vector<wire::MasterDatagram> recorded;
  for (int k = 0; k < 1000; ++k) {
    recorded.push_back(session1.encode(reading_at(0.001 * (k % 10)), 1'000'000ull * static_cast<std::uint64_t>(k + 1)));
    ASSERT_EQ(dec.decode(recorded.back().data(), recorded.back().size(), 0.0, s), DecodeStatus::kOk);
  }
  // Every consecutive recorded pair, replayed: old sequence, old timestamps; never a resync.
  for (const wire::MasterDatagram& d : recorded) {
    const DecodeStatus st = dec.decode(d.data(), d.size(), 0.0, s);
    EXPECT_TRUE(st == DecodeStatus::kOutOfWindow || st == DecodeStatus::kReplayed) << wire::to_string(st);
  }
  EXPECT_EQ(dec.state().count(DecodeStatus::kReplayed), 64u);
  EXPECT_EQ(dec.state().count(DecodeStatus::kOutOfWindow), 936u);
  EXPECT_EQ(dec.state().accepted(), 1000u);
  // The console restarts (sequence from 0 again) on the same monotonic clock: resyncs on its second.
  MasterEncoder session2(0, 0, &auth);
  const wire::MasterDatagram a = session2.encode(reading_at(0.0), 2'000'000'000ull);
  const wire::MasterDatagram b = session2.encode(reading_at(0.0), 2'001'000'000ull);
  EXPECT_EQ(dec.decode(a.data(), a.size(), 0.0, s), DecodeStatus::kOutOfWindow);
  EXPECT_EQ(dec.decode(b.data(), b.size(), 0.0, s), DecodeStatus::kOk);
  EXPECT_EQ(s.sequence, 1u);
  // Session 1 replayed now: forward of the new newest, but its timestamps are older.
  std::uint64_t backwards = 0;
  for (const wire::MasterDatagram& d : recorded) {
    const DecodeStatus st = dec.decode(d.data(), d.size(), 0.0, s);
    EXPECT_NE(st, DecodeStatus::kOk);
    backwards += st == DecodeStatus::kTimestampBackwards ? 1 : 0;
  }
  EXPECT_EQ(backwards, 998u);  // 0 and 1: replayed (the new session's own numbers)
  EXPECT_EQ(dec.state().accepted(), 1001u);
}

// --- Through the real receiver ----------------------------------------------------------------

ReceiverConfig loopback_receiver() {
  ReceiverConfig c;
  c.bind = Endpoint{0x7f000001u, 0};
  return c;
}

/// Drains the receiver completely.
void drain(MasterReceiver& rx, double now_s) {
  while (wait_readable(rx.fd(), 0)) rx.poll(now_s);
}

/// Drains the console's status completely; the number accepted.
std::size_t drain_status(MasterSender& console) {
  std::size_t n = 0;
  while (wait_readable(console.fd(), 0)) n += console.poll_status();
  return n;
}

/// The start-up handshake as laprobd does it: the console's first datagram carries no session
/// nonce, so the receiver refuses it (kWrongSession) and answers it with a status, from which the
/// console takes the nonce.
void handshake(MasterReceiver& rx, MasterSender& console, std::uint64_t t_ns) {
  const std::uint64_t wrong_session = rx.decoder_state().count(DecodeStatus::kWrongSession);
  ASSERT_EQ(console.send(reading_at(0.0), t_ns), NetStatus::kOk);
  drain(rx, 0.0);
  ASSERT_EQ(rx.decoder_state().count(DecodeStatus::kWrongSession), wrong_session + 1);
  ASSERT_TRUE(rx.has_status_peer());
  ASSERT_EQ(rx.send_status(wire::StatusPacket{}, t_ns), NetStatus::kOk);
  ASSERT_EQ(drain_status(console), 1u);
  ASSERT_EQ(console.session(), rx.session());
}

TEST(TeleopAuth, ThousandsOfForgedDatagramsThroughTheReceiverAreAllRefusedAndCountedExactly) {
  const HmacSha512_256 key(seeded_key(100)), wrong(seeded_key(101));
  MasterReceiver rx(loopback_receiver(), &key);
  ASSERT_TRUE(rx.open());
  UdpSocket attacker;
  ASSERT_TRUE(attacker.open(Endpoint{0x7f000001u, 0}));
  MasterSender console(SenderConfig{rx.local(), Endpoint{0x7f000001u, 0}, 0, 1}, &key);
  ASSERT_TRUE(console.open());
  MasterEncoder wrong_key(0, 1'000'000, &wrong);
  MasterEncoder unsigned_enc(0, 1'000'000, nullptr);
  MasterEncoder signer(0, 2'000'000, &key, rx.session());  // a correct signer whose datagrams get tampered with
  handshake(rx, console, 500);  // one datagram refused as wrong session: the console had no nonce yet

  std::mt19937_64 rng(20240901);
  std::uint64_t expect_auth_failed = 0, expect_unauthenticated = 0, expect_format = 0, legit = 0;
  std::uint64_t forged = 0;
  constexpr int kRounds = 400;
  for (int round = 0; round < kRounds; ++round) {
    const std::uint64_t t_ns = 1'000'000ull * static_cast<std::uint64_t>(round + 1);
    // Ahead of the console by far: if any were accepted, the console's next datagrams would be
    // refused as stale and latest() would show the attacker's reading.
    const MasterReading evil = reading_at(0.09);
    auto send = [&](const std::uint8_t* d, std::size_t n) {
      ASSERT_EQ(attacker.send_to(d, n, rx.local()), NetStatus::kOk);
      ++forged;
    };
    // 1. A random tag on a well-formed datagram.
    wire::MasterDatagram d = signer.encode(evil, t_ns + 500);
    for (std::size_t i = 0; i < wire::kMacSize; ++i) d[wire::offset::kMasterMac + i] = static_cast<std::uint8_t>(rng());
    send(d.data(), d.size());
    ++expect_auth_failed;
    // 2. A valid datagram with one random bit flipped.
    d = signer.encode(evil, t_ns + 500);
    const std::size_t byte = static_cast<std::size_t>(rng() % d.size());
    d[byte] = static_cast<std::uint8_t>(d[byte] ^ (1u << (rng() % 8)));
    send(d.data(), d.size());
    if (byte < wire::offset::kAuthKind || (byte > wire::offset::kAuthKind && byte < wire::offset::kSequence)) {
      ++expect_format;  // magic, version, payload size
    } else if (byte == wire::offset::kAuthKind) {
      ++expect_unauthenticated;
    } else {
      ++expect_auth_failed;
    }
    // 3. Another key.
    const wire::MasterDatagram& w = wrong_key.encode(evil, t_ns + 500);
    send(w.data(), w.size());
    ++expect_auth_failed;
    // 4. Unsigned (auth_kind none, zero mac).
    const wire::MasterDatagram& u = unsigned_enc.encode(evil, t_ns + 500);
    send(u.data(), u.size());
    ++expect_unauthenticated;
    // 5. Claims HMAC, carries a zero tag.
    d = signer.encode(evil, t_ns + 500);
    std::memset(d.data() + wire::offset::kMasterMac, 0, wire::kMacSize);
    send(d.data(), d.size());
    ++expect_auth_failed;
    // 6. A genuine tag pasted onto altered content (same header, another position).
    {
      wire::MasterPacket p;
      p.header.sequence = signer.next_sequence();
      p.header.timestamp_ns = t_ns + 500;
      p.reading = reading_at(0.0);
      wire::MasterDatagram genuine{}, altered{};
      wire::encode_master(p, &key, genuine);
      p.reading = evil;
      wire::encode_master(p, &key, altered);
      std::memcpy(altered.data() + wire::offset::kMasterMac, genuine.data() + wire::offset::kMasterMac, wire::kMacSize);
      send(altered.data(), altered.size());
      ++expect_auth_failed;
    }
    // 7. Truncated and oversized.
    d = signer.encode(evil, t_ns + 500);
    send(d.data(), d.size() - wire::kMacSize / 2);
    std::vector<std::uint8_t> big(d.begin(), d.end());
    big.push_back(0);
    send(big.data(), big.size());
    expect_format += 2;
    // The console's own datagram for this round.
    ASSERT_EQ(console.send(reading_at(0.0), t_ns), NetStatus::kOk);
    ++legit;
    drain(rx, static_cast<double>(round) * 1e-3);
    ASSERT_TRUE(rx.latest().has_value());
    ASSERT_EQ(rx.latest()->reading.p_master_handle_m.x(), 0.0) << "round " << round;
    ASSERT_EQ(rx.latest()->sequence, console.next_sequence() - 1);
  }
  const DecoderState& st = rx.decoder_state();
  EXPECT_GE(forged, 3000u);
  EXPECT_EQ(st.received, forged + legit + 1);
  EXPECT_EQ(st.accepted(), legit);
  EXPECT_EQ(st.count(DecodeStatus::kWrongSession), 1u);
  EXPECT_EQ(st.count(DecodeStatus::kAuthFailed), expect_auth_failed);
  EXPECT_EQ(st.count(DecodeStatus::kAuthKindMismatch), expect_unauthenticated);
  const std::uint64_t format = st.count(DecodeStatus::kWrongSize) + st.count(DecodeStatus::kBadMagic) +
                               st.count(DecodeStatus::kBadVersion) + st.count(DecodeStatus::kBadPayloadSize);
  EXPECT_EQ(format, expect_format);
  EXPECT_EQ(st.dropped(), forged + 1);
  std::cout << "[ figures  ] forged datagrams through the receiver: " << forged << ", accepted: " << st.accepted() - legit
            << " (auth failed " << expect_auth_failed << ", unauthenticated " << expect_unauthenticated << ", format "
            << expect_format << ")\n";
}

TEST(TeleopAuth, ThousandsOfReplayedDatagramsThroughTheReceiverAreAllRefusedAndCountedExactly) {
  const HmacSha512_256 key(seeded_key(200));
  MasterReceiver rx(loopback_receiver(), &key);
  ASSERT_TRUE(rx.open());
  UdpSocket wire_tap;  // the attacker: replays what the console sent
  ASSERT_TRUE(wire_tap.open(Endpoint{0x7f000001u, 0}));
  MasterEncoder console(0, 0, &key, rx.session());  // the nonce as the handshake gives it
  UdpSocket console_socket;
  ASSERT_TRUE(console_socket.open(Endpoint{0x7f000001u, 0}));

  std::vector<wire::MasterDatagram> sent;  // index = sequence
  std::mt19937_64 rng(77);
  std::uint64_t expect_replayed = 0, expect_out_of_window = 0, expect_out_of_order = 0, replays = 0, legit = 0;
  std::uint32_t newest = 0;
  auto replay = [&](std::uint32_t seq) {
    const wire::MasterDatagram& d = sent[seq];
    ASSERT_EQ(wire_tap.send_to(d.data(), d.size(), rx.local()), NetStatus::kOk);
    ++replays;
    if (newest - seq >= kSequenceWindowSize) ++expect_out_of_window;
    else ++expect_replayed;  // every sequence in the window has been seen (the held-back ones too)
  };
  constexpr int kRounds = 1500;
  std::optional<wire::MasterDatagram> held;
  for (int round = 0; round < kRounds; ++round) {
    const std::uint64_t t_ns = 1'000'000ull * static_cast<std::uint64_t>(round + 1);
    sent.push_back(console.encode(reading_at(0.001 * (round % 50)), t_ns));
    const std::uint32_t seq = static_cast<std::uint32_t>(sent.size() - 1);
    // Reordering by the network: every 100th datagram is held back and arrives after its successor.
    if (round % 100 == 50) {
      held = sent.back();
    } else {
      ASSERT_EQ(console_socket.send_to(sent.back().data(), sent.back().size(), rx.local()), NetStatus::kOk);
      ++legit;
      newest = seq;
      if (held) {
        ASSERT_EQ(console_socket.send_to(held->data(), held->size(), rx.local()), NetStatus::kOk);
        ++expect_out_of_order;  // passes the window once, stale for control
        held.reset();
      }
    }
    if (round > 0 && !held) {
      replay(newest);                                                       // the same datagram again
      replay(newest - 1 - static_cast<std::uint32_t>(rng() % std::min<std::uint32_t>(newest, 63)));  // inside the window
      if (newest >= 64) replay(static_cast<std::uint32_t>(rng() % (newest - 63)));  // behind the window
      if (round % 100 == 51) replay(newest - 1);  // the one that came late: its second copy
    }
    drain(rx, 0.0);
    if (!held) {
      ASSERT_TRUE(rx.latest().has_value());
      ASSERT_EQ(rx.latest()->sequence, newest);
    }
  }
  const DecoderState& st = rx.decoder_state();
  EXPECT_GE(replays, 3000u);
  EXPECT_EQ(st.received, legit + expect_out_of_order + replays);
  EXPECT_EQ(st.accepted(), legit);
  EXPECT_EQ(st.count(DecodeStatus::kReplayed), expect_replayed);
  EXPECT_EQ(st.count(DecodeStatus::kOutOfWindow), expect_out_of_window);
  EXPECT_EQ(st.count(DecodeStatus::kOutOfOrder), expect_out_of_order);
  EXPECT_EQ(st.dropped(), replays + expect_out_of_order);
  std::cout << "[ figures  ] replayed datagrams through the receiver: " << replays << ", accepted: 0 (replayed "
            << expect_replayed << ", out of window " << expect_out_of_window << "); reordered " << expect_out_of_order
            << " (out of order, once)\n";
}

TEST(TeleopAuth, TheConsoleAcceptsOnlyStatusSignedWithItsKey) {
  const HmacSha512_256 key(seeded_key(300)), wrong(seeded_key(301));
  MasterReceiver daemon(loopback_receiver(), &key);
  ASSERT_TRUE(daemon.open());
  MasterSender console(SenderConfig{daemon.local(), Endpoint{0x7f000001u, 0}, 0, 0}, &key);
  ASSERT_TRUE(console.open());
  ASSERT_EQ(console.send(reading_at(0.0), 1000), NetStatus::kOk);
  drain(daemon, 0.0);
  ASSERT_TRUE(daemon.has_status_peer());  // refused (no nonce yet) but answered
  wire::StatusPacket st;
  st.echo_sequence = 0;
  ASSERT_EQ(daemon.send_status(st, 2000), NetStatus::kOk);
  while (wait_readable(console.fd(), 0)) console.poll_status();
  ASSERT_TRUE(console.latest_status().has_value());
  EXPECT_EQ(console.status_decoder_state().accepted(), 1u);
  EXPECT_EQ(console.session(), daemon.session());
  // A daemon with another key (or none) is not believed.
  MasterReceiver impostor(loopback_receiver(), &wrong);
  ASSERT_TRUE(impostor.open());
  MasterSender console2(SenderConfig{impostor.local(), Endpoint{0x7f000001u, 0}, 0, 0}, &key);
  ASSERT_TRUE(console2.open());
  ASSERT_EQ(console2.send(reading_at(0.0), 1000), NetStatus::kOk);
  drain(impostor, 0.0);
  EXPECT_FALSE(impostor.peer().has_value()) << "the impostor accepted a datagram signed with another key";
  EXPECT_FALSE(impostor.has_status_peer()) << "the impostor answers a datagram signed with another key";
  EXPECT_EQ(impostor.decoder_state().count(DecodeStatus::kAuthFailed), 1u);
}

TEST(TeleopAuth, TheReceiverBindsTheConfiguredAddressOnly) {
  // 127.0.0.1:P bound: a datagram to 127.0.0.2:P (also this host) does not reach it, and another
  // socket can take 127.0.0.2:P, so the receiver is not on the wildcard address.
  MasterReceiver rx(loopback_receiver(), nullptr);
  ASSERT_TRUE(rx.open());
  EXPECT_EQ(rx.local().address, 0x7f000001u);
  UdpSocket other;
  ASSERT_TRUE(other.open(Endpoint{0x7f000002u, rx.local().port})) << other.error();
  MasterEncoder enc;
  UdpSocket tx;
  ASSERT_TRUE(tx.open(Endpoint{0x7f000001u, 0}));
  const wire::MasterDatagram& d = enc.encode(reading_at(0.0), 1);
  ASSERT_EQ(tx.send_to(d.data(), d.size(), Endpoint{0x7f000002u, rx.local().port}), NetStatus::kOk);
  EXPECT_TRUE(wait_readable(other.fd(), 0));
  EXPECT_FALSE(wait_readable(rx.fd(), 0));
  ASSERT_EQ(tx.send_to(d.data(), d.size(), rx.local()), NetStatus::kOk);
  drain(rx, 0.0);
  EXPECT_EQ(rx.decoder_state().received, 1u);
  EXPECT_TRUE(is_loopback(Endpoint{0x7f000002u, 1}));
  EXPECT_FALSE(is_loopback(Endpoint{0xC0A80001u, 1}));
  EXPECT_TRUE(is_wildcard(Endpoint{0u, 47110}));
}

// --- The session nonce ------------------------------------------------------------------------

TEST(TeleopAuth, DatagramsRecordedInOneSessionAreRefusedByAFreshReceiverAsWrongSession) {
  const HmacSha512_256 key(seeded_key(400));
  UdpSocket wire_tap;  // records what the console sends, replays it later
  ASSERT_TRUE(wire_tap.open(Endpoint{0x7f000001u, 0}));
  std::vector<wire::MasterDatagram> recorded;
  {
    MasterReceiver session1(loopback_receiver(), &key);
    ASSERT_TRUE(session1.open());
    MasterEncoder console(0, 0, &key, session1.session());
    UdpSocket console_socket;
    ASSERT_TRUE(console_socket.open(Endpoint{0x7f000001u, 0}));
    for (int k = 0; k < 3000; ++k) {
      recorded.push_back(console.encode(reading_at(0.001 * (k % 50)), 1'000'000ull * static_cast<std::uint64_t>(k + 1)));
      ASSERT_EQ(console_socket.send_to(recorded.back().data(), recorded.back().size(), session1.local()), NetStatus::kOk);
      drain(session1, 0.0);
    }
    ASSERT_EQ(session1.decoder_state().accepted(), 3000u);
  }
  // Without the nonce a fresh window would take the first of them: what the nonce closes.
  {
    MasterDecoder windowless({}, &key);
    MasterSample s;
    EXPECT_EQ(windowless.decode(recorded[0].data(), recorded[0].size(), 0.0, s), DecodeStatus::kOk);
  }
  // A restarted daemon: a new receiver, the same key. Every recorded datagram, in order, then all
  // again in reverse: none accepted, each counted as wrong session, the window still empty.
  MasterReceiver session2(loopback_receiver(), &key);
  ASSERT_TRUE(session2.open());
  std::uint64_t replays = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      const wire::MasterDatagram& d = recorded[pass == 0 ? i : recorded.size() - 1 - i];
      ASSERT_EQ(wire_tap.send_to(d.data(), d.size(), session2.local()), NetStatus::kOk);
      ++replays;
      if (i % 32 == 31) drain(session2, 0.0);
    }
    drain(session2, 0.0);
  }
  const DecoderState& st = session2.decoder_state();
  EXPECT_EQ(replays, 6000u);
  EXPECT_EQ(st.received, replays);
  EXPECT_EQ(st.accepted(), 0u);
  EXPECT_EQ(st.count(DecodeStatus::kWrongSession), replays);
  EXPECT_FALSE(st.window.have_newest);
  EXPECT_FALSE(session2.latest().has_value());
  EXPECT_FALSE(session2.peer().has_value());
  std::cout << "[ figures  ] datagrams of an earlier session replayed into a fresh receiver: " << replays
            << ", accepted: " << st.accepted() << " (wrong session " << st.count(DecodeStatus::kWrongSession) << ")\n";
}

TEST(TeleopAuth, AConsoleFollowsARestartedDaemonToItsNewSessionAndIsAcceptedAgain) {
  const HmacSha512_256 key(seeded_key(410));
  auto daemon = std::make_unique<MasterReceiver>(loopback_receiver(), &key);
  ASSERT_TRUE(daemon->open());
  const Endpoint port = daemon->local();
  MasterSender console(SenderConfig{port, Endpoint{0x7f000001u, 0}, 0, 0}, &key);
  ASSERT_TRUE(console.open());
  std::uint64_t t_ns = 1'000'000;
  handshake(*daemon, console, t_ns);
  const std::uint64_t session1 = daemon->session();
  wire::StatusPacket status;
  for (int k = 0; k < 100; ++k) {  // 100 ms of teleoperation, status every 10th
    t_ns += 1'000'000;
    ASSERT_EQ(console.send(reading_at(0.001 * k), t_ns), NetStatus::kOk);
    drain(*daemon, 0.0);
    ASSERT_TRUE(daemon->latest().has_value());
    ASSERT_EQ(daemon->latest()->sender_time_ns, t_ns);
    if (k % 10 == 0) {
      ASSERT_EQ(daemon->send_status(status, t_ns), NetStatus::kOk);
      drain_status(console);
    }
  }
  EXPECT_EQ(console.status_decoder_state().accepted(), 11u);  // the handshake's and ten

  // laprobd restarts on the same port with the same key (and the same monotonic clock).
  daemon.reset();
  ReceiverConfig same_port = loopback_receiver();
  same_port.bind = port;
  daemon = std::make_unique<MasterReceiver>(same_port, &key);
  ASSERT_TRUE(daemon->open()) << daemon->error();
  ASSERT_NE(daemon->session(), session1);
  // The console goes on with the old nonce: refused (no motion), answered with the new one. The
  // new daemon's status numbers start at 0 again, inside the old window: only the new session on a
  // clock that went on lets the console take it.
  t_ns += 1'000'000;
  ASSERT_EQ(console.send(reading_at(0.05), t_ns), NetStatus::kOk);
  drain(*daemon, 0.0);
  EXPECT_FALSE(daemon->latest().has_value());
  EXPECT_EQ(daemon->decoder_state().count(DecodeStatus::kWrongSession), 1u);
  ASSERT_TRUE(daemon->hello_peer().has_value());
  EXPECT_EQ(*daemon->hello_peer(), console.local());
  ASSERT_EQ(daemon->send_status(status, t_ns), NetStatus::kOk);
  EXPECT_FALSE(daemon->hello_peer().has_value());
  ASSERT_EQ(drain_status(console), 1u);
  EXPECT_EQ(console.session(), daemon->session());
  EXPECT_EQ(console.status_decoder().session_changes(), 2u);
  // Motion resumes: every datagram from now on is accepted.
  for (int k = 0; k < 100; ++k) {
    t_ns += 1'000'000;
    ASSERT_EQ(console.send(reading_at(0.0005 * k), t_ns), NetStatus::kOk);
    drain(*daemon, 0.0);
    ASSERT_TRUE(daemon->latest().has_value()) << k;
    ASSERT_EQ(daemon->latest()->sender_time_ns, t_ns);
    EXPECT_EQ(daemon->latest()->reading.p_master_handle_m.x(), 0.0005 * k);
  }
  EXPECT_EQ(daemon->decoder_state().accepted(), 100u);
  EXPECT_EQ(daemon->decoder_state().dropped(), 1u);
  ASSERT_TRUE(daemon->peer().has_value());
  EXPECT_EQ(*daemon->peer(), console.local());
}

TEST(TeleopAuth, TheConsolesStatusWindowFollowsANewSessionOnlyOnANewerClock) {
  const HmacSha512_256 key(seeded_key(420));
  StatusDecoder console({}, &key);
  auto status = [&](std::uint64_t session, std::uint32_t seq, std::uint64_t t_ns) {
    wire::StatusPacket p;
    p.header.sequence = seq;
    p.header.timestamp_ns = t_ns;
    p.session = session;
    wire::StatusDatagram d{};
    wire::encode_status(p, &key, d);
    return d;
  };
  wire::StatusPacket out;
  std::vector<wire::StatusDatagram> session_a;
  for (std::uint32_t k = 0; k < 20; ++k) {
    session_a.push_back(status(0xA, k, 1000 + k));
    ASSERT_EQ(console.decode(session_a.back().data(), session_a.back().size(), out), DecodeStatus::kOk);
  }
  EXPECT_EQ(console.session(), 0xAu);
  // A restarted daemon: session B, sequence from 0, a later clock: taken at once.
  const wire::StatusDatagram b0 = status(0xB, 0, 5000);
  EXPECT_EQ(console.decode(b0.data(), b0.size(), out), DecodeStatus::kOk);
  EXPECT_EQ(console.session(), 0xBu);
  // Session A's recording replayed: another session, but older: refused; the console stays on B.
  for (const wire::StatusDatagram& d : session_a) {
    EXPECT_NE(console.decode(d.data(), d.size(), out), DecodeStatus::kOk);
    EXPECT_EQ(console.session(), 0xBu);
  }
  const wire::StatusDatagram b1 = status(0xB, 1, 5010);
  EXPECT_EQ(console.decode(b1.data(), b1.size(), out), DecodeStatus::kOk);
  EXPECT_EQ(console.session_changes(), 2u);
  EXPECT_EQ(console.state().accepted(), 22u);
}

TEST(TeleopAuth, ADatagramWithoutTheCurrentSessionNonceIsNeverAccepted) {
  const HmacSha512_256 key(seeded_key(430));
  MasterReceiver rx(loopback_receiver(), &key);
  ASSERT_TRUE(rx.open());
  // A console that has not heard the daemon yet: 2000 signed datagrams, all without a nonce.
  MasterSender console(SenderConfig{rx.local(), Endpoint{0x7f000001u, 0}, 0, 0}, &key);
  ASSERT_TRUE(console.open());
  for (int k = 0; k < 2000; ++k) {
    EXPECT_EQ(console.session(), wire::kNoSession);
    ASSERT_EQ(console.send(reading_at(0.001 * (k % 50)), 1'000'000ull * static_cast<std::uint64_t>(k + 1)), NetStatus::kOk);
    if (k % 32 == 31) drain(rx, 0.0);
  }
  drain(rx, 0.0);
  // Signed datagrams with every other nonce one bit away from the right one.
  UdpSocket other;
  ASSERT_TRUE(other.open(Endpoint{0x7f000001u, 0}));
  for (int bit = 0; bit < 64; ++bit) {
    MasterEncoder near(0, 5000, &key, rx.session() ^ (std::uint64_t{1} << bit));
    const wire::MasterDatagram& d = near.encode(reading_at(0.0), 3'000'000'000ull);
    ASSERT_EQ(other.send_to(d.data(), d.size(), rx.local()), NetStatus::kOk);
  }
  drain(rx, 0.0);
  const DecoderState& st = rx.decoder_state();
  EXPECT_EQ(st.received, 2064u);
  EXPECT_EQ(st.accepted(), 0u);
  EXPECT_EQ(st.count(DecodeStatus::kWrongSession), 2064u);
  EXPECT_FALSE(rx.latest().has_value());
  EXPECT_FALSE(rx.peer().has_value());
  // The refusals left the window as it was: the same sequence, with the nonce, is accepted.
  MasterEncoder right(0, 0, &key, rx.session());
  const wire::MasterDatagram& d = right.encode(reading_at(0.0), 1'000'000);
  ASSERT_EQ(other.send_to(d.data(), d.size(), rx.local()), NetStatus::kOk);
  drain(rx, 0.0);
  EXPECT_EQ(st.accepted(), 1u);
  ASSERT_TRUE(rx.latest().has_value());
  EXPECT_EQ(rx.latest()->sequence, 0u);
}

TEST(TeleopAuth, TheSessionNonceIsInsideTheMac) {
  const HmacSha512_256 key(seeded_key(440));
  const std::uint64_t session = 0x0123456789ABCDEFull;
  DecoderConfig dc;
  dc.session = session;
  MasterEncoder enc(0, 7, &key, session);
  const wire::MasterDatagram good = enc.encode(reading_at(0.01), 5000);
  {
    MasterDecoder dec(dc, &key);
    MasterSample s;
    ASSERT_EQ(dec.decode(good.data(), good.size(), 0.0, s), DecodeStatus::kOk);
  }
  wire::StatusPacket sp;
  sp.header.timestamp_ns = 5000;
  sp.session = session;
  wire::StatusDatagram status{};
  wire::encode_status(sp, &key, status);
  wire::StatusPacket back;
  ASSERT_EQ(wire::parse_status(status.data(), status.size(), &key, back), DecodeStatus::kOk);
  EXPECT_EQ(back.session, session);
  // Every one of the 64 bits of the nonce, flipped, in both directions: the mac fails.
  int refused = 0;
  for (int bit = 0; bit < 64; ++bit) {
    const std::size_t byte = static_cast<std::size_t>(bit / 8);
    const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
    wire::MasterDatagram m = good;
    m[wire::offset::kMasterSession + byte] ^= mask;
    MasterDecoder dec(dc, &key);
    MasterSample s;
    EXPECT_EQ(dec.decode(m.data(), m.size(), 0.0, s), DecodeStatus::kAuthFailed) << bit;
    wire::StatusDatagram st = status;
    st[wire::offset::kStatusSession + byte] ^= mask;
    EXPECT_EQ(wire::parse_status(st.data(), st.size(), &key, back), DecodeStatus::kAuthFailed) << bit;
    refused += 1;
  }
  EXPECT_EQ(refused, 64);
  // Unsigned, the same flip passes the (zero) mac and meets the session check itself.
  MasterEncoder plain(0, 7, nullptr, session);
  wire::MasterDatagram m = plain.encode(reading_at(0.01), 5000);
  m[wire::offset::kMasterSession] ^= 1u;
  MasterDecoder dec(dc, nullptr);
  MasterSample s;
  EXPECT_EQ(dec.decode(m.data(), m.size(), 0.0, s), DecodeStatus::kWrongSession);
}

// --- Key files --------------------------------------------------------------------------------

TEST(TeleopKeyFile, ARawOrHexKeyWithMode0600Or0400IsRead) {
  TempDir dir;
  const AuthKey expected = seeded_key(5);
  std::string hex;
  for (std::uint8_t b : expected.bytes) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", b);
    hex += h;
  }
  std::string upper = hex;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const auto& [name, content, mode] :
       std::vector<std::tuple<std::string, std::string, mode_t>>{{"raw600", raw_key_text(5), 0600},
                                                                   {"raw400", raw_key_text(5), 0400},
                                                                   {"raw700", raw_key_text(5), 0700},
                                                                   {"hex", hex, 0600},
                                                                   {"hexnl", hex + "\n", 0600},
                                                                   {"HEX", upper, 0600}}) {
    AuthKey k;
    std::string msg;
    EXPECT_EQ(load_key_file(dir.file(name, content, mode), k, msg), KeyFileError::kOk) << name << ": " << msg;
    EXPECT_EQ(k.bytes, expected.bytes) << name;
  }
  // Through a symbolic link: the file it names is checked.
  const std::string target = dir.file("target", raw_key_text(5), 0600);
  const std::string link = (dir.path() / "link").string();
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  AuthKey k;
  std::string msg;
  EXPECT_EQ(load_key_file(link, k, msg), KeyFileError::kOk) << msg;
  ASSERT_EQ(::chmod(target.c_str(), 0644), 0);
  EXPECT_EQ(load_key_file(link, k, msg), KeyFileError::kTooOpen);
}

TEST(TeleopKeyFile, AnyPermissionForGroupOrOthersIsRefusedNamingTheFileAndItsMode) {
  TempDir dir;
  for (mode_t bit : {0040, 0020, 0010, 0004, 0002, 0001}) {
    const mode_t mode = 0600 | bit;
    char name[24];
    std::snprintf(name, sizeof name, "key%04o", static_cast<unsigned>(mode));
    const std::string path = dir.file(name, raw_key_text(6), mode);
    AuthKey k;
    std::string msg;
    EXPECT_EQ(load_key_file(path, k, msg), KeyFileError::kTooOpen) << name;
    char mode_text[16];
    std::snprintf(mode_text, sizeof mode_text, "%04o", static_cast<unsigned>(mode));
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::string("mode ") + mode_text), std::string::npos) << msg;
    EXPECT_NE(msg.find("chmod 600"), std::string::npos) << msg;
    EXPECT_EQ(k.bytes, AuthKey{}.bytes) << "nothing is read from a refused file";
  }
  AuthKey k;
  std::string msg;
  EXPECT_EQ(load_key_file(dir.file("world", raw_key_text(6), 0644), k, msg), KeyFileError::kTooOpen);
  EXPECT_NE(msg.find("0644"), std::string::npos);
}

TEST(TeleopKeyFile, WrongSizesBadHexMissingAndNonRegularFilesAreRefused) {
  TempDir dir;
  AuthKey k;
  std::string msg;
  for (std::size_t n : {0u, 1u, 16u, 31u, 33u, 63u, 66u, 100u, 4096u}) {
    const std::string path = dir.file("size" + std::to_string(n), std::string(n, 'a'), 0600);
    EXPECT_EQ(load_key_file(path, k, msg), KeyFileError::kWrongSize) << n;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("32 raw bytes or 64 hexadecimal digits"), std::string::npos) << msg;
  }
  // 64 characters that are not all hex digits; 65 whose last is not a newline.
  EXPECT_EQ(load_key_file(dir.file("badhex", std::string(63, 'a') + "g", 0600), k, msg), KeyFileError::kBadHex);
  EXPECT_EQ(load_key_file(dir.file("nonl", std::string(64, 'a') + " ", 0600), k, msg), KeyFileError::kWrongSize);
  const std::string missing = (dir.path() / "nope" / "master.key").string();
  EXPECT_EQ(load_key_file(missing, k, msg), KeyFileError::kMissing);
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
  EXPECT_EQ(load_key_file("", k, msg), KeyFileError::kMissing);
  const std::string sub = (dir.path() / "adir").string();
  ASSERT_EQ(::mkdir(sub.c_str(), 0700), 0);
  EXPECT_EQ(load_key_file(sub, k, msg), KeyFileError::kNotRegularFile);
  const std::string fifo = (dir.path() / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(load_key_file(fifo, k, msg), KeyFileError::kNotRegularFile);  // and did not block on open
}

TEST(TeleopKeyFile, AFileTheUserCannotReadIsRefused) {
  TempDir dir;
  if (::geteuid() != 0) {
    AuthKey k;
    std::string msg;
    const std::string path = dir.file("locked", raw_key_text(7), 0000);
    EXPECT_EQ(load_key_file(path, k, msg), KeyFileError::kUnreadable);
    EXPECT_NE(msg.find(path), std::string::npos);
    return;
  }
  // Root reads anything: check as the unprivileged user "nobody" in a child process, on root's
  // 0600 key (the exit status carries the KeyFileError).
  const std::string path = dir.file("roots.key", raw_key_text(7), 0600);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(100);
    AuthKey k;
    std::string msg;
    const KeyFileError e = load_key_file(path, k, msg);
    ::_exit(msg.find(path) != std::string::npos ? static_cast<int>(e) : 101);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), static_cast<int>(KeyFileError::kUnreadable));
}

TEST(TeleopKeyFile, CreateWritesANewRandomKeyWithMode0600AndNeverOverwrites) {
  TempDir dir;
  const mode_t old_umask = ::umask(0);  // even with a permissive umask
  const std::string a = (dir.path() / "a.key").string();
  const std::string b = (dir.path() / "b.key").string();
  std::string msg;
  EXPECT_EQ(create_key_file(a, msg), KeyFileError::kOk) << msg;
  EXPECT_EQ(create_key_file(b, msg), KeyFileError::kOk) << msg;
  ::umask(old_umask);
  struct stat st {};
  ASSERT_EQ(::stat(a.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(st.st_size, 32);
  AuthKey ka, kb;
  ASSERT_EQ(load_key_file(a, ka, msg), KeyFileError::kOk) << msg;
  ASSERT_EQ(load_key_file(b, kb, msg), KeyFileError::kOk) << msg;
  EXPECT_NE(ka.bytes, kb.bytes);
  EXPECT_EQ(create_key_file(a, msg), KeyFileError::kExists);
  AuthKey again;
  ASSERT_EQ(load_key_file(a, again, msg), KeyFileError::kOk);
  EXPECT_EQ(again.bytes, ka.bytes) << "an existing key was overwritten";
  // A symbolic link at the path is not followed (nor its target created).
  const std::string link = (dir.path() / "link.key").string();
  const std::string target = (dir.path() / "elsewhere.key").string();
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  EXPECT_NE(create_key_file(link, msg), KeyFileError::kOk);
  EXPECT_FALSE(fs::exists(target));
}

TEST(TeleopKeyFile, MakeAuthenticatorFollowsTheConfiguration) {
  TempDir dir;
  std::unique_ptr<wire::Authenticator> auth;
  std::string err;
  AuthConfig none;
  none.kind = wire::AuthKind::kNone;
  EXPECT_TRUE(make_authenticator(none, auth, err));
  EXPECT_EQ(auth, nullptr);
  AuthConfig hmac;  // the default: on
  EXPECT_EQ(hmac.kind, wire::AuthKind::kHmacSha512_256);
  EXPECT_FALSE(make_authenticator(hmac, auth, err));
  EXPECT_NE(err.find("key_file"), std::string::npos) << err;
  hmac.key_file = dir.file("open.key", raw_key_text(8), 0640);
  EXPECT_FALSE(make_authenticator(hmac, auth, err));
  EXPECT_NE(err.find(hmac.key_file), std::string::npos) << err;
  EXPECT_NE(err.find("0640"), std::string::npos) << err;
  hmac.key_file = dir.file("good.key", raw_key_text(8), 0600);
  ASSERT_TRUE(make_authenticator(hmac, auth, err)) << err;
  ASSERT_NE(auth, nullptr);
  EXPECT_EQ(auth->kind(), wire::AuthKind::kHmacSha512_256);
  // The key read is the file's: it verifies what a directly keyed authenticator signs.
  const HmacSha512_256 direct(seeded_key(8));
  std::uint8_t mac[wire::kMacSize];
  const std::uint8_t msg[4] = {1, 2, 3, 4};
  direct.sign(msg, sizeof msg, mac);
  EXPECT_TRUE(auth->verify(msg, sizeof msg, mac));
  wire::AuthKind k = wire::AuthKind::kTest;
  EXPECT_TRUE(parse_auth_kind("none", k));
  EXPECT_EQ(k, wire::AuthKind::kNone);
  EXPECT_TRUE(parse_auth_kind("hmac-sha512-256", k));
  EXPECT_EQ(k, wire::AuthKind::kHmacSha512_256);
  EXPECT_FALSE(parse_auth_kind("blake2b-256", k));
  EXPECT_FALSE(parse_auth_kind("HMAC", k));
  EXPECT_STREQ(auth_kind_name(wire::AuthKind::kHmacSha512_256), "hmac-sha512-256");
}

}  // namespace
}  // namespace laprob::teleop
