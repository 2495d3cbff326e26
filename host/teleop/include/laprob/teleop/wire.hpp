#pragma once
/// @file
/// The teleop datagrams: master input (console -> daemon) and teleop status (daemon -> console).
///
/// Fixed size, little-endian, versioned. Every datagram is `header | payload | mac`:
///
/// | offset | size | field          | type    | meaning                                             |
/// |--------|------|----------------|---------|-----------------------------------------------------|
/// | 0      | 4    | magic          | u32     | kMasterMagic ("LPMI") or kStatusMagic ("LPTS")       |
/// | 4      | 1    | version        | u8      | kWireVersion (2)                                    |
/// | 5      | 1    | auth_kind      | u8      | AuthKind: 0 none (mac all zero), 1 HMAC-SHA-512-256 |
/// | 6      | 2    | payload_size   | u16     | kMasterPayloadSize (80) / kStatusPayloadSize (112)  |
/// | 8      | 4    | sequence       | u32     | +1 per datagram of this sender (wraps)              |
/// | 12     | 4    | device_id      | u32     | which master (left/right hand); 0 if only one       |
/// | 16     | 8    | timestamp_ns   | u64     | sender's monotonic clock at sampling                |
/// | 24     | n    | payload        |         | below                                               |
/// | 24 + n | 32   | mac            | u8[32]  | over bytes [0, 24 + n); zero when auth_kind = 0     |
///
/// Master payload (n = 80, datagram 136 bytes), frame {M} of the device:
///
/// | offset | size | field            | type      |                                          |
/// |--------|------|------------------|-----------|------------------------------------------|
/// | 24     | 24   | position         | f64[3]    | handle position in {M}, m                |
/// | 48     | 32   | orientation      | f64[4]    | handle orientation, unit quaternion w,x,y,z |
/// | 80     | 8    | gripper          | f64       | gripper angle, rad                       |
/// | 88     | 4    | buttons          | u32       | `buttons::` bitmask; undefined bits zero |
/// | 92     | 4    | reserved         | u32       | zero                                     |
/// | 96     | 8    | session          | u64       | the receiver's session nonce, as learnt from its status; 0: none yet |
///
/// Status payload (n = 112, datagram 168 bytes), sent back to the console so the operator (or the
/// scripted operator) can align: state, reasons, the misalignment, the tool pose.
///
/// | offset | size | field            | type      |                                          |
/// |--------|------|------------------|-----------|------------------------------------------|
/// | 24     | 1    | state            | u8        | TeleopState                              |
/// | 25     | 1    | following        | u8        | 0 / 1                                    |
/// | 26     | 2    | reserved         | u16       | zero                                     |
/// | 28     | 4    | reasons          | u32       | ReasonSet bits                           |
/// | 32     | 4    | echo_sequence    | u32       | last accepted master sequence            |
/// | 36     | 4    | reserved         | u32       | zero                                     |
/// | 40     | 8    | misalignment     | f64       | rad                                      |
/// | 48     | 24   | misalignment_rotvec | f64[3] | rotation to apply to the handle, in {M}, rad |
/// | 72     | 24   | tool position    | f64[3]    | trocar frame, m                          |
/// | 96     | 32   | tool orientation | f64[4]    | trocar frame, unit quaternion w,x,y,z    |
/// | 128    | 8    | session          | u64       | the daemon's session nonce (random per start, never 0) |
///
/// Authentication is a seam (`Authenticator`); auth.hpp implements HMAC-SHA-512-256 (libsodium
/// crypto_auth) over bytes [0, 24 + n), the header included. The mac is the last 32 bytes; a 16-byte
/// tag would use the first 16 and leave the rest zero.
///
/// Session: the receiver (laprobd's MasterReceiver) draws a random 64-bit nonce when it starts and
/// sends it in every status datagram; the console copies the nonce of the last verified status into
/// every master datagram (inside the mac). The receiver accepts only its current nonce, so a datagram
/// recorded in an earlier session (another nonce) is refused as kWrongSession even by a fresh window.

#include <array>
#include <cstddef>
#include <cstdint>

#include "laprob/teleop/master_reading.hpp"
#include "laprob/teleop/teleop_state.hpp"

