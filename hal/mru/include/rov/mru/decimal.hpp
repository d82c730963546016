// Locale-independent number parsing for NMEA fields, written by hand.
//
// Why not strtod: it honours LC_NUMERIC (a "," decimal separator breaks it) and needs a
// NUL-terminated buffer, while NMEA fields are slices of a sentence buffer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::mru {

/// Why a field did not parse as a number. kOk means it did.
enum class NumberError : std::uint8_t {
  kOk = 0,
  kEmpty,         ///< zero characters (a NMEA null field)
  kNoDigits,      ///< a sign and/or a point but no digit ("-", ".", "+.")
  kBadCharacter,  ///< anything but [+-] digits and one '.' (exponents are not accepted)
  kTooManyDigits  ///< more than kMaxDecimalDigits digits
};

/// At most this many digits (integer + fraction) in a decimal field. 18 digits always fit
/// a uint64 mantissa, so the conversion cannot overflow or produce inf/NaN.
inline constexpr std::size_t kMaxDecimalDigits = 18;

/// Parses [begin, end) as `[+|-] digits [. digits]` (either digit run may be empty, not
/// both). On kOk `*out` is the value; for a mantissa below 2^53 and at most 22 fraction
/// digits it is the correctly rounded double. On error `*out` is left unchanged.
[[nodiscard]] NumberError parse_decimal(const char* begin, const char* end, double* out);

/// Parses [begin, end) as an unsigned decimal integer of 1..9 digits (no sign).
[[nodiscard]] NumberError parse_unsigned(const char* begin, const char* end, std::uint32_t* out);

/// Value of one hex digit (0-9, a-f, A-F), or -1.
[[nodiscard]] constexpr int hex_digit_value(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  return -1;
}

}  // namespace rov::mru
