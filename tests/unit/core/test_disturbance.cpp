// The disturbance bias of core/mrac.hpp (issue 21) and the cascaded PID baseline of
// core/pid_law.hpp: steps worked by hand, the 6-DOF bias regressor, convergence on a plant
// with a persistent force, projection, anti-wind-up, guards and configuration checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rov/core/allocation.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/pid_law.hpp"
#include "rov/core/switched_law.hpp"

namespace {

using Yaw = rov::core::MracController<rov::core::DecoupledModel<double, 1>>;
using rov::core::ConfigError;
using rov::core::Fault;

Yaw::Config yaw_config(double bias_gamma) {
  Yaw::Config c;
  c.omega0_rad_s << 0.25;
  c.zeta << 1.0;
  c.lambda_rad_s << 0.25;
  c.gamma_inv << 1000.0, 100.0;
  c.theta0 << 200.0, 50.0;
  c.bias_gamma_inv << bias_gamma;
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

// The update law on the augmented regressor [phi B], B = 1 for the decoupled model, worked by
// hand as Mrac.UpdateLawIsNormalizedEquation49 is: the normalization now counts B's column.
TEST(MracBias, UpdateLawOnTheAugmentedRegressor) {
  Yaw c;
  ASSERT_EQ(c.configure(yaw_config(40.0)), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);
  ASSERT_TRUE(c.set_bias(Yaw::Vec::Constant(3.0)));
  const auto cmd = c.step(meas(0.2, 0.1), ref(0.0), 0.02);
  ASSERT_TRUE(cmd.valid);
  const double lam = 0.25, e = 0.2, ed = 0.1;
  const double a = -2.0 * lam * ed - lam * lam * e;              // (22)
  const double s = ed + lam * e;                                 // (23)
  EXPECT_NEAR(cmd.tau(0), 200.0 * a + 50.0 * 0.1 + 3.0, 1e-12);  // (48) + B b^
  const double norm = 1.0 + a * a + 0.1 * 0.1 + 1.0;
  EXPECT_NEAR(c.theta_hat()(0), 200.0 - 0.02 * 1000.0 * a * s / norm, 1e-12);
  EXPECT_NEAR(c.theta_hat()(1), 50.0 - 0.02 * 100.0 * 0.1 * s / norm, 1e-12);
  EXPECT_NEAR(c.bias_hat()(0), 3.0 - 0.02 * 40.0 * 1.0 * s / norm, 1e-12);
}

TEST(MracBias, OffIsThePaperLawBitForBit) {
  Yaw paper, off;
  Yaw::Config pc = yaw_config(0.0);
  ASSERT_EQ(paper.configure(pc), ConfigError::kOk);
  pc.bias_min << -5.0;  // bounds alone do not switch it on
  pc.bias_max << 5.0;
  ASSERT_EQ(off.configure(pc), ConfigError::kOk);
  for (int k = 0; k < 500; ++k) {
    const double t = 0.02 * k;
    const auto m = meas(0.3 * std::sin(t), 0.3 * std::cos(t));
    const auto a = paper.step(m, ref(1.0), 0.02);
    const auto b = off.step(m, ref(1.0), 0.02);
    ASSERT_EQ(a.tau(0), b.tau(0));
    ASSERT_EQ(paper.theta_hat(), off.theta_hat());
  }
  EXPECT_EQ(off.bias_hat()(0), 0.0);
}

// A yaw plant m r' + d r = tau + tau_d with a persistent moment tau_d and the estimates of
// the true m, d: without the bias the paper's law holds psi off the reference (it adapts m
// and d to explain a force they cannot); with it the error goes to zero and b^ -> -tau_d.
double run_yaw_with_disturbance(double bias_gamma, double tau_d, double* bias_out) {
  Yaw c;
  Yaw::Config cfg = yaw_config(bias_gamma);
  cfg.gamma_inv << 0.0, 0.0;  // the model is exact: only the bias may adapt
  cfg.theta0 << 200.0, 50.0;
  EXPECT_EQ(c.configure(cfg), ConfigError::kOk);
  double psi = 0.0, r = 0.0;
  const double m = 200.0, d = 50.0, h = 0.02;
  for (int k = 0; k < 30000; ++k) {
    const auto cmd = c.step(meas(psi, r), ref(0.5), h);
    const double tau = cmd.tau(0) + tau_d;
    for (int j = 0; j < 20; ++j) {  // plant at h / 20
      r += (h / 20.0) * (tau - d * r) / m;
      psi += (h / 20.0) * r;
    }
  }
  if (bias_out) *bias_out = c.bias_hat()(0);
  return psi - 0.5;
}

TEST(MracBias, CancelsAPersistentForce) {
  double b = 0.0;
  const double without = run_yaw_with_disturbance(0.0, 10.0, nullptr);
  const double with = run_yaw_with_disturbance(200.0, 10.0, &b);
  // Without: the steady state of (22) with a model error tau_d: m lambda^2 e = tau_d.
  EXPECT_NEAR(without, 10.0 / (200.0 * 0.25 * 0.25), 1e-3);
  EXPECT_LT(std::fabs(with), 1e-4);
  EXPECT_NEAR(b, -10.0, 1e-2);
}

// The integral action worked by hand: a_x = -3 l e' - 3 l^2 e - l^3 I, s = e' + 2 l e + l^2 I,
// I += e dt after the step, held at the bound; the update law uses this s.
TEST(MracIntegral, StepIsTheTriplePoleLaw) {
  Yaw c;
  Yaw::Config cfg = yaw_config(0.0);
  cfg.integral_max << 0.5;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);  // starts the reference model at rest, I = 0
  EXPECT_EQ(c.error_integral()(0), 0.0);
  const double l = 0.25, e = 0.2, ed = 0.1, h = 0.02;
  auto cmd = c.step(meas(e, ed), ref(0.0), h);  // I was 0 in this step
  ASSERT_TRUE(cmd.valid);
  double a = -3.0 * l * ed - 3.0 * l * l * e;
  EXPECT_NEAR(cmd.tau(0), 200.0 * a + 50.0 * ed, 1e-12);
  EXPECT_NEAR(c.s()(0), ed + 2.0 * l * e, 1e-15);
  double norm = 1.0 + a * a + ed * ed;
  EXPECT_NEAR(c.theta_hat()(0), 200.0 - h * 1000.0 * a * (ed + 2.0 * l * e) / norm, 1e-12);
  EXPECT_NEAR(c.error_integral()(0), e * h, 1e-15);
  const double th0 = c.theta_hat()(0), th1 = c.theta_hat()(1);
  cmd = c.step(meas(e, ed), ref(0.0), h);
  // The reference model moved from rest toward r = 0 by a step; read its state back.
  const double e2 = e - c.x_d()(0), ed2 = ed - c.xdot_d()(0), i2 = e * h;
  a = -3.0 * l * ed2 - 3.0 * l * l * e2 - l * l * l * i2;
  EXPECT_NEAR(cmd.tau(0), th0 * a + th1 * ed, 1e-12);
  EXPECT_NEAR(c.s()(0), ed2 + 2.0 * l * e2 + l * l * i2, 1e-15);
  for (int k = 0; k < 10000; ++k) c.step(meas(e, 0.0), ref(0.0), h);
  EXPECT_DOUBLE_EQ(c.error_integral()(0), 0.5) << "held at its bound";
  c.restart_reference();
  EXPECT_EQ(c.error_integral()(0), 0.0) << "a re-armed vehicle starts its integral afresh";
  cfg.rmd_enabled = true;
  cfg.rmd_t_m_s << 0.05;
  cfg.rmd_t_n_s << 0.05;
  EXPECT_EQ(c.configure(cfg), ConfigError::kIntegralWithRmd);
  cfg.rmd_enabled = false;
  cfg.integral_max << -1.0;
  EXPECT_EQ(c.configure(cfg), ConfigError::kRobustNegative);
}

// The yaw plant with a persistent moment of CancelsAPersistentForce: integral action alone
// (no bias, the estimates exact and fixed) also removes the paper's law's offset
// tau_d / (m lambda^2) = 0.8 rad, since at rest no column of Phi can hold a constant moment.
TEST(MracIntegral, RemovesThePersistentForcesOffset) {
  Yaw c;
  Yaw::Config cfg = yaw_config(0.0);
  cfg.gamma_inv << 0.0, 0.0;
  cfg.integral_max << 100.0;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  double psi = 0.0, r = 0.0;
  const double m = 200.0, d = 50.0, h = 0.02, tau_d = 10.0;
  for (int k = 0; k < 30000; ++k) {
    const auto cmd = c.step(meas(psi, r), ref(0.5), h);
    const double tau = cmd.tau(0) + tau_d;
    for (int j = 0; j < 20; ++j) {
      r += (h / 20.0) * (tau - d * r) / m;
      psi += (h / 20.0) * r;
    }
  }
  EXPECT_LT(std::fabs(psi - 0.5), 1e-4);
  // At rest the integral's command -m l^3 I holds the moment: m l^3 I = tau_d.
  EXPECT_NEAR(c.error_integral()(0), tau_d / (m * std::pow(0.25, 3)), 1e-2);
  EXPECT_STREQ(rov::core::to_string(ConfigError::kIntegralWithRmd), "integral action needs RMD off");
}

TEST(MracBias, ProjectionHoldsTheBounds) {
  Yaw c;
  Yaw::Config cfg = yaw_config(5000.0);
  cfg.projection_enabled = true;
  cfg.theta_min << 50.0, 0.0;
  cfg.theta_max << 800.0, 200.0;
  cfg.bias_min << -2.0;
  cfg.bias_max << 2.0;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  for (int k = 0; k < 200; ++k) c.step(meas(0.0, 1.0), ref(0.0), 0.02);  // s > 0 all along: b^ falls
  EXPECT_DOUBLE_EQ(c.bias_hat()(0), -2.0);
  EXPECT_FALSE(c.set_bias(Yaw::Vec::Constant(2.5)));
  EXPECT_FALSE(c.set_bias(Yaw::Vec::Constant(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(c.set_bias(Yaw::Vec::Constant(1.0)));
  c.reset();
  EXPECT_EQ(c.bias_hat()(0), 0.0);  // one dive's: reset forgets it
  ASSERT_TRUE(c.set_bias(Yaw::Vec::Constant(1.0)));
  c.restart_reference();  // re-armed in the same dive: kept
  EXPECT_EQ(c.bias_hat()(0), 1.0);
}

TEST(MracBias, ConfigurationIsValidated) {
  Yaw c;
  Yaw::Config cfg = yaw_config(-1.0);
  EXPECT_EQ(c.configure(cfg), ConfigError::kGammaNotPositive);
  cfg = yaw_config(std::numeric_limits<double>::infinity());
  EXPECT_EQ(c.configure(cfg), ConfigError::kNonFinite);
  cfg = yaw_config(1.0);
  cfg.projection_enabled = true;
  cfg.theta_min << 0.0, 0.0;
  cfg.theta_max << 1e3, 1e3;
  cfg.bias_min << 0.5;  // zero, where b^ starts, must be inside
  EXPECT_EQ(c.configure(cfg), ConfigError::kProjectionBounds);
}

// The error gate with max_hold_s: closed after gate_window_s of a large error, reopened after
// max_hold_s although the error persists, closed again after another window.
TEST(MracGate, MaxHoldReopensAGateTheErrorKeepsClosed) {
  Yaw c;
  Yaw::Config cfg = yaw_config(0.0);
  cfg.gate_s_max << 0.1;
  cfg.gate_window_s = 1.0;
  cfg.gate_max_hold_s = 3.0;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);
  int closed_steps = 0, reopen_at = -1, reclose_at = -1;
  bool was_closed = false;
  for (int k = 1; k <= 400; ++k) {  // held 0.5 rad off: |s| = lambda e = 0.125 > 0.1 all along
    c.step(meas(0.5, 0.0), ref(0.0), 0.02);
    const bool closed = c.error_gate_closed();
    if (closed) ++closed_steps;
    if (was_closed && !closed && reopen_at < 0) reopen_at = k;
    if (reopen_at > 0 && closed && reclose_at < 0) reclose_at = k;
    was_closed = closed;
  }
  // Closes at ~1 s (50 steps), reopens 3 s later (~200), closes again ~1 s after that (~250).
  EXPECT_NEAR(reopen_at, 50 + 150, 3);
  EXPECT_NEAR(reclose_at, 200 + 50, 3);
  EXPECT_GT(closed_steps, 250);
  // Without max_hold_s it stays closed.
  cfg.gate_max_hold_s = 0.0;
  ASSERT_EQ(c.configure(cfg), ConfigError::kOk);
  c.step(meas(0.0, 0.0), ref(0.0), 0.02);
  for (int k = 0; k < 400; ++k) c.step(meas(0.5, 0.0), ref(0.0), 0.02);
  EXPECT_TRUE(c.error_gate_closed());
  cfg.gate_max_hold_s = -1.0;
  EXPECT_EQ(c.configure(cfg), ConfigError::kRobustNegative);
}

// B = diag(R^T, I) of the 6-DOF model: an earth-fixed force seen in the body at a heading.
TEST(MracBias, SixDofBiasRegressorRotatesTheEarthForce) {
  using M = rov::core::FossenRegressorModel<double>;
  M model;
  M::Vec eta = M::Vec::Zero(), nu = M::Vec::Zero();
  eta(5) = M_PI / 2.0;  // heading east
  const auto kin = model.kinematics(eta, nu);
  Eigen::Matrix<double, 6, 6> b;
  M::bias_regressor(kin, b);
  M::Vec f = M::Vec::Zero();
  f(0) = 10.0;  // 10 N towards north
  const M::Vec body = b * f;
  EXPECT_NEAR(body(0), 0.0, 1e-12);  // heading east, north is to port: -y
  EXPECT_NEAR(body(1), -10.0, 1e-12);
  EXPECT_NEAR(body(2), 0.0, 1e-12);
  f.setZero();
  f(4) = 2.0;  // a body pitch moment passes unchanged
  EXPECT_NEAR((b * f)(4), 2.0, 1e-12);
}

// ---- PID baseline ----------------------------------------------------------------------

using Six = rov::core::FossenRegressorModel<double>;
using Pid = rov::core::PidLaw<Six>;

template <class Law = Pid>
typename Law::Config pid_config() {
  typename Law::Config c;
  c.omega0_rad_s.setConstant(0.5);
  c.kp_outer.setConstant(0.4);
  c.outer_limit.setConstant(0.2);
  c.kp.setConstant(30.0);
  c.ki.setConstant(5.0);
  c.kd.setZero();
  c.imax.setConstant(8.0);
  return c;
}

struct M6 {
  Six::Vec x = Six::Vec::Zero(), qdot = Six::Vec::Zero();
};
struct R6 {
  Six::Vec r = Six::Vec::Zero();
};

TEST(PidLaw, FirstStepsMatchHandCalculation) {
  Pid p;
  ASSERT_EQ(p.configure(pid_config()), ConfigError::kOk);
  M6 m;
  R6 r;
  // Step 1 at rest on the reference: no error, no command.
  auto c = p.step(m, r, 0.02);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.tau.norm(), 0.0, 1e-15);
  // Step 2: the vehicle is 0.1 m north of the target (reference model at 0, at rest), moving at
  // 0.05 m/s north, heading 0: v_t = 0 + 0.4 (0 - 0.1) = -0.04; e = -0.04 - 0.05 = -0.09;
  // F = 30 e + i (i = 0 before this step's update).
  m.x(0) = 0.1;
  m.qdot(0) = 0.05;
  c = p.step(m, r, 0.02);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.tau(0), 30.0 * -0.09, 1e-12);
  EXPECT_NEAR(p.integrators()(0), 5.0 * -0.09 * 0.02, 1e-15);
  // The outer correction is limited: 2 m off gives 0.4 * 2 = 0.8, limited to 0.2.
  m.x(0) = 2.0;
  m.qdot(0) = 0.0;
  c = p.step(m, r, 0.02);
  EXPECT_NEAR(c.tau(0), 30.0 * -0.2 + 5.0 * -0.09 * 0.02, 1e-12);
}

TEST(PidLaw, EarthFrameVelocityLoopRotatesItsForce) {
  Pid p;
  ASSERT_EQ(p.configure(pid_config()), ConfigError::kOk);
  M6 m;
  m.x(5) = M_PI / 2.0;  // heading east
  R6 r;
  r.r(5) = M_PI / 2.0;
  p.step(m, r, 0.02);
  m.x(0) = 0.1;  // 0.1 m north of the target: the force points south, -y in the body
  const auto c = p.step(m, r, 0.02);
  EXPECT_NEAR(c.tau(0), 0.0, 1e-12);
  EXPECT_NEAR(c.tau(1), -(30.0 * -0.04), 1e-12);
}

TEST(PidLaw, IntegratorIsClampedAndFrozenWhileSaturated) {
  Pid p;
  Pid::Config cfg = pid_config();
  cfg.ki.setConstant(1000.0);
  ASSERT_EQ(p.configure(cfg), ConfigError::kOk);
  M6 m;
  R6 r;
  p.step(m, r, 0.02);
  m.x(2) = -1.0;  // 1 m above the target: integrate down to the clamp
  for (int k = 0; k < 100; ++k) p.step(m, r, 0.02);
  EXPECT_DOUBLE_EQ(p.integrators()(2), 8.0);

  // With an allocation that saturates heave at 5 N: the integrator does not grow past where it is.
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  using Sat = rov::core::AllocationSaturation<double, 8>;
  Alloc alloc;
  Alloc::ConfigMatrix b = Alloc::ConfigMatrix::Zero();
  for (int i = 0; i < 6; ++i) b(i, i) = 1.0;
  Alloc::Thrusts lo = Alloc::Thrusts::Constant(-5.0), hi = Alloc::Thrusts::Constant(5.0);
  ASSERT_EQ(alloc.configure(b, 6, lo, hi, Alloc::Thrusts::Ones(), 0x3FU), rov::core::AllocationError::kOk);
  using PidSat = rov::core::PidLaw<Six, Sat>;
  PidSat ps{Six{}, Sat(&alloc)};
  PidSat::Config cs = pid_config<PidSat>();
  cs.ki.setConstant(50.0);
  ASSERT_EQ(ps.configure(cs), ConfigError::kOk);
  M6 m2;
  ps.step(m2, r, 0.02);
  m2.x(2) = -1.0;
  double before = 0.0;
  for (int k = 0; k < 50; ++k) {
    const auto c = ps.step(m2, r, 0.02);
    if (k == 0) {
      ASSERT_GT(std::fabs(c.tau(2)), 5.0);  // saturated from the first step
      before = ps.integrators()(2);
    }
  }
  EXPECT_DOUBLE_EQ(ps.integrators()(2), before);
  EXPECT_DOUBLE_EQ(before, 0.0);
}

TEST(PidLaw, GuardsAndConfiguration) {
  Pid p;
  M6 m;
  R6 r;
  EXPECT_TRUE(p.step(m, r, 0.02).faults.has(Fault::kNotConfigured));
  ASSERT_EQ(p.configure(pid_config()), ConfigError::kOk);
  EXPECT_TRUE(p.step(m, r, 0.0).faults.has(Fault::kDtNonPositive));
  EXPECT_TRUE(p.step(m, r, 0.5).faults.has(Fault::kDtTooLarge));
  m.x(0) = std::numeric_limits<double>::quiet_NaN();
  const auto c = p.step(m, r, 0.02);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(c.faults.has(Fault::kMeasurementNonFinite));
  EXPECT_EQ(c.tau.norm(), 0.0);
  m.x(0) = 0.0;
  m.x(4) = 89.0 * M_PI / 180.0;  // Euler singularity
  EXPECT_TRUE(p.step(m, r, 0.02).faults.has(Fault::kKinematicsSingular));
  Pid::Config bad = pid_config();
  bad.ki(3) = -1.0;
  EXPECT_EQ(p.configure(bad), ConfigError::kPidGainNegative);
  bad = pid_config();
  bad.d_filter_hz = 0.0;
  EXPECT_EQ(p.configure(bad), ConfigError::kPidGainNegative);
  EXPECT_STREQ(rov::core::to_string(ConfigError::kPidGainNegative),
               "PID gains, limits and IMAX must be >= 0, the D filter > 0");
  bad = pid_config();
  bad.controlled_mask = 0;
  EXPECT_EQ(p.configure(bad), ConfigError::kDofMask);
}

TEST(SwitchedLaw, PidLawFliesThePidAndKeepsTheEstimates) {
  using Law = rov::core::SwitchedLaw<Six>;
  Law law;
  Law::Config cfg;
  cfg.omega0_rad_s.setConstant(0.5);
  cfg.lambda_rad_s.setConstant(0.5);
  cfg.theta0 = Six::ParamVec::Constant(2.0);
  cfg.pid = pid_config();
  cfg.pid_law = true;
  ASSERT_EQ(law.configure(cfg), ConfigError::kOk);
  Pid ref_pid;
  Pid::Config pc = pid_config();
  pc.omega0_rad_s = cfg.omega0_rad_s;
  ASSERT_EQ(ref_pid.configure(pc), ConfigError::kOk);
  Law::Measurement m;
  Law::Reference r;
  r.r(0) = 1.0;
  for (int k = 0; k < 50; ++k) {
    m.x(0) = 0.01 * k;
    const auto a = law.step(m, r, 0.02);
    const auto b = ref_pid.step(m, r, 0.02);
    ASSERT_EQ(a.tau, b.tau);
  }
  EXPECT_EQ(law.theta_hat(), cfg.theta0);  // the MRAC did not step
  EXPECT_FALSE(law.adapted());
  EXPECT_EQ(law.x_d(), ref_pid.x_d());
}

// The reference input's rate limit (ReferenceModel2::shape) in both laws behind the seam: a
// 6 m step in x and a 90 deg step in yaw, the vehicle held at the origin. The model's rates
// stay within the limits (0.25 m/s, 20 deg/s) in the MRAC and in the PID; without them the
// same steps peak at w0 * 6 / e = 0.66 m/s and 1 rad/s * pi/2 / e = 33 deg/s. The limits are
// checked at configure().
TEST(SwitchedLaw, ReferenceRateLimitHoldsInBothLaws) {
  using Law = rov::core::SwitchedLaw<Six>;
  const double v_lim = 0.25, r_lim = 20.0 * M_PI / 180.0;
  for (const bool pid : {false, true}) {
    for (const bool limited : {true, false}) {
      Law law;
      Law::Config cfg;
      cfg.omega0_rad_s << 0.3, 0.3, 0.4, 2.0, 2.0, 1.0;
      cfg.lambda_rad_s.setConstant(0.5);
      cfg.theta0 = Six::ParamVec::Constant(2.0);
      cfg.pid = pid_config();
      cfg.pid_law = pid;
      if (limited) cfg.ref_rate_max << v_lim, v_lim, v_lim, r_lim, r_lim, r_lim;
      ASSERT_EQ(law.configure(cfg), ConfigError::kOk);
      Law::Measurement m;
      Law::Reference r;
      r.r(0) = 6.0;
      r.r(5) = M_PI / 2.0;
      double vx = 0.0, vyaw = 0.0;
      for (int k = 0; k < 3000; ++k) {
        ASSERT_TRUE(law.step(m, r, 0.02).valid);
        vx = std::fmax(vx, std::fabs(law.xdot_d()(0)));
        vyaw = std::fmax(vyaw, std::fabs(law.xdot_d()(5)));
      }
      if (limited) {
        EXPECT_LE(vx, v_lim * (1.0 + 1e-9)) << "pid " << pid;
        EXPECT_GT(vx, 0.95 * v_lim) << "pid " << pid;
        EXPECT_LE(vyaw, r_lim * (1.0 + 1e-9)) << "pid " << pid;
        EXPECT_GT(vyaw, 0.9 * r_lim) << "pid " << pid;
      } else {
        EXPECT_NEAR(vx, 0.3 * 6.0 / std::exp(1.0), 0.01) << "pid " << pid;
        EXPECT_NEAR(vyaw, M_PI / 2.0 / std::exp(1.0), 0.01) << "pid " << pid;
      }
      EXPECT_NEAR(law.x_d()(0), 6.0, 0.01) << "pid " << pid << ": the step is reached either way";
    }
  }
  Law law;
  Law::Config bad;
  bad.ref_rate_max(2) = -0.1;
  EXPECT_EQ(law.configure(bad), ConfigError::kRateLimitNegative);
  bad.pid = pid_config();
  bad.pid_law = true;
  EXPECT_EQ(law.configure(bad), ConfigError::kRateLimitNegative);
  bad.ref_rate_max(2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(law.configure(bad), ConfigError::kNonFinite);
  Pid p;
  Pid::Config pc = pid_config();
  pc.ref_rate_max(4) = -1.0;
  EXPECT_EQ(p.configure(pc), ConfigError::kRateLimitNegative);
  EXPECT_STREQ(rov::core::to_string(ConfigError::kRateLimitNegative), "reference rate limits must be >= 0");
}

}  // namespace
