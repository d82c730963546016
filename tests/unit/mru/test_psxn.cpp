// $PSXN,20/23/24 parsing (hal/mru/PROTOCOL.md): framing, checksum, fields, ranges,
// quality flags, units and sign conventions, and byte-stream robustness.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "mru_test_util.hpp"
#include "rov/mru/mru_parser.hpp"

namespace rov::mru {
namespace {

using test::bytes;
using test::deg;
using test::expected_yaw;
using test::push_all;
using test::with_checksum;

constexpr const char* kExample = "$PSXN,23,-2.82,1.00,235.18,-1.66*3D";  // hal/mru/PROTOCOL.md, "Example sentence"
constexpr std::uint8_t kAttitudeMask = 0x0F;
constexpr std::uint8_t kRateMask = 0xF0;

TEST(MruPsxn, ExampleChecksumIsTheXorBetweenDollarAndStar) {
  EXPECT_EQ(with_checksum("PSXN,23,-2.82,1.00,235.18,-1.66"), kExample);
}

TEST(MruPsxn, ParsesTheSpecExampleIntoSiAndNed) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, std::string(kExample) + "\r\n", 1234);
  ASSERT_EQ(out.size(), 1U);
  const MruSample& s = out[0];
  EXPECT_EQ(s.source, Source::kPsxn23);
  EXPECT_EQ(s.stamp_ns, 1234);
  EXPECT_EQ(s.valid_mask, kAttitudeMask);
  // Seatex roll "positive port side up" == NED roll positive starboard down: no sign change.
  EXPECT_DOUBLE_EQ(s.roll_rad, -2.82 * kPi / 180.0);
  EXPECT_DOUBLE_EQ(s.pitch_rad, 1.00 * kPi / 180.0);
  // Heading 235.18 deg true is yaw -124.82 deg in [-180, 180).
  EXPECT_NEAR(s.yaw_rad, -124.82 * kPi / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.heave_m, -1.66);  // $PSXN,23 heave is already positive down
  for (const Field f : {Field::kRoll, Field::kPitch, Field::kYaw, Field::kHeave}) {
    EXPECT_TRUE(s.valid(f));
    EXPECT_EQ(s.quality_of(f), Quality::kUnreported);
  }
  EXPECT_FALSE(s.valid(Field::kYawRate));
  EXPECT_EQ(s.raw_status, 0U);
  const MruCounters& c = p.counters();
  EXPECT_EQ(c.frames_ok, 1U);
  EXPECT_EQ(c.samples, 1U);
  EXPECT_EQ(c.checksum_errors + c.garbage_bytes + c.too_long + c.malformed + c.truncated + c.out_of_range +
                c.bad_fields + c.invalid_status + c.ignored,
            0U);
  EXPECT_EQ(p.last_error(), FrameError::kNone);
}

TEST(MruPsxn, RatesSentenceInRadiansPerSecond) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, with_checksum("PSXN,24,1.50,-2.25,10.00,-0.30") + "\r\n", 7);
  ASSERT_EQ(out.size(), 1U);
  const MruSample& s = out[0];
  EXPECT_EQ(s.source, Source::kPsxn24);
  EXPECT_EQ(s.valid_mask, kRateMask);
  EXPECT_DOUBLE_EQ(s.roll_rate_rad_s, deg(1.5));
  EXPECT_DOUBLE_EQ(s.pitch_rate_rad_s, deg(-2.25));
  EXPECT_DOUBLE_EQ(s.yaw_rate_rad_s, deg(10.0));  // positive: bow towards starboard == NED r > 0
  EXPECT_DOUBLE_EQ(s.heave_rate_m_s, -0.30);      // positive down, unchanged
  EXPECT_FALSE(s.valid(Field::kRoll));
  EXPECT_EQ(s.roll_rad, 0.0);
}

