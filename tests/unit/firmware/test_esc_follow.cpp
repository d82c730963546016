// EscFollowMonitor (firmware/src/esc_follow_monitor.hpp): the prediction (1), the band (2)
// and the persistence score, against hand-worked values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "esc_follow_monitor.hpp"

namespace {

using rov::fw::EscFollowConfig;
using rov::fw::EscFollowMonitor;
using Curve = rov::core::ThrustCurve<double>;

EscFollowMonitor make(const EscFollowConfig& c = EscFollowConfig{}) {
  static const Curve curves[8]{};
  EscFollowMonitor m;
  EXPECT_TRUE(m.configure(c, curves, 8));
  return m;
}

TEST(EscFollow, PredictionIsLinearInTheCommandBeyondTheDeadband) {
  const EscFollowMonitor m = make();
  EXPECT_DOUBLE_EQ(m.predicted_rpm(0.0, 0), 0.0);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(0.07, 0), 0.0) << "deadband edge (u_db = 0.07)";
  EXPECT_DOUBLE_EQ(m.predicted_rpm(-0.05, 0), 0.0);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(1.0, 0), 3900.0);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(-1.0, 0), -3900.0);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(1.5, 0), 3900.0) << "clamped";
  EXPECT_NEAR(m.predicted_rpm(0.535, 0), 1950.0, 1e-9) << "x = (0.535 - 0.07) / 0.93 = 0.5";
  EXPECT_NEAR(m.predicted_rpm(-0.535, 0), -1950.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(std::numeric_limits<double>::quiet_NaN(), 0), 0.0);
  EXPECT_DOUBLE_EQ(m.predicted_rpm(1.0, 8), 0.0) << "no such thruster";
}

TEST(EscFollow, TheBandSpansThePredictionAndItsLaggedCopyPlusTheTolerance) {
  // One update after a step 0 -> u = 1 with dt 0.02 s, lag 0.2 s:
  //   lagged = 3900 (1 - e^-0.1) = 371.13, band [371.13, 3900] widened by
  //   tol = 500 + 0.25 * 3900 = 1475, i.e. [-1103.9, 5375].
  EscFollowConfig c;
  c.window_s = 0.02;  // the first outside update trips
  {
    EscFollowMonitor m = make(c);
    EXPECT_FALSE(m.update(0, 1.0, -1000.0, 0.0, 0.02)) << "inside: -1000 > -1103.9";
    EXPECT_NEAR(m.lagged_rpm(0), 3900.0 * (1.0 - std::exp(-0.1)), 1e-9);
    EXPECT_DOUBLE_EQ(m.score_s(0), 0.0);
  }
  {
    EscFollowMonitor m = make(c);
    EXPECT_TRUE(m.update(0, 1.0, -1200.0, 0.0, 0.02)) << "outside: -1200 < -1103.9";
    EXPECT_TRUE(m.not_following(0));
    EXPECT_FALSE(m.not_following(1));
  }
  {
    EscFollowMonitor m = make(c);
    EXPECT_FALSE(m.update(0, 1.0, 5300.0, 0.0, 0.02)) << "inside: 5300 < 5375";
    EXPECT_TRUE(m.update(0, 1.0, 5400.0, 0.0, 0.02)) << "outside: 5400 > 3900 + 1475";
  }
}

TEST(EscFollow, AStuckEscTripsAfterTheWindowExactly) {
  // dt 1/32 s and window 1/8 s are exact in binary: the 4th outside update trips.
  EscFollowConfig c;
  c.window_s = 0.125;
  EscFollowMonitor m = make(c);
  // Commanded 0 (predicted 0 rpm), the ESC stuck at 2053 rpm (15 N on the simulator's model):
  // 2053 > 0 + 500.
  for (int k = 1; k <= 3; ++k) {
    EXPECT_FALSE(m.update(2, 0.0, 2053.0, 0.01, 0.03125)) << "update " << k;
    EXPECT_DOUBLE_EQ(m.score_s(2), 0.03125 * k);
  }
  EXPECT_TRUE(m.update(2, 0.0, 2053.0, 0.01, 0.03125)) << "4th update: score 0.125 = window";
  EXPECT_TRUE(m.not_following(2));
  EXPECT_FALSE(m.update(2, 0.0, 2053.0, 0.01, 0.03125)) << "reported once";
  EXPECT_DOUBLE_EQ(m.score_s(2), 0.125) << "the score is capped at the window";
  EXPECT_TRUE(m.not_following(2)) << "latched";
  // Following again does not clear it; reset does.
  for (int k = 0; k < 10; ++k) (void)m.update(2, 0.0, 0.0, 0.01, 0.03125);
  EXPECT_TRUE(m.not_following(2));
  m.reset(2);
  EXPECT_FALSE(m.not_following(2));
  EXPECT_DOUBLE_EQ(m.score_s(2), 0.0);
}

