// The controller step: regressor (48), RMA (33), update law (49) with normalization,
// projection, dt and input guards, configuration checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "rov/core/decoupled_model.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/rma.hpp"

namespace {

using Yaw = rov::core::MracController<rov::core::DecoupledModel<double, 1>>;
using Six = rov::core::MracController<rov::core::DecoupledModel<double, 6>>;
using rov::core::ConfigError;
using rov::core::Fault;

Yaw::Config paper_config() {
  Yaw::Config c;
  c.omega0_rad_s << 0.25;
  c.zeta << 1.0;
  c.lambda_rad_s << 0.25;
  c.gamma_inv << 1000.0, 100.0;
  c.theta0 << 200.0, 50.0;
  return c;
}

Yaw::Measurement meas(double psi, double r) {
  Yaw::Measurement m;
  m.x << psi;
  m.qdot << r;
  return m;
}

Yaw::Reference ref(double r) {
  Yaw::Reference x;
  x.r << r;
  return x;
}

TEST(Rma, Equation33) {
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, 150.0), 1.0);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, 300.0), 0.5);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, -600.0), 0.25);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_DOUBLE_EQ(rov::core::rma_factor(150.0, std::numeric_limits<double>::quiet_NaN()), 1.0);
}

TEST(Regressor, YawIsEquation48) {
  using M = rov::core::DecoupledModel<double, 1>;
  M::Regressor phi;
  M::Vec x, qd, a;
  x << 0.3;
  qd << -0.7;
  a << 0.11;
  M::regressor(x, qd, a, phi);
  EXPECT_DOUBLE_EQ(phi(0, 0), 0.11);
  EXPECT_DOUBLE_EQ(phi(0, 1), -0.7);
}

TEST(Regressor, PhiThetaEqualsModelForceForRandomStates) {
  using M = rov::core::DecoupledModel<double, 6>;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5.0, 5.0), pos(0.1, 500.0);
  for (int trial = 0; trial < 1000; ++trial) {
    M::Vec x, qd, a;
    M::ParamVec theta;
    for (int i = 0; i < 6; ++i) {
      x(i) = u(rng);
      qd(i) = u(rng);
      a(i) = u(rng);
    }
    for (int i = 0; i < 12; ++i) theta(i) = pos(rng);
    M::Regressor phi;
    M::regressor(x, qd, a, phi);
    const M::Vec direct = M::force(theta, qd, a);
    const M::Vec via_phi = phi * theta;
    for (int i = 0; i < 6; ++i) {
      // m_i a_i + d_i q'_i computed independently of the regressor layout
      EXPECT_NEAR(via_phi(i), theta(2 * i) * a(i) + theta(2 * i + 1) * qd(i), 1e-9 * (1.0 + std::fabs(direct(i))));
      EXPECT_NEAR(via_phi(i), direct(i), 1e-9 * (1.0 + std::fabs(direct(i))));
    }
  }
}

// One step from rest, worked by hand with eqs (22), (23), (34), (48), (49).
TEST(Mrac, FirstStepMatchesHandCalculation) {
  Yaw c;
  ASSERT_EQ(c.configure(paper_config()), ConfigError::kOk);
  // Reference model starts at the measurement: x_d = 0.1, x_d' = 0.02.
  const auto cmd = c.step(meas(0.1, 0.02), ref(1.0), 0.02);
  ASSERT_TRUE(cmd.valid);
  const double w = 0.25, lam = 0.25;
  const double xdd_d = w * w * (1.0 - 0.1) - 2.0 * w * 0.02;  // (34)
  const double a = xdd_d;                                     // (22): errors are zero
  const double tau = 200.0 * a + 50.0 * 0.02;                 // (48)
  EXPECT_NEAR(cmd.tau(0), tau, 1e-12);
  EXPECT_NEAR(c.s()(0), 0.0, 1e-15);            // (23)
  EXPECT_NEAR(c.theta_hat()(0), 200.0, 1e-12);  // s = 0: no adaptation
  (void)lam;
}

