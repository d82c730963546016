// JSON report parser and value validation, against messages written from the field table
// of hal/dvl/PROTOCOL.md, "Velocity-and-transducer report" and "Dead-reckoning report" ([WLJ]).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dvl_examples.hpp"
#include "rov/dvl/json_parser.hpp"
#include "rov/dvl/validation.hpp"

namespace rov::dvl {
namespace {

JsonResult parse(std::string s, VelocityReport* v = nullptr, PositionReport* p = nullptr) {
  return parse_json_line(s.data(), s.size(), v, p);  // s is a copy: parsed in place
}

RejectReason rejected(const std::string& s) {
  const JsonResult r = parse(s);
  EXPECT_EQ(r.kind, JsonKind::kRejected) << s;
  return r.reason;
}

TEST(JsonParser, ValidVelocityReport) {
  VelocityReport v;
  const JsonResult r = parse(test::kVelocityValid, &v);
  ASSERT_EQ(r.kind, JsonKind::kVelocity) << reject_reason_name(r.reason);
  EXPECT_EQ(v.vx_m_s, 0.12);
  EXPECT_EQ(v.vy_m_s, -0.4);
  EXPECT_EQ(v.vz_m_s, 0.05);
  EXPECT_EQ(v.fom_m_s, 0.002);
  const std::array<double, 9> cov{2.5e-05, 1e-06, 0, 1e-06, 3.5e-05, -2e-06, 0, -2e-06, 4.5e-05};
  EXPECT_EQ(v.cov_m2_s2, cov);
  EXPECT_EQ(v.altitude_m, 1.3);
  EXPECT_TRUE(v.velocity_valid);
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.time_of_validity_us, test::kTov);
  EXPECT_EQ(v.time_of_transmission_us, test::kTot);
  EXPECT_EQ(v.time_ms, 106.32);
  EXPECT_EQ(validate_velocity(v, ValidationLimits{}), RejectReason::kNone);
  EXPECT_EQ(json_stack_allocator_calls(), 0U);
}

TEST(JsonParser, InvalidVelocityReportParsesAndPassesAsInvalid) {
  VelocityReport v;
  ASSERT_EQ(parse(test::kVelocityInvalid, &v).kind, JsonKind::kVelocity);
  EXPECT_FALSE(v.velocity_valid);
  EXPECT_EQ(v.altitude_m, -1.0);  // outside 0.05..50, but the report says it is not valid
  EXPECT_EQ(v.fom_m_s, 2.66);
  EXPECT_EQ(v.status, 1);
  EXPECT_EQ(validate_velocity(v, ValidationLimits{}), RejectReason::kNone);
}

TEST(JsonParser, PositionLocalReport) {
  PositionReport p;
  ASSERT_EQ(parse(test::kPositionLocal, nullptr, &p).kind, JsonKind::kPosition);
  EXPECT_EQ(p.ts_s, 1638191471.5);
  EXPECT_EQ(p.x_m, 10.25);
  EXPECT_EQ(p.y_m, -3.5);
  EXPECT_EQ(p.z_m, 1.75);
  EXPECT_EQ(p.std_m, 0.4);
  EXPECT_EQ(p.roll_deg, 1.5);
  EXPECT_EQ(p.pitch_deg, -2.25);
  EXPECT_EQ(p.yaw_deg, 90.5);
  EXPECT_EQ(p.status, 0);
  EXPECT_EQ(validate_position(p, ValidationLimits{}), RejectReason::kNone);
}

TEST(JsonParser, OtherTypesAreIgnored) {
  EXPECT_EQ(parse(test::kResponse).kind, JsonKind::kOtherType);
  EXPECT_EQ(parse(test::replace(test::kVelocityValid, R"("type": "velocity")", R"("type": "velocity_water")")).kind,
            JsonKind::kWaterVelocity);
  EXPECT_EQ(parse(R"({"type": "a_very_long_type_name_that_does_not_fit"})").kind, JsonKind::kOtherType);
  EXPECT_EQ(parse(R"({"type": "velocityX"})").kind, JsonKind::kOtherType);
}

TEST(JsonParser, EscapedTypeStringIsDecoded) {
  EXPECT_EQ(parse(test::replace(test::kVelocityValid, R"("type": "velocity")", R"("type": "\u0076elocity")")).kind,
            JsonKind::kVelocity);
}

TEST(JsonParser, EveryTruncationIsRejected) {
  const std::string& s = test::kVelocityValid;
  for (std::size_t n = 1; n < s.size(); ++n) {
    const JsonResult r = parse(s.substr(0, n));
    ASSERT_EQ(r.kind, JsonKind::kRejected) << n;
    ASSERT_EQ(r.reason, RejectReason::kSyntax) << n;
  }
}

TEST(JsonParser, GarbageIsRejected) {
  EXPECT_EQ(rejected("hello"), RejectReason::kSyntax);
  EXPECT_EQ(rejected("{"), RejectReason::kSyntax);
  EXPECT_EQ(rejected("}"), RejectReason::kSyntax);
  EXPECT_EQ(rejected("{\"type\": \"velocity\",}"), RejectReason::kSyntax);
  EXPECT_EQ(rejected("{'type': 'velocity'}"), RejectReason::kSyntax);
  EXPECT_EQ(rejected(test::kVelocityValid + " x"), RejectReason::kSyntax);
  EXPECT_EQ(rejected(test::kVelocityValid + test::kVelocityValid), RejectReason::kSyntax);
  EXPECT_EQ(rejected("{\"type\": \"vel\xFFocity\"}"), RejectReason::kSyntax);  // not UTF-8
  EXPECT_EQ(rejected("// comment\n{}"), RejectReason::kSyntax);
  EXPECT_EQ(rejected("[1, 2]"), RejectReason::kNotObject);
  EXPECT_EQ(rejected("123"), RejectReason::kNotObject);
  EXPECT_EQ(rejected("\"velocity\""), RejectReason::kNotObject);
  EXPECT_EQ(rejected("null"), RejectReason::kNotObject);
  EXPECT_EQ(rejected("{}"), RejectReason::kNoType);
  EXPECT_EQ(rejected(R"({"type": 5})"), RejectReason::kWrongType);
  EXPECT_EQ(rejected(R"({"type": null})"), RejectReason::kWrongType);
  EXPECT_EQ(rejected(R"({"type": ["velocity"]})"), RejectReason::kWrongType);
  std::string empty;
  EXPECT_EQ(parse_json_line(empty.data(), 0, nullptr, nullptr).reason, RejectReason::kSyntax);
}

TEST(JsonParser, NanInfinityAndHugeNumbersAreRejected) {
  const std::string& s = test::kVelocityValid;
  EXPECT_EQ(rejected(test::replace(s, "0.12", "NaN")), RejectReason::kSyntax);
  EXPECT_EQ(rejected(test::replace(s, "0.12", "Infinity")), RejectReason::kSyntax);
  EXPECT_EQ(rejected(test::replace(s, "0.12", "-Infinity")), RejectReason::kSyntax);
  EXPECT_EQ(rejected(test::replace(s, "0.12", "1e400")), RejectReason::kSyntax);  // beyond double
  EXPECT_EQ(rejected(test::replace(s, "0.12", "0.00000000001e-2147483639")), RejectReason::kNumberGuard);
  EXPECT_EQ(rejected(test::replace(s, "0.12", "1E+0001")), RejectReason::kNumberGuard);
  VelocityReport v;
  ASSERT_EQ(parse(test::replace(s, "0.12", "1.2e-1"), &v).kind, JsonKind::kVelocity);
  EXPECT_EQ(v.vx_m_s, 0.12);
  ASSERT_EQ(parse(test::replace(s, "0.12", "1e-300"), &v).kind, JsonKind::kVelocity);
  EXPECT_DOUBLE_EQ(v.vx_m_s, 1e-300);
}

TEST(JsonParser, NestingDepthIsBounded) {
  std::string deep = R"({"type": "velocity", "transducers": )";
  for (int i = 0; i < 2000; ++i) {
    deep += "[";
  }
  EXPECT_EQ(rejected(deep), RejectReason::kTooDeep);
  // Nine levels of objects are too deep, eight (kMaxJsonDepth) are fine.
  EXPECT_EQ(rejected(R"({"a": {"b": {"c": {"d": {"e": {"f": {"g": {"h": {"i": 1}}}}}}}}, "type": "x"})"),
            RejectReason::kTooDeep);
  EXPECT_EQ(parse(R"({"a": {"b": {"c": {"d": {"e": {"f": {"g": {"h": 1}}}}}}}, "type": "x"})").kind,
            JsonKind::kOtherType);
}

TEST(JsonParser, MissingFieldsAreRejected) {
  const char* required[] = {"\"vx\"",
                            "\"vy\"",
                            "\"vz\"",
                            "\"fom\"",
                            "\"covariance\"",
                            "\"altitude\"",
                            "\"velocity_valid\"",
                            "\"status\"",
                            "\"time_of_validity\"",
                            "\"time_of_transmission\"",
                            "\"time\""};
  for (const char* key : required) {
    // Renaming the member makes it unknown (ignored), so the required one is missing.
    const std::string renamed = std::string("\"_") + (key + 1);
    EXPECT_EQ(rejected(test::replace(test::kVelocityValid, key, renamed)), RejectReason::kMissingField) << key;
  }
  const char* position_required[] = {"\"ts\"",   "\"x\"",     "\"y\"",   "\"z\"",     "\"std\"",
                                     "\"roll\"", "\"pitch\"", "\"yaw\"", "\"status\""};
  for (const char* key : position_required) {
    const std::string renamed = std::string("\"_") + (key + 1);
    EXPECT_EQ(rejected(test::replace(test::kPositionLocal, key, renamed)), RejectReason::kMissingField) << key;
  }
}

TEST(JsonParser, WronglyTypedFieldsAreRejected) {
  const std::string& s = test::kVelocityValid;
  const std::pair<const char*, const char*> cases[] = {
      {R"("vx": 0.12)", R"("vx": "0.12")"},
      {R"("vx": 0.12)", R"("vx": null)"},
      {R"("vx": 0.12)", R"("vx": true)"},
      {R"("vx": 0.12)", R"("vx": [0.12])"},
      {R"("vx": 0.12)", R"("vx": {"v": 0.12})"},
      {R"("velocity_valid": true)", R"("velocity_valid": 1)"},
      {R"("velocity_valid": true)", R"("velocity_valid": "true")"},
      {R"("status": 0)", R"("status": 0.5)"},
      {R"("status": 0)", R"("status": "0")"},
      {R"("time_of_validity": 1638191471563017)", R"("time_of_validity": 1638191471563017.5)"},
      {R"("time_of_validity": 1638191471563017)", R"("time_of_validity": 18446744073709551615)"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]",
       "[2.5e-05, 1e-06, 0, 1e-06, 3.5e-05, -2e-06, 0, -2e-06, 4.5e-05]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "[[1, 0, 0], [0, 1, 0]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]",
       "[[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "[[1, 0, 0, 0], [0, 1, 0], [0, 0, 1]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "[[1, 0], [0, 1, 0], [0, 0, 1]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]",
       "[[1, \"0\", 0], [0, 1, 0], [0, 0, 1]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "[[1, [0], 0], [0, 1, 0], [0, 0, 1]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "[[1, {}, 0], [0, 1, 0], [0, 0, 1]]"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "null"},
      {"[[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]]", "{}"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(rejected(test::replace(s, c.first, c.second)), RejectReason::kWrongType) << c.second;
  }
  // An integral number written as a double is an integer.
  VelocityReport v;
  ASSERT_EQ(parse(test::replace(s, R"("status": 0)", R"("status": 1.0)"), &v).kind, JsonKind::kVelocity);
  EXPECT_EQ(v.status, 1);
  // Integers where doubles are wanted are fine (the A50 writes 0, -1).
  ASSERT_EQ(parse(test::replace(s, R"("altitude": 1.3)", R"("altitude": 2)"), &v).kind, JsonKind::kVelocity);
  EXPECT_EQ(v.altitude_m, 2.0);
}

TEST(JsonParser, DuplicateMembersAreRejected) {
  EXPECT_EQ(rejected(test::replace(test::kVelocityValid, R"("vx": 0.12,)", R"("vx": 0.12, "vx": 3.0,)")),
            RejectReason::kDuplicateField);
  EXPECT_EQ(rejected(R"({"type": "velocity", "type": "velocity"})"), RejectReason::kDuplicateField);
}

TEST(JsonParser, MembersInNestedObjectsDoNotCount) {
  // "vx" inside the transducers does not stand in for the missing top-level one.
  std::string s = test::replace(test::kVelocityValid, R"("vx": 0.12,)", "");
  s = test::replace(s, R"("id": 0,)", R"("id": 0, "vx": 1.0,)");
  EXPECT_EQ(rejected(s), RejectReason::kMissingField);
}

TEST(JsonParser, ExtraUnknownMembersAreIgnored) {
  VelocityReport v;
  ASSERT_EQ(parse(test::replace(test::kVelocityValid, R"("vx": 0.12,)",
                                R"("vx": 0.12, "new_field": {"a": [1, "b", null]}, "other": "x",)"),
                  &v)
                .kind,
            JsonKind::kVelocity);
  EXPECT_EQ(v.vx_m_s, 0.12);
}

TEST(JsonParser, TheReaderStackIsNeverUsed) { EXPECT_EQ(json_stack_allocator_calls(), 0U); }

VelocityReport valid_report() {
  VelocityReport v;
  EXPECT_EQ(parse(test::kVelocityValid, &v).kind, JsonKind::kVelocity);
  return v;
}

TEST(Validation, AbsurdValuesOfAValidReport) {
  const ValidationLimits l;  // 3.75 m/s * 1.5 = 5.625 m/s
  VelocityReport v = valid_report();
  v.vx_m_s = 5.6;
  v.vy_m_s = 0.0;
  v.vz_m_s = 0.0;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
  v.vx_m_s = 4.0;
  v.vy_m_s = 4.0;  // |v| = 5.66 > 5.625
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kVelocityRange);
  v.vx_m_s = 1e300;  // |v|^2 overflows
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kVelocityRange);
  v.vx_m_s = -6.0;
  v.vy_m_s = 0.0;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kVelocityRange);

