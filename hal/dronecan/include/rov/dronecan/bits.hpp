// DSDL (UAVCAN v0) bit packing, CRC-16/CCITT-FALSE and IEEE half-precision floats.
//
// Bit packing (hal/dronecan/PROTOCOL.md, "Bit packing"; UAVCAN v0 DSDL spec): a scalar of n bits is
// split into little-endian bytes; when n is not a multiple of 8 the last (most significant) partial
// byte is shifted left so that its n % 8 bits sit at the top of that byte; the bytes' bits are then
// appended to the stream most-significant-bit first. Equivalently: for each little-endian byte of
// the value, append its k significant bits (k = 8, or n % 8 for the last) MSB first.
// Example: int14 2000 = 0x07D0 -> bytes D0 07 -> stream 11010000 000111 -> D0 1C (2 bits left over).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::dronecan {

/// Appends DSDL scalars to a caller-provided byte buffer. Never writes past `capacity_bytes`: a
/// write that does not fit sets overflow() and writes nothing. Bytes are zeroed as they are entered,
/// so the padding bits of the last byte are 0 as the spec requires.
class BitWriter {
 public:
  BitWriter(std::uint8_t* buf, std::size_t capacity_bytes) : buf_(buf), cap_bits_(capacity_bytes * 8U) {}

  /// Appends the low `bit_len` (1..64) bits of `value`.
  void write_unsigned(std::uint64_t value, unsigned bit_len);
  /// Appends a two's-complement signed value of `bit_len` (2..64) bits (the value is not clamped:
  /// callers saturate first; bits above bit_len are dropped).
  void write_signed(std::int64_t value, unsigned bit_len) {
    write_unsigned(static_cast<std::uint64_t>(value), bit_len);
  }

  [[nodiscard]] std::size_t bit_count() const { return bit_pos_; }
  /// Whole bytes used so far (the last one possibly partial, zero-padded).
  [[nodiscard]] std::size_t byte_count() const { return (bit_pos_ + 7U) / 8U; }
  [[nodiscard]] bool overflow() const { return overflow_; }

 private:
  void append_bits(std::uint8_t bits, unsigned n);  // the low n (1..8) bits of `bits`, MSB first

  std::uint8_t* buf_;
  std::size_t cap_bits_;
  std::size_t bit_pos_ = 0;
  bool overflow_ = false;
};

/// Reads DSDL scalars from a byte buffer. A read past the end returns 0 and sets underflow().
class BitReader {
 public:
  BitReader(const std::uint8_t* buf, std::size_t len_bytes) : buf_(buf), len_bits_(len_bytes * 8U) {}

  /// Reads `bit_len` (1..64) bits as an unsigned value.
  std::uint64_t read_unsigned(unsigned bit_len);
  /// Reads `bit_len` (2..64) bits as a two's-complement value, sign-extended.
  std::int64_t read_signed(unsigned bit_len);

  [[nodiscard]] std::size_t bit_position() const { return bit_pos_; }
  [[nodiscard]] std::size_t bits_left() const { return len_bits_ - bit_pos_; }
  [[nodiscard]] bool underflow() const { return underflow_; }

 private:
  std::uint8_t read_bits(unsigned n);  // n (1..8) bits, MSB first, returned in the low bits

  const std::uint8_t* buf_;
  std::size_t len_bits_;
  std::size_t bit_pos_ = 0;
  bool underflow_ = false;
};

// ---- CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor. ----

inline constexpr std::uint16_t kCrcInitial = 0xFFFFU;

/// Continues a CRC-16/CCITT-FALSE over `len` bytes. Check value: "123456789" from 0xFFFF -> 0x29B1.
std::uint16_t crc16_add(std::uint16_t crc, const std::uint8_t* data, std::size_t len);

/// The transfer-CRC seed of a data type: the CRC (from 0xFFFF) of the 8 bytes of its 64-bit
/// data type signature, least significant byte first (PROTOCOL.md, "Transfer CRC").
std::uint16_t crc16_signature_seed(std::uint64_t data_type_signature);

// ---- IEEE 754 binary16. ----

/// float -> half, round to nearest, ties to even; |x| >= 65520 gives +-inf; +-inf stays +-inf.
/// NaN gives 0x7FFF with the sign of the input: the encoding libuavcan, libcanard, ArduPilot and the
/// dronecan Python package all emit (any pattern with exponent 31 and a nonzero mantissa is a NaN).
std::uint16_t float16_from_float(float x);

/// half -> float, exact (every half is representable); NaN payloads and the sign are kept.
float float_from_float16(std::uint16_t h);

}  // namespace rov::dronecan
