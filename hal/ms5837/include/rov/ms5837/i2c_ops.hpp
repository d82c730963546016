// The three bus operations the MS5837 needs, as an abstract interface with errors as values.
//
// Each maps onto one Linux i2c-dev call (hal/linux_i2c implements both):
//   operation               SMBus ioctl(I2C_SMBUS)                      plain ioctl(I2C_RDWR)
//   write_byte(cmd)         I2C_SMBUS_WRITE, I2C_SMBUS_BYTE, command=cmd  1 msg: write [cmd]
//                           ("send byte": only the command byte)
//   read_word(cmd, w)       I2C_SMBUS_READ, I2C_SMBUS_WORD_DATA            2 msgs: write [cmd],
//                           (SMBus words are little-endian: the            read 2 bytes (repeated
//                           first byte on the wire is data.word's low      start); w = b0 << 8 | b1
//                           byte, so w = swap(data.word))
//   read_block(cmd, b, 3)   I2C_SMBUS_READ, I2C_SMBUS_I2C_BLOCK_DATA,      2 msgs: write [cmd],
//                           data.block[0] = 3 in, bytes in block[1..3]     read 3 bytes
// The MS5837 answers a PROM word and an ADC result MSB first ([DS] p.9-11, DATASHEET.md), so read_word
// returns the 16-bit value big-endian-decoded and read_block the bytes in wire order. The
// datasheet draws the command and the read as two transactions with a stop between them;
// the combined (repeated-start) form above is what ms5837-python (SMBus read_word_data /
// read_i2c_block_data) and ArduPilot (transfer(&cmd, 1, buf, n)) use [MSPY], [BARO].
//
// Implementations must not block for longer than one I2C transaction and must not allocate.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::ms5837 {

/// Outcome of one bus operation. Kinds are distinct so that each can be counted.
enum class BusError : std::uint8_t {
  kOk = 0,
  kNack,         ///< no acknowledge (Linux: ENXIO, EREMOTEIO)
  kTimeout,      ///< the adapter timed out (ETIMEDOUT)
  kBusBusy,      ///< arbitration lost / bus busy (EAGAIN, EBUSY)
  kShortRead,    ///< fewer bytes than asked (I2C block length mismatch, RDWR count)
  kIo,           ///< any other transfer error (EIO, EPROTO, ...)
  kNotOpen,      ///< the bus device is closed (being reopened by the backend)
  kUnsupported,  ///< the adapter cannot do this operation (EOPNOTSUPP, missing I2C_FUNCS bit)
};
inline constexpr std::size_t kBusErrorKinds = 8;

/// Short name of a bus error (for counters and log lines).
[[nodiscard]] constexpr const char* bus_error_name(BusError e) {
  switch (e) {
    case BusError::kOk:
      return "ok";
    case BusError::kNack:
      return "nack";
    case BusError::kTimeout:
      return "timeout";
    case BusError::kBusBusy:
      return "bus_busy";
    case BusError::kShortRead:
      return "short_read";
    case BusError::kIo:
      return "io";
    case BusError::kNotOpen:
      return "not_open";
    case BusError::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

class I2cOps {
 public:
  virtual ~I2cOps() = default;
  /// Sends the single command byte (reset, start a conversion).
  virtual BusError write_byte(std::uint8_t cmd) = 0;
  /// Sends cmd, reads 2 bytes; value = first byte << 8 | second byte (a PROM word).
  virtual BusError read_word(std::uint8_t cmd, std::uint16_t& value) = 0;
  /// Sends cmd, reads n bytes (1..32) in wire order into out (an ADC result: n = 3).
  virtual BusError read_block(std::uint8_t cmd, std::uint8_t* out, std::size_t n) = 0;
};

}  // namespace rov::ms5837
