// Google Benchmark: the firmware's whole sample -> frames path per control cycle, without the
// kernel (sample_path.hpp): the bytes of a $PSXN,24 + $PSXN,23 pair through the MRU parser
// and the 23/24 pairing, ControlCycle::run_once (6-DOF MRAC step + thruster allocation, as
// FirmwareApp builds them from firmware/rov_firmware.toml and the BlueROV2 Heavy), and the
// DroneCAN RawCommand encoding into 3 CAN frames (DroneCanThrusterBus::write into a CanIo
// that keeps the frames instead of writing the socket). Every time is per cycle.
//
//   BM_ParsePair        stage 1: push the pair's bytes, pop, pair -> MotionSample
//   BM_StepAllocate     stage 2: ControlCycle::run_once on a ready sample, into a capture
//   BM_EncodeFrames     stage 3: setpoints -> thrust curve -> int14 -> RawCommand frames
//   BM_EncodeRawCommand stage 3's codec alone: rov::dronecan::encode_raw_command of int14s
//   BM_SamplePath       the whole path (compare with stage 1 + 2 + 3)
//
// Inputs cycle through kPairs precomputed telegram pairs (and the samples / setpoints they
// give), so the controller is not fed a constant. Run:
//   build/tests/bench/bench_sample_path --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "sample_path.hpp"

