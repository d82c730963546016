// Reference model (34)-(35) with its exact discretization, against closed-form answers.
#include <gtest/gtest.h>

#include <cmath>

#include "rov/core/reference_model.hpp"

using rov::core::ReferenceModel2;
using rov::core::ReferenceModelState;

namespace {

// Critically damped step response: x(t) = r (1 - (1 + w t) e^{-w t}), x' = r w^2 t e^{-w t}.
TEST(ReferenceModel, CriticallyDampedStepMatchesClosedForm) {
  const double w = 0.25, r = 2.0, h = 0.02;
  ReferenceModel2<double> m;
  m.set_parameters(w, 1.0);
  ReferenceModelState<double> st;
  for (int k = 1; k <= 3000; ++k) {
    m.propagate(st, r, 1.0, h);
    const double t = k * h;
    ASSERT_NEAR(st.x_d, r * (1.0 - (1.0 + w * t) * std::exp(-w * t)), 1e-12) << "t=" << t;
    ASSERT_NEAR(st.xdot_d, r * w * w * t * std::exp(-w * t), 1e-12) << "t=" << t;
  }
}

// Underdamped: x(t) = r (1 - e^{-zw t} (cos wd t + zw/wd sin wd t)), wd = w sqrt(1 - z^2).
TEST(ReferenceModel, UnderdampedStepMatchesClosedForm) {
  const double w = 0.8, z = 0.3, r = -1.5, h = 0.02;
  const double wd = w * std::sqrt(1.0 - z * z);
  ReferenceModel2<double> m;
  m.set_parameters(w, z);
  ReferenceModelState<double> st;
  for (int k = 1; k <= 2000; ++k) {
    m.propagate(st, r, 1.0, h);
    const double t = k * h;
    const double x = r * (1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t)));
    ASSERT_NEAR(st.x_d, x, 1e-12) << "t=" << t;
  }
}

// Overdamped: roots p1, p2 = -w (z -+ sqrt(z^2 - 1)); x = r (1 + (p2 e^{p1 t} - p1 e^{p2 t})/(p1 - p2)).
TEST(ReferenceModel, OverdampedStepMatchesClosedForm) {
  const double w = 0.5, z = 2.0, r = 3.0, h = 0.02;
  const double p1 = -w * (z - std::sqrt(z * z - 1.0)), p2 = -w * (z + std::sqrt(z * z - 1.0));
  ReferenceModel2<double> m;
  m.set_parameters(w, z);
  ReferenceModelState<double> st;
  for (int k = 1; k <= 2000; ++k) {
    m.propagate(st, r, 1.0, h);
    const double t = k * h;
    const double x = r * (1.0 + (p2 * std::exp(p1 * t) - p1 * std::exp(p2 * t)) / (p1 - p2));
    ASSERT_NEAR(st.x_d, x, 1e-11) << "t=" << t;
  }
}

// With the RMA factor f the model is x'' = f (w^2 (r - x) - 2 z w x'): a reference model with
// natural frequency w sqrt(f) and damping z sqrt(f). f = 0.64, z = 1 -> w' = 0.8 w, z' = 0.8.
TEST(ReferenceModel, RmaFactorScalesTheModelAcceleration) {
  const double w = 0.25, h = 0.02, f = 0.64, r = 1.0;
  ReferenceModel2<double> scaled;
  scaled.set_parameters(w, 1.0);
  ReferenceModel2<double> equivalent;
  equivalent.set_parameters(w * 0.8, 0.8);
  ReferenceModelState<double> a, b;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_NEAR(scaled.acceleration(a, r, f), equivalent.acceleration(b, r, 1.0), 1e-12);
    scaled.propagate(a, r, f, h);
    equivalent.propagate(b, r, 1.0, h);
    ASSERT_NEAR(a.x_d, b.x_d, 1e-12);
    ASSERT_NEAR(a.xdot_d, b.xdot_d, 1e-12);
  }
  EXPECT_GT(a.x_d, 0.99);
}

