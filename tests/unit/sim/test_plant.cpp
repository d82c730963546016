// The simulated plant against closed-form solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "thruster.hpp"
#include "yaw_plant.hpp"

namespace {

// m psi'' + d psi' = tau0 from rest: psi' = tau0/d (1 - e^{-t d/m}),
// psi = tau0/d (t - m/d (1 - e^{-t d/m})).
TEST(YawPlant, ConstantTorqueMatchesClosedForm) {
  rov::sim::YawPlant p({400.0, 100.0, {}});
  const double tau0 = 30.0, dt = 0.02;
  for (int k = 1; k <= 5000; ++k) {
    p.advance(tau0, dt, 10);
    const double t = k * dt, c = 100.0 / 400.0;
    ASSERT_NEAR(p.state().r_rad_s, tau0 / 100.0 * (1.0 - std::exp(-c * t)), 1e-10);
    ASSERT_NEAR(p.state().psi_rad, tau0 / 100.0 * (t - (1.0 - std::exp(-c * t)) / c), 1e-9);
  }
}

TEST(Thruster, SaturatesThenLagsExactly) {
  rov::sim::FirstOrderThruster th({1.0, 150.0});
  th.command(400.0);
  EXPECT_DOUBLE_EQ(th.clipped_command(), 150.0);
  EXPECT_TRUE(th.saturated(400.0));
  EXPECT_FALSE(th.saturated(-150.0));
  for (int k = 1; k <= 100; ++k) {
    th.advance(0.02);
    ASSERT_NEAR(th.force(), 150.0 * (1.0 - std::exp(-0.02 * k)), 1e-12);
  }
  th.command(-1e9);
  EXPECT_DOUBLE_EQ(th.clipped_command(), -150.0);
}

// With the lag, m psi'' + d psi' = tau(t), tau = u (1 - e^{-t/T}). RK4 with the exact
// thruster force at the stage times: compare against a 100x finer integration.
TEST(YawPlant, ThrusterLagIntegrationConverges) {
  rov::sim::YawPlant coarse({400.0, 100.0, {1.0, 1e9}});
  rov::sim::YawPlant fine({400.0, 100.0, {1.0, 1e9}});
  for (int k = 0; k < 1000; ++k) {
    const double u = 50.0 * std::sin(0.05 * k);
    coarse.advance(u, 0.02, 10);
    fine.advance(u, 0.02, 1000);
  }
  EXPECT_NEAR(coarse.state().psi_rad, fine.state().psi_rad, 1e-10);
  EXPECT_NEAR(coarse.actual_torque(), fine.actual_torque(), 1e-12 * (1.0 + std::fabs(fine.actual_torque())));
}

}  // namespace
