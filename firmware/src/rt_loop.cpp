#include "rt_loop.hpp"

#include <poll.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rov::fw {

void LatencyHistogram::record(std::int64_t latency_ns) {
  if (latency_ns < 0) latency_ns = 0;
  const auto b = static_cast<std::size_t>(latency_ns / kBucketNs);
  ++buckets_[b < kBuckets ? b : kBuckets];
  ++count_;
  if (latency_ns > max_ns_) max_ns_ = latency_ns;
}

std::int64_t LatencyHistogram::percentile_ns(double p) const {
  if (count_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(p * static_cast<double>(count_));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b <= kBuckets; ++b) {
    seen += buckets_[b];
    if (seen > target || seen == count_) {
      return b == kBuckets ? max_ns_ : static_cast<std::int64_t>(b + 1) * kBucketNs;
    }
  }
  return max_ns_;
}

std::int64_t MonotonicClock::now_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {
timespec to_timespec(std::int64_t t_ns) {
  if (t_ns < 1) t_ns = 1;  // a zero it_value would disarm a timerfd
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  return ts;
}

/// Books a cycle's work (wake to end) in `st`; true if it overran (> 120 % of the period).
bool book_work(LoopStats& st, std::int64_t wake_ns, std::int64_t end_ns, std::int64_t period_ns) {
  const std::int64_t work = end_ns - wake_ns;
  ++st.cycles;
  if (work > st.max_cycle_ns) st.max_cycle_ns = work;
  const bool overrun = work * 10 > period_ns * 12;
  if (overrun) ++st.overruns;
  return overrun;
}

/// Moves `deadline_ns` past `end_ns` by whole periods, counting each one skipped: the next
/// cycle starts on the period grid after now, never a burst of catch-up cycles.
void skip_past(std::int64_t& deadline_ns, std::int64_t end_ns, std::int64_t period_ns, LoopStats& st) {
  if (deadline_ns > end_ns) return;
  const std::int64_t behind = (end_ns - deadline_ns) / period_ns + 1;
  st.missed_periods += static_cast<std::uint64_t>(behind);
  deadline_ns += behind * period_ns;
}
}  // namespace

MonotonicClock::~MonotonicClock() {
  if (timer_fd_ >= 0) ::close(timer_fd_);
}

