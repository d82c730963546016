// CRC-8, number parsing and the wrz/wrp/wru/wrx sentences of hal/dvl/PROTOCOL.md, "Serial
// protocol" ("B2" in the test names: its "Golden sentences").
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dvl_examples.hpp"
#include "rov/dvl/crc8.hpp"
#include "rov/dvl/number.hpp"
#include "rov/dvl/serial_parser.hpp"

namespace rov::dvl {
namespace {

SerialResult parse(const std::string& s, VelocityReport* v = nullptr, PositionReport* p = nullptr) {
  return parse_serial_line(s.data(), s.size(), v, p);
}

TEST(Crc8, CheckValueOf123456789Is0xF4) {
  EXPECT_EQ(crc8("123456789", 9), 0xF4U);
  EXPECT_EQ(test::crc8_reference("123456789"), 0xF4U);
  EXPECT_EQ(crc8("", 0), 0x00U);
}

TEST(Crc8, TheFiveExamplesOfB2Verify) {
  struct Case {
    const std::string* line;
    unsigned crc;
  };
  const Case cases[] = {
      {&test::kWrz, 0x50}, {&test::kWru, 0x9c}, {&test::kWrp, 0xde}, {&test::kWrx, 0xd2}, {&test::kWrxPython, 0x6e}};
  for (const Case& c : cases) {
    const std::string& s = *c.line;
    const std::size_t star = s.rfind('*');
    EXPECT_EQ(crc8(s.data(), star), c.crc) << s;
    EXPECT_EQ(test::crc8_reference(s.substr(0, star)), c.crc) << s;
    std::size_t body = 0;
    EXPECT_EQ(check_serial_checksum(s.data(), s.size(), &body), RejectReason::kNone) << s;
    EXPECT_EQ(body, star);
  }
}

TEST(Crc8, AnyChangedCharacterIsABadChecksum) {
  const std::string& s = test::kWrz;
  const std::size_t star = s.rfind('*');
  for (std::size_t i = 1; i < star; ++i) {  // 'w' kept: a CRC-8 detects every single-byte change
    std::string t = s;
    t[i] = t[i] == '1' ? '2' : '1';
    EXPECT_EQ(parse(t).reason, RejectReason::kBadChecksum) << t;
  }
  EXPECT_EQ(parse(test::replace(s, "*50", "*51")).reason, RejectReason::kBadChecksum);
}

TEST(Crc8, UpperCaseHexIsAccepted) {
  EXPECT_EQ(parse(test::replace(test::kWru, "*9c", "*9C")).kind, SerialKind::kTransducer);
}

TEST(ParseReal, AcceptsTheDvlFormatsExactly) {
  auto p = [](const char* s, double* d) { return parse_real(s, s + std::char_traits<char>::length(s), d); };
  double d = 0.0;
  ASSERT_TRUE(p("1e-07", &d));
  EXPECT_EQ(d, 1e-07);
  ASSERT_TRUE(p("1e+09", &d));
  EXPECT_EQ(d, 1e+09);
  ASSERT_TRUE(p("-0.400", &d));
  EXPECT_EQ(d, -0.4);
  ASSERT_TRUE(p("123.00", &d));
  EXPECT_EQ(d, 123.0);
  ASSERT_TRUE(p("49056.809", &d));
  EXPECT_EQ(d, 49056.809);
  ASSERT_TRUE(p("1638191471563017", &d));
  EXPECT_EQ(d, 1638191471563017.0);
  ASSERT_TRUE(p(".5", &d));
  EXPECT_EQ(d, 0.5);
  ASSERT_TRUE(p("5.", &d));
  EXPECT_EQ(d, 5.0);
  ASSERT_TRUE(p("+3", &d));
  EXPECT_EQ(d, 3.0);
  ASSERT_TRUE(p("2.5E2", &d));
  EXPECT_EQ(d, 250.0);
  ASSERT_TRUE(p("0.000", &d));
  EXPECT_EQ(d, 0.0);
  ASSERT_TRUE(p("12345678901234567890123", &d));  // more digits than kept: within an ULP or two
  EXPECT_NEAR(d, 1.2345678901234567890123e22, 1e22 * 1e-15);
}

TEST(ParseReal, RefusesJunk) {
  const char* bad[] = {"",     "-",    "+",     ".",  "-.", "e5",  "1e",    "1e+",    "nan",   "NaN", "inf",
                       "-inf", "0x10", "1.2.3", " 1", "1 ", "1,2", "1e999", "1e-999", "1e400", "--1", "1e5.5"};
  for (const char* s : bad) {
    double d = 42.0;
    EXPECT_FALSE(parse_real(s, s + std::char_traits<char>::length(s), &d)) << '"' << s << '"';
    EXPECT_EQ(d, 42.0);
  }
}

TEST(ParseReal, IntegralValue) {
  std::int64_t i = 0;
  EXPECT_TRUE(integral_value(7.0, &i));
  EXPECT_EQ(i, 7);
  EXPECT_TRUE(integral_value(-3.0, &i));
  EXPECT_EQ(i, -3);
  EXPECT_FALSE(integral_value(0.5, &i));
  EXPECT_FALSE(integral_value(1e19, &i));
  EXPECT_FALSE(integral_value(std::nan(""), &i));
  EXPECT_FALSE(integral_value(INFINITY, &i));
}

TEST(SerialParser, WrzExampleOfB2) {
  VelocityReport v;
  const SerialResult r = parse(test::kWrz, &v);
  ASSERT_EQ(r.kind, SerialKind::kVelocity) << reject_reason_name(r.reason);
  EXPECT_EQ(v.vx_m_s, 0.12);
  EXPECT_EQ(v.vy_m_s, -0.4);
  EXPECT_EQ(v.vz_m_s, 2.0);
  EXPECT_TRUE(v.velocity_valid);
  EXPECT_EQ(v.altitude_m, 1.3);
  EXPECT_EQ(v.fom_m_s, 1.855);
  const std::array<double, 9> cov{1e-07, 0, 1.4, 0, 1.2, 0, 0.2, 0, 1e+09};
  EXPECT_EQ(v.cov_m2_s2, cov);
  EXPECT_EQ(v.time_of_validity_us, 7);
  EXPECT_EQ(v.time_of_transmission_us, 14);
  EXPECT_EQ(v.time_ms, 123.0);
  EXPECT_EQ(v.status, 1);
}

TEST(SerialParser, WrpExampleOfB2) {
  PositionReport p;
  const SerialResult r = parse(test::kWrp, nullptr, &p);
  ASSERT_EQ(r.kind, SerialKind::kPosition);
  EXPECT_EQ(p.ts_s, 49056.809);
  EXPECT_EQ(p.x_m, 0.41);
  EXPECT_EQ(p.y_m, 0.15);
  EXPECT_EQ(p.z_m, 1.23);
  EXPECT_EQ(p.std_m, 0.4);
  EXPECT_EQ(p.roll_deg, 53.9);
  EXPECT_EQ(p.pitch_deg, 13.0);
  EXPECT_EQ(p.yaw_deg, 19.3);
  EXPECT_EQ(p.status, 0);
}

TEST(SerialParser, WruAndWrxAreRecognisedNotUsed) {
  EXPECT_EQ(parse(test::kWru).kind, SerialKind::kTransducer);
  EXPECT_EQ(parse(test::kWrx).kind, SerialKind::kDeprecated);
  EXPECT_EQ(parse(test::kWrxPython).kind, SerialKind::kDeprecated);
  EXPECT_EQ(parse(test::with_crc("wra")).kind, SerialKind::kOther);
  EXPECT_EQ(parse(test::with_crc("wr!")).kind, SerialKind::kOther);
  EXPECT_EQ(parse(test::with_crc("wrn,bad")).kind, SerialKind::kOther);
}

TEST(SerialParser, MalformedSentencesAreRejectedByReason) {
  struct Case {
    std::string line;
    RejectReason reason;
  };
  const std::string wrz_body = test::kWrz.substr(0, test::kWrz.rfind('*'));
  const Case cases[] = {
      {wrz_body, RejectReason::kNoChecksum},
      {wrz_body + "*5", RejectReason::kSyntax},
      {wrz_body + "*500", RejectReason::kSyntax},
      {wrz_body + "*zz", RejectReason::kSyntax},
      {"xrz,1*00", RejectReason::kSyntax},
      {"w*0", RejectReason::kSyntax},
      {test::with_crc(wrz_body + ",5"), RejectReason::kFieldCount},
      {test::with_crc("wrz,0.1,0.2"), RejectReason::kFieldCount},
      {test::with_crc(test::replace(wrz_body, ";1e+09", "")), RejectReason::kFieldCount},
      {test::with_crc(test::replace(wrz_body, ",y,", ",Y,")), RejectReason::kWrongType},
      {test::with_crc(test::replace(wrz_body, ",y,", ",yes,")), RejectReason::kWrongType},
      {test::with_crc(test::replace(wrz_body, "0.120", "nan")), RejectReason::kBadNumber},
      {test::with_crc(test::replace(wrz_body, "0.120", "inf")), RejectReason::kBadNumber},
      {test::with_crc(test::replace(wrz_body, "0.120", "")), RejectReason::kBadNumber},
      {test::with_crc(test::replace(wrz_body, "1.4;", "x;")), RejectReason::kBadNumber},
      {test::with_crc(test::replace(wrz_body, ",7,14,", ",7.5,14,")), RejectReason::kWrongType},
      {test::with_crc(test::replace(wrz_body, ",123.00,1", ",123.00,")), RejectReason::kBadNumber},
      {test::with_crc("wrp,1,2,3"), RejectReason::kFieldCount},
      {test::with_crc(test::replace(test::kWrp.substr(0, test::kWrp.rfind('*')), "0.41", "0..41")),
       RejectReason::kBadNumber},
  };
  for (const Case& c : cases) {
    VelocityReport v;
    PositionReport p;
    const SerialResult r = parse(c.line, &v, &p);
    EXPECT_EQ(r.kind, SerialKind::kRejected) << c.line;
    EXPECT_EQ(r.reason, c.reason) << c.line << ": " << reject_reason_name(r.reason);
  }
}

TEST(SerialParser, RejectedSentenceLeavesTheReportUntouched) {
  VelocityReport v;
  v.vx_m_s = 9.0;
  const std::string body = test::kWrz.substr(0, test::kWrz.rfind('*'));
  EXPECT_EQ(parse(test::with_crc(test::replace(body, ",1", ",x")), &v).kind, SerialKind::kRejected);
  EXPECT_EQ(v.vx_m_s, 9.0);
}

}  // namespace
}  // namespace rov::dvl