TEST(ReferenceModel, AccelerationIsEquation34) {
  ReferenceModel2<double> m;
  m.set_parameters(0.5, 0.7);
  ReferenceModelState<double> st{0.3, -0.2};
  EXPECT_DOUBLE_EQ(m.acceleration(st, 1.0, 1.0), 0.25 * (1.0 - 0.3) - 2.0 * 0.7 * 0.5 * (-0.2));
  EXPECT_DOUBLE_EQ(m.acceleration(st, 1.0, 0.5), 0.5 * (0.25 * 0.7 + 0.14));
}

TEST(ReferenceModel, FloatBuildTracksDouble) {
  ReferenceModel2<float> mf;
  mf.set_parameters(0.25F, 1.0F);
  ReferenceModel2<double> md;
  md.set_parameters(0.25, 1.0);
  ReferenceModelState<float> sf;
  ReferenceModelState<double> sd;
  for (int k = 0; k < 3000; ++k) {
    mf.propagate(sf, 1.0F, 1.0F, 0.02F);
    md.propagate(sd, 1.0, 1.0, 0.02);
  }
  EXPECT_NEAR(static_cast<double>(sf.x_d), sd.x_d, 1e-4);
}

// Without a rate limit shape() hands r through unchanged, bit for bit, and records it.
TEST(ReferenceModel, ShapeWithoutALimitIsR) {
  ReferenceModel2<double> m;
  m.set_parameters(0.3, 1.0);
  ReferenceModelState<double> st;
  for (const double r : {0.0, 6.0, -1e6, 0.1 + 0.2, 1e-300}) {
    EXPECT_EQ(m.shape(st, r, 0.02), r);
    EXPECT_EQ(st.r_s, r);
  }
}

// A 6 m step with a 0.25 m/s limit, omega_0 0.3 rad/s, zeta 1: the shaped input ramps at the
// limit and arrives at r after 24 s; the model's rate reaches the limit but never exceeds it,
// its acceleration stays within 2 w0 rate / e (the header's bound), and it settles on r.
// Without the limit the same step peaks at w0 * 6 / e = 0.66 m/s.
TEST(ReferenceModel, RateLimitBoundsTheModelsRateAndAcceleration) {
  const double w = 0.3, h = 0.02, rate = 0.25, r = 6.0;
  ReferenceModel2<double> m;
  m.set_parameters(w, 1.0);
  m.set_rate_limit(rate);
  ReferenceModel2<double> free_model;
  free_model.set_parameters(w, 1.0);
  ReferenceModelState<double> st, fr;
  double v_max = 0.0, a_max = 0.0, v_free = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double rs = m.shape(st, r, h);
    const double expect_rs = std::fmin(r, (k + 1) * rate * h);
    ASSERT_NEAR(rs, expect_rs, 1e-9) << "k=" << k;
    a_max = std::fmax(a_max, std::fabs(m.acceleration(st, rs, 1.0)));
    m.propagate(st, rs, 1.0, h);
    v_max = std::fmax(v_max, std::fabs(st.xdot_d));
    free_model.propagate(fr, r, 1.0, h);
    v_free = std::fmax(v_free, std::fabs(fr.xdot_d));
  }
  EXPECT_LE(v_max, rate * (1.0 + 1e-9));
  EXPECT_GT(v_max, 0.99 * rate) << "the ramp is long enough for the model to reach its speed";
  EXPECT_LE(a_max, 2.0 * w * rate / std::exp(1.0) * (1.0 + 1e-6));
  EXPECT_GT(a_max, 0.5 * 2.0 * w * rate / std::exp(1.0));
  EXPECT_NEAR(st.x_d, r, 1e-6);
  EXPECT_NEAR(v_free, w * r / std::exp(1.0), 1e-3);
  // A step back down ramps the other way at the same rate.
  EXPECT_NEAR(m.shape(st, 0.0, h), r - rate * h, 1e-12);
}

}  // namespace