namespace laprob::teleop::wire {

inline constexpr std::uint32_t kMasterMagic = 0x494D504Cu;  ///< bytes "LPMI" on the wire
inline constexpr std::uint32_t kStatusMagic = 0x5354504Cu;  ///< bytes "LPTS" on the wire
inline constexpr std::uint8_t kWireVersion = 2;             ///< bumped on any layout change (2: session nonce)
inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kMacSize = 32;
inline constexpr std::size_t kMasterPayloadSize = 80;
inline constexpr std::size_t kStatusPayloadSize = 112;
inline constexpr std::size_t kMasterDatagramSize = kHeaderSize + kMasterPayloadSize + kMacSize;  // 136
inline constexpr std::size_t kStatusDatagramSize = kHeaderSize + kStatusPayloadSize + kMacSize;  // 168
/// The largest datagram of this protocol: a receive buffer one byte larger detects oversize.
inline constexpr std::size_t kMaxDatagramSize = kStatusDatagramSize;

/// Field offsets (bytes from the start of the datagram).
namespace offset {
inline constexpr std::size_t kMagic = 0;
inline constexpr std::size_t kVersion = 4;
inline constexpr std::size_t kAuthKind = 5;
inline constexpr std::size_t kPayloadSize = 6;
inline constexpr std::size_t kSequence = 8;
inline constexpr std::size_t kDeviceId = 12;
inline constexpr std::size_t kTimestamp = 16;
inline constexpr std::size_t kMasterPosition = 24;
inline constexpr std::size_t kMasterOrientation = 48;
inline constexpr std::size_t kMasterGripper = 80;
inline constexpr std::size_t kMasterButtons = 88;
inline constexpr std::size_t kMasterReserved = 92;
inline constexpr std::size_t kMasterSession = 96;
inline constexpr std::size_t kMasterMac = 104;
inline constexpr std::size_t kStatusState = 24;
inline constexpr std::size_t kStatusFollowing = 25;
inline constexpr std::size_t kStatusReserved16 = 26;
inline constexpr std::size_t kStatusReasons = 28;
inline constexpr std::size_t kStatusEchoSequence = 32;
inline constexpr std::size_t kStatusReserved32 = 36;
inline constexpr std::size_t kStatusMisalignment = 40;
inline constexpr std::size_t kStatusMisalignmentRotvec = 48;
inline constexpr std::size_t kStatusToolPosition = 72;
inline constexpr std::size_t kStatusToolOrientation = 96;
inline constexpr std::size_t kStatusSession = 128;
inline constexpr std::size_t kStatusMac = 136;
}  // namespace offset
static_assert(offset::kMasterMac == kHeaderSize + kMasterPayloadSize, "master layout");
static_assert(offset::kStatusMac == kHeaderSize + kStatusPayloadSize, "status layout");

/// How the mac is computed. kNone and kHmacSha512_256 exist (auth.hpp); the others are reserved.
enum class AuthKind : std::uint8_t {
  kNone = 0,            ///< mac bytes all zero
  kHmacSha512_256 = 1,  ///< libsodium crypto_auth_hmacsha512256 (32-byte tag), teleop::HmacSha512_256
  kBlake2b256 = 2,      ///< reserved: libsodium crypto_generichash keyed (32-byte tag)
  kTest = 255,          ///< reserved for tests of the seam
};

/// The seam for message authentication: signs and verifies the bytes before the mac.
class Authenticator {
 public:
  virtual ~Authenticator() = default;
  /// The kind written to the header and required of received datagrams.
  virtual AuthKind kind() const = 0;
  /// Writes the kMacSize-byte mac of message[0, size).
  virtual void sign(const std::uint8_t* message, std::size_t size, std::uint8_t* mac) const = 0;
  /// True when `mac` (kMacSize bytes) authenticates message[0, size). Must be constant-time.
  virtual bool verify(const std::uint8_t* message, std::size_t size, const std::uint8_t* mac) const = 0;
};

/// Why a datagram was not accepted. Numbered; each is counted by the decoder.
enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kWrongSize = 1,            ///< not kMasterDatagramSize / kStatusDatagramSize bytes
  kBadMagic = 2,             ///< not this protocol (or the other direction's datagram)
  kBadVersion = 3,           ///< another wire version
  kBadPayloadSize = 4,       ///< header's payload_size disagrees with the layout
  kAuthKindMismatch = 5,     ///< auth_kind is not what the receiver requires
  kAuthFailed = 6,           ///< mac does not verify (kNone: mac not all zero)
  kWrongDevice = 7,          ///< DecoderConfig::device_id
  kNonFinite = 8,            ///< NaN or infinity in a field
  kNotUnitQuaternion = 9,    ///< ValueLimits::quaternion_norm_tolerance
  kPositionOutOfRange = 10,  ///< ValueLimits::max_abs_position_m
  kGripperOutOfRange = 11,   ///< ValueLimits::gripper_min_rad / gripper_max_rad
  kUnknownButtons = 12,      ///< a bit outside buttons::kKnownMask
  kReservedNonZero = 13,     ///< a reserved field is not zero
  kBadEnum = 14,             ///< status: state or following out of range
  kReplayed = 15,            ///< sequence already accepted (or seen) within the window
  kOutOfOrder = 16,          ///< older than the newest accepted, inside the window: stale for control
  kOutOfWindow = 17,         ///< older than the replay window
  kSequenceJump = 18,        ///< forward jump above DecoderConfig::max_forward_jump (resyncs on the next)
  kTimestampBackwards = 19,  ///< newer sequence with an older timestamp
  kWrongSource = 20,         ///< receiver: source address is not the configured peer
  kWrongSession = 21,        ///< authentic, but not the receiver's current session nonce (stale or none yet)
};
inline constexpr std::size_t kDecodeStatusCount = 22;

