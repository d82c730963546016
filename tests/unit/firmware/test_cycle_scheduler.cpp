// CycleScheduler (firmware/src/rt_loop.hpp): the sensor-synchronous (mru) trigger and the
// timer trigger, driven by a fake clock on which serial data "arrives" at given times.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "rt_loop.hpp"

namespace {

using rov::fw::CycleScheduler;
using rov::fw::CycleStart;
using rov::fw::Trigger;

constexpr std::int64_t kT = 20'000'000;   // 50 Hz
constexpr std::int64_t kMargin = kT / 2;  // fallback 1.5 periods after the last sample
constexpr std::int64_t kLate = 30'000;    // wake-up latency of the fake clock
constexpr std::int64_t kWork = 400'000;   // a cycle's work
constexpr std::int64_t kT0 = 1'000'000'000;

/// Serial data arrives at given times; a chunk either completes a sample or not.
struct Chunk {
  std::int64_t at_ns;
  bool completes;
};

class ArrivalClock final : public rov::fw::LoopClock {
 public:
  std::int64_t t = kT0;
  std::vector<Chunk> chunks;
  std::size_t next = 0;  // first chunk not yet readable
  std::uint64_t timed_waits = 0;
  [[nodiscard]] std::int64_t now_ns() const override { return t; }
  void sleep_until_ns(std::int64_t d) override { t = std::max(t, d) + kLate; }
  bool wait_readable_until_ns(int fd, std::int64_t d) override {
    if (fd >= 0 && next < chunks.size() && chunks[next].at_ns < d) {
      t = std::max(t, chunks[next].at_ns) + kLate;
      return true;
    }
    ++timed_waits;
    t = std::max(t, d) + kLate;
    return false;
  }
};

/// The serial backend: service() parses every chunk that has arrived by `now`.
class FakeSource final : public rov::fw::SampleSource {
 public:
  explicit FakeSource(ArrivalClock& c) : c_(c) {}
  int open_fd = 5;
  std::uint64_t overwritten = 0;
  std::uint64_t services = 0;
  [[nodiscard]] int fd() const override { return open_fd; }
  void service(std::int64_t now_ns) override {
    ++services;
    while (c_.next < c_.chunks.size() && c_.chunks[c_.next].at_ns <= now_ns) {
      if (c_.chunks[c_.next].completes) {
        if (pending_) ++overwritten;
        pending_ = true;
        stamp_ = now_ns;  // SerialMru stamps a sample with the service() time
      }
      ++c_.next;
    }
  }
  [[nodiscard]] bool pending(std::int64_t& stamp_ns) const override {
    if (pending_) stamp_ns = stamp_;
    return pending_;
  }
  void take() { pending_ = false; }  // what the cycle's sensor read does

