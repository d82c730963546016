// The shipped 6-DOF scenarios flown with and without RMD and RMA, under trapped
// floating-point exceptions; and the 6-DOF controller reduced to the paper's yaw case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware_config.hpp"
#include "fpe_trap.hpp"
#include "paper.hpp"
#include "rov/core/allocation.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "scenario.hpp"
#include "yaw_plant.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Bounds {
  std::array<double, 6> rms;  // [m, m, m, deg, deg, deg]
  std::array<double, 6> max;
};

rov::sim::ScenarioSpec load(const std::string& name) {
  rov::sim::ScenarioSpec spec;
  std::string err;
  EXPECT_TRUE(rov::sim::load_scenario(std::string(ROV_SCENARIO_DIR) + "/" + name + ".toml", spec, err)) << err;
  return spec;
}

void fly(const std::string& name, bool compensation, const Bounds& b, rov::sim::ScenarioResult* out = nullptr) {
  const auto spec = load(name);
  rov::sim::ScenarioOptions opt;
  opt.rmd = compensation;
  opt.rma = compensation;
  const auto res = rov::sim::run_scenario(spec, opt);
  ASSERT_TRUE(res.summary.completed) << res.summary.failure;
  ASSERT_EQ(res.rows.size(), static_cast<std::size_t>(std::llround(spec.duration_s / spec.dt_s)));
  for (std::size_t i = 0; i < 6; ++i) {
    const double k = i >= 3 ? 1.0 / kDeg : 1.0;
    EXPECT_LT(res.summary.rms_error[i] * k, b.rms[i]) << name << " DOF " << i << (compensation ? " RMD+RMA" : " plain");
    EXPECT_LT(res.summary.max_error[i] * k, b.max[i]) << name << " DOF " << i << (compensation ? " RMD+RMA" : " plain");
  }
  if (out != nullptr) *out = res;
}

// Bounds: about 1.5 times what the runs give (README, "6-DOF scenarios"); units m and deg.
const Bounds kLawnmower{{0.25, 0.10, 0.01, 0.1, 1.2, 2.5}, {1.3, 0.32, 0.03, 0.3, 5.5, 15.0}};
const Bounds kAttitude{{0.32, 0.20, 0.01, 1.9, 1.2, 3.2}, {1.05, 0.66, 0.03, 12.0, 5.6, 23.0}};
// On the estimate (lawnmower_nav.toml): about 1.4 times that run.
const Bounds kLawnmowerNav{{0.36, 0.19, 0.015, 0.05, 1.2, 3.5}, {1.45, 0.55, 0.07, 0.25, 5.0, 21.0}};
const Bounds kDegraded{{0.28, 0.14, 0.02, 0.5, 2.3, 4.2}, {1.4, 0.37, 0.23, 3.6, 14.0, 22.0}};

TEST(Scenarios, LawnmowerWithRmdAndRma) { fly("lawnmower", true, kLawnmower); }
TEST(Scenarios, LawnmowerWithoutCompensation) { fly("lawnmower", false, kLawnmower); }
TEST(Scenarios, AttitudeWithRmdAndRma) { fly("attitude_6dof", true, kAttitude); }
TEST(Scenarios, AttitudeWithoutCompensation) { fly("attitude_6dof", false, kAttitude); }
TEST(Scenarios, DegradedWithRmdAndRma) {
  rov::sim::ScenarioResult r;
  fly("lawnmower_degraded", true, kDegraded, &r);
  // The estimator finds the heavier vehicle: W - B from the initial +1 N to the true +27.5 N.
  EXPECT_NEAR(r.theta_true[18], 27.5, 0.1);
  EXPECT_NEAR(r.theta_final[18], r.theta_true[18], 0.2 * r.theta_true[18]);
}
TEST(Scenarios, DegradedWithoutCompensation) { fly("lawnmower_degraded", false, kDegraded); }

// Figures of the 2 m -> 3 m depth step at t = 10 s (depth_step*.toml), from the true z.
struct DepthStepFigures {
  double hold_err = 0.0;                     ///< max |z - 2| over [hold_from_s, 10) s [m]
  double overshoot = 0.0;                    ///< max z - 3 after the step [m]
  double t95 = -1.0, t98 = -1.0;             ///< time after the step to 95 % / 98 % of it [s]
  double after_min = 1e9, after_max = -1e9;  ///< z range once at 98 % [m]
};

