// Transfer reassembly: good sequences and every kind of malformed input.
#include <gtest/gtest.h>

#include <cstring>

#include "rov/dronecan/dronecan.hpp"

namespace rov::dronecan {
namespace {

constexpr TxMeta kMeta{16, 20, 5};

// Three frames of an esc.Status from `meta`.
struct StatusFrames {
  CanFrame f[kEscStatusFrames];
};

StatusFrames status_frames(const TxMeta& meta, std::int32_t rpm = 1234) {
  EscStatus s;
  s.error_count = 3;
  s.voltage_v = 16.5F;
  s.current_a = -2.25F;
  s.temperature_k = 310.0F;
  s.rpm = rpm;
  s.power_rating_pct = 50;
  s.esc_index = static_cast<std::uint8_t>(meta.source_node_id % 32U);
  StatusFrames out{};
  const EncodeResult r = encode_esc_status(s, meta, out.f, kEscStatusFrames);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.frame_count, kEscStatusFrames);
  return out;
}

class DroneCanReceiver : public ::testing::Test {
 protected:
  RxStatus feed(const CanFrame& f) { return rx_.accept(f, now_us_ += 100U, t_); }
  RxStatus feed_all(const CanFrame* f, std::size_t n) {
    RxStatus s = RxStatus::kDropped;
    for (std::size_t i = 0; i < n; ++i) s = feed(f[i]);
    return s;
  }
  void expect_drop(const CanFrame& f, RxDrop why) {
    const std::uint32_t before = rx_.stats().count(why);
    EXPECT_EQ(feed(f), RxStatus::kDropped);
    EXPECT_EQ(rx_.last_drop(), why) << to_string(rx_.last_drop());
    EXPECT_EQ(rx_.stats().count(why), before + 1U);
  }
  std::int32_t decoded_rpm() {
    EscStatus m;
    EXPECT_EQ(decode_esc_status(t_.payload, t_.payload_len, m), DecodeError::kOk);
    return m.rpm;
  }

  Receiver rx_;
  RxTransfer t_;
  std::uint64_t now_us_ = 1000000;
};

TEST_F(DroneCanReceiver, CompletesMultiFrameTransfer) {
  const StatusFrames s = status_frames(kMeta);
  const std::uint64_t t0 = now_us_ + 100U;
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[2]), RxStatus::kComplete);
  EXPECT_EQ(t_.data_type_id, kEscStatusType.id);
  EXPECT_EQ(t_.source_node_id, 20);
  EXPECT_EQ(t_.priority, 16);
  EXPECT_EQ(t_.transfer_id, 5);
  EXPECT_EQ(t_.timestamp_us, t0) << "time stamp of the first frame";
  EXPECT_EQ(decoded_rpm(), 1234);
  EXPECT_EQ(rx_.stats().frames, 3U);
  EXPECT_EQ(rx_.stats().transfers, 1U);
  EXPECT_EQ(rx_.stats().dropped, 0U);
}

TEST_F(DroneCanReceiver, SingleFrameNeedsNoSession) {
  NodeStatus ns;
  ns.uptime_sec = 99;
  CanFrame f[1];
  ASSERT_TRUE(encode_node_status(ns, kMeta, f, 1).ok());
  for (int i = 0; i < 40; ++i) ASSERT_EQ(feed(f[0]), RxStatus::kComplete);
  EXPECT_EQ(t_.payload_len, 7U);
  EXPECT_EQ(rx_.stats().transfers, 40U);
}

TEST_F(DroneCanReceiver, WrongToggleIsDroppedAndDuplicateTolerated) {
  const StatusFrames s = status_frames(kMeta);
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  expect_drop(s.f[1], RxDrop::kWrongToggle);  // a duplicated frame (toggle repeats)
  EXPECT_EQ(feed(s.f[2]), RxStatus::kComplete) << "the duplicate must not break the transfer";

  CanFrame bad = s.f[1];
  bad.data[7] ^= kTailToggle;
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  expect_drop(bad, RxDrop::kWrongToggle);
  expect_drop(s.f[2], RxDrop::kWrongToggle);  // the last frame has toggle 0, expected 1

  CanFrame start_toggled = s.f[0];
  start_toggled.data[7] |= kTailToggle;
  expect_drop(start_toggled, RxDrop::kWrongToggle);
}

TEST_F(DroneCanReceiver, MissingStart) {
  const StatusFrames s = status_frames(kMeta);
  expect_drop(s.f[1], RxDrop::kMissingStart);
  expect_drop(s.f[2], RxDrop::kMissingStart);
  // A completed transfer closes its session: a repeated end frame has no start.
  feed_all(s.f, 3);
  EXPECT_EQ(rx_.stats().transfers, 1U);
  expect_drop(s.f[2], RxDrop::kMissingStart);
}