TEST(Mrac, UpdateLawIsNormalizedEquation49) {
  Yaw c;
  ASSERT_EQ(c.configure(paper_config()), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);  // starts the reference model at rest at 0
  // Now psi = 0.2, psi' = 0.1 while the model is at x_d = 0, x_d' = 0 and r = 0.
  const auto cmd = c.step(meas(0.2, 0.1), ref(0.0), 0.02);
  ASSERT_TRUE(cmd.valid);
  const double lam = 0.25;
  const double e = 0.2, ed = 0.1;
  const double a = 0.0 - 2.0 * lam * ed - lam * lam * e;  // (22)
  const double s = ed + lam * e;                          // (23)
  const double tau = 200.0 * a + 50.0 * 0.1;
  EXPECT_NEAR(cmd.tau(0), tau, 1e-12);
  EXPECT_NEAR(c.s()(0), s, 1e-15);
  const double norm = 1.0 + a * a + 0.1 * 0.1;
  EXPECT_NEAR(c.theta_hat()(0), 200.0 - 0.02 * 1000.0 * a * s / norm, 1e-12);
  EXPECT_NEAR(c.theta_hat()(1), 50.0 - 0.02 * 100.0 * 0.1 * s / norm, 1e-12);
}

TEST(Mrac, RmaScalesReferenceAccelerationInTheSameStep) {
  auto cfg = paper_config();
  cfg.rma_enabled = true;
  cfg.rma_tau_max << 10.0;
  Yaw c;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  const auto cmd = c.step(meas(0.0, 0.0), ref(4.0), 0.02);
  ASSERT_TRUE(cmd.valid);
  const double first = 200.0 * 0.0625 * 4.0;  // m^ w^2 r = 50 > 10
  EXPECT_NEAR(c.tau_unadjusted()(0), first, 1e-12);
  const double f = 10.0 / first;  // eq (33)
  EXPECT_NEAR(c.f_a()(0), f, 1e-12);
  EXPECT_NEAR(cmd.tau(0), 200.0 * f * 0.0625 * 4.0, 1e-12);  // recomputed: exactly the limit here
  // The reference model moved with the scaled acceleration.
  const auto next = c.next_reference_state(0);
  EXPECT_NEAR(next.xdot_d, f * 0.25 * 4.0 * 0.02 * 0.25, 1e-5);
}

