// Google Benchmark: parse cost per telegram of rov::mru::MruParser (push + pop), for the
// NMEA $PSXN,23/24 pair and for the 10-byte EM3000 telegram. The input is built before
// the timed loop; "per_telegram" is the CPU time per telegram (push of its bytes + pop).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "rov/mru/mru_parser.hpp"

namespace {

using rov::mru::MruParser;
using rov::mru::MruSample;
using rov::mru::Protocol;

constexpr int kTelegrams = 1000;

std::string checksummed(const char* body) {
  unsigned x = 0;
  for (const char* p = body; *p != '\0'; ++p) {
    x ^= static_cast<unsigned char>(*p);
  }
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", x & 0xFFU);
  return std::string("$") + body + "*" + cs + "\r\n";
}

std::vector<std::uint8_t> nmea_stream() {
  std::string s;
  for (int i = 0; i < kTelegrams / 2; ++i) {
    char b[96];
    std::snprintf(b, sizeof b, "PSXN,23,%.2f,%.2f,%.2f,%.2f", -2.82 + 0.01 * (i % 50), 1.00 - 0.01 * (i % 30),
                  (i * 0.37) - 360.0 * static_cast<int>(i * 0.37 / 360.0), -1.66 + 0.01 * (i % 10));
    s += checksummed(b);
    std::snprintf(b, sizeof b, "PSXN,24,%.2f,%.2f,%.2f,%.2f", 1.5 - 0.1 * (i % 7), -2.25 + 0.1 * (i % 9),
                  3.0 - 0.05 * (i % 11), 0.25);
    s += checksummed(b);
  }
  return {s.begin(), s.end()};
}

std::vector<std::uint8_t> em3000_stream() {
  std::vector<std::uint8_t> v;
  for (int i = 0; i < kTelegrams; ++i) {
    const int roll = 123 + i % 100;
    const int pitch = -45 - i % 50;
    const int heave = 12;
    const int heading = (300 + i * 37) % 36000;
    const int vals[4] = {roll, pitch, heave, heading};
    v.push_back(0x90);
    v.push_back(0x90);
    for (const int x : vals) {
      v.push_back(static_cast<std::uint8_t>(static_cast<unsigned>(x) & 0xFFU));
      v.push_back(static_cast<std::uint8_t>((static_cast<unsigned>(x) >> 8U) & 0xFFU));
    }
  }
  return v;
}

void run(benchmark::State& state, Protocol protocol, const std::vector<std::uint8_t>& data, std::size_t chunk) {
  MruParser parser(protocol);
  std::int64_t stamp = 0;
  std::uint64_t samples = 0;
  double sink = 0.0;
  for (auto _ : state) {
    std::size_t done = 0;
    while (done < data.size()) {
      const std::size_t n = data.size() - done < chunk ? data.size() - done : chunk;
      std::size_t used = 0;
      while (used < n) {
        used += parser.push(data.data() + done + used, n - used, stamp);
        MruSample s;
        while (parser.pop(&s)) {
          sink += s.roll_rad;
          ++samples;
        }
      }
      done += n;
      stamp += 1'000'000;
    }
    benchmark::DoNotOptimize(sink);
  }
  if (samples < static_cast<std::uint64_t>(state.iterations()) * (kTelegrams - 1)) {
    state.SkipWithError("parser lost telegrams");
  }
  state.SetItemsProcessed(state.iterations() * kTelegrams);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(data.size()));
  // Inverted rate: CPU seconds per telegram, printed with a unit prefix (e.g. "390ns").
  state.counters["per_telegram"] = benchmark::Counter(
      static_cast<double>(kTelegrams), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_PsxnParse(benchmark::State& state) {
  static const auto data = nmea_stream();
  run(state, Protocol::kNmea, data, static_cast<std::size_t>(state.range(0)));
}
void BM_Em3000Parse(benchmark::State& state) {
  static const auto data = em3000_stream();
  run(state, Protocol::kEm3000, data, static_cast<std::size_t>(state.range(0)));
}

// Argument: bytes per push (a serial read of 64 bytes, or a 4 KiB burst).
BENCHMARK(BM_PsxnParse)->Arg(64)->Arg(4096);
BENCHMARK(BM_Em3000Parse)->Arg(64)->Arg(4096);

}  // namespace

BENCHMARK_MAIN();
