// The firmware's periodic loop: absolute deadlines on CLOCK_MONOTONIC
// (clock_nanosleep(TIMER_ABSTIME)), overruns counted, missed periods skipped instead of
// bunched, and a wake-latency histogram. The scheduling arithmetic is separate from the OS
// calls (LoopClock) so that tests drive it with a fake clock.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace rov::fw {

/// Wake-up latency histogram: 10 us buckets up to 20 ms, then an overflow bucket.
class LatencyHistogram {
 public:
  static constexpr std::int64_t kBucketNs = 10'000;
  static constexpr std::size_t kBuckets = 2000;

  void record(std::int64_t latency_ns);
  /// Latency below which a fraction p (0..1) of the samples lie [ns], bucket resolution.
  [[nodiscard]] std::int64_t percentile_ns(double p) const;
  [[nodiscard]] std::int64_t max_ns() const { return max_ns_; }
  [[nodiscard]] std::uint64_t count() const { return count_; }
  void reset() { *this = LatencyHistogram{}; }

 private:
  std::array<std::uint32_t, kBuckets + 1> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

class LoopClock {
 public:
  virtual ~LoopClock() = default;
  [[nodiscard]] virtual std::int64_t now_ns() const = 0;
  /// Sleeps until the absolute time t_ns (returns at once if it has passed).
  virtual void sleep_until_ns(std::int64_t t_ns) = 0;
};

/// CLOCK_MONOTONIC and clock_nanosleep(TIMER_ABSTIME), restarted on EINTR.
class MonotonicClock final : public LoopClock {
 public:
  [[nodiscard]] std::int64_t now_ns() const override;
  void sleep_until_ns(std::int64_t t_ns) override;
};

struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;        ///< cycles whose work took more than 120 % of the period
  std::uint64_t missed_periods = 0;  ///< deadlines skipped because a cycle ran past them
  std::int64_t max_cycle_ns = 0;     ///< longest work time of a cycle
  LatencyHistogram wake;             ///< wake time minus deadline
};

/// Deadline arithmetic of the loop: wait() sleeps to the next deadline and returns the wake
/// time; end_cycle() books the work time, counts an overrun beyond 120 % of the period, and
/// moves the deadline on by whole periods past the current time (missed periods are skipped,
/// never run back to back).
class PeriodicScheduler {
 public:
  PeriodicScheduler(LoopClock& clock, std::int64_t period_ns) : clock_(clock), period_ns_(period_ns) {}
  void start() { next_ns_ = clock_.now_ns() + period_ns_; }
  /// Sleeps until the next deadline; returns the wake time [ns].
  std::int64_t wait();
  /// Books the cycle that began at `wake_ns`. Returns true if it overran.
  bool end_cycle(std::int64_t wake_ns);
  [[nodiscard]] const LoopStats& stats() const { return stats_; }
  [[nodiscard]] std::int64_t period_ns() const { return period_ns_; }
  [[nodiscard]] std::int64_t next_deadline_ns() const { return next_ns_; }

 private:
  LoopClock& clock_;
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  LoopStats stats_{};
};

/// SCHED_FIFO at `priority` and mlockall(MCL_CURRENT | MCL_FUTURE). Returns an empty string
/// when both took effect, else a one-line warning saying which did not and why.
std::string enter_realtime(int priority);

}  // namespace rov::fw
