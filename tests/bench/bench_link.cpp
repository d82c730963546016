// Cost per 50 Hz cycle of the operator link: receiving a cycle's packets (one MANUAL_CONTROL
// and one GCS HEARTBEAT, as QGroundControl sends at 25 Hz / 1 Hz) through the receiver into a
// fake OperatorPort, and building the streams due (all of them at once: the worst cycle).
// Fake transport: no sockets, the protocol and glue cost only.
#include <benchmark/benchmark.h>

#include "fake_port.hpp"
#include "mav_test_util.hpp"
#include "operator_link.hpp"

namespace {

void BM_ReceiveCycle(benchmark::State& state) {
  rov::fw::MavlinkConfig cfg;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  rov::fw::OperatorLink link(cfg, port, tr);
  mavtest::Packer gcs;
  const auto mc = gcs.manual(1, 120, -40, 650, 10, 0x0040);
  const auto hb = gcs.heartbeat();
  std::int64_t now = 1'000'000'000;
  for (auto _ : state) {
    tr.inbox.push_back(mc);
    tr.inbox.push_back(hb);
    link.service(now);
    now += 20'000'000;
  }
  benchmark::DoNotOptimize(port.sticks);
  state.counters["messages"] = static_cast<double>(link.rx_counters().accepted);
}
BENCHMARK(BM_ReceiveCycle);

void BM_DecodeOnly(benchmark::State& state) {
  rov::mavlink::Receiver r;
  struct Sink : rov::mavlink::MessageSink {
    std::uint64_t n = 0;
    void on_message(const rov::mavlink::Message&) override { ++n; }
  } sink;
  mavtest::Packer gcs;
  const auto d = mavtest::cat({gcs.manual(1, 120, -40, 650, 10, 0x0040), gcs.heartbeat()});
  for (auto _ : state) r.feed(d.data(), d.size(), sink);
  benchmark::DoNotOptimize(sink.n);
}
BENCHMARK(BM_DecodeOnly);

void BM_SendAllStreams(benchmark::State& state) {
  rov::fw::MavlinkConfig cfg;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  tr.peer = true;
  rov::fw::OperatorLink link(cfg, port, tr);
  std::int64_t now = 1'000'000'000;
  for (auto _ : state) {
    link.send_due(now);  // 1 s apart: every stream is due every time
    now += 1'000'000'000;
    state.PauseTiming();
    tr.sent.clear();
    state.ResumeTiming();
  }
  state.counters["datagrams"] = static_cast<double>(link.counters().tx_datagrams);
}
BENCHMARK(BM_SendAllStreams);

void BM_SendTypicalCycle(benchmark::State& state) {
  rov::fw::MavlinkConfig cfg;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  tr.peer = true;
  rov::fw::OperatorLink link(cfg, port, tr);
  std::int64_t now = 1'000'000'000;
  for (auto _ : state) {
    link.send_due(now);  // 50 Hz: streams due as in flight
    now += 20'000'000;
    if (tr.sent.size() > 1000) {
      state.PauseTiming();
      tr.sent.clear();
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_SendTypicalCycle);

}  // namespace

BENCHMARK_MAIN();
