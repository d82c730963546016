// Locale-independent number parsing for the comma-separated fields of the A50 serial
// protocol, which uses exponents ("1e-07", "1e+09" in the wrz example of
// PROTOCOL.md, "Golden sentences"). strtod is not used: it honours LC_NUMERIC and needs a
// NUL-terminated field.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::dvl {

/// Parses [begin, end) as `[+|-] digits [. digits] [(e|E) [+|-] digits]` (the mantissa
/// needs at least one digit; "nan", "inf", hex and blanks are refused). The result is
/// the correctly rounded double when the significant digits fit 2^53 and the decimal
/// exponent is within +-22 (all DVL fields); otherwise within a few ULP. Exponents beyond
/// +-400 and overflow to infinity are refused. On false *out is unchanged.
[[nodiscard]] bool parse_real(const char* begin, const char* end, double* out);

/// An integral double within +-2^62 as int64. False otherwise (fraction, NaN, too big).
[[nodiscard]] bool integral_value(double d, std::int64_t* out);

}  // namespace rov::dvl
