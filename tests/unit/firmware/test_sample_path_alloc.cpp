// The firmware's sample -> frames path allocates nothing per cycle: the bytes of a $PSXN,24 +
// $PSXN,23 pair through the MRU parser and pairing, ControlCycle::run_once (6-DOF controller step
// and allocation as FirmwareApp builds them), and the DroneCAN RawCommand frames, the same code
// bench_sample_path times (tests/bench/sample_path.hpp). tests/support/alloc_counter.cpp hooks
// operator new and, outside ASan, the malloc family.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "sample_path.hpp"

namespace {

constexpr const char* kConfig = ROV_SOURCE_DIR "/firmware/rov_firmware.toml";
constexpr std::uint64_t kCycles = 1000;

TEST(SamplePathNoAlloc, CounterWorks) {
  const auto before = rov::test::allocation_count();
  auto v = std::make_unique<std::vector<int>>(100, 1);
  EXPECT_GE(rov::test::allocation_count() - before, 2U);
}

TEST(SamplePathNoAlloc, ThousandCyclesAllocateNothing) {
  std::string err;
  auto p = rov::bench::SamplePath::make(kConfig, err);
  ASSERT_TRUE(p) << err;
  std::uint64_t controlled = 0;
  const auto before = rov::test::allocation_count();
  for (std::uint64_t k = 0; k < kCycles; ++k) {
    if (p->cycle(k).controlled) ++controlled;
  }
  const auto allocs = rov::test::allocation_count() - before;
  EXPECT_EQ(allocs, 0U);
  // ... and it really ran the whole path every cycle: one paired sample, a controlled step, a
  // complete 3-frame RawCommand transfer (8 ESCs).
  EXPECT_EQ(controlled, kCycles);
  EXPECT_EQ(p->mru.samples(), kCycles);
  EXPECT_EQ(p->mru.rates_attached(), kCycles);
  EXPECT_EQ(p->mru.parser().counters().checksum_errors, 0U);
  EXPECT_EQ(p->full.counters().stale_cycles, 0U);
  EXPECT_EQ(p->bus.counters().tx.raw_commands, kCycles);
  EXPECT_EQ(p->can.sent(), 3U * kCycles);
}

}  // namespace