TEST(MruPsxn, HeadingWrapsToHalfOpenPiInterval) {
  struct Case {
    const char* heading;
    double yaw;
  };
  const Case cases[] = {{"0.00", 0.0},         {"90.00", kPi / 2},       {"179.99", deg(179.99)},
                        {"180.00", -kPi},      {"180.01", deg(-179.99)}, {"270.00", -kPi / 2},
                        {"359.99", deg(-0.01)}};
  for (const Case& c : cases) {
    MruParser p(Protocol::kNmea);
    const auto out = push_all(p, with_checksum(std::string("PSXN,23,0,0,") + c.heading + ",0") + "\n");
    ASSERT_EQ(out.size(), 1U) << c.heading;
    ASSERT_TRUE(out[0].valid(Field::kYaw)) << c.heading;
    EXPECT_NEAR(out[0].yaw_rad, c.yaw, 1e-12) << c.heading;
    EXPECT_GE(out[0].yaw_rad, -kPi);
    EXPECT_LT(out[0].yaw_rad, kPi);
  }
}

TEST(MruPsxn, AcceptsLowerCaseChecksumDigits) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, "$PSXN,23,-2.82,1.00,235.18,-1.66*3d\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, kAttitudeMask);
  // Printable ASCII is < 0x80, so only the low checksum digit can be a letter; both
  // cases of every letter digit are accepted.
  for (const char* body :
       {"PSXN,24,1.50,-2.25,10.00,-0.30", "PSXN,23,0,0,0,1", "PSXN,23,0,0,0,2", "PSXN,23,0,0,0,3", "PSXN,23,0,0,0,4",
        "PSXN,23,0,0,0,5", "PSXN,23,0,0,0,6", "PSXN,23,0,0,0,7", "PSXN,23,0,0,0,8", "PSXN,23,0,0,0,9"}) {
    const std::string upper = with_checksum(body);
    std::string lower = upper;
    lower.back() = static_cast<char>(std::tolower(static_cast<unsigned char>(lower.back())));
    MruParser q(Protocol::kNmea);
    EXPECT_EQ(push_all(q, upper + "\r\n" + lower + "\r\n").size(), 2U) << lower;
    EXPECT_EQ(q.counters().checksum_errors + q.counters().malformed, 0U) << lower;
  }
}

TEST(MruPsxn, LineEndings) {
  // CR LF, CR alone, LF alone, LF CR: each ends the sentence, none counts as garbage.
  for (const char* eol : {"\r\n", "\r", "\n", "\n\r", "\r\n\r\n"}) {
    MruParser p(Protocol::kNmea);
    const std::string one = std::string(kExample) + eol;
    const auto out = push_all(p, one + one);
    EXPECT_EQ(out.size(), 2U) << "eol " << static_cast<int>(eol[0]);
    EXPECT_EQ(p.counters().garbage_bytes, 0U);
  }
}

TEST(MruPsxn, SentenceIsEmittedOnlyAtItsLineEndWithThatStamp) {
  MruParser p(Protocol::kNmea);
  EXPECT_TRUE(push_all(p, kExample, 100).empty());
  EXPECT_EQ(p.counters().frames_ok, 0U);
  const auto out = push_all(p, "\r\n", 200);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].stamp_ns, 200);
}

TEST(MruPsxn, BadChecksumIsCountedAndDropped) {
  MruParser p(Protocol::kNmea);
  EXPECT_TRUE(push_all(p, "$PSXN,23,-2.82,1.00,235.18,-1.66*3C\r\n").empty());
  EXPECT_EQ(p.counters().checksum_errors, 1U);
  EXPECT_EQ(p.last_error(), FrameError::kChecksum);
  // One corrupted data character with the original checksum.
  EXPECT_TRUE(push_all(p, "$PSXN,23,-2.83,1.00,235.18,-1.66*3D\r\n").empty());
  EXPECT_EQ(p.counters().checksum_errors, 2U);
  EXPECT_EQ(p.counters().frames_ok, 0U);
  // The stream carries on.
  EXPECT_EQ(push_all(p, std::string(kExample) + "\r\n").size(), 1U);
  EXPECT_EQ(p.last_error(), FrameError::kNone);
}

