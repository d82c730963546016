// The codec allocates nothing: encoding, receiving and decoding a busy bus mix counts zero heap
// allocations (tests/support/alloc_counter.cpp hooks operator new and, outside ASan, malloc).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "rov/dronecan/dronecan.hpp"

namespace rov::dronecan {
namespace {

TEST(DroneCanNoAlloc, CounterWorks) {
  const auto before = rov::test::allocation_count();
  auto v = std::make_unique<std::vector<int>>(100, 1);
  EXPECT_GE(rov::test::allocation_count() - before, 2U) << "the hook must count, or the zero below proves nothing";
}

TEST(DroneCanNoAlloc, EncodeReceiveDecodeAllocateNothing) {
  Receiver rx;  // constructed before counting: the receiver itself is a plain object
  RxTransfer t;
  CanFrame frames[kRawCommandMaxFrames];
  TransferIdCounter tid_cmd;
  TransferIdCounter tid_status;
  std::size_t completed = 0;
  const auto before = rov::test::allocation_count();
  for (int cycle = 0; cycle < 200; ++cycle) {
    std::int32_t cmd[8];
    for (int i = 0; i < 8; ++i) cmd[i] = (cycle * 37 + i * 1000) % 16384 - 8192;
    EncodeResult r = encode_raw_command(cmd, 8, TxMeta{7, 10, tid_cmd.take()}, frames, kRawCommandMaxFrames);
    for (std::size_t i = 0; i < r.frame_count; ++i) {
      if (rx.accept(frames[i], static_cast<std::uint64_t>(cycle) * 20000U, t) == RxStatus::kComplete) {
        RawCommand m;
        completed += decode_raw_command(t.payload, t.payload_len, m) == DecodeError::kOk ? 1U : 0U;
      }
    }
    EscStatus s;
    s.rpm = cycle;
    s.voltage_v = 16.0F;
    r = encode_esc_status(s, TxMeta{16, 20, tid_status.take()}, frames, kRawCommandMaxFrames);
    for (std::size_t i = 0; i < r.frame_count; ++i) {
      if (rx.accept(frames[i], static_cast<std::uint64_t>(cycle) * 20000U + 5U, t) == RxStatus::kComplete) {
        EscStatus m;
        completed += decode_esc_status(t.payload, t.payload_len, m) == DecodeError::kOk ? 1U : 0U;
      }
    }
    NodeStatus ns;
    ns.uptime_sec = static_cast<std::uint32_t>(cycle);
    r = encode_node_status(ns, TxMeta{16, 20, 0}, frames, 1);
    if (rx.accept(frames[0], static_cast<std::uint64_t>(cycle) * 20000U + 9U, t) == RxStatus::kComplete) {
      NodeStatus m;
      completed += decode_node_status(t.payload, t.payload_len, m) == DecodeError::kOk ? 1U : 0U;
    }
    (void)float16_from_float(static_cast<float>(cycle) * 0.37F);
  }
  const auto after = rov::test::allocation_count();
  EXPECT_EQ(after - before, 0U);
  EXPECT_EQ(completed, 600U);
}

}  // namespace
}  // namespace rov::dronecan
