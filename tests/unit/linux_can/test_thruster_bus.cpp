// Pure logic of the SocketCAN DroneCAN thruster bus, through a fake CanIo (no kernel CAN needed):
// setpoint -> int14 mapping, ESC index map, framing and transfer ids, ENOBUFS/EAGAIN handling,
// zero-after-bus-off, error-frame classes and controller state, esc.Status / NodeStatus decoding,
// liveness, our NodeStatus at 1 Hz, malformed frames; and open() on a host without CAN.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fake_can_io.hpp"
#include "rov/hal/linux_can/dronecan_thruster_bus.hpp"

namespace rov::hal::linux_can {
namespace {

namespace dc = rov::dronecan;
using test::FakeCanIo;

constexpr std::uint8_t kNode = 10;
constexpr std::int64_t kMs = 1'000'000;

DroneCanBusConfig make_config(std::initializer_list<std::uint8_t> esc_indices) {
  DroneCanBusConfig c;
  c.interface_name = "vcan0";
  c.node_id = kNode;
  for (std::uint8_t e : esc_indices) c.thrusters[c.thruster_count++].esc_index = e;
  return c;
}

DroneCanBusConfig config8() { return make_config({0, 1, 2, 3, 4, 5, 6, 7}); }

ThrusterSetpoints setpoints(std::initializer_list<double> f) {
  ThrusterSetpoints sp;
  for (double x : f) sp.thrust[sp.count++] = x;
  return sp;
}

struct Decoded {
  std::vector<dc::RawCommand> raw;
  std::vector<std::uint8_t> raw_tid;
  std::vector<std::size_t> raw_frames;
  std::vector<dc::NodeStatus> node_status;
  std::vector<std::uint8_t> priorities;
  std::uint32_t dropped = 0;
};

/// Reassembles what the bus sent with the codec's own receiver (which checks tails, toggles and CRC).
Decoded decode_sent(const FakeCanIo& io) {
  Decoded d;
  dc::Receiver rx;
  std::size_t frames_in_transfer = 0;
  for (std::size_t i = 0; i < io.n_sent; ++i) {
    const WireFrame& w = io.sent[i];
    EXPECT_NE(w.can_id & kWireEffFlag, 0U) << "DroneCAN frames are extended";
    dc::CanFrame f{w.can_id & kWireEffMask, w.len, {}};
    std::memcpy(f.data, w.data, 8);
    ++frames_in_transfer;
    dc::RxTransfer t;
    const dc::RxStatus s = rx.accept(f, i, t);
    if (s == dc::RxStatus::kDropped) ++d.dropped;
    if (s != dc::RxStatus::kComplete) continue;
    if (t.data_type_id == dc::kRawCommandType.id) {
      dc::RawCommand m;
      EXPECT_EQ(dc::decode_raw_command(t.payload, t.payload_len, m), dc::DecodeError::kOk);
      d.raw.push_back(m);
      d.raw_tid.push_back(t.transfer_id);
      d.raw_frames.push_back(frames_in_transfer);
      d.priorities.push_back(t.priority);
    } else if (t.data_type_id == dc::kNodeStatusType.id) {
      dc::NodeStatus m;
      EXPECT_EQ(dc::decode_node_status(t.payload, t.payload_len, m), dc::DecodeError::kOk);
      d.node_status.push_back(m);
    }
    frames_in_transfer = 0;
  }
  return d;
}

std::int32_t expected_cmd(double thrust, const rov::core::ThrustCurve<double>& c = {}) {
  if (!std::isfinite(thrust)) return 0;
  return static_cast<std::int32_t>(std::lround(c.command(thrust) * 8191.0));
}

// ---- setpoint -> int14 ----

TEST(ThrusterBusMapping, ToInt14RoundsAndClamps) {
  EXPECT_EQ(DroneCanThrusterBus::to_int14(0.0), 0);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(1.0), 8191);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(-1.0), -8191);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(0.5), 4096);  // 4095.5 rounds away from zero
  EXPECT_EQ(DroneCanThrusterBus::to_int14(-0.5), -4096);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(0.25), 2048);  // 2047.75
  EXPECT_EQ(DroneCanThrusterBus::to_int14(7.0), 8191);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(-7.0), -8191);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(DroneCanThrusterBus::to_int14(std::numeric_limits<double>::infinity()), 0);
}