void MonotonicClock::sleep_until_ns(std::int64_t t_ns) {
  const timespec ts = to_timespec(t_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

bool MonotonicClock::wait_readable_until_ns(int fd, std::int64_t t_ns) {
  if (timer_fd_ < 0 && !timer_failed_) {
    timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    timer_failed_ = timer_fd_ < 0;
  }
  pollfd p[2] = {{fd, POLLIN, 0}, {-1, POLLIN, 0}};
  if (timer_fd_ >= 0) {
    itimerspec its{};
    its.it_value = to_timespec(t_ns);
    if (::timerfd_settime(timer_fd_, TFD_TIMER_ABSTIME, &its, nullptr) == 0) {
      p[1].fd = timer_fd_;
      const int r = ::poll(p, 2, -1);  // EINTR: returns, the caller's loop decides
      if (r > 0 && (p[1].revents & POLLIN) != 0) {
        std::uint64_t expirations = 0;
        (void)!::read(timer_fd_, &expirations, sizeof expirations);
      }
      return r > 0 && fd >= 0 && p[0].revents != 0;
    }
  }
  // No timerfd: ppoll with the time remaining to the absolute deadline.
  const timespec rel = to_timespec(t_ns - now_ns());
  const int r = ::ppoll(p, 1, &rel, nullptr);
  return r > 0 && fd >= 0 && p[0].revents != 0;
}

std::int64_t PeriodicScheduler::wait() {
  clock_.sleep_until_ns(next_ns_);
  const std::int64_t wake = clock_.now_ns();
  stats_.wake.record(wake - next_ns_);
  return wake;
}

bool PeriodicScheduler::end_cycle(std::int64_t wake_ns) {
  const std::int64_t end = clock_.now_ns();
  const bool overrun = book_work(stats_, wake_ns, end, period_ns_);
  next_ns_ += period_ns_;
  skip_past(next_ns_, end, period_ns_, stats_);
  return overrun;
}

CycleScheduler::CycleScheduler(LoopClock& clock, SampleSource& source, Trigger trigger, std::int64_t period_ns,
                               std::int64_t fallback_margin_ns)
    : clock_(clock),
      source_(source),
      trigger_(trigger),
      period_ns_(period_ns),
      margin_ns_(fallback_margin_ns),
      timer_(clock, period_ns) {}

void CycleScheduler::start() {
  have_prev_ = false;
  if (trigger_ == Trigger::kTimer) {
    timer_.start();
    return;
  }
  fallback_ns_ = clock_.now_ns() + period_ns_ + margin_ns_;
  deadline_ns_ = fallback_ns_;
}

const LoopStats& CycleScheduler::stats() const { return trigger_ == Trigger::kTimer ? timer_.stats() : stats_; }

std::int64_t CycleScheduler::next_deadline_ns() const {
  return trigger_ == Trigger::kTimer ? timer_.next_deadline_ns() : deadline_ns_;
}

CycleStart CycleScheduler::next() {
  CycleStart c;
  if (trigger_ == Trigger::kTimer) {
    const std::int64_t deadline = timer_.next_deadline_ns();
    c.wake_ns = timer_.wait();
    source_.service(c.wake_ns);
    c.t_ns = c.wake_ns;
    c.latency_ns = c.wake_ns - deadline;
  } else {
    bool held = false;         // this cycle's sample came early and is being held
    std::uint32_t wakes = 0U;  // wake-ups on data that completed no sample
    for (;;) {
      // Beyond kWakeBudget data wake-ups without a sample (a writer dribbling bytes), the
      // fd is looked at once a millisecond only: the loop cannot be kept spinning.
      constexpr std::uint32_t kWakeBudget = 64U;
      const bool throttled = wakes >= kWakeBudget;
      const std::int64_t until = throttled ? std::min(deadline_ns_, clock_.now_ns() + 1'000'000) : deadline_ns_;
      const bool readable = clock_.wait_readable_until_ns(throttled ? -1 : source_.fd(), until);
      const std::int64_t wake = clock_.now_ns();
      source_.service(wake);
      std::int64_t stamp = 0;
      if (source_.pending(stamp)) {
        const std::int64_t earliest = prev_t_ns_ + period_ns_ / kMinSpacingDiv;
        if (have_prev_ && wake < earliest) {
          if (!held) ++stats_.early_samples;
          held = true;
          deadline_ns_ = std::min(fallback_ns_, earliest);
          continue;
        }
        c.wake_ns = wake;
        c.t_ns = stamp < wake ? stamp : wake;
        c.on_sample = true;
        c.latency_ns = wake - c.t_ns;
        stats_.sample_service.record(clock_.now_ns() - c.t_ns);
        break;
      }
      if (wake >= fallback_ns_) {
        c.wake_ns = wake;
        c.t_ns = wake;
        c.latency_ns = wake - fallback_ns_;
        stats_.wake.record(c.latency_ns);
        break;
      }
      if (readable) {
        ++stats_.partial_wakes;
        ++wakes;
      }
    }
  }
  // dt from the cycles' own times (the samples' stamps in mru mode), one period first.
  c.dt_s = have_prev_ ? static_cast<double>(c.t_ns - prev_t_ns_) * 1e-9 : static_cast<double>(period_ns_) * 1e-9;
  prev_t_ns_ = c.t_ns;
  have_prev_ = true;
  return c;
}

bool CycleScheduler::end_cycle(const CycleStart& c, std::int64_t command_ns) {
  if (trigger_ == Trigger::kTimer) return timer_.end_cycle(c.wake_ns);
  const std::int64_t end = clock_.now_ns();
  const bool overrun = book_work(stats_, c.wake_ns, end, period_ns_);
  if (c.on_sample) {
    ++stats_.sample_cycles;
    stats_.sample_to_command.record(command_ns - c.t_ns);
    fallback_ns_ = c.t_ns + period_ns_ + margin_ns_;
  } else {
    ++stats_.fallback_cycles;
    fallback_ns_ += period_ns_;  // while the MRU is silent: every period on the fallback grid
  }
  skip_past(fallback_ns_, end, period_ns_, stats_);
  deadline_ns_ = fallback_ns_;
  return overrun;
}

std::string enter_realtime(int priority) {
  std::string warn;
  if (priority > 0) {
    sched_param sp{};
    sp.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      warn += std::string("SCHED_FIFO ") + std::to_string(priority) + " not available (" + std::strerror(errno) +
              "; needs CAP_SYS_NICE)";
    }
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    if (!warn.empty()) warn += "; ";
    warn += std::string("mlockall failed (") + std::strerror(errno) + "; needs CAP_IPC_LOCK or a memlock limit)";
  }
  return warn.empty() ? warn : "warning: running without real-time guarantees: " + warn;
}

}  // namespace rov::fw