DepthStepFigures depth_step_figures(const rov::sim::ScenarioResult& res, double hold_from_s) {
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(res.columns.begin(), res.columns.end(), name) - res.columns.begin());
  };
  const std::size_t it = col("t"), iz = col("z");
  DepthStepFigures f;
  double zmax = 0.0;
  for (const auto& r : res.rows) {
    const double t = r[it], z = r[iz];
    if (t < 10.0) {
      if (t >= hold_from_s) f.hold_err = std::max(f.hold_err, std::fabs(z - 2.0));
      continue;
    }
    zmax = std::max(zmax, z);
    if (f.t95 < 0.0 && z >= 2.95) f.t95 = t - 10.0;
    if (f.t98 < 0.0 && z >= 2.98) f.t98 = t - 10.0;
    if (f.t98 >= 0.0) {
      f.after_min = std::min(f.after_min, z);
      f.after_max = std::max(f.after_max, z);
    }
  }
  f.overshoot = zmax - 3.0;
  return f;
}

// Depth hold (issue 11's goal: a 1 m step with overshoot <= 5 cm and no bounce), flown on the
// true state with the ALT_HOLD set of DOFs. The reference model is critically damped (zeta 1),
// so the vehicle approaches 3 m from above without crossing it: the run gives 0.0 mm overshoot,
// 95 % of the step in 11.8 s, |z - z_d| <= 2.3 cm. Bounds: overshoot 5 mm (one tenth of the goal),
// once within 2 cm never out of [2.98, 3.005] m again, 95 % within 15 s.
TEST(Scenarios, DepthStepHasNoOvershootAndNoBounce) {
  const auto spec = load("depth_step");
  const auto res = rov::sim::run_scenario(spec, rov::sim::ScenarioOptions{});
  ASSERT_TRUE(res.summary.completed) << res.summary.failure;
  ASSERT_EQ(res.rows.size(), static_cast<std::size_t>(std::llround(spec.duration_s / spec.dt_s)));
  const DepthStepFigures f = depth_step_figures(res, 0.0);
  EXPECT_LT(f.hold_err, 0.01) << "held at 2 m before the step";
  EXPECT_LE(f.overshoot, 0.005) << "overshoot";
  ASSERT_GE(f.t95, 0.0);
  EXPECT_LT(f.t95, 15.0);
  ASSERT_GE(f.t98, 0.0);
  EXPECT_GE(f.after_min, 2.98 - 1e-9) << "bounce back after reaching the depth";
  EXPECT_LE(f.after_max, 3.005);
}

// Flown on the navigation estimate ([nav]): the firmware's NavMotionSource between the
// simulated Bar30 / DVL A50 and the controller (sim_host/src/nav_feed.hpp). Error figures are
// of the true state; the estimate's own error is checked against the filter's reported std.
struct NavRun {
  rov::sim::ScenarioSpec spec;
  rov::sim::ScenarioResult res;
  std::size_t col(const char* name) const {
    return static_cast<std::size_t>(std::find(res.columns.begin(), res.columns.end(), name) - res.columns.begin());
  }
};

NavRun fly_on_estimate(const std::string& name) {
  NavRun r;
  r.spec = load(name);
  EXPECT_TRUE(r.spec.nav_feedback) << name << " has no [nav] table";
  r.res = rov::sim::run_scenario(r.spec, rov::sim::ScenarioOptions{});
  EXPECT_TRUE(r.res.summary.completed) << r.res.summary.failure;
  EXPECT_EQ(r.res.rows.size(), static_cast<std::size_t>(std::llround(r.spec.duration_s / r.spec.dt_s)));
  return r;
}