  v = valid_report();
  v.altitude_m = 0.049;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kAltitudeRange);
  v.altitude_m = 0.05;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
  v.altitude_m = 50.0;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
  v.altitude_m = 50.5;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kAltitudeRange);
  v.altitude_m = -1.0;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kAltitudeRange);

  v = valid_report();
  v.fom_m_s = -0.1;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kFomRange);
  v = valid_report();
  v.cov_m2_s2[4] = -1e-6;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kCovariance);
  v = valid_report();
  v.cov_m2_s2[1] = -1e-6;  // an off-diagonal term may be negative
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
}

TEST(Validation, NonFiniteValuesAlwaysReject) {
  const ValidationLimits l;
  for (const bool valid : {true, false}) {
    VelocityReport v = valid_report();
    v.velocity_valid = valid;
    v.vy_m_s = std::nan("");
    EXPECT_EQ(validate_velocity(v, l), RejectReason::kNotFinite);
    v = valid_report();
    v.velocity_valid = valid;
    v.altitude_m = INFINITY;
    EXPECT_EQ(validate_velocity(v, l), RejectReason::kNotFinite);
    v = valid_report();
    v.velocity_valid = valid;
    v.cov_m2_s2[7] = std::nan("");
    EXPECT_EQ(validate_velocity(v, l), RejectReason::kCovariance);
    v = valid_report();
    v.velocity_valid = valid;
    v.cov_m2_s2[0] = -INFINITY;
    EXPECT_EQ(validate_velocity(v, l), RejectReason::kCovariance);
  }
}

