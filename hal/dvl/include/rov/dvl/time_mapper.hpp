// Maps the DVL's own time stamps onto the loop's clock (CLOCK_MONOTONIC [ns]).
//
// The A50 stamps each velocity report with time_of_validity (centre of the ping) and
// time_of_transmission (just before sending), Unix microseconds of its own clock; TCP
// adds typically ~4 ms (PROTOCOL.md, "Time stamps", [WLJ]). For every report
//   offset_i = receive_ns_i - sent_ns_i = clock_offset + latency_i,   latency_i >= 0,
// so the minimum over a sliding window is clock_offset + the smallest latency seen: the
// estimate. The report's stamp is
//   stamp = event_ns + min_window(offset),
// i.e. time_of_validity moved onto the loop clock, late by only the smallest latency
// (~1 ms), not by each report's jitter; the DVL's processing time between validity and
// transmission is kept. Because the current report is in the window, stamp <=
// sent_ns + offset_i = receive_ns: a stamp is never in the future of its receive time.
// It is also clamped to >= receive_ns - max_age_ns (counted).
//
// Window: kBuckets buckets of window_ns / kBuckets of receive time, each keeping its
// minimum; the estimate is the minimum over the buckets of the last window_ns (fixed
// memory at any report rate). Clock drift between the DVL and the loop (tens of ppm)
// moves the offset by well under a millisecond per window.
// Clock steps: a DVL clock stepped forward lowers the offsets and is followed at once; one
// stepped back (e.g. NTP on the DVL) raises them: jump_confirm consecutive reports more
// than jump_threshold_ns above the estimate restart the estimator (counted in resets).
//
// receive_ns is when the backend read the bytes (the service() time, which may lag the
// arrival by one loop period; the minimum picks the reports that were read promptly).
// No heap, no exceptions, no OS headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace rov::dvl {

struct TimeMapperConfig {
  std::int64_t window_ns = 10'000'000'000LL;       ///< minimum-tracking window [ns]
  std::int64_t max_age_ns = 1'000'000'000LL;       ///< stamp >= receive - max_age [ns]
  std::int64_t jump_threshold_ns = 200'000'000LL;  ///< offset rise treated as a clock step [ns]
  std::uint32_t jump_confirm = 3;                  ///< consecutive risen reports before a restart
};

struct TimeMapperCounters {
  std::uint64_t samples = 0;
  std::uint64_t clamped_future = 0;  ///< stamp was after receive (cannot happen by construction)
  std::uint64_t clamped_old = 0;     ///< stamp was older than max_age
  std::uint64_t resets = 0;          ///< restarts on a DVL clock step back
};

class TimeMapper {
 public:
  static constexpr std::size_t kBuckets = 8;

  TimeMapper() = default;
  explicit TimeMapper(const TimeMapperConfig& c) { (void)configure(c); }
  /// False (defaults kept) when a value is out of range (window < kBuckets ns, age or
  /// threshold <= 0, any of them above 1e6 s, confirm 0).
  bool configure(const TimeMapperConfig& c);

  /// One report: received at receive_ns (loop clock), event and send time on the DVL
  /// clock [ns] (event_ns <= sent_ns; pass sent_ns = event_ns when there is no send
  /// stamp). Returns the event time on the loop clock [ns].
  std::int64_t map(std::int64_t receive_ns, std::int64_t event_ns, std::int64_t sent_ns);

  /// Forgets the estimate (reconnect); keeps counters.
  void reset();

  [[nodiscard]] bool has_estimate() const { return has_estimate_; }
  /// Current loop-minus-DVL offset estimate [ns] (valid when has_estimate()).
  [[nodiscard]] std::int64_t offset_ns() const { return estimate_; }
  [[nodiscard]] const TimeMapperCounters& counters() const { return counters_; }
  [[nodiscard]] const TimeMapperConfig& config() const { return config_; }

 private:
  struct Bucket {
    std::int64_t index = 0;
    std::int64_t min_offset = 0;
    bool used = false;
  };
  [[nodiscard]] bool window_min(std::int64_t index, std::int64_t* out) const;

  TimeMapperConfig config_{};
  std::int64_t bucket_ns_ = config_.window_ns / static_cast<std::int64_t>(kBuckets);
  std::array<Bucket, kBuckets> buckets_{};
  bool has_estimate_ = false;
  std::int64_t estimate_ = 0;
  std::uint32_t high_run_ = 0;
  TimeMapperCounters counters_{};
};

}  // namespace rov::dvl