// Depth step on the estimate (depth_step_nav.toml: the Bar30 model's 0.2 mbar noise, 0.1 mbar
// LSB, 18.7 ms latency, no sample in one slot in eleven). The run (README "Flown on the
// estimate"): the first controlled cycle at 0.16 s (8 cycles until the filter's z and w are
// valid), before the step |z - 2| <= 3.0 cm (the reference model starts from the first,
// noisy, velocity estimate), overshoot of 3 m 3.0 mm, 95 % of the step in 8.9 s, once at 2.98 m
// it dips to 2.966 m (a 1.5 cm bounce) and stays below 3.003 m, |z_est - z| <= 5.1 mm.
// Bounds: overshoot 1 cm (a fifth of the goal), the rest about 1.5 times the run.
TEST(ScenariosOnEstimate, DepthStepHasNoOvershootAndNoBounce) {
  const NavRun r = fly_on_estimate("depth_step_nav");
  const std::size_t it = r.col("t"), iz = r.col("z"), ize = r.col("z_est");
  ASSERT_LT(ize, r.res.columns.size());
  EXPECT_LE(r.res.summary.nav_stale_cycles, 12) << "cycles before the estimate has z and w";
  double est_err = 0.0;
  for (const auto& row : r.res.rows) {
    if (row[it] >= 0.2) est_err = std::max(est_err, std::fabs(row[ize] - row[iz]));
  }
  const DepthStepFigures f = depth_step_figures(r.res, 1.0);
  EXPECT_LT(f.hold_err, 0.045) << "held at 2 m before the step";
  EXPECT_LE(f.overshoot, 0.01) << "overshoot";
  ASSERT_GE(f.t95, 0.0);
  EXPECT_LT(f.t95, 15.0);
  ASSERT_GE(f.t98, 0.0);
  EXPECT_GE(f.after_min, 2.955) << "bounce back after reaching the depth";
  EXPECT_LE(f.after_max, 3.01);
  EXPECT_LT(est_err, 0.01) << "depth estimate against the true depth";
}

// Position hold for 120 s and more (poshold_nav.toml). The run: first controlled at 0.22 s,
// true horizontal excursion 1.36 cm, depth 8.4 cm (the 2 % heavier vehicle sinks in the first
// 4 s until W - B is learnt: 3.64 N against the true 3.63 N), horizontal estimate error 1.43 cm,
// filter std up to 0.335 m (conservative: q_xy = 0.02 m^2/s^3). Bounds about 1.5-2 times that.
TEST(ScenariosOnEstimate, PositionHoldFor120s) {
  const NavRun r = fly_on_estimate("poshold_nav");
  const std::size_t it = r.col("t"), ix = r.col("x"), iy = r.col("y"), iz = r.col("z"), ixe = r.col("x_est"),
                    iye = r.col("y_est"), istd = r.col("xy_std_m"), iv = r.col("nav_valid");
  ASSERT_LT(iv, r.res.columns.size());
  // The first DVL report comes 0.2-0.4 s in (a 189 ms latency after the first ping).
  EXPECT_LE(r.res.summary.nav_stale_cycles, 25);
  ASSERT_GE(r.res.summary.nav_first_controlled_s, 0.0);
  EXPECT_LT(r.res.summary.nav_first_controlled_s, 0.5);
  double horiz = 0.0, depth_err = 0.0, est_err = 0.0, max_std = 0.0;
  long invalid_after_start = 0;
  for (const auto& row : r.res.rows) {
    if (row[it] < 1.0) continue;
    horiz = std::max(horiz, std::hypot(row[ix], row[iy]));
    depth_err = std::max(depth_err, std::fabs(row[iz] - 2.0));
    est_err = std::max(est_err, std::hypot(row[ixe] - row[ix], row[iye] - row[iy]));
    max_std = std::max(max_std, row[istd]);
    if (row[iv] != 3.0) ++invalid_after_start;
  }
  EXPECT_EQ(invalid_after_start, 0) << "the estimate stayed valid throughout";
  EXPECT_LT(horiz, 0.03) << "true horizontal excursion from the hold point [m]";
  EXPECT_LT(depth_err, 0.12) << "true depth error [m]";
  EXPECT_LT(est_err, 0.03) << "horizontal estimate error [m]";
  EXPECT_LT(max_std, 0.5) << "the filter's horizontal std [m]";
}

