#include "rov/mru/decimal.hpp"

namespace rov::mru {
namespace {

// Exact powers of ten: every entry up to 1e22 is representable in a double.
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

}  // namespace

NumberError parse_decimal(const char* begin, const char* end, double* out) {
  if (begin == end) {
    return NumberError::kEmpty;
  }
  const char* p = begin;
  bool negative = false;
  if (*p == '+' || *p == '-') {
    negative = (*p == '-');
    ++p;
  }
  std::uint64_t mantissa = 0U;
  std::size_t digits = 0U;
  std::size_t fraction_digits = 0U;
  bool seen_point = false;
  for (; p != end; ++p) {
    const char c = *p;
    if (c >= '0' && c <= '9') {
      if (++digits > kMaxDecimalDigits) {
        return NumberError::kTooManyDigits;
      }
      mantissa = mantissa * 10U + static_cast<std::uint64_t>(c - '0');
      if (seen_point) {
        ++fraction_digits;
      }
    } else if (c == '.' && !seen_point) {
      seen_point = true;
    } else {
      return NumberError::kBadCharacter;
    }
  }
  if (digits == 0U) {
    return NumberError::kNoDigits;
  }
  // mantissa < 10^18 < 2^60 and fraction_digits <= 18: one rounding in the conversion of
  // the mantissa (none below 2^53) and one in the division by an exact power of ten.
  double v = static_cast<double>(mantissa);
  if (fraction_digits > 0U) {
    v /= kPow10[fraction_digits];
  }
  *out = negative ? -v : v;
  return NumberError::kOk;
}

NumberError parse_unsigned(const char* begin, const char* end, std::uint32_t* out) {
  if (begin == end) {
    return NumberError::kEmpty;
  }
  std::uint32_t v = 0U;
  std::size_t digits = 0U;
  for (const char* p = begin; p != end; ++p) {
    const char c = *p;
    if (c < '0' || c > '9') {
      return NumberError::kBadCharacter;
    }
    if (++digits > 9U) {
      return NumberError::kTooManyDigits;
    }
    v = v * 10U + static_cast<std::uint32_t>(c - '0');
  }
  *out = v;
  return NumberError::kOk;
}

}  // namespace rov::mru
