// CRC-8 of the A50 serial protocol: polynomial 0x07, initial value 0x00, no reflection,
// no final XOR (check value 0xF4 for "123456789"), computed over the sentence from the
// leading 'w' up to, not including, the '*' (PROTOCOL.md, "CRC-8", [WLS]).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::dvl {

[[nodiscard]] constexpr std::uint8_t crc8_update(std::uint8_t crc, std::uint8_t byte) {
  unsigned c = static_cast<unsigned>(crc) ^ static_cast<unsigned>(byte);
  for (int bit = 0; bit < 8; ++bit) {
    c = (c & 0x80U) != 0U ? ((c << 1U) ^ 0x07U) & 0xFFU : (c << 1U) & 0xFFU;
  }
  return static_cast<std::uint8_t>(c);
}

[[nodiscard]] constexpr std::uint8_t crc8(const char* data, std::size_t n) {
  std::uint8_t c = 0U;
  for (std::size_t i = 0; i < n; ++i) {
    c = crc8_update(c, static_cast<std::uint8_t>(data[i]));
  }
  return c;
}

static_assert(crc8("123456789", 9) == 0xF4U, "CRC-8/SMBUS check value");

}  // namespace rov::dvl