TEST_F(DroneCanReceiver, LostMiddleFrame) {
  const StatusFrames s = status_frames(kMeta);
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  expect_drop(s.f[2], RxDrop::kWrongToggle);  // f[1] lost: f[2]'s toggle 0 is out of sequence
  EXPECT_EQ(rx_.stats().transfers, 0U);
}

TEST_F(DroneCanReceiver, BadCrc) {
  StatusFrames s = status_frames(kMeta);
  s.f[1].data[3] ^= 0x01U;  // one payload bit
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  expect_drop(s.f[2], RxDrop::kBadCrc);
  EXPECT_EQ(rx_.stats().transfers, 0U);

  StatusFrames c = status_frames(kMeta);
  c.f[0].data[0] ^= 0x80U;  // the CRC itself
  feed(c.f[0]);
  feed(c.f[1]);
  expect_drop(c.f[2], RxDrop::kBadCrc);
}

TEST_F(DroneCanReceiver, CrcIsSeededWithTheSignature) {
  // A RawCommand transfer relabelled as esc.Status (same payload size class) must fail the CRC.
  const std::int32_t cmd[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CanFrame f[3];
  ASSERT_TRUE(encode_raw_command(cmd, 8, kMeta, f, 3).ok());
  std::uint32_t status_id = 0;
  ASSERT_EQ(compose_message_id({kMeta.priority, kEscStatusType.id, kMeta.source_node_id}, status_id), IdError::kOk);
  for (CanFrame& x : f) x.id = status_id;
  feed(f[0]);
  feed(f[1]);
  expect_drop(f[2], RxDrop::kBadCrc);
}

TEST_F(DroneCanReceiver, TruncatedFrames) {
  StatusFrames s = status_frames(kMeta);
  CanFrame short_start = s.f[0];
  short_start.len = 7;
  short_start.data[6] = s.f[0].data[7];  // keep a start tail byte at the end
  expect_drop(short_start, RxDrop::kShortFrame);

  CanFrame short_middle = s.f[1];
  short_middle.len = 5;
  short_middle.data[4] = s.f[1].data[7];
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  expect_drop(short_middle, RxDrop::kShortFrame);
  expect_drop(s.f[2], RxDrop::kMissingStart);  // a short middle frame abandons the transfer

  // A transfer that ends early passes the framing but not the CRC / decoder.
  CanFrame early_end = s.f[1];
  early_end.data[7] |= kTailEndOfTransfer;
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  expect_drop(early_end, RxDrop::kBadCrc);

  CanFrame empty = s.f[0];
  empty.len = 0;
  expect_drop(empty, RxDrop::kBadLength);
  CanFrame too_big = s.f[0];
  too_big.len = 9;
  expect_drop(too_big, RxDrop::kBadLength);
}

TEST_F(DroneCanReceiver, TooLong) {
  // esc.Status is 14 bytes; a fourth frame makes it longer.
  StatusFrames s = status_frames(kMeta);
  CanFrame middle2 = s.f[0];
  middle2.data[7] = make_tail(false, false, false, kMeta.transfer_id);
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  CanFrame middle1 = s.f[1];
  EXPECT_EQ(feed(middle1), RxStatus::kIncomplete);  // 12 bytes
  expect_drop(middle2, RxDrop::kTooLong);           // 19 > 14

  // NodeStatus fits 7 bytes; a single frame cannot exceed it, but a multi-frame one can.
  std::uint32_t ns_id = 0;
  ASSERT_EQ(compose_message_id({16, kNodeStatusType.id, 20}, ns_id), IdError::kOk);
  CanFrame a{ns_id, 8, {0, 0, 1, 2, 3, 4, 5, make_tail(true, false, false, 1)}};
  CanFrame b{ns_id, 4, {6, 7, 8, make_tail(false, true, true, 1)}};
  EXPECT_EQ(feed(a), RxStatus::kIncomplete);
  expect_drop(b, RxDrop::kTooLong);

  // RawCommand: 20 commands (35 bytes, 6 frames) is the limit; a full-length sixth frame is too long.
  std::int32_t cmd[20] = {};
  CanFrame f[6];
  ASSERT_TRUE(encode_raw_command(cmd, 20, kMeta, f, 6).ok());
  EXPECT_EQ(feed_all(f, 6), RxStatus::kComplete);
  EXPECT_EQ(t_.payload_len, 35U);
  CanFrame sixth = f[4];  // 7 data bytes: 5 + 4 * 7 + 7 = 40 > 35
  sixth.data[7] = make_tail(false, true, true, kMeta.transfer_id);
  EXPECT_EQ(feed_all(f, 5), RxStatus::kIncomplete);
  expect_drop(sixth, RxDrop::kTooLong);
}

TEST_F(DroneCanReceiver, WrongDataTypeAndIds) {
  StatusFrames s = status_frames(kMeta);
  CanFrame unknown = s.f[0];
  ASSERT_EQ(compose_message_id({16, 1063, 20}, unknown.id), IdError::kOk);  // esc.RPMCommand: not ours
  expect_drop(unknown, RxDrop::kUnknownDataType);
  CanFrame service = s.f[0];
  service.id |= 0x80U;
  expect_drop(service, RxDrop::kServiceFrame);
  CanFrame anon = s.f[0];
  anon.id &= ~0x7FU;
  expect_drop(anon, RxDrop::kAnonymous);
  CanFrame wide = s.f[0];
  wide.id |= 0x80000000U;
  expect_drop(wide, RxDrop::kBadId);

  // A continuation frame of a different data type does not join the Status session.
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  CanFrame other = s.f[1];
  ASSERT_EQ(compose_message_id({16, kRawCommandType.id, 20}, other.id), IdError::kOk);
  expect_drop(other, RxDrop::kMissingStart);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[2]), RxStatus::kComplete);
}

