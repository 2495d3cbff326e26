#pragma once
/// @file
/// The classic CAN 2.0 frame as the protocol sees it, independent of any driver (SocketCAN, bxCAN,
/// FDCAN): the port copies its driver's frame into this struct and back.

#include <array>
#include <cstdint>

namespace laprob::protocol {

/// Largest classic-CAN payload, bytes.
inline constexpr std::uint8_t kMaxDlc = 8;

/// One classic CAN frame. Every field may hold any value: decoding is total over all of them.
struct CanFrame {
  std::uint32_t id = 0;                 ///< arbitration ID; this protocol uses 11-bit IDs only
  std::uint8_t dlc = 0;                 ///< data length code as received (0..15; only 0..8 are lengths)
  bool extended = false;                ///< 29-bit ID frame (never sent by this protocol: rejected)
  bool remote = false;                  ///< remote transmission request (never sent: rejected)
  std::array<std::uint8_t, kMaxDlc> data{};  ///< payload; bytes at index >= dlc are ignored
};

}  // namespace laprob::protocol
