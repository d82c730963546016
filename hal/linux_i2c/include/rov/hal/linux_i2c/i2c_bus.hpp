// Linux i2c-dev access for one I2C target: the rov::ms5837::I2cOps bus over
// ioctl(I2C_SMBUS) or ioctl(I2C_RDWR), behind a small injectable system-call layer.
//
// Device node: open("/dev/i2c-N", O_RDWR | O_CLOEXEC), ioctl(I2C_SLAVE, address), then
// ioctl(I2C_FUNCS) to check that the adapter can do what the transport needs
// (linux/i2c-dev.h, linux/i2c.h; the kernel's Documentation/i2c/dev-interface):
//  - Transport::kSmbus (default): I2C_FUNC_SMBUS_WRITE_BYTE, _READ_WORD_DATA and
//    _READ_I2C_BLOCK. The Linux I2C core emulates these SMBus transfers on every plain I2C
//    adapter, and the kernel's i2c-stub test driver speaks only SMBus, so this transport
//    works on both (a VM test with i2c-stub is planned).
//      write_byte   I2C_SMBUS_WRITE, size I2C_SMBUS_BYTE, command = cmd ("send byte")
//      read_word    I2C_SMBUS_READ, size I2C_SMBUS_WORD_DATA: SMBus words are little-endian
//                   (first byte on the wire in data.word's low byte) and the MS5837 sends
//                   MSB first, so the value is data.word byte-swapped
//      read_block   I2C_SMBUS_READ, size I2C_SMBUS_I2C_BLOCK_DATA, data.block[0] = n in;
//                   bytes in block[1..n]; a returned block[0] != n is a short read
//  - Transport::kRdwr: I2C_FUNC_I2C; the same three as I2C_RDWR transfers: one write
//    message [cmd], or a write [cmd] plus a read of 2 / n bytes joined by a repeated start.
//
// Errors are values: ioctl's errno -> rov::ms5837::BusError (ENXIO, EREMOTEIO: kNack;
// ETIMEDOUT: kTimeout; EAGAIN, EBUSY: kBusBusy; EOPNOTSUPP, EINVAL: kUnsupported; ENODEV,
// EBADF, ESHUTDOWN: the adapter is gone, the fd is closed, kNotOpen, and device_lost() turns
// true so that the owner reopens; others: kIo). The last errno is kept (last_errno()).
//
// Nothing here blocks longer than one kernel I2C transfer, allocates after construction or
// throws.
#pragma once

#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "rov/ms5837/i2c_ops.hpp"

namespace rov::hal::linux_i2c {

/// The system calls, injectable: tests put a simulated device behind it. Every call
/// returns >= 0 on success and -errno on failure (no global errno).
class I2cSys {
 public:
  virtual ~I2cSys() = default;
  /// open(path, O_RDWR | O_CLOEXEC): fd or -errno.
  virtual int open_device(const char* path) = 0;
  virtual int close_device(int fd) = 0;
  /// ioctl(fd, I2C_SLAVE, address).
  virtual int set_slave(int fd, std::uint16_t address) = 0;
  /// ioctl(fd, I2C_FUNCS, &funcs).
  virtual int get_funcs(int fd, unsigned long& funcs) = 0;
  /// ioctl(fd, I2C_SMBUS, &args).
  virtual int smbus(int fd, i2c_smbus_ioctl_data& args) = 0;
  /// ioctl(fd, I2C_RDWR, &args): number of messages transferred or -errno.
  virtual int rdwr(int fd, i2c_rdwr_ioctl_data& args) = 0;
};

/// The real system calls.
class LinuxI2cSys final : public I2cSys {
 public:
  int open_device(const char* path) override;
  int close_device(int fd) override;
  int set_slave(int fd, std::uint16_t address) override;
  int get_funcs(int fd, unsigned long& funcs) override;
  int smbus(int fd, i2c_smbus_ioctl_data& args) override;
  int rdwr(int fd, i2c_rdwr_ioctl_data& args) override;
  /// One shared instance (stateless).
  static LinuxI2cSys& instance();
};

enum class Transport : std::uint8_t {
  kSmbus = 0,  ///< ioctl(I2C_SMBUS): send byte, read word data, read I2C block data
  kRdwr = 1,   ///< ioctl(I2C_RDWR): plain I2C messages
};

/// Why open() failed.
enum class OpenError : std::uint8_t {
  kOk = 0,
  kOpen,   ///< open(2) failed (ENOENT: no such adapter, EACCES: permissions ...)
  kSlave,  ///< ioctl(I2C_SLAVE) failed (ENOTTY: not an i2c-dev node; EBUSY: a kernel driver owns the address)
  kFuncs,  ///< ioctl(I2C_FUNCS) failed
  kMissingFunctions,  ///< the adapter lacks a function the transport needs (see missing_funcs())
};

[[nodiscard]] const char* open_error_name(OpenError e);

/// errno of a failed transfer -> BusError (see the file comment).
[[nodiscard]] rov::ms5837::BusError bus_error_from_errno(int err);

/// The I2C_FUNCS bits a transport needs.
[[nodiscard]] unsigned long required_funcs(Transport t);

struct I2cBusConfig {
  std::string device_path = "/dev/i2c-1";
  std::uint16_t address = 0x76;  ///< 7-bit target address (MS5837: 0x76, hal/ms5837/DATASHEET.md)
  Transport transport = Transport::kSmbus;
};

class I2cBus final : public rov::ms5837::I2cOps {
 public:
  static constexpr std::size_t kErrorTextSize = 160;

  I2cBus(I2cSys& sys, I2cBusConfig config);
  ~I2cBus() override;
  I2cBus(const I2cBus&) = delete;
  I2cBus& operator=(const I2cBus&) = delete;

  /// Opens the node, selects the target, checks I2C_FUNCS. Closes first if open.
  OpenError open();
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// A transfer found the adapter gone (ENODEV, EBADF, ESHUTDOWN); cleared by open().
  [[nodiscard]] bool device_lost() const { return device_lost_; }
  /// errno of the last failed call (0: none yet).
  [[nodiscard]] int last_errno() const { return last_errno_; }
  /// Bits of required_funcs() the adapter lacked at the last kMissingFunctions.
  [[nodiscard]] unsigned long missing_funcs() const { return missing_funcs_; }
  /// One line: what failed and why ("" after a successful open()).
  [[nodiscard]] const char* last_error() const { return error_.data(); }
  [[nodiscard]] const I2cBusConfig& config() const { return config_; }

  rov::ms5837::BusError write_byte(std::uint8_t cmd) override;
  rov::ms5837::BusError read_word(std::uint8_t cmd, std::uint16_t& value) override;
  rov::ms5837::BusError read_block(std::uint8_t cmd, std::uint8_t* out, std::size_t n) override;

 private:
  rov::ms5837::BusError fail(const char* what, int neg_errno);
  void set_error(const char* what, int err);

  I2cSys& sys_;
  I2cBusConfig config_;
  int fd_ = -1;
  bool device_lost_ = false;
  int last_errno_ = 0;
  unsigned long missing_funcs_ = 0UL;
  std::array<char, kErrorTextSize> error_{};
};

}  // namespace rov::hal::linux_i2c