TEST(Mrac, RmaIdleBelowLimitAndOffByConfiguration) {
  auto cfg = paper_config();
  cfg.rma_enabled = true;
  cfg.rma_tau_max << 1000.0;
  Yaw on;
  ASSERT_EQ(on.configure(cfg), ConfigError::kOk);
  EXPECT_NEAR(on.step(meas(0.0, 0.0), ref(4.0), 0.02).tau(0), 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(on.f_a()(0), 1.0);
  cfg.rma_enabled = false;
  cfg.rma_tau_max << 10.0;
  Yaw off;
  ASSERT_EQ(off.configure(cfg), ConfigError::kOk);
  EXPECT_NEAR(off.step(meas(0.0, 0.0), ref(4.0), 0.02).tau(0), 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(off.f_a()(0), 1.0);
}

TEST(Mrac, RmdReplacesSInTheUpdateLaw) {
  auto cfg = paper_config();
  cfg.rmd_enabled = true;
  cfg.rmd_t_m_s << 1.0;
  cfg.rmd_t_n_s << 0.05;
  Yaw rmd;
  ASSERT_EQ(rmd.configure(cfg), ConfigError::kOk);
  Yaw plain;
  ASSERT_EQ(plain.configure(paper_config()), ConfigError::kOk);
  rmd.step(meas(0.0, 0.0), ref(1.0), 0.02);
  plain.step(meas(0.0, 0.0), ref(1.0), 0.02);
  // Same measurement history; with RMD the adaptation error differs from s after the start.
  rmd.step(meas(0.001, 0.05), ref(1.0), 0.02);
  plain.step(meas(0.001, 0.05), ref(1.0), 0.02);
  EXPECT_NEAR(rmd.s()(0), plain.s()(0), 1e-15);
  EXPECT_NE(rmd.s_adapt()(0), rmd.s()(0));
  EXPECT_DOUBLE_EQ(plain.s_adapt()(0), plain.s()(0));
  EXPECT_NE(rmd.theta_hat()(0), plain.theta_hat()(0));
}

TEST(Mrac, ProjectionKeepsEstimatesInBounds) {
  auto cfg = paper_config();
  cfg.projection_enabled = true;
  cfg.theta_min << 150.0, 40.0;
  cfg.theta_max << 250.0, 60.0;
  cfg.gamma_inv << 1e7, 1e7;  // adapt violently
  Yaw c;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  bool hit_min = false, hit_max = false;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(c.step(meas(u(rng), u(rng)), ref(u(rng)), 0.02).valid);
    const auto th = c.theta_hat();
    ASSERT_GE(th(0), 150.0);
    ASSERT_LE(th(0), 250.0);
    ASSERT_GE(th(1), 40.0);
    ASSERT_LE(th(1), 60.0);
    hit_min = hit_min || th(0) == 150.0;
    hit_max = hit_max || th(0) == 250.0;
  }
  EXPECT_TRUE(hit_min && hit_max) << "the bounds were never active: the test proves nothing";
}

// The robust modifications, one hand-worked step each from the state of
// UpdateLawIsNormalizedEquation49 (psi = 0.2, psi' = 0.1, model at rest at 0, theta0 = (200, 50)).
struct RobustStep {
  double a, s, norm;
};
RobustStep robust_step_inputs() {
  const double lam = 0.25, e = 0.2, ed = 0.1;
  const double a = -2.0 * lam * ed - lam * lam * e;
  return {a, ed + lam * e, 1.0 + a * a + 0.1 * 0.1};
}

/// A controller after those two steps (the second one adapting).
Yaw after_two_steps(const Yaw::Config& cfg) {
  Yaw c;
  EXPECT_EQ(c.configure(cfg), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);
  EXPECT_TRUE(c.step(meas(0.2, 0.1), ref(0.0), 0.02).valid);
  return c;
}

Yaw::ParamVec second_step_theta(const Yaw::Config& cfg) { return after_two_steps(cfg).theta_hat(); }

TEST(MracRobust, SigmaModificationPullsTowardTheta0ByItsRate) {
  // From theta0 the leakage term sigma (theta^ - theta0) is zero in the first adapting step;
  // start away from the prior: theta0 = (200, 50) but the estimate is moved by a first
  // adapting step, then the second one is worked by hand.
  auto cfg = paper_config();
  cfg.sigma_1_s << 0.5, 2.0;
  Yaw c = after_two_steps(cfg);
  const auto r = robust_step_inputs();
  // Step 2 starts at theta0: only the gradient moved it (leakage of a zero distance).
  const double th0 = 200.0 - 0.02 * 1000.0 * r.a * r.s / r.norm;
  const double th1 = 50.0 - 0.02 * 100.0 * 0.1 * r.s / r.norm;
  ASSERT_NEAR(c.theta_hat()(0), th0, 1e-12);
  ASSERT_NEAR(c.theta_hat()(1), th1, 1e-12);
  // Step 3: the vehicle is exactly on the reference model's state (at rest at 0), so the
  // gradient term is zero (s = 0) and the leakage alone acts where the regressor column is
  // nonzero: a new reference r = 1 gives phi = (a, r) = (omega0^2, 0), so the inertia
  // estimate leaks, theta^ -= dt sigma (theta^ - theta0), and the damping estimate, not
  // adapted in this step (its column is zero at rest), keeps its value.
  const double xd = c.next_reference_state(0).x_d, xdd = c.next_reference_state(0).xdot_d;
  ASSERT_EQ(xd, 0.0);
  ASSERT_EQ(xdd, 0.0);
  c.step(meas(xd, xdd), ref(1.0), 0.02);
  ASSERT_NEAR(c.s()(0), 0.0, 1e-15);
  EXPECT_NEAR(c.theta_hat()(0), th0 - 0.02 * 0.5 * (th0 - 200.0), 1e-12);
  EXPECT_DOUBLE_EQ(c.theta_hat()(1), th1);
  // Step 4: on the model's state again, now moving (x_d' > 0): both columns are nonzero.
  const auto rs = c.next_reference_state(0);
  ASSERT_GT(rs.xdot_d, 0.0);
  const double th0_3 = c.theta_hat()(0);
  c.step(meas(rs.x_d, rs.xdot_d), ref(1.0), 0.02);
  ASSERT_NEAR(c.s()(0), 0.0, 1e-15);
  EXPECT_NEAR(c.theta_hat()(0), th0_3 - 0.02 * 0.5 * (th0_3 - 200.0), 1e-12);
  EXPECT_NEAR(c.theta_hat()(1), th1 - 0.02 * 2.0 * (th1 - 50.0), 1e-12);
}

TEST(MracRobust, SigmaLeakageNeverOvershootsThePrior) {
  auto cfg = paper_config();
  cfg.sigma_1_s << 1000.0, 1000.0;  // dt sigma = 20: the step is clamped to the prior
  Yaw c = after_two_steps(cfg);
  c.step(meas(0.0, 0.0), ref(1.0), 0.02);  // s = 0 on the model's state; phi = (omega0^2, 0)
  c.step(meas(c.next_reference_state(0).x_d, c.next_reference_state(0).xdot_d), ref(1.0), 0.02);
  EXPECT_DOUBLE_EQ(c.theta_hat()(0), 200.0);
  EXPECT_DOUBLE_EQ(c.theta_hat()(1), 50.0);
}

TEST(MracRobust, EModificationLeaksInProportionToTheError) {
  auto cfg = paper_config();
  cfg.e_mod_nu = 3.0;
  Yaw c = after_two_steps(cfg);
  const auto r = robust_step_inputs();
  const double th0 = 200.0 - 0.02 * 1000.0 * r.a * r.s / r.norm;
  ASSERT_NEAR(c.theta_hat()(0), th0, 1e-12);  // leakage of a zero distance
  // s = 0: no error, no e-modification leakage (unlike sigma).
  const double xd = c.next_reference_state(0).x_d, xdd = c.next_reference_state(0).xdot_d;
  c.step(meas(xd, xdd), ref(0.0), 0.02);
  EXPECT_NEAR(c.theta_hat()(0), th0, 1e-12);
  // An error again: gradient plus nu |s| (theta^ - theta0), worked by hand. The model's state
  // for this step is next_reference_state() before it.
  const auto rs = c.next_reference_state(0);
  const double th_before0 = c.theta_hat()(0), th_before1 = c.theta_hat()(1);
  const double psi = rs.x_d + 0.1, r_meas = rs.xdot_d + 0.05;
  c.step(meas(psi, r_meas), ref(0.0), 0.02);
  const double lam = 0.25, w = 0.25;
  const double e = 0.1, ed = 0.05;
  const double xdd_d = w * w * (0.0 - rs.x_d) - 2.0 * w * rs.xdot_d;  // (34), f_a = 1
  const double a = xdd_d - 2.0 * lam * ed - lam * lam * e;            // (22)
  const double s = ed + lam * e;                                      // (23)
  const double norm = 1.0 + a * a + r_meas * r_meas;
  const double leak = 0.02 * 3.0 * std::fabs(s);
  EXPECT_NEAR(c.theta_hat()(0), th_before0 - 0.02 * 1000.0 * a * s / norm - leak * (th_before0 - 200.0), 1e-10);
  EXPECT_NEAR(c.theta_hat()(1), th_before1 - 0.02 * 100.0 * r_meas * s / norm - leak * (th_before1 - 50.0), 1e-10);
}

TEST(MracRobust, DeadZoneShrinksTheAdaptationError) {
  const auto r = robust_step_inputs();  // s = 0.15
  auto cfg = paper_config();
  cfg.dead_zone << 0.2;  // |s| inside the band: no adaptation at all
  auto th = second_step_theta(cfg);
  EXPECT_DOUBLE_EQ(th(0), 200.0);
  EXPECT_DOUBLE_EQ(th(1), 50.0);
  cfg.dead_zone << 0.05;  // continuous dead-zone: the law sees s - 0.05
  th = second_step_theta(cfg);
  const double s_dz = r.s - 0.05;
  EXPECT_NEAR(th(0), 200.0 - 0.02 * 1000.0 * r.a * s_dz / r.norm, 1e-12);
  EXPECT_NEAR(th(1), 50.0 - 0.02 * 100.0 * 0.1 * s_dz / r.norm, 1e-12);
  // The tracking measure itself is reported unchanged.
  EXPECT_NEAR(after_two_steps(cfg).s()(0), r.s, 1e-15);
}

TEST(MracRobust, OffByDefaultIsThePaperLaw) {
  const Yaw::Config d{};
  EXPECT_TRUE(d.sigma_1_s.isZero());
  EXPECT_EQ(d.e_mod_nu, 0.0);
  EXPECT_TRUE(d.dead_zone.isZero());
  const auto r = robust_step_inputs();
  const auto th = second_step_theta(paper_config());
  EXPECT_NEAR(th(0), 200.0 - 0.02 * 1000.0 * r.a * r.s / r.norm, 1e-12);
}

TEST(MracRobust, UnadaptedParametersDoNotLeak) {
  auto cfg = paper_config();
  cfg.gamma_inv << 1000.0, 0.0;  // the damping estimate is fixed
  cfg.theta0 << 200.0, 50.0;
  cfg.sigma_1_s << 1.0, 1.0;
  Yaw c;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  for (int k = 0; k < 200; ++k) c.step(meas(0.2 * std::sin(0.05 * k), 0.1 * std::cos(0.05 * k)), ref(0.0), 0.02);
  EXPECT_NE(c.theta_hat()(0), 200.0);
  EXPECT_EQ(c.theta_hat()(1), 50.0);
}

TEST(MracRobust, NegativeOrNonFiniteGainsAreRefused) {
  auto cfg = paper_config();
  cfg.sigma_1_s << -1.0, 0.0;
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kRobustNegative);
  cfg = paper_config();
  cfg.e_mod_nu = -0.1;
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kRobustNegative);
  cfg = paper_config();
  cfg.dead_zone << -0.01;
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kRobustNegative);
  cfg = paper_config();
  cfg.e_mod_nu = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kNonFinite);
  cfg = paper_config();
  cfg.gate_window_s = 0.0;
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kRobustNegative);
  cfg = paper_config();
  cfg.gate_s_max << -0.1;
  EXPECT_EQ(Yaw::validate(cfg), ConfigError::kRobustNegative);
  EXPECT_STREQ(rov::core::to_string(ConfigError::kRobustNegative),
               "sigma, e-modification, dead-zone, gate and integral values must be >= 0, gate window > 0");
}

