// The hand-written, locale-independent number parser used for NMEA fields.
#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rov/mru/decimal.hpp"

namespace rov::mru {
namespace {

NumberError parse(const std::string& s, double* v) { return parse_decimal(s.data(), s.data() + s.size(), v); }

double value_of(const std::string& s) {
  double v = -12345.0;
  EXPECT_EQ(parse(s, &v), NumberError::kOk) << s;
  return v;
}

TEST(MruDecimal, AcceptsSignDigitsAndPoint) {
  EXPECT_EQ(value_of("0"), 0.0);
  EXPECT_EQ(value_of("235.18"), 235.18);
  EXPECT_EQ(value_of("-2.82"), -2.82);
  EXPECT_EQ(value_of("+1.00"), 1.0);
  EXPECT_EQ(value_of(".5"), 0.5);
  EXPECT_EQ(value_of("-.25"), -0.25);
  EXPECT_EQ(value_of("7."), 7.0);
  EXPECT_EQ(value_of("000123.4500"), 123.45);
  EXPECT_EQ(value_of("359.99"), 359.99);
  EXPECT_EQ(value_of("123456789012345678"), 123456789012345678.0);
  EXPECT_EQ(value_of("0.00000000000000001"), 1e-17);  // 18 digits, the most allowed
}

TEST(MruDecimal, NegativeZeroKeepsItsSign) {
  const double v = value_of("-0.00");
  EXPECT_EQ(v, 0.0);
  EXPECT_TRUE(std::signbit(v));
}

TEST(MruDecimal, MatchesCorrectlyRoundedValuesOfShortDecimals) {
  // Every d.dd value in +-1000 must equal the correctly rounded literal (the compiler's).
  for (int i = -100000; i <= 100000; i += 7) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof(buf), "%d.%02d", i / 100, std::abs(i % 100));
    std::string s(buf, static_cast<std::size_t>(n));
    if (i < 0 && i > -100) {
      s = "-" + s;  // "-0.xx": %d prints 0 without the sign
    }
    double v = 0.0;
    ASSERT_EQ(parse(s, &v), NumberError::kOk) << s;
    EXPECT_EQ(v, static_cast<double>(i) / 100.0) << s;  // i/100 is correctly rounded too
  }
}

TEST(MruDecimal, RejectsWhatIsNotAPlainDecimal) {
  double v = 42.0;
  EXPECT_EQ(parse("", &v), NumberError::kEmpty);
  EXPECT_EQ(parse("-", &v), NumberError::kNoDigits);
  EXPECT_EQ(parse("+", &v), NumberError::kNoDigits);
  EXPECT_EQ(parse(".", &v), NumberError::kNoDigits);
  EXPECT_EQ(parse("-.", &v), NumberError::kNoDigits);
  EXPECT_EQ(parse("1.2.3", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("1,5", &v), NumberError::kBadCharacter);  // the locale decimal comma is not a point
  EXPECT_EQ(parse("1e5", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("1E5", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("nan", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("inf", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("-inf", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("0x10", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse(" 1", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("1 ", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("--1", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("+-1", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("1-", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse("1234567890123456789", &v), NumberError::kTooManyDigits);  // 19 digits
  EXPECT_EQ(parse("0.0000000000000000001", &v), NumberError::kTooManyDigits);
  EXPECT_EQ(v, 42.0) << "out must be untouched on error";
}

TEST(MruDecimal, DoesNotReadPastTheEndOrNeedANul) {
  const char buf[] = {'1', '2', '.', '5', '9', '9'};  // no terminator; parse only "12.5"
  double v = 0.0;
  ASSERT_EQ(parse_decimal(buf, buf + 4, &v), NumberError::kOk);
  EXPECT_EQ(v, 12.5);
}

TEST(MruDecimal, IgnoresTheCLocale) {
  // strtod would read "1.5" as 1 under a decimal-comma locale; this parser has no locale.
  const char* set = std::setlocale(LC_NUMERIC, "de_DE.UTF-8");
  if (set == nullptr) {
    set = std::setlocale(LC_NUMERIC, "C.UTF-8");
  }
  EXPECT_EQ(value_of("1.5"), 1.5);
  std::setlocale(LC_NUMERIC, "C");
}

TEST(MruUnsigned, ParsesQualityCodes) {
  auto parse_u = [](const std::string& s, std::uint32_t* v) {
    return parse_unsigned(s.data(), s.data() + s.size(), v);
  };
  std::uint32_t v = 99;
  EXPECT_EQ(parse_u("0", &v), NumberError::kOk);
  EXPECT_EQ(v, 0U);
  EXPECT_EQ(parse_u("2", &v), NumberError::kOk);
  EXPECT_EQ(v, 2U);
  EXPECT_EQ(parse_u("123456789", &v), NumberError::kOk);
  EXPECT_EQ(v, 123456789U);
  EXPECT_EQ(parse_u("", &v), NumberError::kEmpty);
  EXPECT_EQ(parse_u("-1", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse_u("1.0", &v), NumberError::kBadCharacter);
  EXPECT_EQ(parse_u("1234567890", &v), NumberError::kTooManyDigits);
}

TEST(MruHex, DigitsInBothCases) {
  EXPECT_EQ(hex_digit_value('0'), 0);
  EXPECT_EQ(hex_digit_value('9'), 9);
  EXPECT_EQ(hex_digit_value('a'), 10);
  EXPECT_EQ(hex_digit_value('F'), 15);
  EXPECT_EQ(hex_digit_value('f'), 15);
  EXPECT_EQ(hex_digit_value('g'), -1);
  EXPECT_EQ(hex_digit_value('G'), -1);
  EXPECT_EQ(hex_digit_value('*'), -1);
}

}  // namespace
}  // namespace rov::mru
