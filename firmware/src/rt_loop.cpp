#include "rt_loop.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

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

void MonotonicClock::sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::int64_t PeriodicScheduler::wait() {
  clock_.sleep_until_ns(next_ns_);
  const std::int64_t wake = clock_.now_ns();
  stats_.wake.record(wake - next_ns_);
  return wake;
}

bool PeriodicScheduler::end_cycle(std::int64_t wake_ns) {
  const std::int64_t end = clock_.now_ns();
  const std::int64_t work = end - wake_ns;
  ++stats_.cycles;
  if (work > stats_.max_cycle_ns) stats_.max_cycle_ns = work;
  const bool overrun = work * 10 > period_ns_ * 12;
  if (overrun) ++stats_.overruns;
  next_ns_ += period_ns_;
  if (next_ns_ <= end) {
    // Skip every deadline already past: the next cycle starts on the period grid after now.
    const std::int64_t behind = (end - next_ns_) / period_ns_ + 1;
    stats_.missed_periods += static_cast<std::uint64_t>(behind);
    next_ns_ += behind * period_ns_;
  }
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
