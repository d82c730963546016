// firmware/src/params: the parameter table, its ranges and the armed rule.
#include "params.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

namespace {

using rov::fw::find_param;
using rov::fw::kParamCount;
using rov::fw::OperatorParams;
using rov::fw::param_spec;
using rov::fw::ParamTable;
constexpr std::uint8_t kReal = 9, kInt = 6;

TEST(Params, NamesAreUniqueShortAndFound) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const auto& s = param_spec(i);
    EXPECT_LE(std::strlen(s.name), 16U) << s.name;
    EXPECT_LT(s.min, s.max) << s.name;
    names.insert(s.name);
    EXPECT_EQ(find_param(s.name), static_cast<int>(i));
  }
  EXPECT_EQ(names.size(), kParamCount);
  EXPECT_EQ(find_param("JS_GAIN"), -1);
  EXPECT_EQ(find_param("js_gain_default"), -1);
}

TEST(Params, DefaultsAreWithinTheirRanges) {
  OperatorParams p;
  ParamTable t(255);
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const auto& s = param_spec(i);
    const float v = t.value(p, i);
    EXPECT_GE(v, static_cast<float>(s.min)) << s.name;
    EXPECT_LE(v, static_cast<float>(s.max)) << s.name;
  }
  EXPECT_EQ(t.value(p, static_cast<std::size_t>(find_param("SYSID_MYGCS"))), 255.0F);
  EXPECT_EQ(t.value(p, static_cast<std::size_t>(find_param("FS_PILOT_INPUT"))), 2.0F);
}

std::size_t at(const char* n) { return static_cast<std::size_t>(find_param(n)); }

TEST(Params, SetChecksRangeTypeAndIntegers) {
  OperatorParams p;
  ParamTable t(255);
  EXPECT_TRUE(t.set(p, at("PILOT_YAW_RATE"), 90.0F, kReal, false).accepted);
  EXPECT_DOUBLE_EQ(p.max_yaw_rate_deg_s, 90.0);
  EXPECT_FALSE(t.set(p, at("PILOT_YAW_RATE"), 181.0F, kReal, false).accepted);
  EXPECT_FALSE(t.set(p, at("PILOT_YAW_RATE"), std::numeric_limits<float>::infinity(), kReal, false).accepted);
  EXPECT_DOUBLE_EQ(p.max_yaw_rate_deg_s, 90.0);
  // The limits themselves are settable although 0.8 is not exact in float.
  EXPECT_TRUE(t.set(p, at("JS_GAIN_MIN"), 0.1F, kReal, false).accepted);
  EXPECT_TRUE(t.set(p, at("FS_PILOT_TIMEOUT"), 3.0F, kReal, false).accepted);
  EXPECT_TRUE(t.set(p, at("FS_PILOT_TIMEOUT"), 0.1F, kReal, false).accepted);
  // Integers: INT32 or REAL32 type, integral value.
  EXPECT_TRUE(t.set(p, at("JS_GAIN_STEPS"), 8.0F, kInt, false).accepted);
  EXPECT_EQ(p.pilot_gain_steps, 8);
  EXPECT_TRUE(t.set(p, at("JS_GAIN_STEPS"), 6.0F, kReal, false).accepted);
  EXPECT_EQ(p.pilot_gain_steps, 6);
  const auto r = t.set(p, at("JS_GAIN_STEPS"), 6.5F, kInt, false);
  EXPECT_FALSE(r.accepted);
  EXPECT_STREQ(r.why, "value must be an integer");
  EXPECT_FALSE(t.set(p, at("JS_GAIN_STEPS"), 7.0F, 2 /* UINT8 */, false).accepted);
  EXPECT_FALSE(t.set(p, at("PILOT_YAW_RATE"), 7.0F, kInt, false).accepted);  // REAL32 param
  EXPECT_EQ(p.pilot_gain_steps, 6);
  // FS 3 (depth hold) is not offered.
  EXPECT_FALSE(t.set(p, at("FS_GCS_ENABLE"), 3.0F, kInt, false).accepted);
  EXPECT_TRUE(t.set(p, at("FS_GCS_ENABLE"), 1.0F, kInt, false).accepted);
  EXPECT_EQ(p.fs_gcs, rov::fw::FailsafeAction::kWarn);
  // SYSID_MYGCS: read-only.
  EXPECT_FALSE(t.set(p, at("SYSID_MYGCS"), 200.0F, kInt, false).accepted);
  EXPECT_EQ(t.value(p, at("SYSID_MYGCS")), 255.0F);
  EXPECT_FALSE(t.set(p, kParamCount, 1.0F, kReal, false).accepted);
}

TEST(Params, ArmedRule) {
  OperatorParams p;
  ParamTable t(255);
  // Stick scales any time.
  EXPECT_TRUE(t.set(p, at("JS_GAIN_DEFAULT"), 0.6F, kReal, true).accepted);
  EXPECT_TRUE(t.set(p, at("PILOT_YAW_RATE"), 30.0F, kReal, true).accepted);
  EXPECT_TRUE(t.set(p, at("PILOT_WRENCH_FRC"), 0.5F, kReal, true).accepted);
  // Failsafes and motor-test limits only disarmed.
  for (const char* n : {"FS_PILOT_INPUT", "FS_PILOT_TIMEOUT", "FS_GCS_ENABLE", "FS_GCS_TIMEOUT", "MOT_TEST_MAX_PCT",
                        "MOT_TEST_MAX_S"}) {
    const OperatorParams before = p;
    const auto r = t.set(p, at(n), 1.0F, param_spec(at(n)).type == rov::fw::ParamType::kInt32 ? kInt : kReal, true);
    EXPECT_FALSE(r.accepted) << n;
    EXPECT_STREQ(r.why, "can only be set while disarmed") << n;
    EXPECT_EQ(t.value(p, at(n)), t.value(before, at(n))) << n;
    EXPECT_TRUE(t.set(p, at(n), 1.0F, kReal, false).accepted) << n;
  }
}

TEST(Params, GainOrderIsKept) {
  OperatorParams p;  // 0.25 <= 0.5 <= 1.0
  ParamTable t(255);
  EXPECT_FALSE(t.set(p, at("JS_GAIN_MIN"), 0.6F, kReal, false).accepted);
  EXPECT_FALSE(t.set(p, at("JS_GAIN_MAX"), 0.4F, kReal, false).accepted);
  EXPECT_TRUE(t.set(p, at("JS_GAIN_MIN"), 0.5F, kReal, false).accepted);
  EXPECT_FALSE(t.set(p, at("JS_GAIN_DEFAULT"), 0.45F, kReal, false).accepted);
  EXPECT_DOUBLE_EQ(p.pilot_gain, 0.5);
}

}  // namespace
