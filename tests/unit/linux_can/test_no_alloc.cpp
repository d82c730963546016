// write(), write_zero() and poll() of the thruster bus allocate nothing (tests/support/alloc_counter.cpp
// hooks operator new and, outside ASan, malloc), on a busy mixed bus through the fake CanIo.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "fake_can_io.hpp"
#include "rov/hal/linux_can/dronecan_thruster_bus.hpp"

namespace rov::hal::linux_can {
namespace {

namespace dc = rov::dronecan;

TEST(ThrusterBusNoAlloc, CounterWorks) {
  const auto before = rov::test::allocation_count();
  auto v = std::make_unique<std::vector<int>>(100, 1);
  EXPECT_GE(rov::test::allocation_count() - before, 2U);
}

TEST(ThrusterBusNoAlloc, WritePollAllocateNothing) {
  auto io = std::make_unique<test::FakeCanIo>();
  DroneCanBusConfig c;
  c.node_id = 10;
  c.thruster_count = 8;
  for (std::uint8_t i = 0; i < 8; ++i) c.thrusters[i].esc_index = i;
  auto bus = std::make_unique<DroneCanThrusterBus>(c, *io);
  ASSERT_EQ(bus->open(), Status::kOk);
  ThrusterSetpoints sp;
  sp.count = 8;
  const auto before = rov::test::allocation_count();
  for (int cycle = 0; cycle < 300; ++cycle) {
    io->clear_sent();
    for (std::uint8_t e = 0; e < 8; ++e) {
      dc::EscStatus s;
      s.esc_index = e;
      s.rpm = cycle;
      dc::CanFrame f[3];
      const dc::EncodeResult r =
          dc::encode_esc_status(s, dc::TxMeta{16, 30, static_cast<std::uint8_t>(cycle % 32)}, f, 3);
      io->push_rx(f, r.frame_count, cycle * 20'000'000LL);
    }
    if (cycle % 50 == 7) io->push_error(kErrBusOff);
    if (cycle % 13 == 0) io->script_sends({IoResult::kOk, IoResult::kNoBufs});
    (void)bus->poll(cycle * 20'000'000LL);
    for (std::size_t i = 0; i < 8; ++i) sp.thrust[i] = static_cast<double>((cycle + static_cast<int>(i)) % 80) - 40.0;
    (void)bus->write(sp);
    if (cycle % 100 == 99) (void)bus->write_zero();
  }
  const auto allocs = rov::test::allocation_count() - before;
  EXPECT_EQ(allocs, 0U);
  EXPECT_EQ(bus->counters().rx.esc_status, 2400U);
  EXPECT_GT(bus->counters().tx.enobufs, 0U);
}

}  // namespace
}  // namespace rov::hal::linux_can
