// CAN identifiers, tail bytes, bit packing, CRC and float16 of the DroneCAN codec.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "rov/dronecan/dronecan.hpp"
#include "vector_types.hpp"

namespace rov::dronecan {
namespace {

using testing::kCrcSeedVectors;
using testing::kFloat16Vectors;
using testing::kHalfToFloatVectors;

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

// ---- CAN identifier ---------------------------------------------------------------------------

TEST(DroneCanId, ComposeMatchesProtocolsMdVector) {
  std::uint32_t id = 0;
  ASSERT_EQ(compose_message_id({7, 1030, 10}, id), IdError::kOk);
  EXPECT_EQ(id, 0x0704060AU);  // hal/dronecan/PROTOCOL.md: priority 7, RawCommand, node 10
}

TEST(DroneCanId, ParseFields) {
  MessageId m;
  ASSERT_EQ(parse_message_id(0x0704060AU, m), IdError::kOk);
  EXPECT_EQ(m.priority, 7);
  EXPECT_EQ(m.data_type_id, 1030);
  EXPECT_EQ(m.source_node_id, 10);
  ASSERT_EQ(parse_message_id(0x1FFFFF7FU, m), IdError::kOk);
  EXPECT_EQ(m.priority, 31);
  EXPECT_EQ(m.data_type_id, 0xFFFF);
  EXPECT_EQ(m.source_node_id, 127);
}

TEST(DroneCanId, RoundTripOverAllFields) {
  for (unsigned prio = 0; prio <= 31; prio += 3) {
    for (unsigned dtid : {0U, 1U, 341U, 1030U, 1034U, 0x8000U, 0xFFFFU}) {
      for (unsigned node = 1; node <= 127; node += 9) {
        const MessageId in{static_cast<std::uint8_t>(prio), static_cast<std::uint16_t>(dtid),
                           static_cast<std::uint8_t>(node)};
        std::uint32_t id = 0;
        ASSERT_EQ(compose_message_id(in, id), IdError::kOk);
        EXPECT_EQ(id & ~kExtendedIdMask, 0U);
        EXPECT_EQ(id & 0x80U, 0U);
        MessageId out;
        ASSERT_EQ(parse_message_id(id, out), IdError::kOk);
        EXPECT_EQ(out.priority, in.priority);
        EXPECT_EQ(out.data_type_id, in.data_type_id);
        EXPECT_EQ(out.source_node_id, in.source_node_id);
      }
    }
  }
}

TEST(DroneCanId, ComposeRejectsBadFields) {
  std::uint32_t id = 0xDEADBEEFU;
  EXPECT_EQ(compose_message_id({32, 1030, 10}, id), IdError::kBadPriority);
  EXPECT_EQ(compose_message_id({7, 1030, 0}, id), IdError::kBadNodeId);
  EXPECT_EQ(compose_message_id({7, 1030, 128}, id), IdError::kBadNodeId);
  EXPECT_EQ(id, 0xDEADBEEFU) << "output must be untouched on error";
}

TEST(DroneCanId, ParseRejectsServiceAnonymousAndWideIds) {
  MessageId m{1, 2, 3};
  EXPECT_EQ(parse_message_id(0x0704068AU, m), IdError::kServiceFrame);  // bit 7
  EXPECT_EQ(parse_message_id(0x07040600U, m), IdError::kAnonymous);     // node 0
  EXPECT_EQ(parse_message_id(0x2704060AU, m), IdError::kNotExtended);   // bit 29
  EXPECT_EQ(parse_message_id(0x8704060AU, m), IdError::kNotExtended);   // e.g. CAN_EFF_FLAG left on
  EXPECT_EQ(m.priority, 1);
  EXPECT_EQ(m.data_type_id, 2);
  EXPECT_EQ(m.source_node_id, 3);
  EXPECT_STREQ(to_string(IdError::kServiceFrame), "service frame");
}

TEST(DroneCanTail, PackAndParse) {
  EXPECT_EQ(make_tail(true, true, false, 3), 0xC3);
  EXPECT_EQ(make_tail(true, false, false, 3), 0x83);
  EXPECT_EQ(make_tail(false, false, true, 3), 0x23);
  EXPECT_EQ(make_tail(false, true, false, 3), 0x43);
  EXPECT_EQ(make_tail(false, false, false, 35), 0x03) << "transfer id is masked to 5 bits";
  const Tail t = parse_tail(0xB5);
  EXPECT_TRUE(t.start_of_transfer);
  EXPECT_FALSE(t.end_of_transfer);
  EXPECT_TRUE(t.toggle);
  EXPECT_EQ(t.transfer_id, 21);
}

TEST(DroneCanTransferId, WrapsAt32) {
  TransferIdCounter c;
  for (unsigned i = 0; i < 70; ++i) EXPECT_EQ(c.take(), i % 32U);
  TransferIdCounter d(30);
  EXPECT_EQ(d.take(), 30);
  EXPECT_EQ(d.take(), 31);
  EXPECT_EQ(d.take(), 0);
  EXPECT_EQ(d.peek(), 1);
  EXPECT_EQ(TransferIdCounter(45).peek(), 13) << "the start value is taken modulo 32";
}

// ---- Bit packing ------------------------------------------------------------------------------

TEST(DroneCanBits, Int14SpecExample) {
  // 2000 = 0x07D0 -> LE bytes D0 07 -> the 6-bit top byte 000111 follows D0 MSB-first -> D0 1C.
  std::uint8_t buf[4] = {0xAA, 0xAA, 0xAA, 0xAA};
  BitWriter w(buf, sizeof buf);
  w.write_signed(2000, 14);
  EXPECT_EQ(w.bit_count(), 14U);
  EXPECT_EQ(w.byte_count(), 2U);
  EXPECT_EQ(buf[0], 0xD0);
  EXPECT_EQ(buf[1], 0x1C) << "the padding bits must be zero";
}

TEST(DroneCanBits, PartialLastByteGoesToTheTop) {
  std::uint8_t buf[4] = {};
  BitWriter w(buf, sizeof buf);
  w.write_unsigned(0x3, 2);    // 11
  w.write_unsigned(0x5, 3);    // 101
  w.write_unsigned(0x2, 3);    // 010
  EXPECT_EQ(buf[0], 0xEA);     // 11 101 010
  w.write_unsigned(0x1FF, 9);  // 9 bits: LE bytes FF 01 -> 11111111 then 1
  EXPECT_EQ(buf[1], 0xFF);
  EXPECT_EQ(buf[2], 0x80);
  BitReader r(buf, 3);
  EXPECT_EQ(r.read_unsigned(2), 3U);
  EXPECT_EQ(r.read_unsigned(3), 5U);
  EXPECT_EQ(r.read_unsigned(3), 2U);
  EXPECT_EQ(r.read_unsigned(9), 0x1FFU);
}

TEST(DroneCanBits, ScalarsAreLittleEndian) {
  std::uint8_t buf[8] = {};
  BitWriter w(buf, sizeof buf);
  w.write_unsigned(0x12345678U, 32);
  w.write_unsigned(0xBEEF, 16);
  EXPECT_EQ(buf[0], 0x78);
  EXPECT_EQ(buf[1], 0x56);
  EXPECT_EQ(buf[2], 0x34);
  EXPECT_EQ(buf[3], 0x12);
  EXPECT_EQ(buf[4], 0xEF);
  EXPECT_EQ(buf[5], 0xBE);
}

TEST(DroneCanBits, SignedExtremesRoundTrip) {
  for (unsigned n = 2; n <= 64; ++n) {
    const std::int64_t lo = n == 64 ? std::numeric_limits<std::int64_t>::min() : -(std::int64_t{1} << (n - 1U));
    const std::int64_t hi = n == 64 ? std::numeric_limits<std::int64_t>::max() : (std::int64_t{1} << (n - 1U)) - 1;
    for (std::int64_t v : {lo, lo + 1, std::int64_t{-1}, std::int64_t{0}, std::int64_t{1}, hi - 1, hi}) {
      std::uint8_t buf[9] = {};
      BitWriter w(buf, sizeof buf);
      w.write_unsigned(1, 1);  // misalign by one bit
      w.write_signed(v, n);
      BitReader r(buf, w.byte_count());
      EXPECT_EQ(r.read_unsigned(1), 1U);
      EXPECT_EQ(r.read_signed(n), v) << "n=" << n;
      EXPECT_FALSE(r.underflow());
    }
  }
}

TEST(DroneCanBits, RandomStreamsRoundTrip) {
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 500; ++trial) {
    std::uint8_t buf[64] = {};
    unsigned widths[24];
    std::uint64_t values[24];
    BitWriter w(buf, sizeof buf);
    for (int i = 0; i < 24; ++i) {
      widths[i] = 1U + static_cast<unsigned>(rng() % 20U);
      values[i] = rng() & ((std::uint64_t{1} << widths[i]) - 1U);
      w.write_unsigned(values[i], widths[i]);
    }
    ASSERT_FALSE(w.overflow());
    BitReader r(buf, w.byte_count());
    for (int i = 0; i < 24; ++i) ASSERT_EQ(r.read_unsigned(widths[i]), values[i]);
    EXPECT_LT(r.bits_left(), 8U);
  }
}

TEST(DroneCanBits, WriterNeverOverflowsItsBuffer) {
  std::uint8_t buf[3] = {0, 0, 0x5A};
  BitWriter w(buf, 2);
  w.write_unsigned(0x3FFF, 14);
  EXPECT_FALSE(w.overflow());
  w.write_unsigned(0x7, 3);  // 17 bits > 16
  EXPECT_TRUE(w.overflow());
  EXPECT_EQ(w.bit_count(), 14U);
  EXPECT_EQ(buf[2], 0x5A);
  w.write_unsigned(0x1, 1);  // sticky
  EXPECT_EQ(w.bit_count(), 14U);
  BitWriter bad(buf, 3);
  bad.write_unsigned(0, 0);
  EXPECT_TRUE(bad.overflow());
  BitWriter bad2(buf, 3);
  bad2.write_unsigned(0, 65);
  EXPECT_TRUE(bad2.overflow());
}

TEST(DroneCanBits, ReaderUnderflowReturnsZero) {
  const std::uint8_t buf[2] = {0xFF, 0xFF};
  BitReader r(buf, 2);
  EXPECT_EQ(r.read_unsigned(10), 0x3FFU);
  EXPECT_EQ(r.read_unsigned(7), 0U);
  EXPECT_TRUE(r.underflow());
  EXPECT_EQ(r.read_signed(2), 0);
}

// ---- CRC --------------------------------------------------------------------------------------

TEST(DroneCanCrc, CcittFalseCheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16_add(kCrcInitial, check, sizeof check), 0x29B1);
  EXPECT_EQ(crc16_add(kCrcInitial, check, 0), 0xFFFF);
  // Incremental == one shot.
  EXPECT_EQ(crc16_add(crc16_add(kCrcInitial, check, 4), check + 4, 5), 0x29B1);
}

