#include "laprob/teleop/wire.hpp"

#include <cmath>
#include <cstring>

#include "byte_order.hpp"

namespace laprob::teleop::wire {
namespace {

void write_header(const Header& h, std::uint32_t magic, std::size_t payload_size, const Authenticator* auth,
                  std::uint8_t* out) {
  put_u32(out + offset::kMagic, magic);
  out[offset::kVersion] = kWireVersion;
  out[offset::kAuthKind] = static_cast<std::uint8_t>(auth != nullptr ? auth->kind() : AuthKind::kNone);
  put_u16(out + offset::kPayloadSize, static_cast<std::uint16_t>(payload_size));
  put_u32(out + offset::kSequence, h.sequence);
  put_u32(out + offset::kDeviceId, h.device_id);
  put_u64(out + offset::kTimestamp, h.timestamp_ns);
}

void write_mac(const Authenticator* auth, std::uint8_t* datagram, std::size_t mac_offset) {
  std::memset(datagram + mac_offset, 0, kMacSize);
  if (auth != nullptr) auth->sign(datagram, mac_offset, datagram + mac_offset);
}

void put_vector3(std::uint8_t* p, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) put_f64(p + 8 * i, v[i]);
}

void put_quaternion(std::uint8_t* p, const Eigen::Quaterniond& q) {
  put_f64(p, q.w());
  put_f64(p + 8, q.x());
  put_f64(p + 16, q.y());
  put_f64(p + 24, q.z());
}

Eigen::Vector3d get_vector3(const std::uint8_t* p) { return {get_f64(p), get_f64(p + 8), get_f64(p + 16)}; }

Eigen::Quaterniond get_quaternion(const std::uint8_t* p) {
  return Eigen::Quaterniond(get_f64(p), get_f64(p + 8), get_f64(p + 16), get_f64(p + 24));
}

bool finite(const Eigen::Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

bool finite(const Eigen::Quaterniond& q) { return finite(q.vec()) && std::isfinite(q.w()); }

/// Checks everything common to both directions: size, magic, version, payload size, authentication.
DecodeStatus check_envelope(const std::uint8_t* data, std::size_t size, std::size_t expected_size,
                            std::uint32_t magic, std::size_t payload_size, const Authenticator* auth,
                            Header& header) {
  if (data == nullptr || size != expected_size) return DecodeStatus::kWrongSize;
  if (get_u32(data + offset::kMagic) != magic) return DecodeStatus::kBadMagic;
  if (data[offset::kVersion] != kWireVersion) return DecodeStatus::kBadVersion;
  if (get_u16(data + offset::kPayloadSize) != payload_size) return DecodeStatus::kBadPayloadSize;
  const AuthKind required = auth != nullptr ? auth->kind() : AuthKind::kNone;
  if (data[offset::kAuthKind] != static_cast<std::uint8_t>(required)) return DecodeStatus::kAuthKindMismatch;
  const std::size_t mac_offset = kHeaderSize + payload_size;
  if (auth != nullptr) {
    if (!auth->verify(data, mac_offset, data + mac_offset)) return DecodeStatus::kAuthFailed;
  } else {
    std::uint8_t any = 0;
    for (std::size_t i = 0; i < kMacSize; ++i) any = static_cast<std::uint8_t>(any | data[mac_offset + i]);
    if (any != 0) return DecodeStatus::kAuthFailed;
  }
  header.auth_kind = required;
  header.sequence = get_u32(data + offset::kSequence);
  header.device_id = get_u32(data + offset::kDeviceId);
  header.timestamp_ns = get_u64(data + offset::kTimestamp);
  return DecodeStatus::kOk;
}

}  // namespace

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kWrongSize: return "wrong size";
    case DecodeStatus::kBadMagic: return "bad magic";
    case DecodeStatus::kBadVersion: return "bad version";
    case DecodeStatus::kBadPayloadSize: return "bad payload size";
    case DecodeStatus::kAuthKindMismatch: return "auth kind mismatch";
    case DecodeStatus::kAuthFailed: return "auth failed";
    case DecodeStatus::kWrongDevice: return "wrong device";
    case DecodeStatus::kNonFinite: return "non-finite value";
    case DecodeStatus::kNotUnitQuaternion: return "not a unit quaternion";
    case DecodeStatus::kPositionOutOfRange: return "position out of range";
    case DecodeStatus::kGripperOutOfRange: return "gripper out of range";
    case DecodeStatus::kUnknownButtons: return "unknown buttons";
    case DecodeStatus::kReservedNonZero: return "reserved field not zero";
    case DecodeStatus::kBadEnum: return "bad enum value";
    case DecodeStatus::kReplayed: return "replayed";
    case DecodeStatus::kOutOfOrder: return "out of order";
    case DecodeStatus::kOutOfWindow: return "out of window";
    case DecodeStatus::kSequenceJump: return "sequence jump";
    case DecodeStatus::kTimestampBackwards: return "timestamp backwards";
    case DecodeStatus::kWrongSource: return "wrong source";
    case DecodeStatus::kWrongSession: return "wrong session";
  }
  return "unknown";
}

void encode_master(const MasterPacket& packet, const Authenticator* auth, MasterDatagram& out) {
  std::uint8_t* d = out.data();
  write_header(packet.header, kMasterMagic, kMasterPayloadSize, auth, d);
  const MasterReading& r = packet.reading;
  put_vector3(d + offset::kMasterPosition, r.p_master_handle_m);
  put_quaternion(d + offset::kMasterOrientation, r.q_master_handle);
  put_f64(d + offset::kMasterGripper, r.gripper_rad);
  put_u32(d + offset::kMasterButtons, r.buttons);
  put_u32(d + offset::kMasterReserved, 0);
  put_u64(d + offset::kMasterSession, packet.session);
  write_mac(auth, d, offset::kMasterMac);
}