TEST(MruPsxn, ChecksumSyntaxErrorsAreMalformed) {
  const char* bad[] = {
      "$PSXN,23,-2.82,1.00,235.18,-1.66",      // no checksum at all
      "$PSXN,23,-2.82,1.00,235.18,-1.66*",     // '*' without digits
      "$PSXN,23,-2.82,1.00,235.18,-1.66*3",    // one digit
      "$PSXN,23,-2.82,1.00,235.18,-1.66*3G",   // not hex
      "$PSXN,23,-2.82,1.00,235.18,-1.66*3D0",  // three digits
      "$PSXN,23,-2.82,1.00,235.18,-1.66*3D ",  // trailing blank
      "$PSXN,23,-2.82,1.00*,235.18,-1.66*3D",  // a second '*'
      "$",                                     // nothing at all
      "$*00",                                  // empty body, checksum 0 matches: not PSXN
  };
  for (std::size_t i = 0; i + 1 < sizeof(bad) / sizeof(bad[0]); ++i) {
    MruParser p(Protocol::kNmea);
    EXPECT_TRUE(push_all(p, std::string(bad[i]) + "\r\n").empty()) << bad[i];
    EXPECT_EQ(p.counters().malformed, 1U) << bad[i];
    EXPECT_EQ(p.last_error(), FrameError::kMalformed) << bad[i];
  }
  MruParser p(Protocol::kNmea);
  EXPECT_TRUE(push_all(p, "$*00\r\n").empty());
  EXPECT_EQ(p.counters().ignored, 1U);
}

TEST(MruPsxn, GarbageBetweenSentencesIsSkippedAndCounted) {
  std::mt19937 rng(1);
  std::vector<std::uint8_t> stream;
  std::uint64_t garbage = 0;
  const int kSentences = 50;
  for (int i = 0; i < kSentences; ++i) {
    const int n = static_cast<int>(rng() % 20U);
    for (int k = 0; k < n; ++k) {
      std::uint8_t b = 0;
      do {
        b = static_cast<std::uint8_t>(rng() & 0xFFU);
      } while (b == '$' || b == '\r' || b == '\n');
      stream.push_back(b);
      ++garbage;
    }
    const std::string s = std::string(kExample) + "\r\n";
    stream.insert(stream.end(), s.begin(), s.end());
  }
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, stream);
  EXPECT_EQ(out.size(), static_cast<std::size_t>(kSentences));
  EXPECT_EQ(p.counters().garbage_bytes, garbage);
  EXPECT_EQ(p.counters().frames_ok, static_cast<std::uint64_t>(kSentences));
  for (const auto& s : out) {
    EXPECT_DOUBLE_EQ(s.roll_rad, deg(-2.82));
  }
}

TEST(MruPsxn, TruncatedSentenceIsDroppedWhenTheNextStarts) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, std::string("$PSXN,23,-2.82,1.0") + kExample + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_DOUBLE_EQ(out[0].roll_rad, deg(-2.82));
  EXPECT_EQ(p.counters().truncated, 1U);
  EXPECT_EQ(p.counters().frames_ok, 1U);
  // Cut short by a line end instead: no checksum, so malformed.
  EXPECT_TRUE(push_all(p, "$PSXN,23,-2.82,1.0\r\n").empty());
  EXPECT_EQ(p.counters().malformed, 1U);
  // A sentence that loses its checksum digits and line end to a new '$'.
  EXPECT_EQ(push_all(p, std::string("$PSXN,23,-2.82,1.00,235.18,-1.66*") + kExample + "\n").size(), 1U);
  EXPECT_EQ(p.counters().truncated, 2U);
}

// "$" + body + "*hh" + CR LF == total characters; body padded with an ignored extra field.
std::string sentence_of_length(std::size_t total) {
  std::string body = "PSXN,23,-2.82,1.00,235.18,-1.66,";
  const std::size_t fixed = 1 + 3 + 2;
  while (body.size() + fixed < total) {
    body += '9';
  }
  return with_checksum(body) + "\r\n";
}

TEST(MruPsxn, EightyTwoCharactersIsTheLimit) {
  const std::string ok = sentence_of_length(82);
  ASSERT_EQ(ok.size(), 82U);
  const std::string too_long = sentence_of_length(83);
  ASSERT_EQ(too_long.size(), 83U);
  MruParser p(Protocol::kNmea);
  const auto a = push_all(p, ok);
  ASSERT_EQ(a.size(), 1U) << "extra fields past the fourth are ignored";
  EXPECT_EQ(a[0].valid_mask, kAttitudeMask);
  EXPECT_EQ(p.counters().too_long, 0U);
  EXPECT_TRUE(push_all(p, too_long).empty());
  EXPECT_EQ(p.counters().too_long, 1U);
  EXPECT_EQ(p.last_error(), FrameError::kTooLong);
  EXPECT_EQ(p.counters().garbage_bytes, 0U) << "the rest of a long sentence is not garbage";
  // A runaway line: one too_long, then the next sentence is found.
  const std::string runaway = "$PSXN,23," + std::string(5000, '1') + kExample + "\r\n";
  EXPECT_EQ(push_all(p, runaway).size(), 1U);
  EXPECT_EQ(p.counters().too_long, 2U);
  EXPECT_EQ(p.counters().garbage_bytes, 0U);
}

