// tests/hil/hil_pilot.toml flown by `rov_sim scenario` (run_scenario): the [[pilot]] rows reach
// rov_firmware's own application (scenario.hpp, "Pilot flights"), so this is what the HIL flight
// (tests/hil/hil_pilot.py) must show without the interfaces: yaw stick -> the heading turns at
// the commanded rate, released it stops and is held, forward stick moves the vehicle along its
// heading (STABILIZE and MANUAL), MANUAL leaves the estimates alone, and the pilot-input
// failsafe disarms FS_PILOT_TIMEOUT after the last MANUAL_CONTROL.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fpe_trap.hpp"
#include "operator_port.hpp"
#include "scenario.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Flight {
  rov::sim::ScenarioSpec spec;
  rov::sim::ScenarioResult res;
  [[nodiscard]] std::size_t col(const std::string& name) const {
    const auto it = std::find(res.columns.begin(), res.columns.end(), name);
    EXPECT_NE(it, res.columns.end()) << name;
    return static_cast<std::size_t>(it - res.columns.begin());
  }
  /// Value of column `name` at the first row at or after t [s].
  [[nodiscard]] double at(const std::string& name, double t) const {
    const std::size_t c = col(name);
    for (const auto& r : res.rows) {
      if (r[0] >= t - 1e-9) return r[c];
    }
    return std::nan("");
  }
};

const Flight& flight() {
  static const Flight f = [] {
    Flight out;
    std::string err;
    EXPECT_TRUE(rov::sim::load_scenario(std::string(ROV_HIL_DIR) + "/hil_pilot.toml", out.spec, err)) << err;
    out.res = rov::sim::run_scenario(out.spec, rov::sim::ScenarioOptions{});
    return out;
  }();
  return f;
}

// The file's timeline (the checks below use these times; a changed file fails here first).
constexpr double kYawOn = 1.0, kYawOff = 5.0, kFwdOn = 11.0, kManual = 14.5, kManualFwd = 15.5, kStop = 19.5;

TEST(PilotScenario, FlownByTheFirmwaresApplication) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  const auto& rows = f.spec.pilot.rows;
  ASSERT_EQ(rows.size(), 7U);
  EXPECT_EQ(rows[1].t_s, kYawOn);
  EXPECT_EQ(rows[1].r, 800);
  EXPECT_EQ(rows[2].t_s, kYawOff);
  EXPECT_EQ(rows[3].t_s, kFwdOn);
  EXPECT_EQ(rows[3].x, 600);
  EXPECT_EQ(rows[4].t_s, kManual);
  EXPECT_EQ(rows[4].mode_name, "MANUAL");
  EXPECT_EQ(rows[5].t_s, kManualFwd);
  EXPECT_EQ(rows[6].t_s, kStop);
  EXPECT_TRUE(rows[6].stop_sticks);
  // Modes as the pilot asked (ArduSub numbers: STABILIZE 0, MANUAL 19), armed from 0.
  EXPECT_EQ(f.at("mode", 0.5), 0.0);
  EXPECT_EQ(f.at("mode", kManual + 0.1), 19.0);
  EXPECT_EQ(f.at("armed", 0.0), 1.0);
  EXPECT_EQ(f.at("pilot_r", 3.0), 800.0);
}

TEST(PilotScenario, YawStickTurnsTheHeadingAtTheCommandedRate) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  const rov::fw::OperatorParams p;  // rov_firmware's defaults: JS_GAIN_DEFAULT 0.5, PILOT_YAW_RATE 45 deg/s
  const double rate = 0.8 * p.pilot_gain * p.max_yaw_rate_deg_s;
  ASSERT_NEAR(rate, 18.0, 1e-12);
  const double h0 = f.at("psi", kYawOn) / kDeg, h1 = f.at("psi", kYawOff) / kDeg;
  EXPECT_LT(std::fabs(f.at("psi", kYawOn - 0.02) / kDeg), 0.05) << "heading held at 0 before the stick";
  // Over the 4 s pull the critically damped reference model (yaw omega0 1 rad/s) moves by
  // rate (T - T e^{-omega0 T}) = 0.98 x rate x T: a mean rate of 17.7 deg/s (17.6 with the
  // stick reaching the application at 1.02 s). Within 5 % of the commanded rate.
  const double mean = (h1 - h0) / (kYawOff - kYawOn);
  EXPECT_NEAR(mean, rate, 0.05 * rate) << "mean heading rate over the pull [deg/s]";
  // The rate itself: the model peaks at 1.14 x the commanded rate 2 / omega0 after the stick
  // (pilot_modes.hpp, "Rate sticks"); over each 0.5 s of the last 2 s of the pull it stays
  // within 18 deg/s -5 % / +15 %.
  for (double t = kYawOff - 2.0; t < kYawOff - 0.25; t += 0.5) {
    const double r = (f.at("psi", t + 0.5) - f.at("psi", t)) / kDeg / 0.5;
    EXPECT_GE(r, 0.95 * rate) << "t = " << t;
    EXPECT_LE(r, 1.15 * rate) << "t = " << t;
  }
  std::printf(
      "MEASURED pilot scenario: heading %.2f -> %.2f deg over %.0f-%.0f s, mean rate %.2f deg/s (commanded %.1f)\n", h0,
      h1, kYawOn, kYawOff, mean, rate);
}