TEST(ThrusterBusMapping, ThrustThroughCurveToRawCommand) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk) << bus.error_text();
  // Hand-worked with the default T200 curve (u_db 0.07, 51.4 N fwd, 39.9 N rev):
  // 51.4 N -> u 1 -> 8191; 12.85 N = F_fwd/4 -> x 0.5 -> u 0.535 -> 4382.185 -> 4382;
  // -9.975 N = -F_rev/4 -> -4382; 100 N saturates; 0 N -> 0; NaN -> 0.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(bus.write(setpoints({51.4, 12.85, -9.975, -39.9, 100.0, 0.0, nan, 1.0})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  const dc::RawCommand& m = d.raw[0];
  ASSERT_EQ(m.count, 8);
  EXPECT_EQ(m.cmd[0], 8191);
  EXPECT_EQ(m.cmd[1], 4382);
  EXPECT_EQ(m.cmd[2], -4382);
  EXPECT_EQ(m.cmd[3], -8191);
  EXPECT_EQ(m.cmd[4], 8191);
  EXPECT_EQ(m.cmd[5], 0);
  EXPECT_EQ(m.cmd[6], 0);
  EXPECT_EQ(m.cmd[7], expected_cmd(1.0));
  EXPECT_GT(m.cmd[7], 573);  // the smallest thrust jumps over the deadband: 0.07 * 8191 = 573.4
  EXPECT_EQ(d.raw_frames[0], 3U);
  EXPECT_EQ(d.priorities[0], 7U);
  EXPECT_EQ(bus.counters().tx.nonfinite_setpoints, 1U);
  EXPECT_EQ(bus.counters().tx.frames, 3U);
  EXPECT_EQ(bus.counters().tx.raw_commands, 1U);
}

