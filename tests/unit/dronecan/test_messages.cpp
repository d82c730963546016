// Message encoders and decoders against hal/dronecan/PROTOCOL.md and the dronecan Python package.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "rov/dronecan/dronecan.hpp"
#include "vector_types.hpp"

namespace rov::dronecan {
namespace {

using testing::EscStatusBits;
using testing::kEscStatusVectors;
using testing::kNodeStatusVectors;
using testing::kRawCommandVectors;

float f32(std::uint32_t bits) {
  float f = 0.0F;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::uint32_t bits_of(float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

void expect_frame_eq(const CanFrame& got, const CanFrame& want, std::size_t index) {
  SCOPED_TRACE(::testing::Message() << "frame " << index);
  EXPECT_EQ(got.id, want.id);
  ASSERT_EQ(got.len, want.len);
  for (std::size_t i = 0; i < want.len; ++i) EXPECT_EQ(got.data[i], want.data[i]) << "byte " << i;
  for (std::size_t i = want.len; i < kMaxFrameBytes; ++i) EXPECT_EQ(got.data[i], 0U) << "unused byte " << i;
}

// Feeds frames to a fresh receiver; returns the completed transfer (fails the test otherwise).
RxTransfer reassemble(const CanFrame* frames, std::size_t n) {
  Receiver rx;
  RxTransfer t;
  for (std::size_t i = 0; i < n; ++i) {
    const RxStatus s = rx.accept(frames[i], 1000U * i, t);
    EXPECT_EQ(s, i + 1U == n ? RxStatus::kComplete : RxStatus::kIncomplete)
        << "frame " << i << ": " << to_string(rx.last_drop());
  }
  return t;
}

// ---- RawCommand -------------------------------------------------------------------------------

TEST(DroneCanRawCommand, ProtocolsMdSingleFrame) {
  const std::int32_t cmd[] = {2000, -2000, 0, 8191};
  CanFrame f[kRawCommandMaxFrames] = {};
  const EncodeResult r = encode_raw_command(cmd, 4, TxMeta{7, 10, 3}, f, kRawCommandMaxFrames);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  ASSERT_EQ(r.frame_count, 1U);
  const CanFrame want{0x0704060AU, 8, {0xD0, 0x1C, 0xC3, 0x80, 0x00, 0x3F, 0xDF, 0xC3}};
  expect_frame_eq(f[0], want, 0);
}

TEST(DroneCanRawCommand, ProtocolsMdThreeFrames) {
  const std::int32_t cmd[] = {2000, -2000, 0, 8191, -8192, 1, -1, 4096};
  CanFrame f[3] = {};
  const EncodeResult r = encode_raw_command(cmd, 8, TxMeta{7, 10, 3}, f, 3);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  ASSERT_EQ(r.frame_count, 3U);
  const CanFrame want[3] = {{0x0704060AU, 8, {0x93, 0x01, 0xD0, 0x1C, 0xC3, 0x80, 0x00, 0x83}},
                            {0x0704060AU, 8, {0x3F, 0xDF, 0x00, 0x80, 0x04, 0x0F, 0xFF, 0x23}},
                            {0x0704060AU, 3, {0xC0, 0x10, 0x43}}};
  for (std::size_t i = 0; i < 3; ++i) expect_frame_eq(f[i], want[i], i);
  EXPECT_EQ(f[0].data[0] | (f[0].data[1] << 8), 0x0193) << "transfer CRC, little-endian";
}

TEST(DroneCanRawCommand, MatchesDronecanVectors) {
  ASSERT_GE(std::size(kRawCommandVectors), 30U);
  for (const auto& v : kRawCommandVectors) {
    SCOPED_TRACE(v.name);
    CanFrame f[kRawCommandMaxFrames] = {};
    const EncodeResult r =
        encode_raw_command(v.cmd, v.count, TxMeta{v.priority, v.node_id, v.transfer_id}, f, kRawCommandMaxFrames);
    ASSERT_TRUE(r.ok()) << to_string(r.error);
    ASSERT_EQ(r.frame_count, v.frame_count);
    EXPECT_EQ(r.frame_count, raw_command_frame_count(v.count));
    for (std::size_t i = 0; i < v.frame_count; ++i) expect_frame_eq(f[i], v.frames[i], i);

    // Decode the reference frames and compare with what dronecan itself decodes.
    const RxTransfer t = reassemble(v.frames, v.frame_count);
    EXPECT_EQ(t.data_type_id, kRawCommandType.id);
    EXPECT_EQ(t.source_node_id, v.node_id);
    EXPECT_EQ(t.transfer_id, v.transfer_id);
    EXPECT_EQ(t.priority, v.priority);
    RawCommand m;
    ASSERT_EQ(decode_raw_command(t.payload, t.payload_len, m), DecodeError::kOk);
    ASSERT_EQ(m.count, v.count);
    for (std::size_t i = 0; i < v.count; ++i) EXPECT_EQ(m.cmd[i], v.decoded[i]) << "cmd " << i;
  }
}

TEST(DroneCanRawCommand, ClampsToInt14) {
  const std::int32_t cmd[] = {8192, -8193, std::numeric_limits<std::int32_t>::max(),
                              std::numeric_limits<std::int32_t>::min()};
  CanFrame f[1];
  ASSERT_TRUE(encode_raw_command(cmd, 4, TxMeta{7, 10, 0}, f, 1).ok());
  RawCommand m;
  ASSERT_EQ(decode_raw_command(f[0].data, f[0].len - 1U, m), DecodeError::kOk);
  ASSERT_EQ(m.count, 4);
  EXPECT_EQ(m.cmd[0], 8191);
  EXPECT_EQ(m.cmd[1], -8192);
  EXPECT_EQ(m.cmd[2], 8191);
  EXPECT_EQ(m.cmd[3], -8192);
}

TEST(DroneCanRawCommand, FrameCounts) {
  EXPECT_EQ(raw_command_frame_count(1), 1U);
  EXPECT_EQ(raw_command_frame_count(4), 1U);
  EXPECT_EQ(raw_command_frame_count(5), 2U);   // 9 bytes + CRC = 11 -> 2 frames
  EXPECT_EQ(raw_command_frame_count(8), 3U);   // 14 + 2 = 16 -> 3 frames
  EXPECT_EQ(raw_command_frame_count(20), 6U);  // 35 + 2 = 37 -> 6 frames
  EXPECT_EQ(kRawCommandMaxFrames, 6U);
}

TEST(DroneCanRawCommand, RoundTripEveryCountAndMeta) {
  for (std::size_t n = 1; n <= kRawCommandMaxCount; ++n) {
    std::int32_t cmd[kRawCommandMaxCount];
    for (std::size_t i = 0; i < n; ++i) cmd[i] = static_cast<std::int32_t>((i * 2731U) % 16384U) - 8192;
    const TxMeta meta{static_cast<std::uint8_t>(n % 32U), static_cast<std::uint8_t>(1U + n * 6U),
                      static_cast<std::uint8_t>((n * 7U) % 32U)};
    CanFrame f[kRawCommandMaxFrames];
    const EncodeResult r = encode_raw_command(cmd, n, meta, f, kRawCommandMaxFrames);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.frame_count, raw_command_frame_count(n));
    for (std::size_t i = 0; i + 1U < r.frame_count; ++i) EXPECT_EQ(f[i].len, 8U);
    const RxTransfer t = reassemble(f, r.frame_count);
    EXPECT_EQ(t.priority, meta.priority);
    EXPECT_EQ(t.source_node_id, meta.source_node_id);
    EXPECT_EQ(t.transfer_id, meta.transfer_id);
    RawCommand m;
    ASSERT_EQ(decode_raw_command(t.payload, t.payload_len, m), DecodeError::kOk);
    ASSERT_EQ(m.count, n);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(m.cmd[i], cmd[i]);
  }
}

TEST(DroneCanRawCommand, EncoderErrors) {
  const std::int32_t cmd[21] = {};
  CanFrame f[kRawCommandMaxFrames + 1];
  f[0].id = 0x55U;
  EXPECT_EQ(encode_raw_command(cmd, 0, TxMeta{7, 10, 0}, f, 6).error, EncodeError::kBadCount);
  EXPECT_EQ(encode_raw_command(cmd, 21, TxMeta{7, 10, 0}, f, 7).error, EncodeError::kBadCount);
  EXPECT_EQ(encode_raw_command(nullptr, 4, TxMeta{7, 10, 0}, f, 6).error, EncodeError::kBadCount);
  EXPECT_EQ(encode_raw_command(cmd, 4, TxMeta{32, 10, 0}, f, 6).error, EncodeError::kBadPriority);
  EXPECT_EQ(encode_raw_command(cmd, 4, TxMeta{7, 0, 0}, f, 6).error, EncodeError::kBadNodeId);
  EXPECT_EQ(encode_raw_command(cmd, 4, TxMeta{7, 128, 0}, f, 6).error, EncodeError::kBadNodeId);
  EXPECT_EQ(encode_raw_command(cmd, 4, TxMeta{7, 10, 32}, f, 6).error, EncodeError::kBadTransferId);
  EXPECT_EQ(encode_raw_command(cmd, 8, TxMeta{7, 10, 0}, f, 2).error, EncodeError::kBufferTooSmall);
  EXPECT_EQ(encode_raw_command(cmd, 1, TxMeta{7, 10, 0}, f, 0).error, EncodeError::kBufferTooSmall);
  EXPECT_EQ(encode_raw_command(cmd, 1, TxMeta{7, 10, 0}, nullptr, 1).error, EncodeError::kBufferTooSmall);
  EXPECT_EQ(f[0].id, 0x55U) << "nothing written on error";
  EXPECT_EQ(encode_raw_command(cmd, 8, TxMeta{7, 10, 0}, f, 2).frame_count, 0U);
}

TEST(DroneCanRawCommand, DecoderRejectsBadLengths) {
  std::uint8_t p[kRawCommandType.max_payload + 1] = {};
  RawCommand m;
  m.count = 99;
  EXPECT_EQ(decode_raw_command(p, 0, m), DecodeError::kOk);  // empty array is valid DSDL
  EXPECT_EQ(m.count, 0);
  EXPECT_EQ(decode_raw_command(p, 1, m), DecodeError::kBadPadding);  // 8 bits: no whole int14
  EXPECT_EQ(decode_raw_command(p, 3, m), DecodeError::kBadPadding);  // 24 = 14 + 10
  EXPECT_EQ(decode_raw_command(p, 2, m), DecodeError::kOk);
  EXPECT_EQ(m.count, 1);
  EXPECT_EQ(decode_raw_command(p, 35, m), DecodeError::kOk);
  EXPECT_EQ(m.count, 20);
  EXPECT_EQ(decode_raw_command(p, 36, m), DecodeError::kTooLong);
}

// ---- NodeStatus -------------------------------------------------------------------------------

TEST(DroneCanNodeStatus, MatchesDronecanVectors) {
  ASSERT_GE(std::size(kNodeStatusVectors), 10U);
  for (const auto& v : kNodeStatusVectors) {
    SCOPED_TRACE(v.name);
    CanFrame f[1] = {};
    const EncodeResult r = encode_node_status(v.input, TxMeta{v.priority, v.node_id, v.transfer_id}, f, 1);
    ASSERT_TRUE(r.ok()) << to_string(r.error);
    ASSERT_EQ(r.frame_count, 1U);
    expect_frame_eq(f[0], v.frame, 0);

    const RxTransfer t = reassemble(&v.frame, 1);
    NodeStatus m;
    ASSERT_EQ(decode_node_status(t.payload, t.payload_len, m), DecodeError::kOk);
    EXPECT_EQ(m.uptime_sec, v.decoded.uptime_sec);
    EXPECT_EQ(m.health, v.decoded.health);
    EXPECT_EQ(m.mode, v.decoded.mode);
    EXPECT_EQ(m.sub_mode, v.decoded.sub_mode);
    EXPECT_EQ(m.vendor_specific_status_code, v.decoded.vendor_specific_status_code);
  }
}

TEST(DroneCanNodeStatus, DecoderLengths) {
  const std::uint8_t p[8] = {};
  NodeStatus m;
  EXPECT_EQ(decode_node_status(p, 6, m), DecodeError::kTooShort);
  EXPECT_EQ(decode_node_status(p, 8, m), DecodeError::kTooLong);
  EXPECT_EQ(decode_node_status(p, 7, m), DecodeError::kOk);
}

TEST(DroneCanNodeStatus, EnumsMatchDsdl) {
  NodeStatus s;
  s.uptime_sec = 77;
  s.health = static_cast<std::uint8_t>(NodeHealth::kCritical);
  s.mode = static_cast<std::uint8_t>(NodeMode::kOffline);
  CanFrame f[1];
  ASSERT_TRUE(encode_node_status(s, TxMeta{16, 42, 9}, f, 1).ok());
  EXPECT_EQ(f[0].len, 8U);
  EXPECT_EQ(f[0].id, (16U << 24U) | (341U << 8U) | 42U);
  EXPECT_EQ(f[0].data[4], 0xF8) << "health 3 (11) then mode 7 (111) then sub_mode 0 (000)";
  EXPECT_EQ(f[0].data[7], 0xC9);
}

// ---- esc.Status -------------------------------------------------------------------------------

void expect_float_bits(float got, std::uint32_t want_bits, const char* what) {
  const float want = f32(want_bits);
  if (std::isnan(want)) {
    EXPECT_TRUE(std::isnan(got)) << what;
  } else {
    EXPECT_EQ(bits_of(got), want_bits) << what << ": got " << got << " want " << want;
  }
}

EscStatus from_bits(const EscStatusBits& b) {
  EscStatus s;
  s.error_count = b.error_count;
  s.voltage_v = f32(b.voltage_bits);
  s.current_a = f32(b.current_bits);
  s.temperature_k = f32(b.temperature_bits);
  s.rpm = b.rpm;
  s.power_rating_pct = static_cast<std::uint8_t>(b.power_rating_pct);
  s.esc_index = static_cast<std::uint8_t>(b.esc_index);
  return s;
}

TEST(DroneCanEscStatus, DecodesDronecanVectors) {
  ASSERT_GE(std::size(kEscStatusVectors), 20U);
  for (const auto& v : kEscStatusVectors) {
    SCOPED_TRACE(v.name);
    ASSERT_EQ(v.frame_count, kEscStatusFrames);
    const RxTransfer t = reassemble(v.frames, v.frame_count);
    EXPECT_EQ(t.data_type_id, kEscStatusType.id);
    EXPECT_EQ(t.source_node_id, v.node_id);
    EXPECT_EQ(t.transfer_id, v.transfer_id);
    ASSERT_EQ(t.payload_len, 14U);
    EscStatus m;
    ASSERT_EQ(decode_esc_status(t.payload, t.payload_len, m), DecodeError::kOk);
    EXPECT_EQ(m.error_count, v.decoded.error_count);
    expect_float_bits(m.voltage_v, v.decoded.voltage_bits, "voltage");
    expect_float_bits(m.current_a, v.decoded.current_bits, "current");
    expect_float_bits(m.temperature_k, v.decoded.temperature_bits, "temperature");
    EXPECT_EQ(m.rpm, v.decoded.rpm);
    EXPECT_EQ(m.power_rating_pct, v.decoded.power_rating_pct);
    EXPECT_EQ(m.esc_index, v.decoded.esc_index);
    EXPECT_EQ((m.nonfinite & kEscVoltageNonFinite) != 0, !std::isfinite(m.voltage_v));
    EXPECT_EQ((m.nonfinite & kEscCurrentNonFinite) != 0, !std::isfinite(m.current_a));
    EXPECT_EQ((m.nonfinite & kEscTemperatureNonFinite) != 0, !std::isfinite(m.temperature_k));
  }
}

TEST(DroneCanEscStatus, EncoderMatchesDronecanVectors) {
  std::size_t from_input = 0;
  for (const auto& v : kEscStatusVectors) {
    SCOPED_TRACE(v.name);
    const TxMeta meta{v.priority, v.node_id, v.transfer_id};
    CanFrame f[kEscStatusFrames] = {};
    // The decoded values are exact halves: re-encoding them must give dronecan's bytes.
    EncodeResult r = encode_esc_status(from_bits(v.decoded), meta, f, kEscStatusFrames);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.frame_count, v.frame_count);
    for (std::size_t i = 0; i < v.frame_count; ++i) expect_frame_eq(f[i], v.frames[i], i);
    // From the raw inputs where both stacks round and saturate alike.
    if (v.same_float16_rule) {
      ++from_input;
      r = encode_esc_status(from_bits(v.input), meta, f, kEscStatusFrames);
      ASSERT_TRUE(r.ok());
      for (std::size_t i = 0; i < v.frame_count; ++i) expect_frame_eq(f[i], v.frames[i], i);
    }
  }
  EXPECT_GE(from_input, 15U);
}

TEST(DroneCanEscStatus, SaturatedCastKeepsInfinityAndNan) {
  EscStatus s;
  s.voltage_v = std::numeric_limits<float>::infinity();
  s.current_a = -1e9F;
  s.temperature_k = std::numeric_limits<float>::quiet_NaN();
  s.rpm = -1000000;
  s.power_rating_pct = 255;
  s.esc_index = 255;
  CanFrame f[3];
  ASSERT_TRUE(encode_esc_status(s, TxMeta{16, 5, 0}, f, 3).ok());
  const RxTransfer t = reassemble(f, 3);
  EscStatus m;
  ASSERT_EQ(decode_esc_status(t.payload, t.payload_len, m), DecodeError::kOk);
  EXPECT_TRUE(std::isinf(m.voltage_v) && m.voltage_v > 0.0F);
  EXPECT_EQ(m.current_a, -65504.0F);
  EXPECT_TRUE(std::isnan(m.temperature_k));
  EXPECT_EQ(m.nonfinite, kEscVoltageNonFinite | kEscTemperatureNonFinite);
  EXPECT_EQ(m.rpm, -131072);
  EXPECT_EQ(m.power_rating_pct, 127);
  EXPECT_EQ(m.esc_index, 31);
}

TEST(DroneCanEscStatus, DecoderLengths) {
  const std::uint8_t p[15] = {};
  EscStatus m;
  EXPECT_EQ(decode_esc_status(p, 13, m), DecodeError::kTooShort);
  EXPECT_EQ(decode_esc_status(p, 15, m), DecodeError::kTooLong);
  EXPECT_EQ(decode_esc_status(p, 14, m), DecodeError::kOk);
  EXPECT_EQ(m.nonfinite, 0);
}

TEST(DroneCanEscStatus, IsAlwaysThreeFrames) {
  EscStatus s;
  CanFrame f[3];
  const EncodeResult r = encode_esc_status(s, TxMeta{16, 5, 0}, f, 3);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame_count, 3U);
  EXPECT_EQ(encode_esc_status(s, TxMeta{16, 5, 0}, f, 2).error, EncodeError::kBufferTooSmall);
}

}  // namespace
}  // namespace rov::dronecan
