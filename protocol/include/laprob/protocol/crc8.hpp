#pragma once
/// @file
/// CRC-8 SAE J1850 as AUTOSAR specifies it for E2E profile 1 (Crc_CalculateCRC8): polynomial 0x1D,
/// initial value 0xFF, final XOR 0xFF, no reflection. Check value: CRC of "123456789" = 0x4B.

#include <array>
#include <cstddef>
#include <cstdint>

namespace laprob::protocol {

/// Generator polynomial x^8 + x^4 + x^3 + x^2 + 1 (normal form, x^8 implied).
inline constexpr std::uint8_t kCrc8J1850Polynomial = 0x1D;
/// Register value before the first byte.
inline constexpr std::uint8_t kCrc8J1850Init = 0xFF;
/// XOR applied to the register after the last byte.
inline constexpr std::uint8_t kCrc8J1850XorOut = 0xFF;

namespace detail {

constexpr std::array<std::uint8_t, 256> make_crc8_j1850_table() noexcept {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    unsigned r = i;
    for (int b = 0; b < 8; ++b) {
      r = (r & 0x80u) != 0 ? ((r << 1) ^ kCrc8J1850Polynomial) : (r << 1);
    }
    t[i] = static_cast<std::uint8_t>(r & 0xFFu);
  }
  return t;
}

/// 256-byte lookup table (in flash on the firmware).
inline constexpr std::array<std::uint8_t, 256> kCrc8J1850Table = make_crc8_j1850_table();

}  // namespace detail

/// Feeds `n` bytes into a running CRC register (no initial value or final XOR applied here).
constexpr std::uint8_t crc8_j1850_update(std::uint8_t reg, const std::uint8_t* data,
                                         std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    reg = detail::kCrc8J1850Table[static_cast<std::uint8_t>(reg ^ data[i])];
  }
  return reg;
}

/// CRC-8 SAE J1850 of `n` bytes (init 0xFF, final XOR 0xFF).
constexpr std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t n) noexcept {
  return static_cast<std::uint8_t>(crc8_j1850_update(kCrc8J1850Init, data, n) ^ kCrc8J1850XorOut);
}

namespace detail {
constexpr std::uint8_t kCrc8CheckInput[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
}  // namespace detail

static_assert(crc8_j1850(detail::kCrc8CheckInput, 9) == 0x4B, "AUTOSAR CRC-8 J1850 check value");

}  // namespace laprob::protocol
