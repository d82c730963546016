// Telemetry stream scheduler of the operator link: one interval per stream, keyed on
// absolute time (CLOCK_MONOTONIC ns). A stream is due when now reaches its deadline; the next
// deadline is the first grid point (deadline + k * interval) after now, so a stream keeps its
// phase, and after a gap (a stalled cycle, a disabled stream re-enabled) it is sent once, never
// in a burst to catch up. Pure code, no OS header.
//
// Defaults (ArduSub's stream rates, hal/mavlink/README.md, "What the vehicle sends", [SR]):
// HEARTBEAT 1 Hz (fixed: a ground station judges the link by it), ATTITUDE 10 Hz (EXTRA1),
// VFR_HUD 10 Hz (EXTRA2), SYS_STATUS 2 Hz (EXT_STAT), SERVO_OUTPUT_RAW 2 Hz (RC_CHAN),
// ESC_TELEMETRY_1_TO_4 and _5_TO_8 10 Hz (EXTRA1), NAMED_VALUE_FLOAT 2 Hz (EXT_STAT).
//
// MAV_CMD_SET_MESSAGE_INTERVAL (param1 message id, param2 interval [us]): -1 disables, 0
// restores the default, > 0 sets it (a stream cannot go faster than the loop calls due(): an
// interval below the loop period means once per cycle). HEARTBEAT accepts only 0 and its
// 1 s default; a message that is not one of these streams is DENIED.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::mavlink {

enum class Stream : std::uint8_t {
  kHeartbeat,
  kSysStatus,
  kAttitude,
  kVfrHud,
  kServoOutputRaw,
  kEscTelemetry1To4,
  kEscTelemetry5To8,
  kNamedValueFloat,
};
inline constexpr std::size_t kStreamCount = 8;

struct StreamInfo {
  std::uint32_t msgid;
  std::int64_t default_interval_us;
  bool fixed;  ///< the interval cannot be changed
};

/// Message id and default of each stream.
const StreamInfo& stream_info(Stream s);
/// The stream sending `msgid`; false when it is not one.
bool stream_of(std::uint32_t msgid, Stream& out);

class StreamScheduler {
 public:
  StreamScheduler();

  /// True when `s` is to be sent now (then the deadline moves on). A stream requested once
  /// (request_once) is due at the next call whatever its interval, disabled ones included.
  bool due(Stream s, std::int64_t now_ns);

  /// MAV_CMD_SET_MESSAGE_INTERVAL. Returns the MAV_RESULT: 0 ACCEPTED, 2 DENIED (not a
  /// stream, a fixed stream, a non-finite or < -1 interval).
  std::uint8_t set_interval(std::uint32_t msgid, float interval_us, std::int64_t now_ns);
  /// MAV_CMD_REQUEST_MESSAGE for a stream: sent once at the next due() call. False: not a stream.
  bool request_once(std::uint32_t msgid);

  /// Current interval [us]; -1 when disabled.
  [[nodiscard]] std::int64_t interval_us(Stream s) const { return slot(s).interval_us; }

 private:
  struct Slot {
    std::int64_t interval_us = 0;  // -1: disabled
    std::int64_t next_ns = 0;
    bool started = false;  // next_ns valid
    bool once = false;
  };
  [[nodiscard]] const Slot& slot(Stream s) const { return slots_[static_cast<std::size_t>(s)]; }
  Slot& slot(Stream s) { return slots_[static_cast<std::size_t>(s)]; }

  Slot slots_[kStreamCount];
};

}  // namespace rov::mavlink
