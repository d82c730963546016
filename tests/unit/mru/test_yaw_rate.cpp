// Yaw rate from an EM3000 heading stream: filtered derivative of the unwrapped heading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mru_test_util.hpp"
#include "rov/mru/mru_parser.hpp"
#include "rov/mru/yaw_rate_estimator.hpp"

namespace rov::mru {
namespace {

using test::deg;

constexpr std::int64_t kMs = 1'000'000;

TEST(MruYawRate, ConfigIsValidated) {
  YawRateEstimator e;
  YawRateEstimatorConfig c;
  c.time_constant_s = -0.1;
  EXPECT_EQ(e.configure(c), YawRateConfigError::kTimeConstantNegative);
  c = {};
  c.max_gap_s = 0.0;
  EXPECT_EQ(e.configure(c), YawRateConfigError::kMaxGapNotPositive);
  c = {};
  c.max_rate_rad_s = -1.0;
  EXPECT_EQ(e.configure(c), YawRateConfigError::kMaxRateNotPositive);
  c = {};
  c.time_constant_s = std::nan("");
  EXPECT_EQ(e.configure(c), YawRateConfigError::kNonFinite);
  c = {};
  c.max_gap_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(e.configure(c), YawRateConfigError::kNonFinite);
  EXPECT_DOUBLE_EQ(e.config().time_constant_s, YawRateEstimatorConfig{}.time_constant_s) << "old config kept";
  c = {};
  c.time_constant_s = 0.0;  // unfiltered is allowed
  EXPECT_EQ(e.configure(c), YawRateConfigError::kOk);
}

// Constant-rate heading ramp through the EM3000 parser, crossing 360 -> 0 (or 0 -> 360).
void ramp_through_parser(double rate_deg_s, double start_deg, int expected_yaw_jumps) {
  MruParser p(Protocol::kEm3000);
  YawRateEstimator e;
  YawRateEstimatorConfig c;
  c.time_constant_s = 0.05;
  ASSERT_EQ(e.configure(c), YawRateConfigError::kOk);
  const double dt = 0.02;  // 50 Hz
  int rates = 0;
  int jumps = 0;
  double prev_yaw = 0.0;
  for (int i = 0; i < 200; ++i) {
    double h = std::fmod(start_deg + rate_deg_s * dt * i, 360.0);
    if (h < 0) {
      h += 360.0;
    }
    const auto t = test::em3000(0x90, 0, 0, 0, static_cast<std::uint16_t>(std::lround(h * 100.0) % 36000));
    for (const MruSample& s : test::push_all(p, t, static_cast<std::int64_t>(i) * 20 * kMs)) {
      if (rates > 0 && std::fabs(s.yaw_rad - prev_yaw) > kPi) {
        ++jumps;
      }
      prev_yaw = s.yaw_rad;
      if (e.update(s) == YawRateUpdate::kRate) {
        ++rates;
        // Heading quantised to 0.01 deg: the rate is exact to 0.01 deg / 20 ms.
        ASSERT_TRUE(e.valid());
        EXPECT_NEAR(e.rate_rad_s(), deg(rate_deg_s), deg(0.01 / dt)) << "sample " << i;
      }
    }
  }
  EXPECT_GT(rates, 190);
  // yaw is wrapped to [-pi, pi): crossing north is no jump, crossing south is one.
  EXPECT_EQ(jumps, expected_yaw_jumps);
  // The unwrapped heading has gone the full distance.
  EXPECT_NEAR(e.unwrapped_yaw_rad() - deg(start_deg > 180 ? start_deg - 360 : start_deg),
              deg(rate_deg_s * dt * (rates)), deg(0.02));
}

TEST(MruYawRate, ConstantRateRampCrossingNorthClockwise) { ramp_through_parser(30.0, 300.0, 0); }
TEST(MruYawRate, ConstantRateRampCrossingNorthAnticlockwise) { ramp_through_parser(-45.0, 60.0, 0); }
TEST(MruYawRate, ConstantRateRampCrossingSouth) { ramp_through_parser(25.0, 120.0, 1); }

TEST(MruYawRate, ExactOnAnUnquantisedRampWithUnevenSpacing) {
  YawRateEstimator e;
  const double r = deg(-12.5);
  std::int64_t t = 0;
  double yaw = deg(-170.0);
  ASSERT_EQ(e.update(yaw, t), YawRateUpdate::kStarted);
  EXPECT_FALSE(e.valid());
  EXPECT_EQ(e.rate_rad_s(), 0.0);
  const std::int64_t steps[] = {20, 7, 33, 20, 1, 45, 20, 20};
  for (int k = 0; k < 40; ++k) {
    const std::int64_t dt = steps[k % 8] * kMs;
    t += dt;
    yaw += r * static_cast<double>(dt) * 1e-9;
    const double wrapped = std::remainder(yaw, 2 * kPi);
    ASSERT_EQ(e.update(wrapped, t), YawRateUpdate::kRate);
    EXPECT_NEAR(e.rate_rad_s(), r, 1e-9) << k;
  }
}

TEST(MruYawRate, LowPassStepResponseIsFirstOrder) {
  YawRateEstimator e;
  YawRateEstimatorConfig c;
  c.time_constant_s = 0.2;
  ASSERT_EQ(e.configure(c), YawRateConfigError::kOk);
  // Rate 0 for a while, then a step to 10 deg/s: y(t) = 10 (1 - exp(-t/T)) at the samples.
  std::int64_t t = 0;
  double yaw = 0.0;
  e.update(yaw, t);
  for (int i = 0; i < 10; ++i) {
    t += 10 * kMs;
    e.update(yaw, t);
  }
  EXPECT_NEAR(e.rate_rad_s(), 0.0, 1e-15);
  const double r = deg(10.0);
  for (int i = 1; i <= 50; ++i) {
    t += 10 * kMs;
    yaw += r * 0.01;
    ASSERT_EQ(e.update(yaw, t), YawRateUpdate::kRate);
    EXPECT_NEAR(e.rate_rad_s(), r * (1.0 - std::exp(-0.01 * i / 0.2)), 1e-12) << i;
  }
}

TEST(MruYawRate, DuplicateStampIsIgnored) {
  YawRateEstimator e;
  e.update(0.0, 0);
  e.update(deg(1.0), 100 * kMs);
  const double before = e.rate_rad_s();
  EXPECT_EQ(e.update(deg(5.0), 100 * kMs), YawRateUpdate::kDuplicateStamp);
  EXPECT_EQ(e.rate_rad_s(), before);
  EXPECT_TRUE(e.valid());
}

TEST(MruYawRate, BackwardsStampRestarts) {
  YawRateEstimator e;
  e.update(0.0, 1000 * kMs);
  e.update(deg(1.0), 1100 * kMs);
  ASSERT_TRUE(e.valid());
  EXPECT_EQ(e.update(deg(2.0), 1050 * kMs), YawRateUpdate::kRestarted);
  EXPECT_FALSE(e.valid());
  EXPECT_EQ(e.rate_rad_s(), 0.0);
  EXPECT_EQ(e.update(deg(3.0), 1150 * kMs), YawRateUpdate::kRate);
  EXPECT_NEAR(e.rate_rad_s(), deg(10.0), 1e-12) << "seeded by the first difference after the restart";
}

TEST(MruYawRate, LargeGapRestarts) {
  YawRateEstimator e;
  YawRateEstimatorConfig c;
  c.max_gap_s = 0.25;
  ASSERT_EQ(e.configure(c), YawRateConfigError::kOk);
  e.update(0.0, 0);
  e.update(deg(1.0), 250 * kMs);  // exactly the limit: accepted
  ASSERT_TRUE(e.valid());
  EXPECT_EQ(e.update(deg(50.0), 501 * kMs), YawRateUpdate::kRestarted);
  EXPECT_FALSE(e.valid());
  EXPECT_EQ(e.update(deg(51.0), 601 * kMs), YawRateUpdate::kRate);
  EXPECT_NEAR(e.rate_rad_s(), deg(10.0), 1e-12);
}

TEST(MruYawRate, ImplausibleJumpRestarts) {
  YawRateEstimator e;
  e.update(0.0, 0);
  e.update(deg(0.2), 20 * kMs);
  ASSERT_TRUE(e.valid());
  // 90 deg in 20 ms = 4500 deg/s > 1000 deg/s default.
  EXPECT_EQ(e.update(deg(90.2), 40 * kMs), YawRateUpdate::kRestarted);
  EXPECT_FALSE(e.valid());
}

TEST(MruYawRate, ExtremeStampsDoNotOverflow) {
  YawRateEstimator e;
  e.update(0.0, INT64_MIN);
  EXPECT_EQ(e.update(0.1, INT64_MAX), YawRateUpdate::kRestarted);  // huge gap, no UB
  EXPECT_EQ(e.update(0.1, INT64_MIN), YawRateUpdate::kRestarted);  // backwards
}

TEST(MruYawRate, IgnoresNonFiniteAndInvalidYaw) {
  YawRateEstimator e;
  EXPECT_EQ(e.update(std::nan(""), 0), YawRateUpdate::kNonFinite);
  EXPECT_EQ(e.update(std::numeric_limits<double>::infinity(), 0), YawRateUpdate::kNonFinite);
  MruSample s;
  s.yaw_rad = 1.0;
  EXPECT_EQ(e.update(s), YawRateUpdate::kNoYaw);
  s.valid_mask = field_bit(Field::kYaw);
  EXPECT_EQ(e.update(s), YawRateUpdate::kStarted);
  e.reset();
  EXPECT_FALSE(e.valid());
  EXPECT_EQ(e.update(0.5, 10), YawRateUpdate::kStarted);
}

}  // namespace
}  // namespace rov::mru