TEST_F(DroneCanReceiver, CustomTypeTable) {
  static constexpr DataTypeSpec kOnlyNodeStatus[] = {kNodeStatusType};
  Receiver rx(kOnlyNodeStatus, 1);
  const StatusFrames s = status_frames(kMeta);
  RxTransfer t;
  EXPECT_EQ(rx.accept(s.f[0], 0, t), RxStatus::kDropped);
  EXPECT_EQ(rx.last_drop(), RxDrop::kUnknownDataType);
  Receiver none(nullptr, 5);
  EXPECT_EQ(none.accept(s.f[0], 0, t), RxStatus::kDropped);
  EXPECT_EQ(none.last_drop(), RxDrop::kUnknownDataType);
}

TEST_F(DroneCanReceiver, InterleavedTransfersFromTwoNodes) {
  const StatusFrames a = status_frames(TxMeta{16, 20, 7}, 1111);
  const StatusFrames b = status_frames(TxMeta{16, 21, 7}, -2222);  // same transfer id, other node
  std::int32_t rpms[2] = {};
  std::uint8_t nodes[2] = {};
  int done = 0;
  for (std::size_t i = 0; i < kEscStatusFrames; ++i) {
    for (const StatusFrames* s : {&a, &b}) {
      const RxStatus st = feed(s->f[i]);
      if (st == RxStatus::kComplete) {
        rpms[done] = decoded_rpm();
        nodes[done] = t_.source_node_id;
        ++done;
      } else {
        EXPECT_EQ(st, RxStatus::kIncomplete);
      }
    }
  }
  ASSERT_EQ(done, 2);
  EXPECT_EQ(nodes[0], 20);
  EXPECT_EQ(rpms[0], 1111);
  EXPECT_EQ(nodes[1], 21);
  EXPECT_EQ(rpms[1], -2222);
  EXPECT_EQ(rx_.stats().dropped, 0U);
}