TEST(Mrac, SetEstimateReplacesThetaWithinTheBounds) {
  auto cfg = paper_config();
  cfg.projection_enabled = true;
  cfg.theta_min << 150.0, 40.0;
  cfg.theta_max << 250.0, 60.0;
  Yaw c;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  Yaw::ParamVec th;
  th << 220.0, 45.0;
  ASSERT_TRUE(c.set_estimate(th));
  EXPECT_EQ(c.theta_hat(), th);
  // The command uses it from the next step: tau = m^ a + d^ r.
  const auto cmd = c.step(meas(0.1, 0.02), ref(1.0), 0.02);
  const double a = 0.0625 * (1.0 - 0.1) - 0.5 * 0.02;
  EXPECT_NEAR(cmd.tau(0), 220.0 * a + 45.0 * 0.02, 1e-12);
  th << 260.0, 45.0;
  EXPECT_FALSE(c.set_estimate(th)) << "outside the projection bounds";
  th << std::nan(""), 45.0;
  EXPECT_FALSE(c.set_estimate(th));
  EXPECT_NE(c.theta_hat()(0), 260.0);
}

// The error gate: a DOF whose |s| stays above gate_s_max for gate_window_s (a vehicle held
// by hand) holds the estimates until the error is back below half the limit.
TEST(MracGate, PersistentLargeErrorHoldsTheEstimates) {
  auto cfg = paper_config();
  cfg.gate_s_max << 0.1;
  cfg.gate_window_s = 0.5;
  Yaw gated, free;
  ASSERT_EQ(gated.configure(cfg), ConfigError::kOk);
  ASSERT_EQ(free.configure(paper_config()), ConfigError::kOk);
  // Held at psi = 0.3 rad against a reference at 0: s = lambda e = 0.075 .. the model moves,
  // so hold at 0.8 rad (s = 0.2 > 0.1).
  for (Yaw* c : {&gated, &free}) c->step(meas(0.0, 0.0), ref(0.0), 0.02);
  Yaw::ParamVec before = gated.theta_hat();
  int steps_adapting = 0;
  for (int k = 0; k < 200; ++k) {  // 4 s held
    gated.step(meas(0.8, 0.0), ref(0.0), 0.02);
    free.step(meas(0.8, 0.0), ref(0.0), 0.02);
    if (gated.adapted()) ++steps_adapting;
  }
  EXPECT_TRUE(gated.error_gate_closed());
  EXPECT_LE(steps_adapting, 26) << "adapts only until the window (0.5 s = 25 steps) is over";
  EXPECT_GE(steps_adapting, 24);
  const double wound_free = std::fabs(free.theta_hat()(0) - before(0));
  const double wound_gated = std::fabs(gated.theta_hat()(0) - before(0));
  EXPECT_LT(wound_gated, 0.2 * wound_free) << "free " << wound_free << " gated " << wound_gated;
  // Error back to small: the gate opens again once |s| < 0.05 and adaptation resumes.
  const auto rs = gated.next_reference_state(0);
  gated.step(meas(rs.x_d + 0.01, rs.xdot_d), ref(0.0), 0.02);
  EXPECT_FALSE(gated.error_gate_closed());
  EXPECT_TRUE(gated.adapted());
  // A re-arm (restart_reference) opens it too.
  for (int k = 0; k < 40; ++k) gated.step(meas(0.8, 0.0), ref(0.0), 0.02);
  ASSERT_TRUE(gated.error_gate_closed());
  gated.restart_reference();
  gated.step(meas(0.8, 0.0), ref(0.8), 0.02);
  EXPECT_FALSE(gated.error_gate_closed());
}