// The law rov_firmware.toml ships, on the estimate in a 0.3 m/s current (poshold_nav_current.toml,
// README "In a current"): the file's [controller] is the firmware's (but dofs), and it holds.
// This is tune.py's nav check at the shipped lambda_xy 2.52 (the nav cap's choice). The run: the
// estimate valid from the first report on, horizontal RMS 4.19 cm after 30 s, largest 10.0 cm
// (the start, before b^ has learnt the current), depth within 1.4 cm, roll within 0.35 deg.
// Bounds about 1.5-2 times that. The tuning's gains (controllers/disturbance.toml) lose the
// estimate on this scenario within 90 s; so does lambda_xy 3.55 with the shipped bias.
TEST(ScenariosOnEstimate, FirmwareLawHoldsPositionInACurrent) {
  rov::fw::FirmwareConfig fw;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(std::string(ROV_SOURCE_DIR) + "/firmware/rov_firmware.toml", fw, err))
      << err;
  const NavRun r = fly_on_estimate("poshold_nav_current");
  const auto& a = fw.controller;
  const auto& b = r.spec.controller;
  EXPECT_EQ(a.law, rov::config::Law::kDisturbance);
  EXPECT_EQ(a.law, b.law);
  EXPECT_EQ(a.omega0, b.omega0);
  EXPECT_EQ(a.lambda, b.lambda);
  EXPECT_EQ(a.reference_speed_max_m_s, b.reference_speed_max_m_s);
  EXPECT_EQ(a.reference_rate_max_deg_s, b.reference_rate_max_deg_s);
  EXPECT_EQ(a.integral_force_max_n, b.integral_force_max_n);
  EXPECT_EQ(a.gamma_inv, b.gamma_inv);
  EXPECT_EQ(a.bias_gamma_inv, b.bias_gamma_inv);
  EXPECT_EQ(a.sigma_1_s, b.sigma_1_s);
  EXPECT_EQ(a.gate_s_max, b.gate_s_max);
  EXPECT_EQ(a.rmd, b.rmd);
  EXPECT_EQ(a.bias_force_max_n, b.bias_force_max_n);
  const std::size_t it = r.col("t"), ix = r.col("x"), iy = r.col("y"), iz = r.col("z"), iphi = r.col("phi"),
                    iv = r.col("nav_valid");
  ASSERT_LT(iv, r.res.columns.size());
  double sum2 = 0.0, worst = 0.0, depth_err = 0.0, roll = 0.0;
  long n = 0, invalid = 0;
  for (const auto& row : r.res.rows) {
    if (row[it] < 1.0) continue;
    const double h = std::hypot(row[ix], row[iy]);
    worst = std::max(worst, h);
    depth_err = std::max(depth_err, std::fabs(row[iz] - 2.0));
    roll = std::max(roll, std::fabs(row[iphi]));
    if (row[iv] != 3.0) ++invalid;
    if (row[it] >= 30.0) {
      sum2 += h * h;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  const double rms = std::sqrt(sum2 / static_cast<double>(n));
  std::printf(
      "MEASURED poshold_nav_current: horizontal RMS %.4f m after 30 s, largest %.4f m, depth error %.4f m, "
      "roll %.2f deg\n",
      rms, worst, depth_err, roll * 180.0 / M_PI);
  EXPECT_EQ(invalid, 0) << "the estimate stayed valid throughout";
  EXPECT_LT(rms, 0.07);
  EXPECT_LT(worst, 0.2);
  EXPECT_LT(depth_err, 0.03);
  EXPECT_LT(roll, 0.7 * M_PI / 180.0);
}

// The lawn-mower on the estimate (lawnmower_nav.toml: the DVL with a 1 % scale error).
// The run: the estimate error follows the accelerations (-8 cm on the first leg's start,
// +14 cm at the end of a 5 m leg: the report is 0.189 s old, 0.72 m/s * 0.189 s = 0.14 m) and
// stays within 1 % of the distance flown + 0.141 m; |z_est - z| <= 4.3 mm. Bound: 1 % of the
// distance + 0.2 m (the latency term plus the noise's random walk, 1 mm/s over 200 s of
// 0.18 s reports: 6 mm). True tracking (rms / max): x 0.259 / 1.03 m, y 0.135 / 0.386 m,
// z 0.010 / 0.047 m, roll 0.03 / 0.17, pitch 0.82 / 3.45, yaw 2.53 / 15.1 deg (on the true
// state: x 0.164 / 0.88, y 0.062 / 0.20, z 0.0015 / 0.011 m, yaw 1.63 / 10.1 deg).
TEST(ScenariosOnEstimate, LawnmowerWithDepthAndDvl) {
  const NavRun r = fly_on_estimate("lawnmower_nav");
  EXPECT_LE(r.res.summary.nav_stale_cycles, 25);
  const std::size_t it = r.col("t"), ix = r.col("x"), iy = r.col("y"), iz = r.col("z"), ixe = r.col("x_est"),
                    iye = r.col("y_est"), ize = r.col("z_est");
  ASSERT_LT(ize, r.res.columns.size());
  double path = 0.0, px = 0.0, py = 0.0, worst_ratio_excess = -1e9, est_z = 0.0;
  bool first = true;
  for (const auto& row : r.res.rows) {
    if (!first) path += std::hypot(row[ix] - px, row[iy] - py);
    first = false;
    px = row[ix];
    py = row[iy];
    if (row[it] < 1.0) continue;
    // The dead-reckoning error is at most the scale error times the distance flown plus the
    // noise's random walk: |e| <= 0.01 path + 0.2.
    const double e = std::hypot(row[ixe] - row[ix], row[iye] - row[iy]);
    worst_ratio_excess = std::max(worst_ratio_excess, e - 0.01 * path);
    est_z = std::max(est_z, std::fabs(row[ize] - row[iz]));
  }
  EXPECT_GT(path, 20.0) << "the pattern was flown";
  EXPECT_LT(worst_ratio_excess, 0.2) << "horizontal estimate error beyond 1 % of the distance flown [m]";
  EXPECT_LT(est_z, 0.01) << "depth estimate error [m]";
  const auto& sm = r.res.summary;
  for (std::size_t i = 0; i < 6; ++i) {
    const double k = i >= 3 ? 1.0 / kDeg : 1.0;
    EXPECT_LT(sm.rms_error[i] * k, kLawnmowerNav.rms[i]) << "DOF " << i;
    EXPECT_LT(sm.max_error[i] * k, kLawnmowerNav.max[i]) << "DOF " << i;
  }
}

TEST(Scenarios, RmaActsWhenTheThrustersSaturate) {
  // The lawn-mower with faster reference models saturates the thrusters; RMA then lowers
  // f_a and the allocation desaturates less often than without it.
  auto spec = load("lawnmower");
  for (int i = 0; i < 3; ++i) spec.controller.omega0[static_cast<std::size_t>(i)] = 1.0;
  rov::sim::ScenarioOptions with, without;
  with.rma = true;
  without.rma = false;
  const auto a = rov::sim::run_scenario(spec, with);
  const auto b = rov::sim::run_scenario(spec, without);
  ASSERT_TRUE(a.summary.completed) << a.summary.failure;
  ASSERT_TRUE(b.summary.completed) << b.summary.failure;
  EXPECT_GT(b.summary.saturated_share, 0.01);
  EXPECT_LT(a.summary.saturated_share, b.summary.saturated_share);
  double min_fa = 1.0;
  const auto col = static_cast<std::size_t>(std::find(a.columns.begin(), a.columns.end(), "f_a_X") - a.columns.begin());
  ASSERT_LT(col, a.columns.size());
  for (const auto& row : a.rows) min_fa = std::min(min_fa, row[col]);
  EXPECT_LT(min_fa, 0.9);
}

// With only yaw enabled and B = I the 6-DOF code is the paper's Case I, number for number.
TEST(SixDofReducesToYaw, SameNumbersAsCaseI) {
  using Model = rov::core::FossenRegressorModel<double>;
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  const rov::sim::PaperSettings ps;
  const auto case1 = rov::sim::run_paper_case(rov::sim::paper_cases()[0], ps);

  Alloc alloc;
  Alloc::ConfigMatrix b = Alloc::ConfigMatrix::Zero();
  b.leftCols<6>().setIdentity();
  ASSERT_EQ(alloc.configure(b, 6, Alloc::Thrusts::Constant(-1e9), Alloc::Thrusts::Constant(1e9), Alloc::Thrusts::Ones(),
                            0x3F),
            rov::core::AllocationError::kOk);
  C::Config cfg;
  cfg.controlled_mask = 1U << 5;
  cfg.omega0_rad_s.setConstant(ps.omega0_rad_s);
  cfg.zeta.setConstant(ps.zeta);
  cfg.lambda_rad_s.setConstant(ps.lambda_rad_s);
  cfg.gamma_inv.setZero();
  cfg.gamma_inv(Model::kMass + 5) = ps.gamma_inv_m;
  cfg.gamma_inv(Model::kLinearDamping + 5) = ps.gamma_inv_d;
  cfg.theta0.setZero();
  cfg.theta0(Model::kMass + 5) = ps.m_hat0;
  cfg.theta0(Model::kLinearDamping + 5) = ps.d_hat0;
  C ctrl(Model{}, rov::core::AllocationSaturation<double, 8>(&alloc));
  ASSERT_EQ(ctrl.configure(cfg), rov::core::ConfigError::kOk);
  rov::sim::YawPlant plant({ps.m_kg_m2, ps.d_kg_m2_s, {}});
  ASSERT_EQ(case1.rows.size(), 30000U);
  for (std::size_t k = 0; k < case1.rows.size(); ++k) {
    C::Measurement m;
    m.x(5) = plant.state().psi_rad;
    m.qdot(5) = plant.state().r_rad_s;
    C::Reference r;
    r.r(5) = rov::sim::square_wave(ps, static_cast<double>(k) * ps.dt_s);
    const double m_hat = ctrl.theta_hat()(Model::kMass + 5);
    const auto cmd = ctrl.step(m, r, ps.dt_s);
    ASSERT_TRUE(cmd.valid);
    Alloc::Thrusts f;
    alloc.allocate(cmd.tau, f);
    const auto& row = case1.rows[k];
    ASSERT_NEAR(f(5), row.tau_c, 1e-9 * (1.0 + std::fabs(row.tau_c))) << "step " << k;
    ASSERT_NEAR(m_hat, row.m_hat, 1e-9 * row.m_hat) << "step " << k;
    for (int i = 0; i < 5; ++i) ASSERT_EQ(f(i), 0.0);
    plant.advance(f(5), ps.dt_s, ps.substeps);
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new rov::test::FpeTrapEnvironment);
  return RUN_ALL_TESTS();
}

namespace {

std::size_t column(const rov::sim::ScenarioResult& r, const std::string& name) {
  const auto it = std::find(r.columns.begin(), r.columns.end(), name);
  EXPECT_NE(it, r.columns.end()) << name;
  return static_cast<std::size_t>(it - r.columns.begin());
}

double column_mean(const rov::sim::ScenarioResult& r, const std::string& name, double from_s) {
  const std::size_t c = column(r, name);
  double sum = 0.0;
  long n = 0;
  for (const auto& row : r.rows) {
    if (row[0] < from_s) continue;
    sum += row[c];
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

// The 0.3 m/s eastward current of station_keeping_current.toml reaches the plant through the
// scenario: the vehicle, holding (0, 0) with the paper's law (no integral action in x, y), sits
// downstream; without the current it holds the point. Deterministic from the seeds.
TEST(ScenariosInTheSea, TheCurrentPushesTheVehicleDownstream) {
  auto spec = load("station_keeping_current");
  spec.duration_s = 120.0;
  const auto a = rov::sim::run_scenario(spec, {});
  ASSERT_TRUE(a.summary.completed) << a.summary.failure;
  const double vc_e = column_mean(a, "vc_e", 0.0);
  EXPECT_GT(vc_e, 0.2);
  EXPECT_LT(vc_e, 0.4);
  EXPECT_NEAR(column_mean(a, "vc_n", 0.0), 0.0, 0.1);
  const double y_mean = column_mean(a, "y", 60.0);
  EXPECT_GT(y_mean, 0.5) << "pushed east by the current";
  EXPECT_LT(y_mean, 6.0);

  const auto again = rov::sim::run_scenario(spec, {});
  ASSERT_EQ(again.rows.size(), a.rows.size());
  EXPECT_EQ(again.rows.back(), a.rows.back()) << "same seeds, same run";
  auto other = spec;
  other.environment_seed = 2;
  const auto b = rov::sim::run_scenario(other, {});
  EXPECT_NE(b.rows.back(), a.rows.back()) << "another seed, another current";

  auto calm = spec;
  calm.current = {};
  const auto c = rov::sim::run_scenario(calm, {});
  ASSERT_TRUE(c.summary.completed) << c.summary.failure;
  EXPECT_LT(std::fabs(column_mean(c, "y", 60.0)), 0.05);
  EXPECT_EQ(std::find(c.columns.begin(), c.columns.end(), "vc_e"), c.columns.end()) << "no current, no columns";
}

// MRU noise reaches the controller (the estimates move differently) but not the plant's truth
// columns directly; the noise-free twin keeps roll within a hundredth of a degree.
TEST(ScenariosInTheSea, MruNoiseReachesTheController) {
  auto spec = load("station_keeping_current");
  spec.duration_s = 60.0;
  spec.current = {};
  spec.thruster_spread = {};
  auto quiet = spec;
  quiet.motion_noise = {};
  const auto noisy = rov::sim::run_scenario(spec, {});
  const auto clean = rov::sim::run_scenario(quiet, {});
  ASSERT_TRUE(noisy.summary.completed) << noisy.summary.failure;
  ASSERT_TRUE(clean.summary.completed) << clean.summary.failure;
  EXPECT_LT(clean.summary.rms_error[3] / kDeg, 0.01);
  EXPECT_GT(noisy.summary.rms_error[3] / kDeg, clean.summary.rms_error[3] / kDeg);
  EXPECT_NE(noisy.theta_final, clean.theta_final);
}

// [sensors.esc] in the sea: healthy thrusters are never judged not following; a thruster stuck
// at 20 N from 30 s is judged after the follow window (0.5 s net) and left out of the
// allocation (esc_failed column, summary), and the run without the check keeps commanding it.
TEST(ScenariosInTheSea, AStuckEscIsFoundByTheFollowCheckAndLeftOut) {
  auto spec = load("station_keeping_current");
  spec.duration_s = 45.0;
  ASSERT_TRUE(spec.esc.enabled) << "the shipped scenario has [sensors.esc]";
  const auto healthy = rov::sim::run_scenario(spec, {});
  ASSERT_TRUE(healthy.summary.completed) << healthy.summary.failure;
  EXPECT_EQ(healthy.summary.esc_false_trips, 0);
  EXPECT_EQ(healthy.summary.esc_failed, 0U);
  EXPECT_LT(healthy.summary.esc_max_healthy_score_s, 0.25) << "half the window at most";
  EXPECT_DOUBLE_EQ(healthy.summary.esc_detect_s, -1.0);

  auto stuck = spec;
  rov::sim::EscStuckFault f;
  f.thruster = 2;  // T3, horizontal
  f.t_s = 30.0;
  f.thrust_n = 20.0;
  stuck.esc.stuck.push_back(f);
  const auto s = rov::sim::run_scenario(stuck, {});
  EXPECT_EQ(s.summary.esc_false_trips, 0);
  EXPECT_EQ(s.summary.esc_failed, 1U << 2);
  EXPECT_GE(s.summary.esc_detect_s, 0.5 - 1e-9) << "not before the window";
  EXPECT_LE(s.summary.esc_detect_s, 2.0);
  const std::size_t col = column(s, "esc_failed");
  const std::size_t f3 = column(s, "f_c_3");
  for (const auto& row : s.rows) {
    if (row[0] < 30.0) {
      EXPECT_EQ(row[col], 0.0) << "t = " << row[0];
    }
    if (row[0] > 30.0 + s.summary.esc_detect_s + 0.05) {
      EXPECT_EQ(row[col], 4.0) << "t = " << row[0];
      EXPECT_EQ(row[f3], 0.0) << "the failed thruster is commanded nothing, t = " << row[0];
    }
  }
  auto blind = stuck;
  blind.esc.follow.enabled = false;
  const auto b = rov::sim::run_scenario(blind, {});
  EXPECT_EQ(b.summary.esc_failed, 0U);
  EXPECT_DOUBLE_EQ(b.summary.esc_detect_s, -1.0);
  EXPECT_NE(b.rows.back()[f3], 0.0) << "without the check the allocation still counts on it";
}