TEST(DroneCanCrc, SignatureSeedsMatchDronecanPackage) {
  ASSERT_EQ(std::size(kCrcSeedVectors), 3U);
  const DataTypeSpec ours[] = {kRawCommandType, kEscStatusType, kNodeStatusType};
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(kCrcSeedVectors[i].name);
    EXPECT_EQ(ours[i].id, kCrcSeedVectors[i].data_type_id);
    EXPECT_EQ(ours[i].signature, kCrcSeedVectors[i].signature);
    EXPECT_EQ(crc16_signature_seed(ours[i].signature), kCrcSeedVectors[i].seed);
  }
}

TEST(DroneCanCrc, ProtocolsMdTransferCrc) {
  // Payload of cmd = [2000, -2000, 0, 8191, -8192, 1, -1, 4096]: 14 bytes.
  const std::uint8_t payload[] = {0xD0, 0x1C, 0xC3, 0x80, 0x00, 0x3F, 0xDF, 0x00, 0x80, 0x04, 0x0F, 0xFF, 0xC0, 0x10};
  EXPECT_EQ(crc16_add(crc16_signature_seed(kRawCommandType.signature), payload, sizeof payload), 0x0193);
}

// ---- float16 ----------------------------------------------------------------------------------

TEST(DroneCanFloat16, MatchesIeeeAndDronecanVectors) {
  std::size_t ties = 0;
  for (const auto& v : kFloat16Vectors) {
    const float x = f32(v.f32_bits);
    SCOPED_TRACE(::testing::Message() << "f32 0x" << std::hex << v.f32_bits << " = " << x);
    const std::uint16_t h = float16_from_float(x);
    EXPECT_EQ(h, v.ieee) << "IEEE round-to-nearest-even";
    if (v.tie) {
      ++ties;  // dronecan/libuavcan round ties away from zero; IEEE ties go to even
    } else {
      EXPECT_EQ(h, v.dronecan) << "off a tie, the reference stack must agree";
    }
  }
  EXPECT_GE(ties, 5U);
}

