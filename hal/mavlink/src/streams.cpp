#include "rov/mavlink/streams.hpp"

#include <cmath>

#include "rov/mavlink/mavlink_c.hpp"

namespace rov::mavlink {
namespace {

constexpr StreamInfo kStreams[kStreamCount] = {
    {MAVLINK_MSG_ID_HEARTBEAT, 1'000'000, true},
    {MAVLINK_MSG_ID_SYS_STATUS, 500'000, false},
    {MAVLINK_MSG_ID_ATTITUDE, 100'000, false},
    {MAVLINK_MSG_ID_VFR_HUD, 100'000, false},
    {MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, 500'000, false},
    {MAVLINK_MSG_ID_ESC_TELEMETRY_1_TO_4, 100'000, false},
    {MAVLINK_MSG_ID_ESC_TELEMETRY_5_TO_8, 100'000, false},
    {MAVLINK_MSG_ID_NAMED_VALUE_FLOAT, 500'000, false},
};

constexpr std::uint8_t kAccepted = MAV_RESULT_ACCEPTED;
constexpr std::uint8_t kDenied = MAV_RESULT_DENIED;

}  // namespace

const StreamInfo& stream_info(Stream s) { return kStreams[static_cast<std::size_t>(s)]; }

bool stream_of(std::uint32_t msgid, Stream& out) {
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    if (kStreams[i].msgid == msgid) {
      out = static_cast<Stream>(i);
      return true;
    }
  }
  return false;
}

StreamScheduler::StreamScheduler() {
  for (std::size_t i = 0; i < kStreamCount; ++i) slots_[i].interval_us = kStreams[i].default_interval_us;
}

bool StreamScheduler::due(Stream s, std::int64_t now_ns) {
  Slot& sl = slot(s);
  const bool once = sl.once;
  sl.once = false;
  if (sl.interval_us < 0) return once;
  const std::int64_t period_ns = sl.interval_us * 1000;
  if (!sl.started) {
    sl.started = true;
    sl.next_ns = now_ns + period_ns;
    return true;
  }
  if (now_ns < sl.next_ns) return once;
  // The first grid point after now: one send, however long the gap was.
  const std::int64_t k = period_ns > 0 ? (now_ns - sl.next_ns) / period_ns + 1 : 1;
  sl.next_ns = period_ns > 0 ? sl.next_ns + k * period_ns : now_ns;
  return true;
}

std::uint8_t StreamScheduler::set_interval(std::uint32_t msgid, float interval_us, std::int64_t now_ns) {
  Stream s;
  if (!stream_of(msgid, s) || !std::isfinite(interval_us) || interval_us < -1.0F) return kDenied;
  const StreamInfo& info = stream_info(s);
  Slot& sl = slot(s);
  std::int64_t v = 0;
  if (interval_us == -1.0F) {
    v = -1;
  } else if (interval_us == 0.0F) {
    v = info.default_interval_us;
  } else if (interval_us > 0.0F) {
    // At most an hour (keeps the ns arithmetic far from overflow).
    v = std::llround(std::fmin(static_cast<double>(interval_us), 3.6e9));
    if (v < 1) v = 1;
  } else {
    return kDenied;  // between -1 and 0
  }
  if (info.fixed && v != info.default_interval_us) return kDenied;
  const bool was_disabled = sl.interval_us < 0;
  sl.interval_us = v;
  // Restart the grid: the new interval counts from now (a re-enabled stream goes out now).
  if (v >= 0) {
    sl.started = !was_disabled;
    sl.next_ns = now_ns + v * 1000;
  }
  return kAccepted;
}

bool StreamScheduler::request_once(std::uint32_t msgid) {
  Stream s;
  if (!stream_of(msgid, s)) return false;
  slot(s).once = true;
  return true;
}

}  // namespace rov::mavlink