TEST_F(DroneCanReceiver, InterleavedTypesFromOneNode) {
  const StatusFrames s = status_frames(kMeta);
  const std::int32_t cmd[8] = {10, 20, 30, 40, 50, 60, 70, 80};
  CanFrame c[3];
  ASSERT_TRUE(encode_raw_command(cmd, 8, kMeta, c, 3).ok());
  NodeStatus ns;
  CanFrame n[1];
  ASSERT_TRUE(encode_node_status(ns, kMeta, n, 1).ok());
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(c[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(n[0]), RxStatus::kComplete);
  EXPECT_EQ(t_.data_type_id, kNodeStatusType.id);
  EXPECT_EQ(feed(c[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(c[2]), RxStatus::kComplete);
  EXPECT_EQ(t_.data_type_id, kRawCommandType.id);
  RawCommand m;
  ASSERT_EQ(decode_raw_command(t_.payload, t_.payload_len, m), DecodeError::kOk);
  EXPECT_EQ(m.cmd[7], 80);
  EXPECT_EQ(feed(s.f[2]), RxStatus::kComplete);
  EXPECT_EQ(decoded_rpm(), 1234);
}

TEST_F(DroneCanReceiver, WrongTransferIdIsDroppedAndSessionKept) {
  const StatusFrames s = status_frames(TxMeta{16, 20, 5});
  const StatusFrames other = status_frames(TxMeta{16, 20, 6});
  EXPECT_EQ(feed(s.f[0]), RxStatus::kIncomplete);
  expect_drop(other.f[1], RxDrop::kWrongTransferId);
  EXPECT_EQ(feed(s.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s.f[2]), RxStatus::kComplete);
}

TEST_F(DroneCanReceiver, NewStartAbandonsUnfinishedTransfer) {
  const StatusFrames s5 = status_frames(TxMeta{16, 20, 5}, 5);
  const StatusFrames s6 = status_frames(TxMeta{16, 20, 6}, 6);
  EXPECT_EQ(feed(s5.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s5.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s6.f[0]), RxStatus::kIncomplete);
  EXPECT_EQ(rx_.stats().abandoned, 1U);
  expect_drop(s5.f[2], RxDrop::kWrongTransferId);
  EXPECT_EQ(feed(s6.f[1]), RxStatus::kIncomplete);
  EXPECT_EQ(feed(s6.f[2]), RxStatus::kComplete);
  EXPECT_EQ(decoded_rpm(), 6);
}

TEST_F(DroneCanReceiver, TransferIdWrap) {
  TransferIdCounter tid(29);
  for (int i = 0; i < 70; ++i) {
    const std::uint8_t id = tid.take();
    const StatusFrames s = status_frames(TxMeta{16, 20, id}, i);
    ASSERT_EQ(feed_all(s.f, kEscStatusFrames), RxStatus::kComplete) << i;
    EXPECT_EQ(t_.transfer_id, id);
    EXPECT_EQ(decoded_rpm(), i);
    const std::int32_t cmd[5] = {i, i, i, i, i};
    CanFrame c[2];
    ASSERT_TRUE(encode_raw_command(cmd, 5, TxMeta{7, 20, id}, c, 2).ok());
    ASSERT_EQ(feed_all(c, 2), RxStatus::kComplete);
  }
  EXPECT_EQ(tid.peek(), (29 + 70) % 32);
  EXPECT_EQ(rx_.stats().dropped, 0U);
}

TEST_F(DroneCanReceiver, SessionTimesOut) {
  Receiver rx(1000U);  // 1 ms
  const StatusFrames s = status_frames(kMeta);
  RxTransfer t;
  EXPECT_EQ(rx.accept(s.f[0], 10000, t), RxStatus::kIncomplete);
  EXPECT_EQ(rx.accept(s.f[1], 11000, t), RxStatus::kIncomplete);  // exactly the timeout: still alive
  EXPECT_EQ(rx.accept(s.f[2], 12001, t), RxStatus::kDropped);
  EXPECT_EQ(rx.last_drop(), RxDrop::kMissingStart);
  EXPECT_EQ(rx.stats().abandoned, 1U);
}

TEST_F(DroneCanReceiver, SessionSlotsAreBoundedAndReclaimed) {
  Receiver rx(1000U);
  RxTransfer t;
  // kRxSessions nodes each start a transfer and never finish it.
  for (std::size_t i = 0; i < kRxSessions; ++i) {
    const StatusFrames s = status_frames(TxMeta{16, static_cast<std::uint8_t>(1U + i), 0});
    ASSERT_EQ(rx.accept(s.f[0], 0, t), RxStatus::kIncomplete);
  }
  const StatusFrames late = status_frames(TxMeta{16, 100, 0});
  EXPECT_EQ(rx.accept(late.f[0], 500, t), RxStatus::kDropped);
  EXPECT_EQ(rx.last_drop(), RxDrop::kNoSession);
  // Once the stale sessions expire their slots are reused.
  EXPECT_EQ(rx.accept(late.f[0], 5000, t), RxStatus::kIncomplete);
  EXPECT_EQ(rx.accept(late.f[1], 5001, t), RxStatus::kIncomplete);
  EXPECT_EQ(rx.accept(late.f[2], 5002, t), RxStatus::kComplete);
  EXPECT_EQ(rx.stats().abandoned, 1U);
  rx.reset_sessions();
  rx.reset_stats();
  EXPECT_EQ(rx.stats().frames, 0U);
}

TEST_F(DroneCanReceiver, PayloadSurvivesLaterFrames) {
  const StatusFrames s = status_frames(kMeta, 4321);
  feed_all(s.f, 3);
  const RxTransfer saved = t_;
  const StatusFrames other = status_frames(TxMeta{16, 21, 0}, -1);
  feed(other.f[0]);
  EXPECT_EQ(std::memcmp(saved.payload, t_.payload, saved.payload_len), 0);
}

TEST(DroneCanRxDrop, NamesAreDistinct) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(RxDrop::kCount); ++i) {
    for (std::size_t j = i + 1U; j < static_cast<std::size_t>(RxDrop::kCount); ++j) {
      EXPECT_STRNE(to_string(static_cast<RxDrop>(i)), to_string(static_cast<RxDrop>(j)));
    }
  }
}

}  // namespace
}  // namespace rov::dronecan