namespace {

using rov::bench::kPairs;
using rov::bench::SamplePath;

const char* const kConfig = ROV_SOURCE_DIR "/firmware/rov_firmware.toml";

/// Cycles run before the stage inputs are recorded (past the controller's start).
constexpr std::uint64_t kWarmupCycles = 500;

std::unique_ptr<SamplePath> make_path(benchmark::State& state) {
  std::string err;
  auto p = SamplePath::make(kConfig, err);
  if (!p) state.SkipWithError(("sample path: " + err).c_str());
  return p;
}

/// What the whole path produces for each pair after the warm-up: the sample stage 2 is fed,
/// the setpoints stage 3 is fed, and their int14 commands for the codec alone.
struct StageInputs {
  std::array<rov::hal::MotionSample, kPairs> samples{};
  std::array<rov::hal::ThrusterSetpoints, kPairs> setpoints{};
  std::array<std::array<std::int32_t, rov::dronecan::kRawCommandMaxCount>, kPairs> int14{};
  std::size_t raw_len = 0;
  bool ok = false;
};

const StageInputs& stage_inputs() {
  static const StageInputs in = [] {
    StageInputs s;
    std::string err;
    auto p = SamplePath::make(kConfig, err);
    if (!p) return s;
    bool controlled = true;
    for (std::uint64_t k = 0; k < kWarmupCycles + kPairs; ++k) {
      const rov::hal::CycleReport r = p->cycle(k);
      if (k < kWarmupCycles) continue;
      const std::size_t i = static_cast<std::size_t>(k % kPairs);
      controlled = controlled && r.controlled;
      s.samples[i] = p->full.last_sample();
      s.setpoints[i] = p->full.last_setpoints();
    }
    // The int14 commands as DroneCanThrusterBus::write() computes them.
    const auto bc = rov::bench::bus_config(p->cfg);
    for (std::size_t i = 0; i < kPairs; ++i) {
      for (std::size_t j = 0; j < bc.thruster_count; ++j) {
        const auto& ch = bc.thrusters[j];
        const double u = ch.curve.command(s.setpoints[i].thrust[j]);
        s.int14[i][ch.esc_index] = rov::hal::linux_can::DroneCanThrusterBus::to_int14(ch.reversed ? -u : u);
      }
    }
    s.raw_len = p->bus.raw_command_length();
    s.ok = controlled && s.raw_len > 0;
    return s;
  }();
  return in;
}

void BM_ParsePair(benchmark::State& state) {
  auto p = make_path(state);
  if (!p) return;
  std::uint64_t k = 0, missing = 0;
  rov::hal::MotionSample s;
  for (auto _ : state) {
    if (!p->parse_pair(k++, s)) ++missing;
    benchmark::DoNotOptimize(s);
    benchmark::ClobberMemory();
  }
  if (missing != 0 || p->mru.rates_attached() != k) state.SkipWithError("a pair gave no sample or no rates");
  state.counters["bytes_per_pair"] = static_cast<double>(p->telegrams.text().size()) / static_cast<double>(kPairs);
}
BENCHMARK(BM_ParsePair);

void BM_StepAllocate(benchmark::State& state) {
  const StageInputs& in = stage_inputs();
  if (!in.ok) {
    state.SkipWithError("stage inputs: the warm-up failed");
    return;
  }
  auto p = make_path(state);
  if (!p) return;
  std::uint64_t k = 0, refused = 0;
  for (auto _ : state) {
    const rov::hal::CycleReport r = p->step_allocate(k, in.samples[static_cast<std::size_t>(k % kPairs)]);
    ++k;
    if (!r.controlled) ++refused;
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(p->capture.last);
    benchmark::ClobberMemory();
  }
  if (refused != 0) state.SkipWithError("a cycle sent zero thrust (refused, stale or non-finite)");
}
BENCHMARK(BM_StepAllocate);

void BM_EncodeFrames(benchmark::State& state) {
  const StageInputs& in = stage_inputs();
  if (!in.ok) {
    state.SkipWithError("stage inputs: the warm-up failed");
    return;
  }
  auto p = make_path(state);
  if (!p) return;
  std::uint64_t k = 0, failed = 0;
  for (auto _ : state) {
    const rov::hal::Status st = p->encode(in.setpoints[static_cast<std::size_t>(k++ % kPairs)]);
    if (st != rov::hal::Status::kOk) ++failed;
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(p->can.frame(p->can.sent() - 1));
    benchmark::ClobberMemory();
  }
  if (failed != 0) state.SkipWithError("a write failed");
  state.counters["frames_per_cycle"] = k > 0 ? static_cast<double>(p->can.sent()) / static_cast<double>(k) : 0.0;
}
BENCHMARK(BM_EncodeFrames);

void BM_EncodeRawCommand(benchmark::State& state) {
  const StageInputs& in = stage_inputs();
  if (!in.ok) {
    state.SkipWithError("stage inputs: the warm-up failed");
    return;
  }
  rov::dronecan::TransferIdCounter tid;
  rov::dronecan::CanFrame frames[rov::dronecan::kRawCommandMaxFrames];
  std::uint64_t k = 0, failed = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    const rov::dronecan::TxMeta meta{rov::dronecan::kPriorityEscCommand, 10, tid.take()};
    const rov::dronecan::EncodeResult r =
        rov::dronecan::encode_raw_command(in.int14[static_cast<std::size_t>(k++ % kPairs)].data(), in.raw_len, meta,
                                          frames, rov::dronecan::kRawCommandMaxFrames);
    if (!r.ok()) ++failed;
    n = r.frame_count;
    benchmark::DoNotOptimize(frames);
    benchmark::ClobberMemory();
  }
  if (failed != 0) state.SkipWithError("encode_raw_command failed");
  state.counters["frames_per_cycle"] = static_cast<double>(n);
}
BENCHMARK(BM_EncodeRawCommand);

void BM_SamplePath(benchmark::State& state) {
  auto p = make_path(state);
  if (!p) return;
  std::uint64_t k = 0, uncontrolled = 0;
  for (auto _ : state) {
    const rov::hal::CycleReport r = p->cycle(k++);
    if (!r.controlled) ++uncontrolled;
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(p->can.frame(p->can.sent() - 1));
    benchmark::ClobberMemory();
  }
  // The first cycle has a sample and is controlled too (nothing is stale at the start).
  if (uncontrolled != 0) state.SkipWithError("a cycle sent zero thrust (refused, stale or non-finite)");
  state.counters["frames_per_cycle"] = k > 0 ? static_cast<double>(p->can.sent()) / static_cast<double>(k) : 0.0;
}
BENCHMARK(BM_SamplePath);

}  // namespace

BENCHMARK_MAIN();
