// systemd's notification protocol without libsystemd: a datagram to $NOTIFY_SOCKET.
// "READY=1" once the loop runs, "WATCHDOG=1" from the loop (a stalled loop stops feeding
// it and systemd restarts the service, see firmware/rov-firmware.service).
#pragma once

#include <cstdint>

namespace rov::fw {

class SdNotify {
 public:
  SdNotify();
  ~SdNotify();
  SdNotify(const SdNotify&) = delete;
  SdNotify& operator=(const SdNotify&) = delete;
  [[nodiscard]] bool enabled() const { return fd_ >= 0; }
  /// Watchdog interval from $WATCHDOG_USEC [ns]; 0 when not set.
  [[nodiscard]] std::int64_t watchdog_ns() const { return watchdog_ns_; }
  void send(const char* state) const;

 private:
  int fd_ = -1;
  char path_[108] = {};
  unsigned path_len_ = 0;
  std::int64_t watchdog_ns_ = 0;
};

}  // namespace rov::fw
