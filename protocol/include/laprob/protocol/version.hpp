#pragma once
/// @file
/// Version of the CAN message set. Bump the major version on any change of a frame's layout,
/// scaling or meaning: the major version is part of every E2E data ID (see e2e.hpp), so a host and a
/// node that disagree on it reject each other's protected frames as bad CRC instead of misreading them.

#include <cstdint>

namespace laprob::protocol {

/// Major version: changes whenever a frame layout, scaling or meaning changes (incompatible).
inline constexpr std::uint8_t kProtocolVersionMajor = 1;
/// Minor version: compatible additions (new messages, new enum values, new parameters).
inline constexpr std::uint8_t kProtocolVersionMinor = 0;

}  // namespace laprob::protocol
