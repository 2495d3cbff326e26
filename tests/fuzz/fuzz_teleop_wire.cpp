// Fuzz harness: the teleoperation datagrams (host/teleop wire.hpp parse_master / parse_status,
// decoder.hpp MasterDecoder / StatusDecoder with the replay window and the session nonce), without
// and with HMAC-SHA-512-256 authentication (auth.hpp, a fixed test key). The master decoder requires
// the session nonce kFuzzSession (fuzz_teleop_key.hpp), as a receiver in its session does.
//
// Input: u8 mode (bit 0: authenticated link), then records until the input ends:
//   u8 flags: bit 0 status datagram (else master), bit 1 offer it twice, bit 2 sign it with the
//             link's key first (so the fuzzer reaches the checks behind the mac), bits 3..7 unused
//   u16 size, then that many bytes
//
// Invariants:
//   - parse_master kOk: the reading is finite, inside the value limits, a unit quaternion (the
//     parser normalises one within tolerance), only known buttons; the mac is the real one (with a
//     key: nothing unsigned or altered is accepted) or all zero (without); encode_master(parsed)
//     rebuilds the datagram byte for byte but for the normalised orientation, and parses again to
//     the same packet;
//   - parse_status kOk: the same for status datagrams;
//   - the decoders count every datagram once; a datagram refused by the stateless checks leaves
//     the replay window as it was, and so does one refused as wrong session; the same datagram
//     offered twice is never accepted twice; an accepted sample is finite, its sequence is the
//     datagram's and it carries the session nonce.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numeric>
#include <vector>

#include "fuzz_support.hpp"
#include "fuzz_teleop_key.hpp"
#include "laprob/teleop/auth.hpp"
#include "laprob/teleop/decoder.hpp"
#include "laprob/teleop/wire.hpp"