TEST(EscFollow, AStalledMotorCommandedFullThrustTrips) {
  EscFollowMonitor m = make();
  int trip_at = -1;
  for (int k = 1; k <= 200 && trip_at < 0; ++k) {
    if (m.update(0, 1.0, 0.0, 0.0, 0.02)) trip_at = k;
  }
  // Outside once the lagged prediction passes 0 + 500 + 0.25 * 3900 = 1475 rpm:
  // 3900 (1 - e^{-0.1 k}) > 1475 from k = 5 (k = 4: 1286); then 25 updates of 0.02 s.
  EXPECT_GE(trip_at, 29);
  EXPECT_LE(trip_at, 30);
}

TEST(EscFollow, ViolationsThatDoNotPersistNeverTrip) {
  EscFollowMonitor m = make();
  // Alternating outside / inside: the score goes 0.02, 0, 0.02, ... .
  for (int k = 0; k < 1000; ++k) {
    EXPECT_FALSE(m.update(0, 0.0, (k % 2) == 0 ? 3000.0 : 0.0, 0.0, 0.02));
    EXPECT_LE(m.score_s(0), 0.02 + 1e-12);
  }
  EXPECT_FALSE(m.not_following(0));
}

TEST(EscFollow, AHealthyLaggingNoisyEscNeverTripsOnRandomSteps) {
  // An ESC that follows with a first-order rpm lag of 0.05 s (about twice the T200's mean
  // delay, sim_host/vehicles/BLUEROV2_HEAVY.md 5.7), reports at 20 Hz (held between reports),
  // runs 3 % slow (the simulator's 3800 rpm against the monitor's 3900) with 30 rpm noise,
  // commanded a new random value every 0.3 s over 10 minutes of 50 Hz cycles.
  EscFollowMonitor m = make();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> cmd(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 30.0);
  double u = 0.0, actual = 0.0, reported = 0.0, age = 0.0;
  double worst = 0.0;
  for (int k = 0; k < 30000; ++k) {
    if (k % 15 == 0) u = cmd(gen);
    const double target = 0.97 * m.predicted_rpm(u, 0);
    actual += (target - actual) * (1.0 - std::exp(-0.02 / 0.05));
    age += 0.02;
    if (k % 2 == 0 || k % 5 == 0) {  // ~20 Hz, uneven
      reported = actual + noise(gen);
      age = 0.0;
    }
    ASSERT_FALSE(m.update(0, u, reported, age, 0.02)) << "cycle " << k;
    worst = std::max(worst, m.score_s(0));
  }
  EXPECT_LT(worst, 0.25) << "half the window at most";
}

TEST(EscFollow, OldOrUnusableTelemetryAndBadTimeStepsAreNotJudged) {
  EscFollowConfig c;
  c.window_s = 0.02;
  EscFollowMonitor m = make(c);
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.3, 0.02)) << "older than 0.25 s";
  EXPECT_FALSE(m.update(0, 0.0, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.02));
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, std::numeric_limits<double>::infinity(), 0.02));
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, -0.01, 0.02)) << "telemetry from the future";
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, 0.0)) << "dt = 0";
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, -0.02));
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, 2.0)) << "dt > 1 s";
  EXPECT_FALSE(m.update(9, 0.0, 3000.0, 0.0, 0.02)) << "no such thruster";
  EXPECT_DOUBLE_EQ(m.score_s(0), 0.0);
  EXPECT_FALSE(m.not_following(0));
  EXPECT_TRUE(m.update(0, 0.0, 3000.0, 0.0, 0.02)) << "and a good update does trip";
}

TEST(EscFollow, AnInvalidConfigurationIsRefusedAndDisablesTheCheck) {
  const Curve curves[1]{};
  for (int bad = 0; bad < 5; ++bad) {
    EscFollowConfig c;
    if (bad == 0) c.max_rpm = 0.0;
    if (bad == 1) c.tolerance_rpm = -1.0;
    if (bad == 2) c.window_s = 0.0;
    if (bad == 3) c.lag_s = std::numeric_limits<double>::quiet_NaN();
    if (bad == 4) c.tolerance_share = -0.1;
    EscFollowMonitor m;
    EXPECT_FALSE(m.configure(c, curves, 1)) << "case " << bad;
    EXPECT_FALSE(m.config().enabled);
    for (int k = 0; k < 100; ++k) EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, 0.02));
  }
  EscFollowConfig off;
  off.enabled = false;
  EscFollowMonitor m;
  EXPECT_TRUE(m.configure(off, curves, 1));
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(m.update(0, 0.0, 3000.0, 0.0, 0.02)) << "follow_check = false";
}

}  // namespace