TEST(MruPsxn, NonPrintableByteInsideASentenceDropsIt) {
  MruParser p(Protocol::kNmea);
  std::string s = kExample;
  s[12] = '\x01';
  const auto out = push_all(p, s + "\r\n" + kExample + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(p.counters().malformed, 1U);
  EXPECT_EQ(p.counters().garbage_bytes, 0U);
  std::string t = kExample;
  t[20] = static_cast<char>(0xB0);
  EXPECT_TRUE(push_all(p, t + "\r\n").empty());
  EXPECT_EQ(p.counters().malformed, 2U);
}

TEST(MruPsxn, OutOfRangeFieldsAreRejectedOneByOne) {
  struct Case {
    std::string body;
    std::uint8_t mask;  // fields expected valid
  };
  const Case cases[] = {
      {"PSXN,23,180.01,0,0,0", 0x0E},
      {"PSXN,23,-180.01,0,0,0", 0x0E},
      {"PSXN,23,180.00,-180.00,0,0", 0x0D},  // roll 180 in, pitch -180 out
      {"PSXN,23,0,90.01,0,0", 0x0D},
      {"PSXN,23,0,-90.00,0,0", 0x0F},
      {"PSXN,23,0,0,360.00,0", 0x0B},
      {"PSXN,23,0,0,-0.01,0", 0x0B},
      {"PSXN,23,0,0,359.999,100.00", 0x0F},
      {"PSXN,23,0,0,0,-100.01", 0x07},
      {"PSXN,23,999999999999999999,0,0,0", 0x0E},
      {"PSXN,24,1000.00,-1000.00,0,0", 0xF0},
      {"PSXN,24,1000.01,0,0,0", 0xE0},
      {"PSXN,24,0,-1000.01,0,0", 0xD0},
      {"PSXN,24,0,0,5000,0", 0xB0},
      {"PSXN,24,0,0,0,100.01", 0x70},
      {"PSXN,24,0,0,0,-100.00", 0xF0},
  };
  for (const Case& c : cases) {
    MruParser p(Protocol::kNmea);
    const auto out = push_all(p, with_checksum(c.body) + "\r\n");
    ASSERT_EQ(out.size(), 1U) << c.body;
    EXPECT_EQ(out[0].valid_mask, c.mask) << c.body;
    const int expected_rejects = 4 - __builtin_popcount(c.mask);
    EXPECT_EQ(p.counters().out_of_range, static_cast<std::uint64_t>(expected_rejects)) << c.body;
    EXPECT_EQ(p.last_error(), expected_rejects > 0 ? FrameError::kOutOfRange : FrameError::kNone) << c.body;
  }
}

TEST(MruPsxn, EmptyAndMissingFieldsAreInvalidButNotErrors) {
  MruParser p(Protocol::kNmea);
  auto out = push_all(p, with_checksum("PSXN,23,-2.82,,235.18,") + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, field_bit(Field::kRoll) | field_bit(Field::kYaw));
  EXPECT_EQ(out[0].pitch_rad, 0.0);
  out = push_all(p, with_checksum("PSXN,24,1.0") + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, field_bit(Field::kRollRate));
  out = push_all(p, with_checksum("PSXN,23") + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, 0U);
  EXPECT_EQ(p.counters().bad_fields + p.counters().out_of_range + p.counters().malformed, 0U);
  EXPECT_EQ(p.counters().samples, 3U);
}

TEST(MruPsxn, FieldsThatAreNotNumbersAreInvalidAndCounted) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, with_checksum("PSXN,23,1e1,nan,1,2") + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, field_bit(Field::kYaw) | field_bit(Field::kHeave));
  EXPECT_EQ(p.counters().bad_fields, 2U);
  EXPECT_EQ(p.last_error(), FrameError::kBadField);
}

