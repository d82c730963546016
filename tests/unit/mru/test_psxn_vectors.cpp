// $PSXN sentences built, checksummed and parsed back by the independent pynmea2 library
// (gen_vectors.py -> nmea_vectors.inc): the C++ parser must agree on every field.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mru_test_util.hpp"
#include "rov/mru/mru_parser.hpp"

namespace rov::mru {
namespace {

using test::push_all;

struct NmeaVector {
  const char* sentence;
  int type;
  double values[4];  // wire units (deg, deg/s, m, m/s); type 20: quality codes, -1 = empty
  bool valid[4];
};

const NmeaVector kVectors[] = {
#include "nmea_vectors.inc"
};

constexpr Field kAttitudeFields[4] = {Field::kRoll, Field::kPitch, Field::kYaw, Field::kHeave};
constexpr Field kRateFields[4] = {Field::kRollRate, Field::kPitchRate, Field::kYawRate, Field::kHeaveRate};

double field_value(const MruSample& s, Field f) {
  switch (f) {
    case Field::kRoll:
      return s.roll_rad;
    case Field::kPitch:
      return s.pitch_rad;
    case Field::kYaw:
      return s.yaw_rad;
    case Field::kHeave:
      return s.heave_m;
    case Field::kRollRate:
      return s.roll_rate_rad_s;
    case Field::kPitchRate:
      return s.pitch_rate_rad_s;
    case Field::kYawRate:
      return s.yaw_rate_rad_s;
    case Field::kHeaveRate:
      return s.heave_rate_m_s;
  }
  return 0.0;
}

Quality quality_of_code(double code) {
  if (code < 0) {
    return Quality::kUnreported;
  }
  return code == 0 ? Quality::kNormal : code == 1 ? Quality::kReduced : Quality::kInvalid;
}

void check_vector(const NmeaVector& v, MruParser& p, const std::vector<MruSample>& out) {
  SCOPED_TRACE(v.sentence);
  if (v.type == 20) {
    EXPECT_TRUE(out.empty());
    const PsxnQuality& q = p.nmea_quality();
    EXPECT_EQ(q.horizontal, quality_of_code(v.values[0]));
    EXPECT_EQ(q.height, quality_of_code(v.values[1]));
    EXPECT_EQ(q.heading, quality_of_code(v.values[2]));
    EXPECT_EQ(q.roll_pitch, quality_of_code(v.values[3]));
    return;
  }
  ASSERT_EQ(out.size(), 1U);
  const MruSample& s = out[0];
  EXPECT_EQ(s.source, v.type == 23 ? Source::kPsxn23 : Source::kPsxn24);
  const Field* fields = v.type == 23 ? kAttitudeFields : kRateFields;
  for (int i = 0; i < 4; ++i) {
    const Field f = fields[i];
    EXPECT_EQ(s.valid(f), v.valid[i]) << "field " << i;
    if (!v.valid[i]) {
      EXPECT_EQ(field_value(s, f), 0.0) << "field " << i;
      continue;
    }
    const double got = field_value(s, f);
    if (f == Field::kYaw) {
      EXPECT_NEAR(got, test::expected_yaw(v.values[i]), 1e-12);
    } else if (f == Field::kHeave || f == Field::kHeaveRate) {
      EXPECT_EQ(got, v.values[i]) << "metres: must be bit-identical to pynmea2's float()";
    } else {
      // Bit-identical parse => identical product with the same constant.
      EXPECT_EQ(got, v.values[i] * kDegToRad) << "field " << i;
    }
  }
}

TEST(MruPsxnVectors, ThereAreMany) { EXPECT_GT(sizeof(kVectors) / sizeof(kVectors[0]), 250U); }

TEST(MruPsxnVectors, EachSentenceAlone) {
  for (const NmeaVector& v : kVectors) {
    MruParser p(Protocol::kNmea);
    const auto out = push_all(p, std::string(v.sentence) + "\r\n");
    EXPECT_EQ(p.counters().frames_ok, 1U) << v.sentence;
    EXPECT_EQ(p.counters().checksum_errors + p.counters().malformed, 0U) << v.sentence;
    check_vector(v, p, out);
  }
}

TEST(MruPsxnVectors, AllInOneStreamByteByByte) {
  // Quality sentences carry over in a stream, so only 23/24 values are checked here, and
  // only while no $PSXN,20 has marked anything invalid.
  std::string stream;
  std::size_t expected_frames = 0;
  for (const NmeaVector& v : kVectors) {
    stream += std::string(v.sentence) + "\r\n";
    ++expected_frames;
  }
  MruParser p(Protocol::kNmea);
  std::vector<MruSample> out;
  for (const char c : stream) {
    const auto b = static_cast<std::uint8_t>(c);
    const auto got = push_all(p, &b, 1, 0);
    out.insert(out.end(), got.begin(), got.end());
  }
  EXPECT_EQ(p.counters().frames_ok, expected_frames);
  EXPECT_EQ(p.counters().garbage_bytes, 0U);
  std::size_t k = 0;
  for (const NmeaVector& v : kVectors) {
    if (v.type == 20) {
      continue;
    }
    ASSERT_LT(k, out.size());
    EXPECT_EQ(out[k].source, v.type == 23 ? Source::kPsxn23 : Source::kPsxn24) << v.sentence;
    ++k;
  }
  EXPECT_EQ(k, out.size());
}

}  // namespace
}  // namespace rov::mru