/// The session nonce of no session: a console that has not yet verified a status sends it.
inline constexpr std::uint64_t kNoSession = 0;

/// A short, stable name of a decode status.
const char* to_string(DecodeStatus s);

/// Plausibility limits of a master reading.
struct ValueLimits {
  double max_abs_position_m = 1.0;          ///< any axis; an Omega-class workspace is ~0.08 m
  double quaternion_norm_tolerance = 1e-3;  ///< | |q| - 1 | above this is refused
  double gripper_min_rad = -0.1;            ///< gripper angle range
  double gripper_max_rad = 1.6;
};

/// The header fields that are not constant.
struct Header {
  AuthKind auth_kind = AuthKind::kNone;
  std::uint32_t sequence = 0;
  std::uint32_t device_id = 0;
  std::uint64_t timestamp_ns = 0;
};

/// One master datagram, decoded.
struct MasterPacket {
  Header header;
  MasterReading reading;
  std::uint64_t session = kNoSession;  ///< the receiver's session nonce the sender believes current
};

/// The teleop status sent back to the console.
struct StatusPacket {
  Header header;
  std::uint8_t state = 0;          ///< TeleopState (pipeline.hpp) as its number
  bool following = false;
  std::uint32_t reasons = 0;       ///< ReasonSet bits
  std::uint32_t echo_sequence = 0; ///< last accepted master sequence
  double misalignment_rad = 0.0;
  Eigen::Vector3d misalignment_rotvec_master_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_trocar_tool_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_trocar_tool = Eigen::Quaterniond::Identity();
  std::uint64_t session = kNoSession;  ///< the daemon's session nonce (master datagrams must carry it)
};

using MasterDatagram = std::array<std::uint8_t, kMasterDatagramSize>;
using StatusDatagram = std::array<std::uint8_t, kStatusDatagramSize>;

/// Encodes a master datagram. `auth` signs it (nullptr: auth_kind none, zero mac); the header's
/// auth_kind is taken from `auth`. Values are written as given (the encoder does not validate).
void encode_master(const MasterPacket& packet, const Authenticator* auth, MasterDatagram& out);

/// Encodes a status datagram, as encode_master.
void encode_status(const StatusPacket& packet, const Authenticator* auth, StatusDatagram& out);

/// Parses and validates one master datagram: size, magic, version, payload size, authentication,
/// values. Stateless (no sequence checks: see Decoder). On failure `out` is unspecified.
DecodeStatus parse_master(const std::uint8_t* data, std::size_t size, const Authenticator* auth,
                          const ValueLimits& limits, MasterPacket& out);

/// Parses and validates one status datagram, as parse_master.
DecodeStatus parse_status(const std::uint8_t* data, std::size_t size, const Authenticator* auth,
                          StatusPacket& out);

}  // namespace laprob::teleop::wire