TEST(MruPsxn, QualitySentenceMarksFollowingSamples) {
  MruParser p(Protocol::kNmea);
  // horizontal 0, height 1 (reduced), heading 2 (invalid), roll/pitch 1 (reduced).
  auto out = push_all(p, with_checksum("PSXN,20,0,1,2,1") + "\r\n");
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(p.counters().frames_ok, 1U);
  EXPECT_EQ(p.nmea_quality().horizontal, Quality::kNormal);
  EXPECT_EQ(p.nmea_quality().height, Quality::kReduced);
  EXPECT_EQ(p.nmea_quality().heading, Quality::kInvalid);
  EXPECT_EQ(p.nmea_quality().roll_pitch, Quality::kReduced);

  out = push_all(p, std::string(kExample) + "\r\n" + with_checksum("PSXN,24,1,2,3,4") + "\r\n");
  ASSERT_EQ(out.size(), 2U);
  const MruSample& a = out[0];
  EXPECT_EQ(a.valid_mask, field_bit(Field::kRoll) | field_bit(Field::kPitch) | field_bit(Field::kHeave));
  EXPECT_EQ(a.quality_of(Field::kRoll), Quality::kReduced);
  EXPECT_EQ(a.quality_of(Field::kPitch), Quality::kReduced);
  EXPECT_EQ(a.quality_of(Field::kYaw), Quality::kInvalid);
  EXPECT_EQ(a.quality_of(Field::kHeave), Quality::kReduced);
  EXPECT_EQ(a.yaw_rad, 0.0);
  EXPECT_DOUBLE_EQ(a.roll_rad, deg(-2.82)) << "reduced quality still delivers the value";
  const MruSample& b = out[1];
  EXPECT_EQ(b.valid_mask, field_bit(Field::kRollRate) | field_bit(Field::kPitchRate) | field_bit(Field::kHeaveRate));
  EXPECT_EQ(b.quality_of(Field::kYawRate), Quality::kInvalid);
  EXPECT_EQ(b.quality_of(Field::kHeaveRate), Quality::kReduced);
  EXPECT_EQ(p.counters().invalid_status, 2U);

  // Back to normal.
  out = push_all(p, with_checksum("PSXN,20,0,0,0,0") + "\r\n" + kExample + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, kAttitudeMask);
  EXPECT_EQ(out[0].quality_of(Field::kYaw), Quality::kNormal);
  EXPECT_EQ(p.counters().invalid_status, 2U);
}

TEST(MruPsxn, QualityCodesOutsideZeroToTwoAreDistrusted) {
  MruParser p(Protocol::kNmea);
  push_all(p, with_checksum("PSXN,20,0,3,x,") + "\r\n");
  EXPECT_EQ(p.nmea_quality().horizontal, Quality::kNormal);
  EXPECT_EQ(p.nmea_quality().height, Quality::kInvalid);
  EXPECT_EQ(p.nmea_quality().heading, Quality::kInvalid);
  EXPECT_EQ(p.nmea_quality().roll_pitch, Quality::kUnreported);
  EXPECT_EQ(p.counters().out_of_range, 1U);
  EXPECT_EQ(p.counters().bad_fields, 1U);
  const auto out = push_all(p, std::string(kExample) + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, field_bit(Field::kRoll) | field_bit(Field::kPitch));
}

TEST(MruPsxn, OtherSentencesAreIgnored) {
  MruParser p(Protocol::kNmea);
  const std::string stream = with_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") + "\r\n" +
                             with_checksum("PSXN,21,1") + "\r\n" + with_checksum("PSXN,22,0.10,0.02") + "\r\n" +
                             with_checksum("PSXN,230,1,2,3,4") + "\r\n" + with_checksum("PSXNX,23,1,2,3,4") + "\r\n" +
                             kExample + "\r\n";
  const auto out = push_all(p, stream);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(p.counters().ignored, 5U);
  EXPECT_EQ(p.counters().frames_ok, 1U);
}