TEST(DroneCanFloat16, DecodeMatchesDronecanVectors) {
  for (const auto& v : kHalfToFloatVectors) {
    SCOPED_TRACE(::testing::Message() << "half 0x" << std::hex << v.half);
    const float ours = float_from_float16(v.half);
    const float ref = f32(v.f32_bits);
    if (std::isnan(ref)) {
      EXPECT_TRUE(std::isnan(ours));
    } else {
      EXPECT_EQ(bits_of(ours), v.f32_bits);
    }
  }
}

TEST(DroneCanFloat16, SpecialValues) {
  EXPECT_EQ(float16_from_float(0.0F), 0x0000);
  EXPECT_EQ(float16_from_float(-0.0F), 0x8000);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::infinity()), 0x7C00);
  EXPECT_EQ(float16_from_float(-std::numeric_limits<float>::infinity()), 0xFC00);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::quiet_NaN()), 0x7FFF);
  EXPECT_EQ(float16_from_float(65504.0F), 0x7BFF);
  EXPECT_EQ(float16_from_float(65519.99F), 0x7BFF);
  EXPECT_EQ(float16_from_float(65520.0F), 0x7C00);  // tie between 65504 and 2^16: even -> inf
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::max()), 0x7C00);
  EXPECT_EQ(float16_from_float(std::numeric_limits<float>::denorm_min()), 0x0000);
  EXPECT_EQ(float16_from_float(1.0F), 0x3C00);
  EXPECT_EQ(float16_from_float(-2.0F), 0xC000);
  EXPECT_EQ(float16_from_float(std::ldexp(1.0F, -24)), 0x0001);
  EXPECT_EQ(float16_from_float(std::ldexp(1.0F, -14)), 0x0400);
  EXPECT_TRUE(std::isinf(float_from_float16(0x7C00)));
  EXPECT_TRUE(std::isnan(float_from_float16(0x7FFF)));
  EXPECT_TRUE(std::isnan(float_from_float16(0x7C01)));
  EXPECT_TRUE(std::signbit(float_from_float16(0x8000)));
  EXPECT_EQ(float_from_float16(0x7BFF), 65504.0F);
  EXPECT_EQ(float_from_float16(0x0001), std::ldexp(1.0F, -24));
  EXPECT_EQ(float_from_float16(0x3555), 0.333251953125F);
}