TEST(Validation, AnInvalidReportMayCarryAnyFiniteValue) {
  VelocityReport v = valid_report();
  v.velocity_valid = false;
  v.vx_m_s = 30.0;
  v.altitude_m = -1.0;
  v.fom_m_s = 99.0;
  v.cov_m2_s2[0] = -1.0;
  EXPECT_EQ(validate_velocity(v, ValidationLimits{}), RejectReason::kNone);
}

TEST(Validation, TimesAndStatus) {
  const ValidationLimits l;
  VelocityReport v = valid_report();
  v.time_of_transmission_us = v.time_of_validity_us - 1;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kTimeRange);
  v.time_of_transmission_us = v.time_of_validity_us + 1'000'001;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kTimeRange);
  v.time_of_transmission_us = v.time_of_validity_us + 1'000'000;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
  v = valid_report();
  v.time_of_validity_us = -5;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kTimeRange);
  v = valid_report();
  v.time_of_validity_us = kMaxUnixUs + 1;
  v.time_of_transmission_us = kMaxUnixUs + 2;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kTimeRange);
  v = valid_report();
  v.time_ms = -1.0;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kTimeRange);
  v = valid_report();
  v.status = 256;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kStatusRange);
  v.status = -1;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kStatusRange);
  v.status = 255;
  EXPECT_EQ(validate_velocity(v, l), RejectReason::kNone);
}