TEST(MracGate, ExternalGateHoldsTheEstimatesAndTheLeakage) {
  auto cfg = paper_config();
  cfg.sigma_1_s << 1.0, 1.0;
  Yaw c = after_two_steps(cfg);
  const auto th = c.theta_hat();
  c.set_adaptation_enabled(false);
  for (int k = 0; k < 50; ++k) c.step(meas(0.3 * k * 0.02, 0.3), ref(1.0), 0.02);
  EXPECT_EQ(c.theta_hat(), th) << "no gradient, no leakage while gated";
  EXPECT_FALSE(c.adapted());
  c.set_adaptation_enabled(true);
  c.step(meas(1.2, 0.3), ref(1.0), 0.02);
  EXPECT_NE(c.theta_hat(), th);
}

class DtGuard : public ::testing::TestWithParam<double> {};

TEST_P(DtGuard, BadDtGivesZeroCommandFaultAndNoStateChange) {
  Yaw c, twin;
  ASSERT_EQ(c.configure(paper_config()), ConfigError::kOk);
  ASSERT_EQ(twin.configure(paper_config()), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(1.0), 0.02);
  twin.step(meas(0.0, 0.0), ref(1.0), 0.02);
  const auto theta_before = c.theta_hat();
  const auto bad = c.step(meas(0.05, 0.01), ref(1.0), GetParam());
  EXPECT_FALSE(bad.valid);
  EXPECT_TRUE(bad.faults.any());
  EXPECT_TRUE(std::isfinite(bad.tau(0)));
  EXPECT_EQ(bad.tau(0), 0.0);
  EXPECT_EQ(c.theta_hat(), theta_before);
  EXPECT_TRUE(c.latched_faults().any());
  // The refused step left no trace: the next good step equals the twin's.
  const auto a = c.step(meas(0.05, 0.01), ref(1.0), 0.02);
  const auto b = twin.step(meas(0.05, 0.01), ref(1.0), 0.02);
  EXPECT_TRUE(a.valid);
  EXPECT_FALSE(a.faults.any());
  EXPECT_EQ(a.tau(0), b.tau(0));
  EXPECT_TRUE(c.latched_faults().any()) << "faults latch until cleared";
  c.clear_faults();
  EXPECT_FALSE(c.latched_faults().any());
}

