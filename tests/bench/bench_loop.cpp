// Google Benchmark: wake-up latency of the firmware's 50 Hz loop (PeriodicScheduler on
// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME)), over ROV_LOOP_BENCH_SECONDS (60 s by
// default), reported as p50 / p99 / max counters in microseconds. Run as root to get
// SCHED_FIFO and mlockall as the firmware would (a warning otherwise).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "rt_loop.hpp"

namespace {

void BM_LoopWakeLatency(benchmark::State& state) {
  const char* env = std::getenv("ROV_LOOP_BENCH_SECONDS");
  const double seconds = env != nullptr ? std::atof(env) : 60.0;
  const std::string warn = rov::fw::enter_realtime(80);
  if (!warn.empty()) std::fprintf(stderr, "%s\n", warn.c_str());
  for (auto _ : state) {
    rov::fw::MonotonicClock clock;
    rov::fw::PeriodicScheduler sched(clock, 20'000'000);
    sched.start();
    const auto cycles = static_cast<long>(seconds * 50.0);
    for (long k = 0; k < cycles; ++k) {
      const auto wake = sched.wait();
      benchmark::DoNotOptimize(wake);
      sched.end_cycle(wake);
    }
    const auto& w = sched.stats().wake;
    state.counters["p50_us"] = static_cast<double>(w.percentile_ns(0.50)) / 1e3;
    state.counters["p99_us"] = static_cast<double>(w.percentile_ns(0.99)) / 1e3;
    state.counters["max_us"] = static_cast<double>(w.max_ns()) / 1e3;
    state.counters["cycles"] = static_cast<double>(sched.stats().cycles);
    state.counters["missed"] = static_cast<double>(sched.stats().missed_periods);
    state.counters["realtime"] = warn.empty() ? 1 : 0;
  }
}
BENCHMARK(BM_LoopWakeLatency)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
