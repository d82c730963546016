#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

void BitWriter::append_bits(std::uint8_t bits, unsigned n) {
  // The n bits go MSB first into the stream, at bit_pos_ (bit 7 of a byte is stream position 0).
  const auto v = static_cast<unsigned>(bits & ((1U << n) - 1U));
  const std::size_t byte = bit_pos_ / 8U;
  const unsigned used = static_cast<unsigned>(bit_pos_ % 8U);  // bits already taken in `byte`
  if (used == 0U) buf_[byte] = 0U;
  const unsigned free_bits = 8U - used;
  if (n <= free_bits) {
    buf_[byte] = static_cast<std::uint8_t>(buf_[byte] | (v << (free_bits - n)));
  } else {
    const unsigned rest = n - free_bits;  // goes to the top of the next byte
    buf_[byte] = static_cast<std::uint8_t>(buf_[byte] | (v >> rest));
    buf_[byte + 1U] = static_cast<std::uint8_t>((v << (8U - rest)) & 0xFFU);
  }
  bit_pos_ += n;
}

void BitWriter::write_unsigned(std::uint64_t value, unsigned bit_len) {
  if (overflow_ || bit_len == 0U || bit_len > 64U || bit_pos_ + bit_len > cap_bits_) {
    overflow_ = true;
    return;
  }
  // Little-endian bytes of the value; the last one carries only bit_len % 8 bits.
  unsigned remaining = bit_len;
  while (remaining > 0U) {
    const unsigned n = remaining >= 8U ? 8U : remaining;
    append_bits(static_cast<std::uint8_t>(value & 0xFFU), n);
    value >>= 8U;
    remaining -= n;
  }
}

std::uint8_t BitReader::read_bits(unsigned n) {
  const std::size_t byte = bit_pos_ / 8U;
  const unsigned used = static_cast<unsigned>(bit_pos_ % 8U);
  // Two bytes as a 16-bit window, MSB first; the second byte only if it is inside the buffer.
  unsigned window = static_cast<unsigned>(buf_[byte]) << 8U;
  if (used + n > 8U) window |= buf_[byte + 1U];
  const unsigned v = (window >> (16U - used - n)) & ((1U << n) - 1U);
  bit_pos_ += n;
  return static_cast<std::uint8_t>(v);
}

std::uint64_t BitReader::read_unsigned(unsigned bit_len) {
  if (underflow_ || bit_len == 0U || bit_len > 64U || bit_pos_ + bit_len > len_bits_) {
    underflow_ = true;
    return 0U;
  }
  std::uint64_t value = 0U;
  unsigned shift = 0U;
  unsigned remaining = bit_len;
  while (remaining > 0U) {
    const unsigned n = remaining >= 8U ? 8U : remaining;
    value |= static_cast<std::uint64_t>(read_bits(n)) << shift;
    shift += 8U;
    remaining -= n;
  }
  return value;
}

std::int64_t BitReader::read_signed(unsigned bit_len) {
  const std::uint64_t u = read_unsigned(bit_len);
  if (underflow_ || bit_len >= 64U) return static_cast<std::int64_t>(u);
  const std::uint64_t sign = std::uint64_t{1} << (bit_len - 1U);
  // Sign extension without relying on implementation-defined conversions: (u ^ s) - s.
  return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
}

}  // namespace rov::dronecan