namespace {

namespace tw = laprob::teleop::wire;
namespace tp = laprob::teleop;
namespace fz = laprob::fuzz;

constexpr const char* kName = "fuzz_teleop_wire";
#define CHECK(cond) LAPROB_FUZZ_CHECK(kName, cond)

bool stateless(tw::DecodeStatus s) {
  return s != tw::DecodeStatus::kOk && static_cast<int>(s) <= static_cast<int>(tw::DecodeStatus::kBadEnum);
}

bool same_window(const tp::SequenceWindowState& a, const tp::SequenceWindowState& b) {
  return a.have_newest == b.have_newest && a.newest == b.newest && a.seen_bits == b.seen_bits &&
         a.newest_timestamp_ns == b.newest_timestamp_ns && a.jump_candidate == b.jump_candidate;
}

std::uint64_t total(const tp::DecoderState& s) { return std::accumulate(s.counts.begin(), s.counts.end(), std::uint64_t{0}); }

/// Equal except the orientation field at `q_offset` (the parser normalises the quaternion) and
/// the mac that covers it.
bool same_except_orientation(const std::vector<std::uint8_t>& d, const std::uint8_t* again, std::size_t q_offset) {
  const std::size_t body = d.size() - tw::kMacSize;
  return std::memcmp(d.data(), again, q_offset) == 0 &&
         std::memcmp(d.data() + q_offset + 32, again + q_offset + 32, body - q_offset - 32) == 0;
}

void check_master(const std::vector<std::uint8_t>& d, const tw::Authenticator* auth, const tw::ValueLimits& limits) {
  tw::MasterPacket pkt;
  if (tw::parse_master(d.data(), d.size(), auth, limits, pkt) != tw::DecodeStatus::kOk) return;
  const tp::MasterReading& m = pkt.reading;
  CHECK(m.p_master_handle_m.allFinite() && m.q_master_handle.coeffs().allFinite() && std::isfinite(m.gripper_rad));
  CHECK(m.p_master_handle_m.cwiseAbs().maxCoeff() <= limits.max_abs_position_m);
  CHECK(std::fabs(m.q_master_handle.norm() - 1.0) <= 1e-12);  // normalised
  CHECK(m.gripper_rad >= limits.gripper_min_rad && m.gripper_rad <= limits.gripper_max_rad);
  CHECK((m.buttons & ~tp::buttons::kKnownMask) == 0);
  // The mac is the real one (with a key) or all zero (without).
  const std::size_t body = d.size() - tw::kMacSize;
  if (auth != nullptr) {
    CHECK(auth->verify(d.data(), body, d.data() + body));
  } else {
    for (std::size_t i = body; i < d.size(); ++i) CHECK(d[i] == 0);
  }
  // encode(parse(x)) is x but for the normalised orientation, and parses to the same packet.
  tw::MasterDatagram again;
  tw::encode_master(pkt, auth, again);
  CHECK(d.size() == again.size() && same_except_orientation(d, again.data(), tw::offset::kMasterOrientation));
  tw::MasterPacket pkt2;
  CHECK(tw::parse_master(again.data(), again.size(), auth, limits, pkt2) == tw::DecodeStatus::kOk);
  CHECK(pkt2.reading.p_master_handle_m == m.p_master_handle_m && pkt2.reading.gripper_rad == m.gripper_rad &&
        pkt2.reading.buttons == m.buttons && pkt2.header.sequence == pkt.header.sequence &&
        pkt2.header.timestamp_ns == pkt.header.timestamp_ns && pkt2.header.device_id == pkt.header.device_id &&
        pkt2.session == pkt.session);
  CHECK((pkt2.reading.q_master_handle.coeffs() - m.q_master_handle.coeffs()).cwiseAbs().maxCoeff() <= 1e-15);
}

void check_status(const std::vector<std::uint8_t>& d, const tw::Authenticator* auth) {
  tw::StatusPacket pkt;
  if (tw::parse_status(d.data(), d.size(), auth, pkt) != tw::DecodeStatus::kOk) return;
  const std::size_t body = d.size() - tw::kMacSize;
  if (auth != nullptr) CHECK(auth->verify(d.data(), body, d.data() + body));
  CHECK(std::fabs(pkt.q_trocar_tool.norm() - 1.0) <= 1e-12 && std::isfinite(pkt.misalignment_rad));
  tw::StatusDatagram again;
  tw::encode_status(pkt, auth, again);
  CHECK(d.size() == again.size() && same_except_orientation(d, again.data(), tw::offset::kStatusToolOrientation));
  tw::StatusPacket pkt2;
  CHECK(tw::parse_status(again.data(), again.size(), auth, pkt2) == tw::DecodeStatus::kOk);
  CHECK(pkt2.state == pkt.state && pkt2.following == pkt.following && pkt2.reasons == pkt.reasons &&
        pkt2.echo_sequence == pkt.echo_sequence && pkt2.session == pkt.session);
}

void sign_in_place(std::vector<std::uint8_t>& d, const tw::Authenticator& auth) {
  if (d.size() != tw::kMasterDatagramSize && d.size() != tw::kStatusDatagramSize) return;
  const std::size_t body = d.size() - tw::kMacSize;
  d[tw::offset::kAuthKind] = static_cast<std::uint8_t>(auth.kind());
  auth.sign(d.data(), body, d.data() + body);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tp::HmacSha512_256 hmac(fz::teleop_test_key());
  fz::Reader r(data, size);
  const bool authenticated = (r.u8() & 1u) != 0;
  const tw::Authenticator* auth = authenticated ? &hmac : nullptr;
  tp::DecoderConfig config;
  config.session = fz::kTeleopFuzzSession;
  tp::MasterDecoder master(config, auth);
  tp::StatusDecoder status(config.window, auth);
  double t_s = 0.0;

  while (!r.empty()) {
    const std::uint8_t flags = r.u8();
    const std::uint16_t n = r.u16();
    std::size_t got = 0;
    const std::uint8_t* p = r.take(n, got);
    std::vector<std::uint8_t> d(p, p + got);
    if ((flags & 0x04) != 0) sign_in_place(d, hmac);
    const int offers = (flags & 0x02) != 0 ? 2 : 1;
    t_s += 1e-3;

    if ((flags & 0x01) == 0) {
      check_master(d, auth, config.limits);
      bool accepted = false;
      for (int k = 0; k < offers; ++k) {
        const tp::DecoderState before = master.state();
        tp::MasterSample sample;
        const tw::DecodeStatus st = master.decode(d.data(), d.size(), t_s, sample);
        const tp::DecoderState& after = master.state();
        CHECK(after.received == before.received + 1 && total(after) == total(before) + 1);
        CHECK(after.count(st) == before.count(st) + 1);
        if (stateless(st) || st == tw::DecodeStatus::kWrongSession) CHECK(same_window(after.window, before.window));
        if (st == tw::DecodeStatus::kOk) {
          CHECK(!accepted);  // a second copy is never accepted
          std::uint64_t session = 0;
          std::memcpy(&session, d.data() + tw::offset::kMasterSession, sizeof session);  // little-endian host
          CHECK(session == fz::kTeleopFuzzSession);
          accepted = true;
          CHECK(sample.reading.p_master_handle_m.allFinite() && std::isfinite(sample.reading.gripper_rad));
          std::uint32_t seq = 0;
          std::memcpy(&seq, d.data() + tw::offset::kSequence, sizeof seq);  // little-endian host
          CHECK(sample.sequence == seq && after.window.have_newest && after.window.newest == seq);
        }
      }
    } else {
      check_status(d, auth);
      bool accepted = false;
      for (int k = 0; k < offers; ++k) {
        const tp::DecoderState before = status.state();
        tw::StatusPacket pkt;
        const tw::DecodeStatus st = status.decode(d.data(), d.size(), pkt);
        const tp::DecoderState& after = status.state();
        CHECK(after.received == before.received + 1 && total(after) == total(before) + 1);
        if (stateless(st)) CHECK(same_window(after.window, before.window));
        if (st == tw::DecodeStatus::kOk) {
          CHECK(!accepted);
          accepted = true;
        }
      }
    }
  }
  return 0;
}