 private:
  ArrivalClock& c_;
  bool pending_ = false;
  std::int64_t stamp_ = 0;
};

/// Runs one cycle as the firmware does: next(), the cycle takes the sample and works,
/// the command is handed over, end_cycle().
CycleStart run_cycle(CycleScheduler& s, ArrivalClock& c, FakeSource& src) {
  const CycleStart cs = s.next();
  src.take();
  c.t += kWork / 4;
  const std::int64_t command = c.t;
  c.t += kWork * 3 / 4;
  s.end_cycle(cs, command);
  return cs;
}

void add_samples(ArrivalClock& c, std::int64_t first, int n, std::int64_t spacing = kT) {
  for (int k = 0; k < n; ++k) c.chunks.push_back({first + k * spacing, true});
}

TEST(CycleScheduler, MruTriggerRunsOnEachSampleAsItArrives) {
  ArrivalClock c;
  FakeSource src(c);
  // Samples at an arbitrary phase of 7.3 ms against the start: a timer would wait 12.7 ms.
  add_samples(c, kT0 + 7'300'000, 100);
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  for (int k = 0; k < 100; ++k) {
    const CycleStart cs = run_cycle(s, c, src);
    ASSERT_TRUE(cs.on_sample) << k;
    EXPECT_EQ(cs.t_ns, kT0 + 7'300'000 + k * kT + kLate) << "stamped at the wake-up that read it";
    EXPECT_NEAR(cs.dt_s, 0.02, 1e-12) << "dt from the samples' stamps";
    EXPECT_EQ(cs.latency_ns, 0);
  }
  const auto& st = s.stats();
  EXPECT_EQ(st.cycles, 100U);
  EXPECT_EQ(st.sample_cycles, 100U);
  EXPECT_EQ(st.fallback_cycles, 0U);
  EXPECT_EQ(st.missed_periods, 0U);
  EXPECT_EQ(st.sample_to_command.count(), 100U);
  // stamp -> command = a quarter of the work: 100 us, in the 100-110 us bucket.
  EXPECT_EQ(st.sample_to_command.percentile_ns(0.99), 110'000);
  EXPECT_EQ(st.sample_to_command.max_ns(), kWork / 4);
  EXPECT_EQ(st.wake.count(), 0U) << "no timer wake-ups while samples come";
  EXPECT_EQ(st.sample_service.count(), 100U) << "the serial read and parse of each sample cycle";
}

TEST(CycleScheduler, APartialTelegramWakesButRunsNoCycle) {
  ArrivalClock c;
  FakeSource src(c);
  for (int k = 0; k < 10; ++k) {
    c.chunks.push_back({kT0 + 5'000'000 + k * kT, false});  // $PSXN,24
    c.chunks.push_back({kT0 + 6'000'000 + k * kT, true});   // $PSXN,23 completes the pair
  }
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  for (int k = 0; k < 10; ++k) {
    const CycleStart cs = run_cycle(s, c, src);
    ASSERT_TRUE(cs.on_sample);
    EXPECT_EQ(cs.t_ns, kT0 + 6'000'000 + k * kT + kLate);
  }
  EXPECT_EQ(s.stats().partial_wakes, 10U);
  EXPECT_EQ(s.stats().cycles, 10U);
}

TEST(CycleScheduler, TwoSamplesInOneWakeUpRunOneCycleOnTheNewest) {
  ArrivalClock c;
  FakeSource src(c);
  const std::int64_t base = kT0 + 5'000'000;
  add_samples(c, base, 3);
  // A late serial driver hands over two samples at once, 8 ms after the expected time
  // (inside the fallback margin of 10 ms).
  const std::int64_t burst = base + 3 * kT + 8'000'000;
  c.chunks.push_back({burst, true});
  c.chunks.push_back({burst, true});
  // The next one 5 ms later: sooner than half a period after the burst's cycle.
  const std::int64_t early = burst + 5'000'000;
  c.chunks.push_back({early, true});
  add_samples(c, base + 5 * kT, 2);
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  std::vector<CycleStart> cycles;
  for (int k = 0; k < 7; ++k) cycles.push_back(run_cycle(s, c, src));
  EXPECT_EQ(src.overwritten, 1U) << "the older of the two is replaced, counted by the backend";
  EXPECT_EQ(s.stats().cycles, 7U);
  EXPECT_EQ(s.stats().sample_cycles, 7U) << "one cycle for the burst, not two back to back";
  EXPECT_EQ(cycles[3].t_ns, burst + kLate);
  EXPECT_NEAR(cycles[3].dt_s, 0.028, 1e-9);
  // The early sample is held to half a period after the burst's cycle, and keeps its stamp.
  EXPECT_EQ(s.stats().early_samples, 1U);
  EXPECT_EQ(cycles[4].wake_ns, cycles[3].t_ns + kT / 2 + kLate);
  EXPECT_EQ(cycles[4].t_ns, early + kLate);
  EXPECT_NEAR(cycles[4].dt_s, 0.005, 1e-9);
  EXPECT_EQ(cycles[5].t_ns, base + 5 * kT + kLate);
}

TEST(CycleScheduler, SilentMruFallsBackToTheTimerOnTheSameSchedule) {
  ArrivalClock c;
  FakeSource src(c);
  add_samples(c, kT0 + 3'000'000, 5);
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(run_cycle(s, c, src).on_sample);
  const std::int64_t last = kT0 + 3'000'000 + 4 * kT + kLate;
  // Silent: the first timer cycle 1.5 periods after the last sample, then every period, so
  // a 3-cycle stale limit zeroes thrust 3.5 periods after the last sample (2.5 after the
  // first missing one), as the timer loop does within its 0-1 period phase.
  for (int k = 0; k < 5; ++k) {
    const CycleStart cs = run_cycle(s, c, src);
    EXPECT_FALSE(cs.on_sample);
    EXPECT_EQ(cs.wake_ns, last + kT + kMargin + k * kT + kLate) << k;
    EXPECT_EQ(cs.latency_ns, kLate);
    EXPECT_NEAR(cs.dt_s, k == 0 ? 0.03 + 1e-9 * kLate : 0.02, 1e-9);
  }
  EXPECT_EQ(s.stats().fallback_cycles, 5U);
  EXPECT_EQ(s.stats().wake.count(), 5U);
  // The MRU comes back: the next sample triggers at once, off the fallback grid.
  const std::int64_t back = c.t + 7'000'000;
  add_samples(c, back, 2);
  const CycleStart cs = run_cycle(s, c, src);
  EXPECT_TRUE(cs.on_sample);
  EXPECT_EQ(cs.t_ns, back + kLate);
}

TEST(CycleScheduler, ClosedDeviceRunsOnTheTimerOnly) {
  ArrivalClock c;
  FakeSource src(c);
  src.open_fd = -1;
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  for (int k = 0; k < 4; ++k) {
    const CycleStart cs = run_cycle(s, c, src);
    EXPECT_FALSE(cs.on_sample);
  }
  EXPECT_GE(src.services, 4U) << "serviced on every wake-up, so the reopen backoff runs";
  EXPECT_EQ(s.stats().fallback_cycles, 4U);
}

TEST(CycleScheduler, ADribblingWriterCannotKeepTheLoopSpinning) {
  ArrivalClock c;
  FakeSource src(c);
  // 10 000 chunks that never complete a sample within one period (one every 2 us).
  for (int k = 0; k < 10'000; ++k) c.chunks.push_back({kT0 + 100'000 + k * 2'000, false});
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  const CycleStart cs = run_cycle(s, c, src);
  EXPECT_FALSE(cs.on_sample);
  // 64 data wake-ups, then one look a millisecond until the fallback 30 ms in.
  EXPECT_LE(s.stats().partial_wakes, 64U);
  EXPECT_LE(src.services, 64U + 31U);
  EXPECT_EQ(cs.wake_ns, kT0 + kT + kMargin + kLate);
}

TEST(CycleScheduler, ACycleThatRunsPastTheFallbackSkipsIt) {
  ArrivalClock c;
  FakeSource src(c);
  CycleScheduler s(c, src, Trigger::kMru, kT, kMargin);
  s.start();
  CycleStart cs = s.next();  // a fallback cycle at 30 ms
  c.t += 3 * kT;             // that works 60 ms: overrun, the next fallback deadline passed
  EXPECT_TRUE(s.end_cycle(cs, c.t));
  EXPECT_EQ(s.stats().overruns, 1U);
  EXPECT_EQ(s.stats().missed_periods, 3U);
  EXPECT_GT(s.next_deadline_ns(), c.t);
  cs = s.next();
  EXPECT_FALSE(cs.on_sample);
  EXPECT_EQ(cs.wake_ns, kT0 + kT + kMargin + 4 * kT + kLate) << "on the grid, not bunched";
}

TEST(CycleScheduler, TimerTriggerKeepsThePeriodGridWhateverTheSamples) {
  ArrivalClock c;
  FakeSource src(c);
  add_samples(c, kT0 + 7'300'000, 20);
  CycleScheduler s(c, src, Trigger::kTimer, kT, kMargin);
  s.start();
  for (int k = 0; k < 20; ++k) {
    const CycleStart cs = run_cycle(s, c, src);
    EXPECT_FALSE(cs.on_sample);
    EXPECT_EQ(cs.wake_ns, kT0 + (k + 1) * kT + kLate);
    EXPECT_EQ(cs.latency_ns, kLate);
    EXPECT_NEAR(cs.dt_s, 0.02, 1e-12);
  }
  EXPECT_EQ(s.stats().cycles, 20U);
  EXPECT_EQ(s.stats().wake.count(), 20U);
  EXPECT_EQ(s.stats().sample_to_command.count(), 0U);
  EXPECT_EQ(src.services, 20U);
}

// The real clock's wait: poll() on the fd and an absolute timerfd deadline.
TEST(MonotonicClock, WaitReturnsOnDataOrAtTheAbsoluteDeadline) {
  rov::fw::MonotonicClock clock;
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  // Nothing to read: returns false, and not before the deadline.
  std::int64_t deadline = clock.now_ns() + 2'000'000;
  EXPECT_FALSE(clock.wait_readable_until_ns(p[0], deadline));
  EXPECT_GE(clock.now_ns(), deadline);
  // A deadline in the past: at once, false.
  EXPECT_FALSE(clock.wait_readable_until_ns(p[0], clock.now_ns() - 1'000'000));
  // Data waiting: true, whatever the deadline.
  ASSERT_EQ(::write(p[1], "x", 1), 1);
  EXPECT_TRUE(clock.wait_readable_until_ns(p[0], clock.now_ns() + 10'000'000'000));
  // No fd: a plain sleep to the deadline.
  deadline = clock.now_ns() + 1'000'000;
  EXPECT_FALSE(clock.wait_readable_until_ns(-1, deadline));
  EXPECT_GE(clock.now_ns(), deadline);
  // The writer hung up: readable (POLLHUP), so the owner reads the 0 bytes and reopens.
  char b = 0;
  ASSERT_EQ(::read(p[0], &b, 1), 1);
  ::close(p[1]);
  EXPECT_TRUE(clock.wait_readable_until_ns(p[0], clock.now_ns() + 10'000'000'000));
  ::close(p[0]);
}

}  // namespace