void encode_status(const StatusPacket& packet, const Authenticator* auth, StatusDatagram& out) {
  std::uint8_t* d = out.data();
  write_header(packet.header, kStatusMagic, kStatusPayloadSize, auth, d);
  d[offset::kStatusState] = packet.state;
  d[offset::kStatusFollowing] = packet.following ? 1 : 0;
  put_u16(d + offset::kStatusReserved16, 0);
  put_u32(d + offset::kStatusReasons, packet.reasons);
  put_u32(d + offset::kStatusEchoSequence, packet.echo_sequence);
  put_u32(d + offset::kStatusReserved32, 0);
  put_f64(d + offset::kStatusMisalignment, packet.misalignment_rad);
  put_vector3(d + offset::kStatusMisalignmentRotvec, packet.misalignment_rotvec_master_rad);
  put_vector3(d + offset::kStatusToolPosition, packet.p_trocar_tool_m);
  put_quaternion(d + offset::kStatusToolOrientation, packet.q_trocar_tool);
  put_u64(d + offset::kStatusSession, packet.session);
  write_mac(auth, d, offset::kStatusMac);
}

DecodeStatus parse_master(const std::uint8_t* data, std::size_t size, const Authenticator* auth,
                          const ValueLimits& limits, MasterPacket& out) {
  const DecodeStatus envelope =
      check_envelope(data, size, kMasterDatagramSize, kMasterMagic, kMasterPayloadSize, auth, out.header);
  if (envelope != DecodeStatus::kOk) return envelope;

  MasterReading& r = out.reading;
  r.p_master_handle_m = get_vector3(data + offset::kMasterPosition);
  r.q_master_handle = get_quaternion(data + offset::kMasterOrientation);
  r.gripper_rad = get_f64(data + offset::kMasterGripper);
  r.buttons = get_u32(data + offset::kMasterButtons);
  if (!finite(r.p_master_handle_m) || !finite(r.q_master_handle) || !std::isfinite(r.gripper_rad)) {
    return DecodeStatus::kNonFinite;
  }
  // Compare the norm itself, not its square: the tolerance is stated on |q|.
  const double norm = r.q_master_handle.norm();
  if (!(std::abs(norm - 1.0) <= limits.quaternion_norm_tolerance)) return DecodeStatus::kNotUnitQuaternion;
  r.q_master_handle.coeffs() /= norm;
  if (!(r.p_master_handle_m.cwiseAbs().maxCoeff() <= limits.max_abs_position_m)) {
    return DecodeStatus::kPositionOutOfRange;
  }
  if (!(r.gripper_rad >= limits.gripper_min_rad && r.gripper_rad <= limits.gripper_max_rad)) {
    return DecodeStatus::kGripperOutOfRange;
  }
  if ((r.buttons & ~buttons::kKnownMask) != 0) return DecodeStatus::kUnknownButtons;
  if (get_u32(data + offset::kMasterReserved) != 0) return DecodeStatus::kReservedNonZero;
  out.session = get_u64(data + offset::kMasterSession);  // checked by the receiver (MasterDecoder)
  return DecodeStatus::kOk;
}

DecodeStatus parse_status(const std::uint8_t* data, std::size_t size, const Authenticator* auth,
                          StatusPacket& out) {
  const DecodeStatus envelope =
      check_envelope(data, size, kStatusDatagramSize, kStatusMagic, kStatusPayloadSize, auth, out.header);
  if (envelope != DecodeStatus::kOk) return envelope;
  if (get_u16(data + offset::kStatusReserved16) != 0 || get_u32(data + offset::kStatusReserved32) != 0) {
    return DecodeStatus::kReservedNonZero;
  }
  out.state = data[offset::kStatusState];
  const std::uint8_t following = data[offset::kStatusFollowing];
  out.reasons = get_u32(data + offset::kStatusReasons);
  if (out.state >= kTeleopStateCount || following > 1 || (out.reasons & ~kReasonKnownMask) != 0) {
    return DecodeStatus::kBadEnum;
  }
  out.following = following == 1;
  out.echo_sequence = get_u32(data + offset::kStatusEchoSequence);
  out.misalignment_rad = get_f64(data + offset::kStatusMisalignment);
  out.misalignment_rotvec_master_rad = get_vector3(data + offset::kStatusMisalignmentRotvec);
  out.p_trocar_tool_m = get_vector3(data + offset::kStatusToolPosition);
  out.q_trocar_tool = get_quaternion(data + offset::kStatusToolOrientation);
  out.session = get_u64(data + offset::kStatusSession);
  if (!std::isfinite(out.misalignment_rad) || !finite(out.misalignment_rotvec_master_rad) ||
      !finite(out.p_trocar_tool_m) || !finite(out.q_trocar_tool)) {
    return DecodeStatus::kNonFinite;
  }
  const double norm = out.q_trocar_tool.norm();
  if (!(std::abs(norm - 1.0) <= 1e-3)) return DecodeStatus::kNotUnitQuaternion;
  out.q_trocar_tool.coeffs() /= norm;
  return DecodeStatus::kOk;
}

}  // namespace laprob::teleop::wire
