// Water Linked DVL A50 over its UART (115200 8-N-1 by default, 3.3 V; `wrz` velocity and
// `wrp` dead-reckoning sentences with CRC-8; hal/dvl/PROTOCOL.md, "Serial protocol", [WLS]) on a
// tty (USB adapter, or a pseudo-terminal in the tests).
//
// Line discipline as hal/linux_serial (serial_mru.hpp): open(O_RDWR | O_NOCTTY |
// O_NONBLOCK | O_CLOEXEC), cfmakeraw, CLOCAL | CREAD, no flow control, the configured
// speed, tcsetattr with a read-back check of the speed, tcflush(TCIFLUSH); VMIN 1 / VTIME 0
// so a 0-byte read means a hang-up. A hang-up, an error or the receive timeout closes the
// device; it is reopened after the back-off (stream_dvl.hpp). Nothing is sent to the DVL:
// it must be configured to output its WL protocol (`wcp`, hal/dvl/PROTOCOL.md, "Sentences")
// beforehand.
#pragma once

#include <cstdint>
#include <string>

#include "rov/hal/linux_tcp/stream_dvl.hpp"

namespace rov::hal::linux_tcp {

struct A50SerialConfig {
  std::string device;                 ///< e.g. /dev/ttyUSB0
  std::uint32_t baud = 115200;        ///< 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600
  LinkConfig link{};                  ///< connect_timeout_ns unused (open is synchronous)
  rov::dvl::DecoderConfig decoder{};  ///< protocol is forced to kSerial
};

class A50SerialDvl final : public StreamDvl {
 public:
  explicit A50SerialDvl(const A50SerialConfig& config);
  ~A50SerialDvl() override = default;

  [[nodiscard]] const A50SerialConfig& config() const { return config_; }
  /// termios speed constant for a baud rate of the list above; false when not in it.
  [[nodiscard]] static bool speed_for_baud(std::uint32_t baud, unsigned int* speed);

 private:
  bool validate_endpoint(char* err, std::size_t n) const override;
  Attempt start_attempt(int* fd) override;
  Attempt finish_attempt(int) override { return Attempt::kDone; }
  const char* name() const override { return name_.data(); }

  A50SerialConfig config_;
  std::array<char, 96> name_{};
};

}  // namespace rov::hal::linux_tcp
