#include "rov/hal/linux_tcp/a50_serial_dvl.hpp"

#include <cstdio>

#include "rov/hal/linux_serial/raw_tty.hpp"

namespace rov::hal::linux_tcp {
namespace {

rov::dvl::DecoderConfig serial_decoder(rov::dvl::DecoderConfig c) {
  c.protocol = rov::dvl::Protocol::kSerial;
  return c;
}

}  // namespace

bool A50SerialDvl::speed_for_baud(std::uint32_t baud, unsigned int* speed) {
  // The A50's serial rates (hal/dvl/PROTOCOL.md, "Serial protocol": 115200 default, configurable
  // from firmware 2.6.1).
  static constexpr std::uint32_t kA50Bauds[] = {9600U, 19200U, 38400U, 57600U, 115200U, 230400U, 460800U, 921600U};
  for (const std::uint32_t b : kA50Bauds) {
    if (b == baud) return rov::hal::linux_serial::tty_speed_for_baud(baud, speed);
  }
  return false;
}

A50SerialDvl::A50SerialDvl(const A50SerialConfig& config)
    : StreamDvl(config.link, serial_decoder(config.decoder)), config_(config) {
  config_.decoder.protocol = rov::dvl::Protocol::kSerial;
  std::snprintf(name_.data(), name_.size(), "DVL serial %s", config_.device.c_str());
}

bool A50SerialDvl::validate_endpoint(char* err, std::size_t n) const {
  if (config_.device.empty()) {
    std::snprintf(err, n, "no device configured");
    return false;
  }
  if (!speed_for_baud(config_.baud, nullptr)) {
    std::snprintf(err, n, "baud %u not supported (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)",
                  static_cast<unsigned>(config_.baud));
    return false;
  }
  return true;
}

StreamDvl::Attempt A50SerialDvl::start_attempt(int* fd_out) {
  unsigned int speed = 0;
  (void)speed_for_baud(config_.baud, &speed);
  const rov::hal::linux_serial::RawTtyResult t = rov::hal::linux_serial::open_raw_tty(config_.device.c_str(), speed);
  if (t.fd < 0) {
    set_error(t.step, t.error);
    return Attempt::kFailed;
  }
  const int fd = t.fd;
  *fd_out = fd;
  return Attempt::kDone;
}

}  // namespace rov::hal::linux_tcp
