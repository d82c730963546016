// IEEE 754 binary16 <-> binary32, written from the format definition (1 sign bit, 5 exponent bits
// with bias 15, 10 mantissa bits; exponent 0 = zero/subnormal, 31 = inf/NaN).
#include <cstring>

#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

namespace {

std::uint32_t bits_of(float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

float float_of(std::uint32_t u) {
  float f = 0.0F;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

constexpr std::uint32_t kF32ExpMask = 0x7F800000U;               // +inf
constexpr std::uint32_t kF32HalfOverflow = 0x477FF000U;          // 65520.0f: rounds (ties-to-even) to inf
constexpr std::uint32_t kF32HalfMinNormal = 0x38800000U;         // 2^-14
constexpr std::uint32_t kF32HalfMinSubnormalHalf = 0x33000000U;  // 2^-25: ties to 0
constexpr std::uint32_t kRebias = (127U - 15U) << 23U;           // exponent bias difference, in f32 exponent position

}  // namespace

std::uint16_t float16_from_float(float x) {
  std::uint32_t u = bits_of(x);
  const auto sign = static_cast<std::uint16_t>((u >> 16U) & 0x8000U);
  u &= 0x7FFFFFFFU;

  if (u >= kF32ExpMask) {  // inf or NaN
    return static_cast<std::uint16_t>(sign | (u > kF32ExpMask ? 0x7FFFU : 0x7C00U));
  }
  if (u >= kF32HalfOverflow) return static_cast<std::uint16_t>(sign | 0x7C00U);

  if (u >= kF32HalfMinNormal) {
    // Normal half: drop 13 mantissa bits with round-to-nearest-even. A carry out of the mantissa
    // correctly bumps the exponent (and cannot reach 31 here, by the overflow test above).
    const std::uint32_t lsb = (u >> 13U) & 1U;
    u += 0x0FFFU + lsb;
    return static_cast<std::uint16_t>(sign | ((u - kRebias) >> 13U));
  }
  if (u <= kF32HalfMinSubnormalHalf) return sign;  // rounds to (signed) zero

  // Subnormal half: mantissa m = round(|x| / 2^-24). With M the 24-bit f32 significand and e the
  // f32 biased exponent, |x| / 2^-24 = M * 2^(e - 126); here e is 102..112, so shift = 14..24.
  const std::uint32_t e = u >> 23U;
  const std::uint32_t significand = (u & 0x007FFFFFU) | 0x00800000U;
  const std::uint32_t shift = 126U - e;
  std::uint32_t m = significand >> shift;
  const std::uint32_t rem = significand & ((1U << shift) - 1U);
  const std::uint32_t halfway = 1U << (shift - 1U);
  if (rem > halfway || (rem == halfway && (m & 1U) != 0U)) ++m;  // may carry into 0x400 = min normal
  return static_cast<std::uint16_t>(sign | m);
}

float float_from_float16(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000U) << 16U;
  const std::uint32_t exp = (h >> 10U) & 0x1FU;
  const std::uint32_t mant = h & 0x03FFU;
  if (exp == 0x1FU) return float_of(sign | kF32ExpMask | (mant << 13U));  // inf, NaN (payload kept)
  if (exp != 0U) return float_of(sign | ((exp << 23U) + kRebias) | (mant << 13U));
  if (mant == 0U) return float_of(sign);  // +-0
  // Subnormal: mant * 2^-24, exact in float. Normalize: shift the leading 1 up to bit 10.
  std::uint32_t m = mant;
  std::uint32_t e = 113U;  // f32 biased exponent of 2^-14 = 127 - 14
  while ((m & 0x0400U) == 0U) {
    m <<= 1U;
    --e;
  }
  return float_of(sign | (e << 23U) | ((m & 0x03FFU) << 13U));
}

}  // namespace rov::dronecan
