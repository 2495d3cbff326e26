#pragma once
/// @file
/// Every laprob LCM type (the C++ classes lcm-gen makes from host/telemetry/lcmtypes/*.lcm), their
/// field visitors (lcmt_fields.hpp) and a look-up by fingerprint.

#include <cstdint>

#include "laprob/telemetry/lcmt_fields.hpp"

namespace laprob::telemetry {

/// Name of the laprob type with this fingerprint (the first 8 bytes of an encoded message, as
/// getHash() returns it), or nullptr when it is not a laprob type.
const char* laprob_type_name(std::int64_t fingerprint) noexcept;

/// Fingerprint from the first 8 bytes of an encoded message (big-endian); 0 when len < 8.
std::int64_t fingerprint_of(const void* data, std::size_t len) noexcept;

}  // namespace laprob::telemetry
