// MS5837-30BA compensation and PROM CRC-4 against the datasheet's worked example and an
// independent Python implementation (gen_vectors.py: unbounded integers, floor division,
// CRC by polynomial long division; the ctest ms5837_vectors_up_to_date regenerates the block
// below and fails if it differs).
#include <gtest/gtest.h>

#include <cstdint>
#include <string_view>

#include "rov/ms5837/ms5837.hpp"

namespace rov::ms5837 {
namespace {

struct PromVector {
  const char* name;
  std::uint16_t w[7];
  int crc;
};
struct CompVector {
  const char* name;
  std::uint16_t w[7];
  std::uint32_t d1;
  std::uint32_t d2;
  // dT, TEMP, OFF, SENS, P1, Ti, OFFi, SENSi, TEMP2, P2
  std::int64_t v[10];
};

// clang-format off
// BEGIN gen_vectors.py (do not edit by hand)
// PROMs: name, C0..C6 (C0 with the CRC nibble), crc4
const PromVector kPromVectors[] = {
    {"datasheet", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 9},
    {"other", {0x8123, 0xB524, 0xABCD, 0x7183, 0x6CC2, 0x7B41, 0x6E05}, 8},
    {"all_zero", {0x0000, 0x0000, 0x0000, 0x0000, 0x0000, 0x0000, 0x0000}, 0},
    {"all_ones", {0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF}, 11},
};
// Compensation: name, C0..C6, D1, D2, dT, TEMP, OFF, SENS, P1, Ti, OFFi, SENSi, TEMP2, P2
const CompVector kCompVectors[] = {
    {"datasheet_vector", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4958179, 6815414, {-5962, 1981, 2381323464, 1145816755, 39998, 0, 541, 225, 1981, 39998}},
    {"high_31c", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4958179, 7200000, {378624, 3180, 2448487804, 1176355288, 40613, 2, 87025, 0, 3178, 40623}},
    {"high_boundary_2000", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4958179, 6821376, {0, 2000, 2382364672, 1146290176, 40007, 0, 0, 0, 2000, 40007}},
    {"low_boundary_1999", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4958179, 6821375, {-1, 1999, 2382364497, 1146290096, 40007, 0, 1, 0, 1999, 40007}},
    {"low_minus_5c", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4500000, 6000000, {-821376, -561, 2238919054, 1081067788, 9863, 235, 9838081, 4099200, -796, 9990}},
    {"low_boundary_minus1500", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4500000, 5698446, {-1122930, -1500, 2186255474, 1057122515, 10019, 440, 18375000, 7656250, -1940, 10257}},
    {"very_low_boundary", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4500000, 5698445, {-1122931, -1501, 2186255300, 1057122436, 10019, 440, 18385508, 7660629, -1941, 10257}},
    {"very_low_minus21c", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 4300000, 5500000, {-1321376, -2119, 2151598741, 1041364663, -2001, 609, 28131368, 12136494, -2728, -1604}},
    {"deep_10bar", {0x9340, 0x88A6, 0x8E00, 0x4F68, 0x5752, 0x6816, 0x6622}, 6500000, 6900000, {78624, 2245, 2396095616, 1152533413, 143568, 0, 3751, 0, 2245, 143569}},
    {"extreme_max", {0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF}, 16777215, 16777215, {255, 2001, 4295032318, 2147516159, 1572887, 0, 0, 0, 2001, 1572887}},
    {"extreme_min_d", {0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF}, 1, 1, {-16776959, -129068, -4294770179, -2147385090, 524263, 98300, 139683393304, 75831141386, -227368, 17575454}},
};
// END gen_vectors.py
// clang-format on

Prom make_prom(const std::uint16_t (&w)[7]) {
  Prom p;
  for (int i = 0; i < kPromWords; ++i) p.words[static_cast<std::size_t>(i)] = w[i];
  return p;
}

// The datasheet's worked example (REV C2 p.11, hal/ms5837/DATASHEET.md "Golden vectors"):
// C1..C6 = 34982, 36352, 20328, 22354, 26646, 26146; D1 = 4958179, D2 = 6815414 -> dT = -5962,
// TEMP = 1981, SENS = 1145816755, P = 39998 (3999.8 mbar). These numbers are typed from the
// datasheet, not generated.
TEST(Ms5837Compensation, DatasheetVector) {
  Prom p;
  p.words = {0, 34982, 36352, 20328, 22354, 26646, 26146};
  const Compensation c = compensate_30ba(p, 4958179U, 6815414U);
  EXPECT_EQ(c.dT, -5962);
  EXPECT_EQ(c.temp, 1981);  // floor division; C truncation would give 1982 (DATASHEET.md)
  EXPECT_EQ(c.sens, 1145816755);
  EXPECT_EQ(c.p1, 39998);
  // Second order (TEMP < 2000 branch): Ti = 3 * 5962^2 / 2^33 = 0.0124 -> 0, the datasheet's P stays.
  EXPECT_EQ(second_order_branch(c.temp), SecondOrderBranch::kLow);
  EXPECT_EQ(c.ti, 0);
  EXPECT_EQ(c.temp2, 1981);
  EXPECT_EQ(c.p2, 39998);
}

// Hand check of the TEMP >= 2000 branch ("high_31c" below):
//   dT = 7200000 - 26646 * 256 = 378624
//   TEMP = 2000 + floor(378624 * 26146 / 2^23) = 2000 + floor(1180.13) = 3180
//   Ti = floor(2 * 378624^2 / 2^37) = floor(2.086) = 2;  OFFi = floor(1180^2 / 16) = 87025; SENSi = 0
//   TEMP2 = 3178
TEST(Ms5837Compensation, HighBranchByHand) {
  Prom p;
  p.words = {0, 34982, 36352, 20328, 22354, 26646, 26146};
  const Compensation c = compensate_30ba(p, 4958179U, 7200000U);
  EXPECT_EQ(c.dT, 378624);
  EXPECT_EQ(c.temp, 3180);
  EXPECT_EQ(second_order_branch(c.temp), SecondOrderBranch::kHigh);
  EXPECT_EQ(c.ti, 2);
  EXPECT_EQ(c.offi, 87025);
  EXPECT_EQ(c.sensi, 0);
  EXPECT_EQ(c.temp2, 3178);
}

TEST(Ms5837Compensation, GeneratedVectors) {
  for (const CompVector& v : kCompVectors) {
    SCOPED_TRACE(v.name);
    const Compensation c = compensate_30ba(make_prom(v.w), v.d1, v.d2);
    EXPECT_EQ(c.dT, v.v[0]);
    EXPECT_EQ(c.temp, v.v[1]);
    EXPECT_EQ(c.off, v.v[2]);
    EXPECT_EQ(c.sens, v.v[3]);
    EXPECT_EQ(c.p1, v.v[4]);
    EXPECT_EQ(c.ti, v.v[5]);
    EXPECT_EQ(c.offi, v.v[6]);
    EXPECT_EQ(c.sensi, v.v[7]);
    EXPECT_EQ(c.temp2, v.v[8]);
    EXPECT_EQ(c.p2, v.v[9]);
  }
}

// Each second-order branch is exercised, including both sides of both boundaries.
TEST(Ms5837Compensation, BranchesCovered) {
  auto branch_of = [](const char* name) {
    for (const CompVector& v : kCompVectors) {
      if (std::string_view(v.name) == name) return second_order_branch(v.v[1]);
    }
    ADD_FAILURE() << name;
    return SecondOrderBranch::kHigh;
  };
  EXPECT_EQ(branch_of("high_31c"), SecondOrderBranch::kHigh);
  EXPECT_EQ(branch_of("high_boundary_2000"), SecondOrderBranch::kHigh);
  EXPECT_EQ(branch_of("low_boundary_1999"), SecondOrderBranch::kLow);
  EXPECT_EQ(branch_of("low_minus_5c"), SecondOrderBranch::kLow);
  EXPECT_EQ(branch_of("low_boundary_minus1500"), SecondOrderBranch::kLow);
  EXPECT_EQ(branch_of("very_low_boundary"), SecondOrderBranch::kVeryLow);
  EXPECT_EQ(branch_of("very_low_minus21c"), SecondOrderBranch::kVeryLow);
}

// Inputs above 24 bits are masked (the ADC has 24): same result as the masked value.
TEST(Ms5837Compensation, AdcMaskedTo24Bits) {
  Prom p;
  p.words = {0, 34982, 36352, 20328, 22354, 26646, 26146};
  const Compensation a = compensate_30ba(p, 4958179U | 0x01000000U, 6815414U | 0xFF000000U);
  EXPECT_EQ(a.p2, 39998);
  EXPECT_EQ(a.temp2, 1981);
}

TEST(Ms5837Compensation, FloorDivPow2) {
  EXPECT_EQ(floor_div_pow2(7, 1), 3);
  EXPECT_EQ(floor_div_pow2(-7, 1), -4);
  EXPECT_EQ(floor_div_pow2(-8, 3), -1);
  EXPECT_EQ(floor_div_pow2(-9, 3), -2);
  EXPECT_EQ(floor_div_pow2(-1, 23), -1);
  EXPECT_EQ(floor_div_pow2(0, 23), 0);
  EXPECT_EQ(floor_div_pow2(-155882452, 23), -19);  // dT * C6 of the datasheet example
}

// Command bytes and conversion waits (DATASHEET.md, "I2C interface and commands": [DS] p.9, [MSPY] 2.5 us * OSR).
TEST(Ms5837Commands, OsrCommandsAndTimes) {
  EXPECT_EQ(cmd_convert_d1(Osr::k256), 0x40);
  EXPECT_EQ(cmd_convert_d1(Osr::k1024), 0x44);
  EXPECT_EQ(cmd_convert_d1(Osr::k4096), 0x48);
  EXPECT_EQ(cmd_convert_d1(Osr::k8192), 0x4A);
  EXPECT_EQ(cmd_convert_d2(Osr::k256), 0x50);
  EXPECT_EQ(cmd_convert_d2(Osr::k1024), 0x54);
  EXPECT_EQ(cmd_convert_d2(Osr::k8192), 0x5A);
  EXPECT_EQ(cmd_prom_read(0), 0xA0);
  EXPECT_EQ(cmd_prom_read(6), 0xAC);
  EXPECT_EQ(conversion_time_ns(Osr::k256), 640'000);
  EXPECT_EQ(conversion_time_ns(Osr::k1024), 2'560'000);
  EXPECT_EQ(conversion_time_ns(Osr::k4096), 10'240'000);
  EXPECT_EQ(conversion_time_ns(Osr::k8192), 20'480'000);
  EXPECT_TRUE(osr_valid(Osr::k8192));
  EXPECT_FALSE(osr_valid(static_cast<Osr>(6)));
}

TEST(Ms5837Crc, GeneratedProms) {
  for (const PromVector& v : kPromVectors) {
    SCOPED_TRACE(v.name);
    const Prom p = make_prom(v.w);
    EXPECT_EQ(crc4(p), v.crc);
    EXPECT_EQ(stored_crc(p), std::string_view(v.name) == "all_ones" ? 0xF : v.crc);
  }
  EXPECT_EQ(check_prom(make_prom(kPromVectors[0].w)), PromCheck::kOk);
  EXPECT_EQ(check_prom(make_prom(kPromVectors[1].w)), PromCheck::kOk);
  EXPECT_EQ(prom_version(make_prom(kPromVectors[0].w)), 0x1A);
}

// The CRC nibble and the version bits are not part of the checked data in the same way: the
// nibble is excluded (cleared) from the CRC, every other bit is covered.
TEST(Ms5837Crc, CrcIgnoresItsOwnNibble) {
  Prom p = make_prom(kPromVectors[0].w);
  const std::uint8_t crc = crc4(p);
  p.words[0] = static_cast<std::uint16_t>(p.words[0] ^ 0xF000U);
  EXPECT_EQ(crc4(p), crc);
  EXPECT_EQ(check_prom(p), PromCheck::kCrcMismatch);  // the stored nibble is now wrong
}

// Every single-bit corruption of the 108 covered bits (C0[11:0], C1..C6) is detected: a CRC
// whose polynomial has more than one term catches all single-bit errors.
TEST(Ms5837Crc, EverySingleBitFlipDetected) {
  for (const int which : {0, 1}) {
    const Prom good = make_prom(kPromVectors[which].w);
    ASSERT_EQ(check_prom(good), PromCheck::kOk);
    int flips = 0;
    for (int word = 0; word < kPromWords; ++word) {
      for (int bit = 0; bit < (word == 0 ? 12 : 16); ++bit) {
        Prom bad = good;
        bad.words[static_cast<std::size_t>(word)] =
            static_cast<std::uint16_t>(bad.words[static_cast<std::size_t>(word)] ^ (1U << static_cast<unsigned>(bit)));
        EXPECT_EQ(check_prom(bad), PromCheck::kCrcMismatch) << "word " << word << " bit " << bit;
        ++flips;
      }
    }
    EXPECT_EQ(flips, 108);
  }
}

TEST(Ms5837Crc, BlankPromsRejected) {
  Prom zero;  // all 0x0000: CRC 0 == stored 0, yet unusable
  EXPECT_EQ(crc4(zero), 0);
  EXPECT_EQ(check_prom(zero), PromCheck::kBlank);
  Prom ones;
  ones.words.fill(0xFFFF);
  EXPECT_EQ(check_prom(ones), PromCheck::kBlank);
  // A PROM with a valid CRC but one coefficient non-zero is not blank.
  Prom one_coeff;
  one_coeff.words[3] = 1;
  one_coeff = with_crc(one_coeff);
  EXPECT_EQ(check_prom(one_coeff), PromCheck::kOk);
}

TEST(Ms5837Crc, WithCrcRoundTrip) {
  Prom p = make_prom(kPromVectors[0].w);
  p.words[0] &= 0x0FFF;
  const Prom q = with_crc(p);
  EXPECT_EQ(q.words[0], kPromVectors[0].w[0]);
  EXPECT_EQ(check_prom(q), PromCheck::kOk);
}

}  // namespace
}  // namespace rov::ms5837