std::vector<std::uint8_t> mixed_stream() {
  const std::string s = std::string(kExample) + "\r\n" + "xx" + with_checksum("PSXN,24,1.50,-2.25,10.00,-0.30") +
                        "\r\n" + with_checksum("PSXN,20,0,1,2,1") + "\n" + "$PSXN,2" +
                        with_checksum("PSXN,23,0.30,-0.97,298.57,0.13") + "\r\n" +
                        "$PSXN,23,-2.82,1.00,235.18,-1.66*3C\r\n" +  // bad checksum
                        with_checksum("PSXN,24,,1,,2") + "\r";
  return bytes(s);
}

void expect_same_samples(const std::vector<MruSample>& got, const std::vector<MruSample>& want,
                         const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].source, want[i].source) << what;
    EXPECT_EQ(got[i].valid_mask, want[i].valid_mask) << what;
    EXPECT_EQ(got[i].roll_rad, want[i].roll_rad) << what;
    EXPECT_EQ(got[i].pitch_rad, want[i].pitch_rad) << what;
    EXPECT_EQ(got[i].yaw_rad, want[i].yaw_rad) << what;
    EXPECT_EQ(got[i].heave_m, want[i].heave_m) << what;
    EXPECT_EQ(got[i].roll_rate_rad_s, want[i].roll_rate_rad_s) << what;
    EXPECT_EQ(got[i].yaw_rate_rad_s, want[i].yaw_rate_rad_s) << what;
    EXPECT_EQ(got[i].heave_rate_m_s, want[i].heave_rate_m_s) << what;
    EXPECT_EQ(got[i].quality, want[i].quality) << what;
  }
}

bool same_counters(const MruCounters& a, const MruCounters& b) {
  return a.frames_ok == b.frames_ok && a.samples == b.samples && a.checksum_errors == b.checksum_errors &&
         a.garbage_bytes == b.garbage_bytes && a.too_long == b.too_long && a.malformed == b.malformed &&
         a.truncated == b.truncated && a.ignored == b.ignored && a.bad_fields == b.bad_fields &&
         a.out_of_range == b.out_of_range && a.invalid_status == b.invalid_status;
}

TEST(MruPsxn, MixedStreamReference) {
  MruParser p(Protocol::kNmea);
  const auto out = push_all(p, mixed_stream());
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(out[0].source, Source::kPsxn23);
  EXPECT_EQ(out[1].source, Source::kPsxn24);
  EXPECT_EQ(out[2].source, Source::kPsxn23);
  EXPECT_EQ(out[2].valid_mask, 0x0BU);  // heading quality 2 from the 20
  EXPECT_EQ(out[3].valid_mask, field_bit(Field::kPitchRate) | field_bit(Field::kHeaveRate));
  EXPECT_EQ(p.counters().garbage_bytes, 2U);
  EXPECT_EQ(p.counters().truncated, 1U);
  EXPECT_EQ(p.counters().checksum_errors, 1U);
  EXPECT_EQ(p.counters().frames_ok, 5U);
}

TEST(MruPsxn, EverySplitPointGivesTheSameResult) {
  const auto stream = mixed_stream();
  MruParser ref(Protocol::kNmea);
  const auto want = push_all(ref, stream);
  // Where each sentence ends: feed byte by byte, stamped with the byte index.
  std::vector<std::int64_t> end_index;
  {
    MruParser q(Protocol::kNmea);
    for (std::size_t i = 0; i < stream.size(); ++i) {
      for (const auto& s : push_all(q, stream.data() + i, 1, static_cast<std::int64_t>(i))) {
        end_index.push_back(s.stamp_ns);
      }
    }
    ASSERT_EQ(end_index.size(), want.size());
  }
  for (std::size_t k = 0; k <= stream.size(); ++k) {
    MruParser p(Protocol::kNmea);
    auto got = push_all(p, stream.data(), k, 1);
    const auto rest = push_all(p, stream.data() + k, stream.size() - k, 2);
    got.insert(got.end(), rest.begin(), rest.end());
    expect_same_samples(got, want, "split at " + std::to_string(k));
    EXPECT_TRUE(same_counters(p.counters(), ref.counters())) << "split at " << k;
    for (std::size_t i = 0; i < got.size() && i < end_index.size(); ++i) {
      // The stamp is the one of the push() that delivered the line end.
      EXPECT_EQ(got[i].stamp_ns, end_index[i] < static_cast<std::int64_t>(k) ? 1 : 2) << "split at " << k;
    }
  }
}

