// RMD filter (45) with the ramp-invariant discretization: exactness for ramps and the
// frequency response against (T_m s + 1)/(T_n s + 1).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "rov/core/rmd_filter.hpp"

using rov::core::FirstOrderHoldLag;
using rov::core::RmdFilter;

namespace {

// A ramp u = c t into 1/(T s + 1) from rest gives z(t) = c (t - T (1 - e^{-t/T})): the
// first-order-hold discretization must reproduce it to rounding.
TEST(RmdFilter, LagIsExactForRampInput) {
  const double T = 0.05, h = 0.02, c = 3.0;
  const auto lag = FirstOrderHoldLag<double>::make(T, h);
  double z = 0.0, u_prev = 0.0;
  for (int k = 1; k <= 500; ++k) {
    const double t = k * h;
    const double u = c * t;
    z = lag.a * z + lag.b1 * u_prev + lag.b0 * u;
    u_prev = u;
    ASSERT_NEAR(z, c * (t - T * (1.0 - std::exp(-t / T))), 1e-12) << "t=" << t;
  }
}

TEST(RmdFilter, DcGainIsOne) {
  for (double T : {0.01, 0.05, 0.5, 1.0, 10.0}) {
    const auto lag = FirstOrderHoldLag<double>::make(T, 0.02);
    EXPECT_NEAR((lag.b0 + lag.b1) / (1.0 - lag.a), 1.0, 1e-12) << T;
  }
}

// Drives the filter with a sine in y (y_d = 0) or in y_d (y = 0) and fits the steady-state
// response out = A sin(w t) + B cos(w t) by least squares: H = A + j B.
std::complex<double> measured_response(double t_m, double t_n, double h, double w, bool through_y) {
  RmdFilter<double> f;
  f.configure(t_m, t_n, h);
  const int settle = static_cast<int>(std::ceil(20.0 * t_n / h)) + 10;
  const int n = 4000;
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  f.update(0.0, 0.0, h);  // start at rest at t = 0
  for (int k = 1; k <= settle + n; ++k) {
    const double t = k * h;
    const double u = std::sin(w * t);
    const double out = through_y ? f.update(u, 0.0, h) : f.update(0.0, u, h);
    if (k > settle) {
      const Eigen::Vector2d phi(std::sin(w * t), std::cos(w * t));
      ata += phi * phi.transpose();
      atb += phi * out;
    }
  }
  const Eigen::Vector2d ab = ata.ldlt().solve(atb);
  return {ab(0), ab(1)};
}

struct Case {
  double t_m, t_n;
};

class RmdFrequencyResponse : public ::testing::TestWithParam<Case> {};

TEST_P(RmdFrequencyResponse, MatchesContinuousTransferFunction) {
  const Case c = GetParam();
  const double h = 0.02;
  for (double w : {0.05, 0.2, 1.0, 5.0, 10.0, 20.0}) {
    const std::complex<double> jw(0.0, w);
    const std::complex<double> expected_y = (c.t_m * jw + 1.0) / (c.t_n * jw + 1.0);
    const std::complex<double> expected_yd = -1.0 / (c.t_n * jw + 1.0);
    const auto got_y = measured_response(c.t_m, c.t_n, h, w, true);
    const auto got_yd = measured_response(c.t_m, c.t_n, h, w, false);
    // Ramp-invariant transform: relative error below 1e-3 up to 1 rad/s, 2 % up to 20 rad/s
    // (w h = 0.4). A zero-order-hold transform would be off by about 20 % at T_n = 0.05 s.
    const double tol = w <= 1.0 ? 1e-3 : 2e-2;
    EXPECT_LT(std::abs(got_y - expected_y) / std::abs(expected_y), tol) << "w=" << w;
    EXPECT_LT(std::abs(got_yd - expected_yd) / std::abs(expected_yd), tol) << "w=" << w;
  }
}

INSTANTIATE_TEST_SUITE_P(PaperTimeConstants, RmdFrequencyResponse,
                         ::testing::Values(Case{1.0, 0.05}, Case{1.0, 0.5}, Case{1.0, 1.0}, Case{0.5, 0.2}));

TEST(RmdFilter, EqualTimeConstantsLeaveYUnfiltered) {
  // T_n = T_m: s' = y - y_d/(T_m s + 1); with y_d = 0 the output is y itself.
  RmdFilter<double> f;
  f.configure(1.0, 1.0, 0.02);
  for (int k = 0; k < 100; ++k) {
    const double y = std::sin(0.1 * k);
    EXPECT_NEAR(f.update(y, 0.0, 0.02), y, 1e-12);
  }
}

TEST(RmdFilter, FirstSampleStartsAtRest) {
  RmdFilter<double> f;
  f.configure(1.0, 0.05, 0.02);
  EXPECT_DOUBLE_EQ(f.update(2.0, 0.5, 0.02), 1.5);  // s' = y - y_d before any history
}

}  // namespace
