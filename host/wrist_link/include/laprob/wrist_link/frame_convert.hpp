#pragma once
/// @file Conversion between the transport's frame (`laprob::can::Frame`, struct canfd_frame) and the
/// protocol's classic frame (`laprob::protocol::CanFrame`).

#include <algorithm>
#include <cstring>
#include <optional>

#include "laprob/can/frame.hpp"
#include "laprob/protocol/can_frame.hpp"

namespace laprob::wrist_link {

/// The protocol's view of a transport frame; nullopt for CAN FD and error frames, which the protocol
/// never sends (they are counted apart, not fed to the E2E receiver). The raw DLC (len8_dlc 9..15)
/// is kept so that the receiver rejects it as a wrong DLC.
inline std::optional<protocol::CanFrame> to_protocol(const can::Frame& in) {
  if (in.is_fd() || in.is_error()) {
    return std::nullopt;
  }
  protocol::CanFrame out;
  out.extended = in.is_extended();
  out.remote = in.is_remote();
  out.id = in.arbitration_id();
  out.dlc = (in.len == can::kClassicMaxLen && in.len8_dlc > can::kClassicMaxLen) ? in.len8_dlc : in.len;
  std::memcpy(out.data.data(), in.data, std::min<std::size_t>(in.len, protocol::kMaxDlc));
  return out;
}

/// The transport frame carrying a protocol frame (classic; DLC above 8 goes into len8_dlc).
inline can::Frame to_transport(const protocol::CanFrame& in) {
  can::Frame out;
  out.id = in.extended ? ((in.id & can::kEffMask) | can::kEffFlag) : (in.id & can::kSffMask);
  if (in.remote) {
    out.id |= can::kRtrFlag;
  }
  if (in.dlc > can::kClassicMaxLen) {
    out.len = static_cast<std::uint8_t>(can::kClassicMaxLen);
    out.len8_dlc = in.dlc;
  } else {
    out.len = in.dlc;
  }
  std::memcpy(out.data, in.data.data(), protocol::kMaxDlc);
  return out;
}

}  // namespace laprob::wrist_link
