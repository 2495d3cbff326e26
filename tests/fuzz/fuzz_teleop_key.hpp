#pragma once
// The pre-shared key of fuzz_teleop_wire's authenticated mode (and of its signed seeds), and the
// session nonce of its master decoder.

#include <cstddef>
#include <cstdint>

#include "laprob/teleop/auth.hpp"

namespace laprob::fuzz {

/// The session nonce fuzz_teleop_wire's master decoder requires (and its seeds carry).
inline constexpr std::uint64_t kTeleopFuzzSession = 0x5EC0DE5E55104E01ull;

inline teleop::AuthKey teleop_test_key() {
  teleop::AuthKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(0x40 + i);
  return k;
}

}  // namespace laprob::fuzz
