// systemd's notification protocol without libsystemd: a datagram to $NOTIFY_SOCKET.
// "READY=1" once the loop runs, "WATCHDOG=1" from the loop (a stalled loop stops feeding
// it and systemd restarts the service, see firmware/packaging/rov-firmware.service).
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
  /// Watchdog interval from $WATCHDOG_USEC [ns]; 0 when not set, not a positive number, or
  /// meant for another process ($WATCHDOG_PID set and not ours), as sd_watchdog_enabled().
  [[nodiscard]] std::int64_t watchdog_ns() const { return watchdog_ns_; }
  void send(const char* state) const;

 private:
  int fd_ = -1;
  char path_[108] = {};
  unsigned path_len_ = 0;
  std::int64_t watchdog_ns_ = 0;
};

/// When the control loop sends WATCHDOG=1. The loop calls due() after every completed cycle
/// with the cycle's time and the scheduler's cycle count; it answers true at most once per
/// quarter of the watchdog interval, and only when the count has moved on since the last
/// feed. Nothing else feeds the watchdog, so a loop that stops completing cycles (blocked in
/// a device call, spinning inside a cycle, deadlocked) stops feeding, and systemd kills and
/// restarts the service once WatchdogSec has passed without WATCHDOG=1.
class WatchdogFeeder {
 public:
  /// `watchdog_ns` from SdNotify::watchdog_ns(); 0 disables feeding.
  explicit WatchdogFeeder(std::int64_t watchdog_ns) : interval_ns_(watchdog_ns > 0 ? watchdog_ns / 4 : 0) {}
  [[nodiscard]] bool enabled() const { return interval_ns_ > 0; }
  [[nodiscard]] std::int64_t interval_ns() const { return interval_ns_; }
  /// True when WATCHDOG=1 is due now (and books it as sent).
  bool due(std::int64_t now_ns, std::uint64_t cycles);

 private:
  std::int64_t interval_ns_;
  std::int64_t last_ns_ = 0;
  std::uint64_t last_cycles_ = 0;
};

}  // namespace rov::fw
