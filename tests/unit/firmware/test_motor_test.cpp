// Motor test state machine (firmware/src/motor_test.hpp): refusals, one motor at a time, the
// thrust that the thruster bus turns back into the requested ESC command, and the three ways a
// test ends (deadline, stop, arming).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "motor_test.hpp"
#include "rov/core/thrust_curve.hpp"

namespace {

using rov::fw::MotorTest;
using rov::fw::MotorTestEnd;
using Curve = rov::core::ThrustCurve<double>;

constexpr std::int64_t kS = 1'000'000'000;
constexpr double kMaxPct = 30.0;  // MOT_TEST_MAX_PCT default (operator_port.hpp)
constexpr double kMaxS = 10.0;    // MOT_TEST_MAX_S default

MotorTest eight() {
  MotorTest m;
  Curve c[8];
  c[2].max_forward_n = 40.0;  // thruster 3 has its own curve
  m.configure(c, 8);
  return m;
}

TEST(MotorTest, AcceptedStartDrivesOnlyThatThruster) {
  MotorTest m = eight();
  ASSERT_EQ(m.start(3, 20.0, 2.0, 5 * kS, false, kMaxPct, kMaxS), nullptr);
  EXPECT_TRUE(m.active());
  EXPECT_EQ(m.motor(), 3);
  EXPECT_EQ(m.deadline_ns(), 7 * kS);
  rov::hal::ThrusterSetpoints sp;
  sp.thrust.fill(99.0);
  ASSERT_TRUE(m.setpoints(5 * kS + 1, false, sp));
  EXPECT_EQ(sp.count, 8U);
  // u = 0.2 on thruster 3's curve (deadband 0.07, F_fwd 40 N): 40 ((0.2 - 0.07) / 0.93)^2.
  const double want = 40.0 * std::pow((0.2 - 0.07) / 0.93, 2);
  for (std::size_t j = 0; j < 8; ++j) EXPECT_DOUBLE_EQ(sp.thrust[j], j == 2 ? want : 0.0) << j;
  EXPECT_DOUBLE_EQ(m.thrust_n(), want);
}

TEST(MotorTest, ThrustMapsBackToTheRequestedCommand) {
  // The bus sends curve.command(thrust) (negated for a reversed thruster): the motor test's thrust
  // must come back as u = throttle / 100 outside the deadband, on both curve branches.
  const Curve curve{};
  for (double pct : {-30.0, -15.0, -8.0, 8.0, 15.0, 30.0}) {
    MotorTest m = eight();
    ASSERT_EQ(m.start(1, pct, 1.0, 0, false, kMaxPct, kMaxS), nullptr) << pct;
    rov::hal::ThrusterSetpoints sp;
    ASSERT_TRUE(m.setpoints(1, false, sp));
    EXPECT_NEAR(curve.command(sp.thrust[0]), pct / 100.0, 1e-12) << pct;
    EXPECT_EQ(sp.thrust[0] > 0.0, pct > 0.0) << pct;  // positive throttle pushes along `direction`
  }
  // Inside the deadband (|u| <= 0.07) there is no thrust to ask for.
  MotorTest m = eight();
  ASSERT_EQ(m.start(1, 5.0, 1.0, 0, false, kMaxPct, kMaxS), nullptr);
  EXPECT_EQ(m.thrust_n(), 0.0);
}

TEST(MotorTest, RefusalsAreShortStaticReasons) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    int motor;
    double pct, s;
    bool armed;
    double max_pct, max_s;
    const char* why;
  };
  const Case cases[] = {
      {1, 10, 1, true, kMaxPct, kMaxS, "vehicle is armed"},
      {0, 10, 1, false, kMaxPct, kMaxS, "no such motor"},
      {9, 10, 1, false, kMaxPct, kMaxS, "no such motor"},
      {-1, 10, 1, false, kMaxPct, kMaxS, "no such motor"},
      {1, 30.01, 1, false, kMaxPct, kMaxS, "throttle > MOT_TEST_MAX_PCT"},
      {1, -31, 1, false, kMaxPct, kMaxS, "throttle > MOT_TEST_MAX_PCT"},
      {1, 101, 1, false, 150.0, kMaxS, "throttle > MOT_TEST_MAX_PCT"},  // max capped at 100
      {1, 10, 0, false, kMaxPct, kMaxS, "time must be > 0 s"},
      {1, 10, -1, false, kMaxPct, kMaxS, "time must be > 0 s"},
      {1, 10, 10.5, false, kMaxPct, kMaxS, "time above MOT_TEST_MAX_S"},
      {1, 10, 4000, false, kMaxPct, 1e300, "time above MOT_TEST_MAX_S"},  // max capped at 3600 s
      {1, nan, 1, false, kMaxPct, kMaxS, "throttle or time not finite"},
      {1, 10, inf, false, kMaxPct, kMaxS, "throttle or time not finite"},
      {1, 10, nan, false, kMaxPct, kMaxS, "throttle or time not finite"},
      {1, 10, 1, false, nan, kMaxS, "MOT_TEST_* limits invalid"},
      {1, 10, 1, false, kMaxPct, 0.0, "MOT_TEST_* limits invalid"},
  };
  for (const Case& c : cases) {
    MotorTest m = eight();
    const char* why = m.start(c.motor, c.pct, c.s, 0, c.armed, c.max_pct, c.max_s);
    ASSERT_NE(why, nullptr) << c.why;
    EXPECT_STREQ(why, c.why);
    // As the app says it (app.cpp; through the app: StatusTexts.EveryMotorTestTextFits).
    EXPECT_LE(std::strlen("Motor test refused: ") + std::strlen(why), 50U) << why;
    EXPECT_FALSE(m.active());
    rov::hal::ThrusterSetpoints sp;
    EXPECT_FALSE(m.setpoints(1, false, sp));
    for (double f : sp.thrust) EXPECT_EQ(f, 0.0);
  }
  // The bounds themselves are allowed.
  MotorTest m = eight();
  EXPECT_EQ(m.start(8, -30.0, 10.0, 0, false, kMaxPct, kMaxS), nullptr);
  EXPECT_EQ(m.start(1, 0.0, 1e-3, 0, false, kMaxPct, kMaxS), nullptr);
}