// Every half value converts to float and back unchanged (NaNs stay NaN with their sign).
TEST(DroneCanFloat16, ExhaustiveRoundTrip) {
  for (std::uint32_t h = 0; h <= 0xFFFFU; ++h) {
    const auto hh = static_cast<std::uint16_t>(h);
    const float f = float_from_float16(hh);
    const std::uint16_t back = float16_from_float(f);
    if ((h & 0x7C00U) == 0x7C00U && (h & 0x03FFU) != 0U) {
      ASSERT_TRUE(std::isnan(f)) << h;
      ASSERT_EQ(back, (h & 0x8000U) | 0x7FFFU) << h;
    } else {
      ASSERT_EQ(back, hh) << std::hex << h;
    }
  }
}

// Rounding at every boundary: between each pair of adjacent finite positive halves the midpoint
// rounds to the even one, and one float ulp either side rounds to the nearer one.
TEST(DroneCanFloat16, ExhaustiveRoundToNearestEven) {
  for (std::uint16_t h = 0; h < 0x7BFFU; ++h) {
    const float lo = float_from_float16(h);
    const float hi = float_from_float16(static_cast<std::uint16_t>(h + 1U));
    const float mid = lo + (hi - lo) * 0.5F;  // exact: the midpoint needs one more bit than a half
    ASSERT_EQ(mid - lo, hi - mid);
    const std::uint16_t even = (h & 1U) == 0U ? h : static_cast<std::uint16_t>(h + 1U);
    ASSERT_EQ(float16_from_float(mid), even) << h;
    ASSERT_EQ(float16_from_float(std::nextafter(mid, 0.0F)), h) << h;
    ASSERT_EQ(float16_from_float(std::nextafter(mid, 1e9F)), static_cast<std::uint16_t>(h + 1U)) << h;
    ASSERT_EQ(float16_from_float(-mid), static_cast<std::uint16_t>(even | 0x8000U)) << h;
  }
}

}  // namespace
}  // namespace rov::dronecan
