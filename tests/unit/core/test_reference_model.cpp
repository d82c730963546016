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

}  // namespace
