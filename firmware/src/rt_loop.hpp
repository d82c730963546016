// The firmware's loop scheduling, in two modes ([firmware] trigger):
//  - timer: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep(TIMER_ABSTIME)),
//    overruns counted, missed periods skipped instead of bunched, and a wake-latency
//    histogram (wake time - deadline). An MRU sample waits up to a period for its cycle.
//  - mru (sensor-synchronous, the default): the loop sleeps in poll() on the MRU's serial
//    fd and a timerfd armed at an absolute fallback deadline. Each wake-up services the
//    serial port; a cycle runs as soon as a complete sample has been parsed, on that
//    sample, with dt from the samples' own stamps. When no sample comes within
//    1 + margin periods of the previous one, a cycle runs on the fallback timer instead
//    (and then every period while the MRU stays silent), so staleness and the
//    MRU-silent failsafe act on the same schedule as in timer mode. A sample that
//    arrives sooner than half a period after the previous cycle is held until half a
//    period has passed (counted as early): a misconfigured or flooding MRU cannot drive
//    the loop beyond twice its rate. Two samples in one wake-up run one cycle on the
//    newest (the older is overwritten; the serial backend counts it).
// Statistics (LoopStats): cycles, overruns (work > 120 % of the period) and the longest
// work time mean the same in both modes. `wake` is the timer wake-up latency (timer mode:
// every cycle; mru mode: the fallback cycles only). `sample_to_command` (mru mode) is the
// time from a sample's stamp (the wake-up that read its last byte) to the moment the
// cycle's thruster command was handed to the bus; in timer mode it is not recorded.
// missed_periods: timer deadlines (timer mode) or fallback deadlines (mru mode) skipped
// because a cycle ran past them.
// The scheduling arithmetic is separate from the OS calls (LoopClock, SampleSource) so
// that tests drive it with a fake clock and a fake sensor.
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
  /// Sleeps until `fd` is readable or the absolute time t_ns, whichever comes first; true
  /// when the fd is readable (or reports an error/hang-up for its owner to read). fd < 0:
  /// sleeps until t_ns. This default has no fd to watch (for clocks without one).
  virtual bool wait_readable_until_ns(int fd, std::int64_t t_ns) {
    (void)fd;
    sleep_until_ns(t_ns);
    return false;
  }
};

/// CLOCK_MONOTONIC: clock_nanosleep(TIMER_ABSTIME) restarted on EINTR; the fd wait is
/// poll() on the fd and a timerfd armed with TFD_TIMER_ABSTIME (an absolute deadline, not
/// a relative timeout recomputed each call), falling back to ppoll() with the remaining
/// time if no timerfd can be created.
class MonotonicClock final : public LoopClock {
 public:
  MonotonicClock() = default;
  ~MonotonicClock() override;
  MonotonicClock(const MonotonicClock&) = delete;
  MonotonicClock& operator=(const MonotonicClock&) = delete;
  [[nodiscard]] std::int64_t now_ns() const override;
  void sleep_until_ns(std::int64_t t_ns) override;
  bool wait_readable_until_ns(int fd, std::int64_t t_ns) override;

 private:
  int timer_fd_ = -1;
  bool timer_failed_ = false;
};

struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;        ///< cycles whose work took more than 120 % of the period
  std::uint64_t missed_periods = 0;  ///< deadlines skipped because a cycle ran past them
  std::int64_t max_cycle_ns = 0;     ///< longest work time of a cycle
  LatencyHistogram wake;             ///< wake time minus deadline (mru mode: fallback cycles only)
  // mru trigger only:
  std::uint64_t sample_cycles = 0;     ///< cycles started by a sample
  std::uint64_t fallback_cycles = 0;   ///< cycles started by the fallback timer (no sample in time)
  std::uint64_t early_samples = 0;     ///< samples held because the previous cycle was < half a period ago
  std::uint64_t partial_wakes = 0;     ///< wake-ups on serial data that completed no sample
  LatencyHistogram sample_to_command;  ///< sample stamp -> command handed to the bus
  LatencyHistogram sample_service;     ///< of that: the wake-up's serial read and parse (source service())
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

/// What the mru trigger needs from the motion sensor's backend (SerialMru in the firmware).
class SampleSource {
 public:
  virtual ~SampleSource() = default;
  /// The fd to wait on for data, -1 when closed (then only the fallback timer wakes the loop).
  [[nodiscard]] virtual int fd() const = 0;
  /// Reads what is there and parses it, never blocks. now_ns: the wake-up time.
  virtual void service(std::int64_t now_ns) = 0;
  /// A complete sample not yet taken by a cycle: true and its stamp [ns].
  [[nodiscard]] virtual bool pending(std::int64_t& stamp_ns) const = 0;
};

enum class Trigger : std::uint8_t { kMru = 0, kTimer = 1 };

/// When and on what a cycle runs (CycleScheduler::next()).
struct CycleStart {
  std::int64_t wake_ns = 0;     ///< when the loop woke for this cycle [ns]
  std::int64_t t_ns = 0;        ///< the cycle's time: the sample's stamp (on_sample) or wake_ns [ns]
  double dt_s = 0.0;            ///< t_ns minus the previous cycle's t_ns [s] (one period for the first)
  bool on_sample = false;       ///< mru trigger: started by a sample
  std::int64_t latency_ns = 0;  ///< timer/fallback: wake - deadline; on a sample: wake - its stamp
};

/// The loop's schedule in either mode (file comment). next() blocks until a cycle is due and
/// services the sample source on every wake-up; the caller runs the cycle, then end_cycle().
class CycleScheduler {
 public:
  /// A sample sooner than this share of a period after the previous cycle is held.
  static constexpr std::int64_t kMinSpacingDiv = 2;

  CycleScheduler(LoopClock& clock, SampleSource& source, Trigger trigger, std::int64_t period_ns,
                 std::int64_t fallback_margin_ns);
  void start();
  /// Blocks until the next cycle is due (mru: a sample or the fallback deadline; timer: the
  /// deadline); the source has been serviced at that wake-up.
  CycleStart next();
  /// Books the cycle `c`; command_ns: when its command was handed to the bus. Returns true
  /// if the cycle's work (wake to now) took more than 120 % of the period.
  bool end_cycle(const CycleStart& c, std::int64_t command_ns);
  [[nodiscard]] const LoopStats& stats() const;
  [[nodiscard]] Trigger trigger() const { return trigger_; }
  /// The time the loop next wakes at the latest (timer deadline or fallback deadline) [ns].
  [[nodiscard]] std::int64_t next_deadline_ns() const;

 private:
  LoopClock& clock_;
  SampleSource& source_;
  Trigger trigger_;
  std::int64_t period_ns_;
  std::int64_t margin_ns_;
  PeriodicScheduler timer_;
  LoopStats stats_{};             ///< mru mode
  std::int64_t deadline_ns_ = 0;  ///< mru: fallback deadline, or the end of an early sample's hold
  std::int64_t fallback_ns_ = 0;  ///< mru: the fallback deadline proper
  std::int64_t prev_t_ns_ = 0;
  bool have_prev_ = false;
};

/// SCHED_FIFO at `priority` and mlockall(MCL_CURRENT | MCL_FUTURE). Returns an empty string
/// when both took effect, else a one-line warning saying which did not and why.
std::string enter_realtime(int priority);

}  // namespace rov::fw