TEST(MotorTest, UnconfiguredHasNoMotors) {
  MotorTest m;
  EXPECT_STREQ(m.start(1, 10.0, 1.0, 0, false, kMaxPct, kMaxS), "no such motor");
  Curve c[2];
  m.configure(c, 2);
  EXPECT_EQ(m.start(2, 10.0, 1.0, 0, false, kMaxPct, kMaxS), nullptr);
  EXPECT_STREQ(m.start(3, 10.0, 1.0, 0, false, kMaxPct, kMaxS), "no such motor");
}

TEST(MotorTest, EndsAtTheDeadline) {
  MotorTest m = eight();
  ASSERT_EQ(m.start(2, 15.0, 1.5, 10 * kS, false, kMaxPct, kMaxS), nullptr);
  rov::hal::ThrusterSetpoints sp;
  EXPECT_TRUE(m.active(11 * kS + kS / 2 - 1));
  EXPECT_TRUE(m.setpoints(11 * kS + kS / 2 - 1, false, sp));
  EXPECT_GT(sp.thrust[1], 0.0);
  EXPECT_FALSE(m.active(11 * kS + kS / 2));
  EXPECT_FALSE(m.setpoints(11 * kS + kS / 2, false, sp));
  EXPECT_EQ(sp.thrust[1], 0.0);
  EXPECT_FALSE(m.active());
  EXPECT_EQ(m.motor(), 0);
  EXPECT_EQ(m.last_end(), MotorTestEnd::kTimeout);
}

TEST(MotorTest, EndsOnStopAndOnArming) {
  MotorTest m = eight();
  ASSERT_EQ(m.start(4, 15.0, 5.0, 0, false, kMaxPct, kMaxS), nullptr);
  m.stop();
  EXPECT_FALSE(m.active());
  EXPECT_EQ(m.last_end(), MotorTestEnd::kStopped);

  ASSERT_EQ(m.start(4, 15.0, 5.0, 0, false, kMaxPct, kMaxS), nullptr);
  rov::hal::ThrusterSetpoints sp;
  EXPECT_TRUE(m.setpoints(kS, false, sp));
  EXPECT_FALSE(m.setpoints(kS + 1, true, sp));  // armed: ends at once, zero out
  for (double f : sp.thrust) EXPECT_EQ(f, 0.0);
  EXPECT_EQ(m.last_end(), MotorTestEnd::kArmed);
  EXPECT_FALSE(m.update(kS + 2, false));  // and stays ended after disarming
}

TEST(MotorTest, NewStartReplacesAndRefusedStartEndsTheRunningTest) {
  MotorTest m = eight();
  ASSERT_EQ(m.start(1, 15.0, 5.0, 0, false, kMaxPct, kMaxS), nullptr);
  ASSERT_EQ(m.start(6, -15.0, 1.0, kS, false, kMaxPct, kMaxS), nullptr);
  EXPECT_EQ(m.last_end(), MotorTestEnd::kReplaced);
  rov::hal::ThrusterSetpoints sp;
  ASSERT_TRUE(m.setpoints(kS + 1, false, sp));
  for (std::size_t j = 0; j < 8; ++j) EXPECT_EQ(sp.thrust[j] != 0.0, j == 5) << j;
  EXPECT_LT(sp.thrust[5], 0.0);
  EXPECT_EQ(m.deadline_ns(), 2 * kS);  // the new request's time, not the old one's
  // A refused request (here: armed meanwhile) does not leave the old test running.
  EXPECT_STREQ(m.start(2, 15.0, 1.0, kS, true, kMaxPct, kMaxS), "vehicle is armed");
  EXPECT_FALSE(m.active());
  EXPECT_EQ(m.last_end(), MotorTestEnd::kRefused);
}

TEST(MotorTest, ConfigureEndsARunningTest) {
  MotorTest m = eight();
  ASSERT_EQ(m.start(1, 15.0, 5.0, 0, false, kMaxPct, kMaxS), nullptr);
  Curve c[1];
  m.configure(c, 1);
  EXPECT_FALSE(m.active());
  EXPECT_EQ(m.thruster_count(), 1U);
}

}  // namespace