TEST(MruPsxn, EveryPairOfSplitPointsGivesTheSameResult) {
  const auto stream = bytes(std::string(kExample) + "\r\n" + with_checksum("PSXN,24,1,2,3,4") + "\r\n");
  MruParser ref(Protocol::kNmea);
  const auto want = push_all(ref, stream);
  ASSERT_EQ(want.size(), 2U);
  for (std::size_t a = 0; a <= stream.size(); ++a) {
    for (std::size_t b = a; b <= stream.size(); ++b) {
      MruParser p(Protocol::kNmea);
      auto got = push_all(p, stream.data(), a, 0);
      auto mid = push_all(p, stream.data() + a, b - a, 0);
      auto end = push_all(p, stream.data() + b, stream.size() - b, 0);
      got.insert(got.end(), mid.begin(), mid.end());
      got.insert(got.end(), end.begin(), end.end());
      expect_same_samples(got, want, "splits " + std::to_string(a) + "," + std::to_string(b));
    }
  }
}

TEST(MruPsxn, ByteByByteWithStampsOfTheTerminatingByte) {
  const std::string line = std::string(kExample) + "\r\n";
  MruParser p(Protocol::kNmea);
  std::vector<MruSample> got;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto b = static_cast<std::uint8_t>(line[i]);
    EXPECT_EQ(p.push(&b, 1, static_cast<std::int64_t>(i)), 1U);
    MruSample s;
    while (p.pop(&s)) {
      got.push_back(s);
    }
  }
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].stamp_ns, static_cast<std::int64_t>(line.size() - 2));  // the CR
}

TEST(MruPsxn, FullQueueStopsPushWithoutLosingAnything) {
  std::string stream;
  const int kCount = 3 * static_cast<int>(MruParser::kQueueCapacity) + 1;
  for (int i = 0; i < kCount; ++i) {
    stream += with_checksum("PSXN,24," + std::to_string(i) + ",0,0,0") + "\r\n";
  }
  MruParser p(Protocol::kNmea);
  const auto data = bytes(stream);
  const std::size_t first = p.push(data.data(), data.size(), 0);
  EXPECT_LT(first, data.size());
  EXPECT_TRUE(p.full());
  EXPECT_EQ(p.push(data.data() + first, data.size() - first, 0), 0U) << "nothing consumed while full";
  std::vector<MruSample> got;
  MruSample s;
  while (p.pop(&s)) {
    got.push_back(s);
  }
  const auto rest = push_all(p, data.data() + first, data.size() - first, 0);
  got.insert(got.end(), rest.begin(), rest.end());
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    EXPECT_DOUBLE_EQ(got[static_cast<std::size_t>(i)].roll_rate_rad_s, deg(i));
  }
}

TEST(MruPsxn, ResetDropsPartialSentenceAndQuality) {
  MruParser p(Protocol::kNmea);
  push_all(p, with_checksum("PSXN,20,2,2,2,2") + "\r\n$PSXN,23,1,");
  p.reset();
  EXPECT_EQ(p.nmea_quality().roll_pitch, Quality::kUnreported);
  const auto out = push_all(p, std::string("2,3,4*00\r\n") + kExample + "\r\n");
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].valid_mask, kAttitudeMask);
  EXPECT_EQ(p.counters().truncated, 0U);
  p.reset_counters();
  EXPECT_EQ(p.counters().frames_ok, 0U);
}

TEST(MruPsxn, NullDataConsumesNothing) {
  MruParser p(Protocol::kNmea);
  EXPECT_EQ(p.push(nullptr, 10, 0), 0U);
  EXPECT_EQ(p.push(nullptr, 0, 0), 0U);
  MruSample s;
  EXPECT_FALSE(p.pop(&s));
  EXPECT_FALSE(p.pop(nullptr));
}

TEST(MruPsxn, NmeaModeTreatsBinaryTelegramsAsGarbage) {
  MruParser p(Protocol::kNmea);
  const std::vector<std::uint8_t> em = {0x90, 0x90, 0x7B, 0x00, 0xD3, 0xFF, 0x0C, 0x00, 0x39, 0x30};
  EXPECT_TRUE(push_all(p, em).empty());
  EXPECT_EQ(p.counters().garbage_bytes, em.size());
}

}  // namespace
}  // namespace rov::mru