TEST(PilotScenario, ReleasedStickStopsTheTurnAndHoldsTheHeading) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  const double rate = 18.0, omega0 = f.spec.controller.omega0[5];
  const double h_rel = f.at("psi", kYawOff) / kDeg, h_set = f.at("psi", 10.0) / kDeg;
  // At the release the firmware puts the reference where the model comes to rest,
  // psi_d + psi_d'/omega0: rate / omega0 = 18 deg further at most (+1 deg).
  EXPECT_GT(h_set - h_rel, 0.5 * rate / omega0);
  EXPECT_LE(h_set - h_rel, rate / omega0 + 1.0);
  // Held: from 10 s to the MANUAL switch (forward stick included) within 0.5 deg of 10 s's.
  double off = 0.0;
  const std::size_t c = f.col("psi");
  for (const auto& r : f.res.rows) {
    if (r[0] >= 10.0 && r[0] <= kManual) off = std::max(off, std::fabs(r[c] / kDeg - h_set));
  }
  EXPECT_LE(off, 0.5) << "heading held after the release [deg]";
  std::printf("MEASURED pilot scenario: %.2f deg after the release, held within %.3f deg over 10-%.1f s\n",
              h_set - h_rel, off, kManual);
}

void expect_forward(const Flight& f, double t0, double t1, const char* what) {
  const double h = f.at("psi", t0);
  const double dx = f.at("x", t1) - f.at("x", t0), dy = f.at("y", t1) - f.at("y", t0);
  const double fwd = dx * std::cos(h) + dy * std::sin(h), side = -dx * std::sin(h) + dy * std::cos(h);
  // 0.6 stick x gain 0.5 of the deliverable surge force: about 0.45 m/s after the first second.
  EXPECT_GE(fwd, 1.0) << what << ": forward along the heading [m]";
  EXPECT_LE(std::fabs(side), 0.1 * fwd) << what << ": sideways [m]";
  std::printf("MEASURED pilot scenario %s: %.2f m forward, %+.3f m sideways over %.1f-%.1f s\n", what, fwd, side, t0,
              t1);
}

TEST(PilotScenario, ForwardStickMovesTheVehicleAlongItsHeading) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  // The heading is about 89 deg here: forward is mostly east (y), so a stick that pushed along
  // the earth's x instead of the body's would fail the sideways bound.
  ASSERT_GT(f.at("psi", kFwdOn) / kDeg, 45.0);
  expect_forward(f, kFwdOn, kManual, "STABILIZE");
  expect_forward(f, kManualFwd, kStop, "MANUAL");
}

TEST(PilotScenario, ManualLeavesTheEstimatesUnchanged) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  const std::size_t first = f.col("th_M11"), last = f.col("th_BGz");
  double stab = 0.0, manual = 0.0;
  const auto& rows = f.res.rows;
  const std::vector<double>* at_yaw = nullptr;
  const std::vector<double>* at_manual = nullptr;
  for (const auto& r : rows) {
    if (at_yaw == nullptr && r[0] >= kYawOn) at_yaw = &r;
    if (at_manual == nullptr && r[0] >= kManual + 0.1) at_manual = &r;
  }
  ASSERT_NE(at_yaw, nullptr);
  ASSERT_NE(at_manual, nullptr);
  for (const auto& r : rows) {
    for (std::size_t j = first; j <= last; ++j) {
      if (r[0] >= kYawOn && r[0] <= kManual) stab = std::max(stab, std::fabs(r[j] - (*at_yaw)[j]));
      if (r[0] >= kManual + 0.1) manual = std::max(manual, std::fabs(r[j] - (*at_manual)[j]));
    }
  }
  EXPECT_GT(stab, 1e-5) << "the estimates adapt in STABILIZE (else the MANUAL check below says nothing)";
  EXPECT_EQ(manual, 0.0) << "no estimate moves in MANUAL";
  std::printf("MEASURED pilot scenario: largest estimate change in STABILIZE %.3g, in MANUAL %.3g\n", stab, manual);
}

TEST(PilotScenario, PilotInputLossDisarmsAfterTheTimeout) {
  const Flight& f = flight();
  ASSERT_TRUE(f.res.summary.completed) << f.res.summary.failure;
  // The last MANUAL_CONTROL goes at the last 40 ms tick before the stop row (19.48 s) and reaches
  // the application at the next cycle (19.50 s); FS_PILOT_TIMEOUT 3 s later it disarms: 3 s +
  // the one period of the modelled link after the last send, never sooner.
  const double t_last = std::ceil(kStop / 0.04 - 1e-9) * 0.04 - 0.04;
  const double d = f.res.summary.pilot_disarm_s - t_last;
  EXPECT_GE(d, 3.0 - 1e-9);
  EXPECT_LE(d, 3.0 + f.spec.dt_s + 1e-9);
  EXPECT_EQ(f.at("armed", f.res.summary.pilot_disarm_s - f.spec.dt_s), 1.0);
  // Zero thrust commanded from the disarm on.
  const double t_dis = f.res.summary.pilot_disarm_s;
  for (std::size_t j = 1; j <= f.spec.vehicle.thrusters.size(); ++j) {
    EXPECT_EQ(f.at("f_c_" + std::to_string(j), t_dis), 0.0) << "thruster " << j;
    EXPECT_NE(f.at("f_c_" + std::to_string(j), t_dis - f.spec.dt_s), 0.0) << "thruster " << j;
  }
  std::printf("MEASURED pilot scenario: disarmed at %.2f s, %.3f s after the last MANUAL_CONTROL (%.2f s)\n", t_dis, d,
              t_last);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new rov::test::FpeTrapEnvironment);
  return RUN_ALL_TESTS();
}
