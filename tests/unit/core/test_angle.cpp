#include <gtest/gtest.h>

#include <cmath>

#include "rov/core/angle.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

TEST(Angle, WrapPi) {
  EXPECT_NEAR(rov::core::wrap_pi(0.0), 0.0, 1e-15);
  EXPECT_NEAR(rov::core::wrap_pi(kPi), -kPi, 1e-12);
  EXPECT_NEAR(rov::core::wrap_pi(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(rov::core::wrap_pi(-3.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_NEAR(rov::core::wrap_pi(20.0 * kPi + 0.1), 0.1, 1e-9);
}

TEST(Angle, UnwrapFollowsAContinuousTurnThroughManyRevolutions) {
  rov::core::AngleUnwrapper<double> u;
  for (int k = 0; k <= 10000; ++k) {
    const double truth = -1.0 + 0.01 * k;  // 100 rad: about 16 turns
    ASSERT_NEAR(u.update(rov::core::wrap_pi(truth)), truth, 1e-9) << k;
  }
}
}  // namespace