TEST(Validation, PositionReports) {
  const ValidationLimits l;
  PositionReport p;
  ASSERT_EQ(parse(test::kPositionLocal, nullptr, &p).kind, JsonKind::kPosition);
  PositionReport q = p;
  q.x_m = 2e5;
  EXPECT_EQ(validate_position(q, l), RejectReason::kPositionRange);
  q = p;
  q.std_m = -0.1;
  EXPECT_EQ(validate_position(q, l), RejectReason::kPositionRange);
  q = p;
  q.yaw_deg = 361.0;
  EXPECT_EQ(validate_position(q, l), RejectReason::kAngleRange);
  q = p;
  q.roll_deg = std::nan("");
  EXPECT_EQ(validate_position(q, l), RejectReason::kNotFinite);
  q = p;
  q.ts_s = -1.0;
  EXPECT_EQ(validate_position(q, l), RejectReason::kTimeRange);
  q = p;
  q.status = 300;
  EXPECT_EQ(validate_position(q, l), RejectReason::kStatusRange);
}

TEST(Validation, LimitsThemselves) {
  EXPECT_TRUE(limits_ok(ValidationLimits{}));
  ValidationLimits l;
  l.speed_margin = 0.5;
  EXPECT_FALSE(limits_ok(l));
  l = ValidationLimits{};
  l.min_altitude_m = 60.0;
  EXPECT_FALSE(limits_ok(l));
  l = ValidationLimits{};
  l.max_speed_m_s = std::nan("");
  EXPECT_FALSE(limits_ok(l));
}

TEST(RejectReasons, EveryReasonHasAName) {
  for (std::size_t i = 0; i < kRejectReasonCount; ++i) {
    EXPECT_STRNE(reject_reason_name(static_cast<RejectReason>(i)), "unknown") << i;
  }
  EXPECT_STREQ(reject_reason_name(RejectReason::kMissingField), "missing_field");
  EXPECT_STREQ(reject_reason_name(static_cast<RejectReason>(kRejectReasonCount)), "unknown");
}

}  // namespace
}  // namespace rov::dvl