INSTANTIATE_TEST_SUITE_P(Values, DtGuard,
                         ::testing::Values(0.0, -0.02, 0.1000001, 0.5, std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::infinity(),
                                           -std::numeric_limits<double>::infinity()));

TEST(Mrac, DtFaultBitsNameTheCause) {
  Yaw c;
  ASSERT_EQ(c.configure(paper_config()), ConfigError::kOk);
  EXPECT_TRUE(c.step(meas(0, 0), ref(0), 0.0).faults.has(Fault::kDtNonPositive));
  EXPECT_TRUE(c.step(meas(0, 0), ref(0), std::nan("")).faults.has(Fault::kDtNonFinite));
  EXPECT_TRUE(c.step(meas(0, 0), ref(0), 0.2).faults.has(Fault::kDtTooLarge));
  EXPECT_TRUE(c.step(meas(0, 0), ref(0), 0.1).valid) << "0.1 s itself is allowed";
}

TEST(Mrac, NonFiniteInputsAreRefused) {
  Yaw c;
  ASSERT_EQ(c.configure(paper_config()), ConfigError::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto r1 = c.step(meas(nan, 0.0), ref(0.0), 0.02);
  EXPECT_FALSE(r1.valid);
  EXPECT_TRUE(r1.faults.has(Fault::kMeasurementNonFinite));
  auto r2 = c.step(meas(0.0, inf), ref(0.0), 0.02);
  EXPECT_TRUE(r2.faults.has(Fault::kMeasurementNonFinite));
  auto r3 = c.step(meas(0.0, 0.0), ref(nan), 0.02);
  EXPECT_TRUE(r3.faults.has(Fault::kReferenceNonFinite));
  EXPECT_EQ(r3.tau(0), 0.0);
}

TEST(Mrac, OverflowingCommandIsRefused) {
  auto cfg = paper_config();
  cfg.theta0 << 1e300, 1e300;
  Yaw c;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  const auto cmd = c.step(meas(0.0, 1e10), ref(1e10), 0.02);
  EXPECT_FALSE(cmd.valid);
  EXPECT_TRUE(cmd.faults.has(Fault::kCommandNonFinite));
  EXPECT_EQ(cmd.tau(0), 0.0);
}

TEST(Mrac, StepBeforeConfigureIsRefused) {
  Yaw c;
  const auto cmd = c.step(meas(0.0, 0.0), ref(0.0), 0.02);
  EXPECT_FALSE(cmd.valid);
  EXPECT_TRUE(cmd.faults.has(Fault::kNotConfigured));
}

TEST(Mrac, ConfigurationIsValidated) {
  auto bad = [](auto mutate) {
    auto c = paper_config();
    mutate(c);
    return Yaw::validate(c);
  };
  EXPECT_EQ(bad([](Yaw::Config&) {}), ConfigError::kOk);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.omega0_rad_s << 0.0; }), ConfigError::kOmegaNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.zeta << -1.0; }), ConfigError::kZetaNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.lambda_rad_s << 0.0; }), ConfigError::kLambdaNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.gamma_inv << -1.0, 1.0; }), ConfigError::kGammaNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.theta0 << std::nan(""), 1.0; }), ConfigError::kNonFinite);
  EXPECT_EQ(bad([](Yaw::Config& c) {
              c.rmd_enabled = true;
              c.rmd_t_n_s << 0.0;
            }),
            ConfigError::kRmdTimeConstant);
  EXPECT_EQ(bad([](Yaw::Config& c) {
              c.rmd_enabled = false;
              c.rmd_t_n_s << 0.0;
            }),
            ConfigError::kOk);
  EXPECT_EQ(bad([](Yaw::Config& c) {
              c.rma_enabled = true;
              c.rma_tau_max << 0.0;
            }),
            ConfigError::kRmaLimitNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) { c.dt_max_s = 0.0; }), ConfigError::kDtMaxNotPositive);
  EXPECT_EQ(bad([](Yaw::Config& c) {
              c.projection_enabled = true;
              c.theta_min << 300.0, 0.0;
              c.theta_max << 400.0, 100.0;
            }),
            ConfigError::kProjectionBounds);  // theta0 = 200 is outside
  Yaw c;
  auto cfg = paper_config();
  cfg.zeta << 0.0;
  EXPECT_EQ(c.configure(cfg), ConfigError::kZetaNotPositive);
  EXPECT_FALSE(c.step(meas(0, 0), ref(0), 0.02).valid) << "a rejected configuration is not taken";
  EXPECT_STRNE(rov::core::to_string(ConfigError::kZetaNotPositive), "unknown");
}