TEST(ThrusterBusMapping, PerThrusterCurve) {
  DroneCanBusConfig c = make_config({0, 1});
  c.thrusters[1].curve.deadband = 0.0;
  c.thrusters[1].curve.max_forward_n = 100.0;
  FakeCanIo io;
  DroneCanThrusterBus bus(c, io);
  ASSERT_EQ(bus.open(), Status::kOk);
  ASSERT_EQ(bus.write(setpoints({25.0, 25.0})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  EXPECT_EQ(d.raw[0].cmd[0], expected_cmd(25.0));
  EXPECT_EQ(d.raw[0].cmd[1], 4096);  // sqrt(25/100) = 0.5 -> 4095.5 -> 4096
}

TEST(ThrusterBusMapping, ReversedThrusterSendsTheNegatedCommandOnItsOwnIndex) {
  // Thrusters 1 and 3 (ESC 1 and 3) reversed: a positive ESC command pushes them against their
  // direction, so thrust along the direction needs the negated command. The curve is thrust along the
  // direction, so +12.85 N (F_fwd / 4) still takes the forward branch: u = 0.535 -> -4382.
  DroneCanBusConfig c = make_config({0, 1, 2, 3, 4, 5});
  c.thrusters[1].reversed = true;
  c.thrusters[3].reversed = true;
  c.thrusters[4].reversed = true;
  c.thrusters[5].reversed = true;
  FakeCanIo io;
  DroneCanThrusterBus bus(c, io);
  ASSERT_EQ(bus.open(), Status::kOk) << bus.error_text();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(bus.write(setpoints({12.85, 12.85, -9.975, -39.9, 0.0, nan})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  const dc::RawCommand& m = d.raw[0];
  ASSERT_EQ(m.count, 6);
  EXPECT_EQ(m.cmd[0], 4382);
  EXPECT_EQ(m.cmd[1], -4382);
  EXPECT_EQ(m.cmd[2], -4382);
  EXPECT_EQ(m.cmd[3], 8191);  // full reverse thrust along the direction = full positive ESC command
  EXPECT_EQ(m.cmd[4], 0);     // zero stays zero
  EXPECT_EQ(m.cmd[5], 0);     // non-finite gives zero, reversed or not
  EXPECT_EQ(bus.counters().tx.nonfinite_setpoints, 1U);
  // write_zero() is all zero whatever the signs.
  io.clear_sent();
  ASSERT_EQ(bus.write_zero(), Status::kOk);
  const Decoded z = decode_sent(io);
  ASSERT_EQ(z.raw.size(), 1U);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(z.raw[0].cmd[i], 0) << i;
}

// ---- ESC index map and framing ----

TEST(ThrusterBusMapping, EscIndexMapPlacesCommandsAndZeroesGaps) {
  FakeCanIo io;
  DroneCanThrusterBus bus(make_config({3, 0, 5}), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  EXPECT_EQ(bus.raw_command_length(), 6U);
  ASSERT_EQ(bus.write(setpoints({51.4, -39.9, 12.85})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  ASSERT_EQ(d.raw[0].count, 6);  // length = max index + 1
  EXPECT_EQ(d.raw[0].cmd[3], 8191);
  EXPECT_EQ(d.raw[0].cmd[0], -8191);
  EXPECT_EQ(d.raw[0].cmd[5], 4382);
  EXPECT_EQ(d.raw[0].cmd[1], 0);
  EXPECT_EQ(d.raw[0].cmd[2], 0);
  EXPECT_EQ(d.raw[0].cmd[4], 0);
  EXPECT_EQ(d.raw_frames[0], 2U);  // 6 x 14 bits = 11 bytes + CRC = 13 -> 2 frames
}

TEST(ThrusterBusMapping, FourThrustersFitOneFrameAndTransferIdsWrap) {
  FakeCanIo io;
  DroneCanThrusterBus bus(make_config({0, 1, 2, 3}), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  for (int i = 0; i < 40; ++i) ASSERT_EQ(bus.write(setpoints({1, 2, 3, 4})), Status::kOk);
  ASSERT_EQ(io.n_sent, 40U);
  for (std::size_t i = 0; i < io.n_sent; ++i) {
    EXPECT_EQ(io.sent[i].len, 8U);
    EXPECT_EQ(io.sent[i].data[7], 0xC0U | (i % 32U)) << i;  // single frame: start|end, tid mod 32
    // priority 7, RawCommand 1030, message, node 10
    EXPECT_EQ(io.sent[i].can_id, kWireEffFlag | (7U << 24U) | (1030U << 8U) | kNode);
  }
}

TEST(ThrusterBusMapping, EightThrustersGiveThreeFrameTransfersWithIncrementingIds) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  for (int i = 0; i < 35; ++i) ASSERT_EQ(bus.write(setpoints({1, 2, 3, 4, 5, 6, 7, 8})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 35U);
  EXPECT_EQ(d.dropped, 0U);
  for (std::size_t i = 0; i < d.raw.size(); ++i) {
    EXPECT_EQ(d.raw_tid[i], i % 32U);
    EXPECT_EQ(d.raw_frames[i], 3U);
  }
  EXPECT_EQ(bus.counters().tx.frames, 105U);
  EXPECT_EQ(bus.counters().tx.transfers, 35U);
}

TEST(ThrusterBusMapping, WriteZeroSendsAllZeroOfFullLength) {
  FakeCanIo io;
  DroneCanThrusterBus bus(make_config({0, 2, 4, 6, 1, 3, 5, 7}), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  ASSERT_EQ(bus.write_zero(), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  ASSERT_EQ(d.raw[0].count, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(d.raw[0].cmd[i], 0);
}

// ---- argument and configuration checks ----

TEST(ThrusterBusConfig, RejectsBadConfigurationsWithText) {
  FakeCanIo io;
  {
    DroneCanBusConfig c = make_config({0, 0});
    DroneCanThrusterBus bus(c, io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
    EXPECT_STREQ(bus.error_text(), "esc_index used twice");
  }
  {
    DroneCanThrusterBus bus(make_config({20}), io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
  }
  {
    DroneCanBusConfig c = config8();
    c.node_id = 0;
    DroneCanThrusterBus bus(c, io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
    c.node_id = 128;
    DroneCanThrusterBus bus2(c, io);
    EXPECT_EQ(bus2.open(), Status::kBadArgument);
  }
  {
    DroneCanThrusterBus bus(make_config({}), io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
  }
  {
    DroneCanBusConfig c = config8();
    c.thrusters[2].curve.deadband = 1.5;
    DroneCanThrusterBus bus(c, io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
  }
  {
    DroneCanBusConfig c = config8();
    c.raw_command_priority = 32;
    DroneCanThrusterBus bus(c, io);
    EXPECT_EQ(bus.open(), Status::kBadArgument);
  }
  EXPECT_EQ(io.n_sent, 0U);
}

TEST(ThrusterBusConfig, WriteBeforeOpenAndWrongCount) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  EXPECT_EQ(bus.write(setpoints({1, 2, 3, 4, 5, 6, 7, 8})), Status::kNotOpen);
  EXPECT_EQ(bus.poll(0), Status::kNotOpen);
  ASSERT_EQ(bus.open(), Status::kOk);
  EXPECT_EQ(bus.write(setpoints({1, 2, 3})), Status::kBadArgument);
  EXPECT_EQ(io.n_sent, 0U);
  EXPECT_EQ(bus.thruster_count(), 8U);
  EXPECT_EQ(bus.esc_count(), 8U);
}

// ---- full queue: never queue or retry stale setpoints ----

TEST(ThrusterBusTx, EnobufsOnFirstFrameDropsTransferAndNextWriteIsFresh) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.script_sends({IoResult::kNoBufs});
  EXPECT_EQ(bus.write(setpoints({51.4, 0, 0, 0, 0, 0, 0, 0})), Status::kBusy);
  EXPECT_EQ(io.n_sent, 0U);
  EXPECT_EQ(io.send_calls, 1U) << "the rest of the transfer is not attempted";
  EXPECT_EQ(bus.counters().tx.enobufs, 1U);
  EXPECT_EQ(bus.counters().tx.dropped_transfers, 1U);
  EXPECT_EQ(bus.counters().tx.partial_transfers, 0U);
  EXPECT_EQ(bus.next_raw_command_transfer_id(), 1U) << "the transfer id advances anyway";
  ASSERT_EQ(bus.write(setpoints({-39.9, 0, 0, 0, 0, 0, 0, 0})), Status::kOk);
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U) << "exactly one transfer: nothing stale replayed";
  EXPECT_EQ(d.raw[0].cmd[0], -8191);
  EXPECT_EQ(d.raw_tid[0], 1U);
  EXPECT_EQ(io.n_sent, 3U);
}

TEST(ThrusterBusTx, PartialMultiFrameTransferIsAbandoned) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.script_sends({IoResult::kOk, IoResult::kWouldBlock});
  EXPECT_EQ(bus.write(setpoints({51.4, 0, 0, 0, 0, 0, 0, 0})), Status::kBusy);
  EXPECT_EQ(io.n_sent, 1U);
  EXPECT_EQ(io.send_calls, 2U);
  EXPECT_EQ(bus.counters().tx.eagain, 1U);
  EXPECT_EQ(bus.counters().tx.partial_transfers, 1U);
  EXPECT_EQ(bus.counters().tx.frames, 1U);
  EXPECT_EQ(bus.counters().tx.transfers, 0U);
  ASSERT_EQ(bus.write(setpoints({12.85, 0, 0, 0, 0, 0, 0, 0})), Status::kOk);
  // A receiver sees: start frame of tid 0 (orphaned), then a complete tid 1 transfer.
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 1U);
  EXPECT_EQ(d.raw_tid[0], 1U);
  EXPECT_EQ(d.raw[0].cmd[0], 4382);
}

TEST(ThrusterBusTx, OtherSendErrorIsIoError) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.script_sends({IoResult::kError});
  EXPECT_EQ(bus.write(setpoints({1, 1, 1, 1, 1, 1, 1, 1})), Status::kIoError);
  EXPECT_EQ(bus.counters().tx.errors, 1U);
  EXPECT_EQ(bus.write(setpoints({1, 1, 1, 1, 1, 1, 1, 1})), Status::kOk);
}

// ---- error frames and zero-after-bus-off ----

TEST(ThrusterBusErrors, BusOffForcesOneZeroCommandThenResumes) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  const auto sp = setpoints({51.4, 51.4, 51.4, 51.4, 51.4, 51.4, 51.4, 51.4});
  ASSERT_EQ(bus.write(sp), Status::kOk);
  io.push_error(kErrBusOff);
  EXPECT_EQ(bus.poll(0), Status::kOk);
  EXPECT_EQ(bus.controller_state(), ControllerState::kBusOff);
  EXPECT_TRUE(bus.zero_pending());
  io.clear_sent();
  ASSERT_EQ(bus.write(sp), Status::kOk);  // forced zero
  ASSERT_EQ(bus.write(sp), Status::kOk);  // normal again
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 2U);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(d.raw[0].cmd[i], 0);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(d.raw[1].cmd[i], 8191);
  EXPECT_FALSE(bus.zero_pending());
  EXPECT_EQ(bus.counters().tx.forced_zero, 1U);
  EXPECT_EQ(bus.counters().err.bus_off, 1U);
}

TEST(ThrusterBusErrors, ZeroStaysPendingUntilItGoesOutCompletely) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  const auto sp = setpoints({20, 20, 20, 20, 20, 20, 20, 20});
  io.push_error(kErrBusOff);
  bus.poll(0);
  io.script_sends({IoResult::kNoBufs, IoResult::kOk, IoResult::kNoBufs});
  EXPECT_EQ(bus.write(sp), Status::kBusy);  // zero, refused at frame 1
  EXPECT_TRUE(bus.zero_pending());
  EXPECT_EQ(bus.write(sp), Status::kBusy);  // zero, partial (frame 1 out, frame 2 refused)
  EXPECT_TRUE(bus.zero_pending());
  io.push_error(kErrRestarted);
  bus.poll(kMs);
  EXPECT_EQ(bus.controller_state(), ControllerState::kErrorActive);
  EXPECT_EQ(bus.write(sp), Status::kOk);  // zero, complete
  EXPECT_FALSE(bus.zero_pending());
  EXPECT_EQ(bus.write(sp), Status::kOk);  // normal
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.raw.size(), 2U);
  EXPECT_EQ(d.raw[0].cmd[0], 0);
  EXPECT_EQ(d.raw[1].cmd[0], expected_cmd(20));
  EXPECT_EQ(bus.counters().tx.forced_zero, 3U);
}

TEST(ThrusterBusErrors, RestartedAloneAlsoForcesZero) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.push_error(kErrRestarted);
  bus.poll(0);
  EXPECT_TRUE(bus.zero_pending());
  io.clear_sent();
  ASSERT_EQ(bus.write(setpoints({5, 5, 5, 5, 5, 5, 5, 5})), Status::kOk);
  EXPECT_EQ(decode_sent(io).raw.at(0).cmd[3], 0);
  // write_zero also satisfies it.
  io.push_error(kErrBusOff);
  bus.poll(kMs);
  ASSERT_EQ(bus.write_zero(), Status::kOk);
  EXPECT_FALSE(bus.zero_pending());
}

TEST(ThrusterBusErrors, ControllerStateAndClassCounters) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.push_error(kErrCrtl, 0x08);  // TX warning
  bus.poll(0);
  EXPECT_EQ(bus.controller_state(), ControllerState::kErrorWarning);
  io.push_error(kErrCrtl, 0x20);  // TX passive
  bus.poll(0);
  EXPECT_EQ(bus.controller_state(), ControllerState::kErrorPassive);
  io.push_error(kErrCrtl, 0x40);  // back to active
  bus.poll(0);
  EXPECT_EQ(bus.controller_state(), ControllerState::kErrorActive);
  io.push_error(kErrCrtl, 0x01);  // RX overflow: no state change
  io.push_error(kErrAck);
  io.push_error(kErrTxTimeout);
  io.push_error(kErrAck | kErrCrtl, 0x10);
  io.push_error(0x080U);            // CAN_ERR_BUSERROR: not subscribed, counted as other
  io.push_error(kErrBusOff, 0, 3);  // wrong length: still counted, data ignored
  bus.poll(0);
  const ErrorFrameCounters& e = bus.counters().err;
  EXPECT_EQ(e.frames, 9U);
  EXPECT_EQ(e.controller, 5U);
  EXPECT_EQ(e.ack, 2U);
  EXPECT_EQ(e.tx_timeout, 1U);
  EXPECT_EQ(e.other, 1U);
  EXPECT_EQ(e.malformed, 1U);
  EXPECT_EQ(e.bus_off, 1U);
  EXPECT_EQ(bus.controller_state(), ControllerState::kBusOff);
  EXPECT_FALSE(bus.zero_pending() == false);
  EXPECT_STREQ(to_string(bus.controller_state()), "bus_off");
}

// ---- receive side ----

void push_esc_status(FakeCanIo& io, std::uint8_t esc_index, std::uint8_t node, std::uint8_t tid, std::int64_t t,
                     std::int32_t rpm = 1500) {
  dc::EscStatus s;
  s.error_count = 7;
  s.voltage_v = 16.25F;
  s.current_a = -1.5F;
  s.temperature_k = 310.0F;
  s.rpm = rpm;
  s.power_rating_pct = 42;
  s.esc_index = esc_index;
  dc::CanFrame f[dc::kEscStatusFrames];
  const dc::EncodeResult r = dc::encode_esc_status(s, dc::TxMeta{16, node, tid}, f, dc::kEscStatusFrames);
  ASSERT_TRUE(r.ok());
  io.push_rx(f, r.frame_count, t);
}

TEST(ThrusterBusRx, EscStatusMappedToThrusterAndLiveness) {
  FakeCanIo io;
  DroneCanBusConfig c = make_config({5, 2});
  DroneCanThrusterBus bus(c, io);
  ASSERT_EQ(bus.open(), Status::kOk);
  EXPECT_FALSE(bus.esc_alive(0, 0));
  const std::int64_t t0 = 1000 * kMs;
  push_esc_status(io, 5, 30, 0, t0, -2000);
  push_esc_status(io, 2, 31, 0, t0, 3000);
  push_esc_status(io, 9, 32, 0, t0);  // no thruster uses index 9
  EXPECT_EQ(bus.poll(t0), Status::kOk);
  const EscTelemetry e0 = bus.esc(0);
  EXPECT_TRUE(e0.ever_seen);
  EXPECT_EQ(e0.rpm, -2000);
  EXPECT_EQ(e0.node_id, 30U);
  EXPECT_EQ(e0.error_count, 7U);
  EXPECT_FLOAT_EQ(e0.voltage_v, 16.25F);
  EXPECT_FLOAT_EQ(e0.current_a, -1.5F);
  EXPECT_FLOAT_EQ(e0.temperature_k, 310.0F);
  EXPECT_EQ(e0.power_rating_pct, 42U);
  EXPECT_EQ(e0.last_seen_ns, t0);
  EXPECT_EQ(bus.esc(1).rpm, 3000);
  EXPECT_EQ(bus.esc(1).node_id, 31U);
  EXPECT_FALSE(bus.esc(2).ever_seen);  // out of range: default
  EXPECT_EQ(bus.counters().rx.unknown_esc_index, 1U);
  EXPECT_EQ(bus.counters().rx.esc_status, 2U);
  EXPECT_TRUE(bus.esc_alive(0, t0 + 300 * kMs));
  EXPECT_FALSE(bus.esc_alive(0, t0 + 300 * kMs + 1));
  EXPECT_FALSE(bus.esc_alive(7, t0));
}

TEST(ThrusterBusRx, NodeStatusTableAndConflict) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  dc::NodeStatus ns;
  ns.uptime_sec = 77;
  ns.health = 1;
  ns.mode = 0;
  ns.vendor_specific_status_code = 0xBEEF;
  dc::CanFrame f[1];
  ASSERT_TRUE(dc::encode_node_status(ns, dc::TxMeta{24, 30, 0}, f, 1).ok());
  io.push_rx(f, 1, 5 * kMs);
  ASSERT_TRUE(dc::encode_node_status(ns, dc::TxMeta{24, kNode, 0}, f, 1).ok());  // someone uses our id
  io.push_rx(f, 1, 5 * kMs);
  bus.poll(5 * kMs);
  const RemoteNode n = bus.remote_node(30);
  EXPECT_TRUE(n.ever_seen);
  EXPECT_EQ(n.uptime_sec, 77U);
  EXPECT_EQ(n.health, 1U);
  EXPECT_EQ(n.vendor_specific_status_code, 0xBEEFU);
  EXPECT_TRUE(bus.node_online(30, 3005 * kMs));
  EXPECT_FALSE(bus.node_online(30, 3006 * kMs));
  EXPECT_FALSE(bus.remote_node(kNode).ever_seen);
  EXPECT_EQ(bus.counters().rx.node_id_conflict, 1U);
  EXPECT_EQ(bus.counters().rx.node_status, 1U);
}

TEST(ThrusterBusRx, OwnNodeStatusAtOneHzWithHealth) {
  FakeCanIo io;
  DroneCanBusConfig c = config8();
  DroneCanThrusterBus bus(c, io);
  ASSERT_EQ(bus.open(), Status::kOk);
  const std::int64_t t0 = 123 * kMs;
  for (int k = 0; k <= 250; ++k) {  // 5 s at 50 Hz
    if (k == 100) bus.set_health(dc::NodeHealth::kWarning);
    if (k == 200) bus.set_health(dc::NodeHealth::kError);
    bus.poll(t0 + k * 20 * kMs);
  }
  const Decoded d = decode_sent(io);
  ASSERT_EQ(d.node_status.size(), 6U);  // t = 0, 1, 2, 3, 4, 5 s
  for (std::size_t i = 0; i < d.node_status.size(); ++i) {
    EXPECT_EQ(d.node_status[i].uptime_sec, i);
    EXPECT_EQ(d.node_status[i].mode, 0U);  // OPERATIONAL
  }
  EXPECT_EQ(d.node_status[1].health, 0U);
  EXPECT_EQ(d.node_status[2].health, 1U);
  EXPECT_EQ(d.node_status[4].health, 2U);
  EXPECT_EQ(io.sent[0].can_id, kWireEffFlag | (24U << 24U) | (341U << 8U) | kNode);
  EXPECT_EQ(bus.counters().tx.node_status, 6U);
  // After a 3.5 s stall, one NodeStatus, not a burst of three.
  io.clear_sent();
  bus.poll(t0 + 8500 * kMs);
  bus.poll(t0 + 8520 * kMs);
  EXPECT_EQ(decode_sent(io).node_status.size(), 1U);
}

TEST(ThrusterBusRx, MalformedFramesAreCountedAndDropped) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  WireFrame f;
  f.can_id = 0x123;  // 11-bit
  f.len = 8;
  io.push_rx(f, 0);
  f.can_id = kWireEffFlag | kWireRtrFlag | (1034U << 8U) | 30U;
  io.push_rx(f, 0);
  f.can_id = kWireEffFlag | (1034U << 8U) | 30U;
  f.len = 0;
  io.push_rx(f, 0);
  f.len = 9;
  io.push_rx(f, 0);
  f.len = 8;
  std::memset(f.data, 0xFF, 8);  // middle frame without a start
  f.data[7] = 0x05;
  io.push_rx(f, 0);
  // A complete esc.Status transfer with a corrupted CRC.
  dc::EscStatus s;
  s.esc_index = 1;
  dc::CanFrame fr[3];
  ASSERT_TRUE(dc::encode_esc_status(s, dc::TxMeta{16, 30, 3}, fr, 3).ok());
  fr[0].data[0] ^= 0x01;
  io.push_rx(fr, 3, 0);
  // A NodeStatus that is too short (single frame, 3 payload bytes).
  f.can_id = kWireEffFlag | (341U << 8U) | 30U;
  f.len = 4;
  f.data[3] = 0xC0;
  io.push_rx(f, 0);
  EXPECT_EQ(bus.poll(0), Status::kOk);
  const RxCounters& r = bus.counters().rx;
  EXPECT_EQ(r.frames, 9U);
  EXPECT_EQ(r.not_extended, 1U);
  EXPECT_EQ(r.remote, 1U);
  EXPECT_GE(r.codec, 4U);  // len 0, len 9, missing start, bad CRC
  EXPECT_EQ(r.bad_payload, 1U);
  EXPECT_EQ(r.esc_status, 0U);
  EXPECT_FALSE(bus.esc(1).ever_seen);
  EXPECT_EQ(bus.codec_stats().count(dc::RxDrop::kBadCrc), 1U);
}

TEST(ThrusterBusRx, RandomFramesNeverCrash) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  std::mt19937 rng(12345);
  const std::uint32_t types[] = {1034U, 341U, 1030U, 4242U};
  for (int round = 0; round < 200; ++round) {
    for (int i = 0; i < 100; ++i) {
      WireFrame f;
      f.can_id = (rng() & 0xE0000000U) | (rng() % 32U) << 24U | types[rng() % 4U] << 8U | (rng() % 128U);
      f.len = static_cast<std::uint8_t>(rng() % 10U);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
      io.push_rx(f, round * kMs);
    }
    bus.poll(round * kMs);
    (void)bus.write(setpoints({1, -1, 2, -2, 3, -3, 4, -4}));
  }
  EXPECT_EQ(bus.counters().rx.frames, 20000U);
}

TEST(ThrusterBusRx, ReadErrorIsReported) {
  FakeCanIo io;
  DroneCanThrusterBus bus(config8(), io);
  ASSERT_EQ(bus.open(), Status::kOk);
  io.drops = 17;
  push_esc_status(io, 0, 30, 0, 0);
  EXPECT_EQ(bus.poll(0), Status::kOk);
  EXPECT_EQ(bus.counters().rx.kernel_overflow, 17U);
  io.set_rx_error(true);
  EXPECT_EQ(bus.poll(0), Status::kIoError);
  EXPECT_EQ(bus.counters().rx.read_errors, 1U);
}

// ---- the real socket on this host ----

TEST(ThrusterBusSocket, OpenWithoutCanIsACleanError) {
  DroneCanBusConfig c = config8();
  c.interface_name = "rovnocan0";  // never exists
  DroneCanThrusterBus bus(c);
  const Status s = bus.open();
  EXPECT_EQ(s, Status::kNotOpen);
  EXPECT_FALSE(bus.is_open());
  const std::string text = bus.error_text();
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  const int err = errno;
  if (fd < 0 && err == EAFNOSUPPORT) {
    EXPECT_NE(text.find("kernel has no CAN"), std::string::npos) << text;
  } else {
    if (fd >= 0) ::close(fd);
    EXPECT_NE(text.find("no such interface"), std::string::npos) << text;
  }
  EXPECT_EQ(bus.write(setpoints({1, 1, 1, 1, 1, 1, 1, 1})), Status::kNotOpen);
  EXPECT_EQ(bus.poll(0), Status::kNotOpen);
  std::printf("open() here: %s\n", text.c_str());
}

TEST(ThrusterBusSocket, TooLongInterfaceName) {
  DroneCanBusConfig c = config8();
  c.interface_name = "a_very_long_interface_name";
  DroneCanThrusterBus bus(c);
  EXPECT_EQ(bus.open(), Status::kBadArgument);
}

}  // namespace
}  // namespace rov::hal::linux_can