// Without the normalization the decoupled 6-DOF controller is exactly six yaw controllers
// (same template, N = 6); with it, |Phi|_F couples the update rates, so only the
// commands before any adaptation agree.
void compare_six_with_one(bool normalize, int steps, bool expect_all_equal) {
  Six::Config c6;
  c6.gamma_inv.setConstant(100.0);
  c6.theta0.setConstant(50.0);
  c6.rma_enabled = true;
  c6.rma_tau_max.setConstant(5.0);
  c6.rmd_enabled = true;
  c6.normalize = normalize;
  Six six;
  ASSERT_EQ(six.configure(c6), ConfigError::kOk);
  Yaw one[6];
  for (auto& y : one) {
    Yaw::Config c1;
    c1.gamma_inv.setConstant(100.0);
    c1.theta0.setConstant(50.0);
    c1.rma_enabled = true;
    c1.rma_tau_max.setConstant(5.0);
    c1.rmd_enabled = true;
    c1.normalize = normalize;
    ASSERT_EQ(y.configure(c1), ConfigError::kOk);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double max_diff_after_first = 0.0;
  for (int k = 0; k < steps; ++k) {
    Six::Measurement m;
    Six::Reference r;
    for (int i = 0; i < 6; ++i) {
      m.x(i) = u(rng);
      m.qdot(i) = u(rng);
      r.r(i) = u(rng);
    }
    const auto cmd = six.step(m, r, 0.02);
    ASSERT_TRUE(cmd.valid);
    for (int i = 0; i < 6; ++i) {
      const auto ci = one[i].step(meas(m.x(i), m.qdot(i)), ref(r.r(i)), 0.02);
      const double diff = std::fabs(cmd.tau(i) - ci.tau(0));
      if (k == 0 || expect_all_equal) {
        ASSERT_LE(diff, 1e-9 * (1.0 + std::fabs(ci.tau(0)))) << "step " << k << " dof " << i;
      } else {
        max_diff_after_first = std::max(max_diff_after_first, diff);
      }
    }
  }
  if (!expect_all_equal) {
    EXPECT_GT(max_diff_after_first, 1e-9) << "normalization should couple the DOFs";
  }
}

TEST(Mrac, SixDofWithoutNormalizationIsSixYawControllers) { compare_six_with_one(false, 500, true); }
TEST(Mrac, SixDofWithNormalizationAgreesBeforeAdaptation) { compare_six_with_one(true, 500, false); }

}  // namespace
