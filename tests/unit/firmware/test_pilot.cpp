// Pilot modes, buttons and link failsafes as pure policy (firmware/src/pilot_modes.*,
// link_failsafe.*), and the per-DOF deliverable wrench of the allocation they scale by.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "app_fakes.hpp"
#include "link_failsafe.hpp"
#include "pilot_modes.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/config/vehicle.hpp"

namespace {

using rov::fw::FailsafeAction;
using rov::fw::FlightMode;
using rov::fw::LinkFailsafe;
using rov::fw::OperatorParams;
using rov::fw::PilotModes;
using Vec6 = PilotModes::Vec6;
constexpr std::int64_t kS = 1'000'000'000;
constexpr double kPi = 3.14159265358979323846;

TEST(PilotSticks, NormalizedAsQGroundControlSendsThem) {
  rov::fw::PilotSticks s;
  auto in = rov::fw::normalize_sticks(s);
  EXPECT_EQ(in.surge, 0.0);
  EXPECT_EQ(in.heave_up, 0.0) << "z = 500 is neutral";
  s.x = 1000;
  s.y = -500;
  s.z = 1000;
  s.r = -1000;
  in = rov::fw::normalize_sticks(s);
  EXPECT_EQ(in.surge, 1.0);
  EXPECT_EQ(in.sway, -0.5);
  EXPECT_EQ(in.heave_up, 1.0);
  EXPECT_EQ(in.yaw, -1.0);
  s.x = 32767;  // out of range: saturates
  s.z = -32768;
  in = rov::fw::normalize_sticks(s);
  EXPECT_EQ(in.surge, 1.0);
  EXPECT_EQ(in.heave_up, -1.0);
}

TEST(Buttons, ArduSubDefaultsOnPressEdgesOnly) {
  rov::fw::ButtonDecoder d;
  auto e = d.update(1U << 6);
  EXPECT_TRUE(e.arm);
  EXPECT_FALSE(e.disarm);
  e = d.update(1U << 6);  // held: no new event
  EXPECT_FALSE(e.any());
  e = d.update(0);
  EXPECT_FALSE(e.any());
  e = d.update((1U << 4) | (1U << 1) | (1U << 3) | (1U << 2));
  EXPECT_TRUE(e.disarm);
  EXPECT_TRUE(e.manual);
  EXPECT_TRUE(e.stabilize);
  EXPECT_TRUE(e.depth_hold);
  d.reset();
  e = d.update(1U << 11);
  EXPECT_TRUE(e.gain_up);
  e = d.update((1U << 5) | (1U << 12));  // shift + 12 is a trim, not gain down
  EXPECT_FALSE(e.gain_down);
}

TEST(Buttons, GainStepsByQuarterOfTheRangeAndClamps) {
  OperatorParams p;  // 0.25..1.0, 4 steps, 0.5
  EXPECT_DOUBLE_EQ(rov::fw::step_gain(p, true), 0.6875);
  p.pilot_gain = 1.0;
  EXPECT_DOUBLE_EQ(rov::fw::step_gain(p, true), 1.0);
  p.pilot_gain = 0.3;
  EXPECT_DOUBLE_EQ(rov::fw::step_gain(p, false), 0.25);
}

TEST(PilotModes, DepthAndPositionModesNeedTheirSources) {
  rov::fw::NavAvailability nav;
  nav.depth = true;
  EXPECT_TRUE(PilotModes::can_enter(FlightMode::kAltHold, nav).ok());
  const auto ph = PilotModes::can_enter(FlightMode::kPosHold, nav);
  EXPECT_EQ(ph.result, rov::fw::OpResult::kDenied);
  EXPECT_STREQ(ph.why, "POSHOLD needs a valid position");
  nav.position = true;
  EXPECT_TRUE(PilotModes::can_enter(FlightMode::kPosHold, nav).ok());
  nav.depth = false;
  EXPECT_STREQ(PilotModes::can_enter(FlightMode::kPosHold, nav).why, "POSHOLD needs a valid depth");
  // Fallbacks: position lost -> ALT_HOLD; depth lost -> STABILIZE (never a mode without attitude).
  rov::fw::NavAvailability all{true, true}, depth_only{true, false}, none{};
  EXPECT_EQ(PilotModes::fallback(FlightMode::kPosHold, all), FlightMode::kPosHold);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kPosHold, depth_only), FlightMode::kAltHold);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kPosHold, none), FlightMode::kStabilize);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kAltHold, none), FlightMode::kStabilize);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kAltHold, depth_only), FlightMode::kAltHold);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kManual, none), FlightMode::kManual);
  EXPECT_EQ(PilotModes::fallback(FlightMode::kStabilize, none), FlightMode::kStabilize);
}

TEST(PilotModes, AltHoldIntegratesTheClimbStickAndHoldsDepthWhenReleased) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta(2) = 3.0;  // 3 m deep
  eta(5) = 0.5;
  m.enter(FlightMode::kAltHold, eta);
  EXPECT_DOUBLE_EQ(m.reference()(2), 3.0) << "bumpless";
  OperatorParams p;
  p.pilot_gain = 1.0;
  p.pilot_speed_up_m_s = 0.4;
  p.pilot_speed_dn_m_s = 0.2;
  rov::fw::StickInput in;
  in.heave_up = 0.5;  // ascend at 0.2 m/s
  in.surge = 1.0;
  const Vec6 deliv = Vec6::Constant(50.0);
  for (int k = 0; k < 50; ++k) {  // 1 s, the vehicle follows
    const auto out = m.update(in, eta, deliv, p, 0.02);
    EXPECT_TRUE(out.closed_loop);
    EXPECT_EQ(out.dofs, PilotModes::kDepthDofs);
    EXPECT_DOUBLE_EQ(out.feedforward(2), 0.0) << "heave is closed loop";
    EXPECT_DOUBLE_EQ(out.feedforward(0), 50.0) << "surge stays open loop";
    eta(2) = out.r(2);
  }
  EXPECT_NEAR(m.reference()(2), 3.0 - 0.2, 1e-12) << "up = shallower";
  in.heave_up = -1.0;  // descend at PILOT_SPEED_DN
  for (int k = 0; k < 50; ++k) eta(2) = m.update(in, eta, deliv, p, 0.02).r(2);
  EXPECT_NEAR(m.reference()(2), 3.0 - 0.2 + 0.2, 1e-12);
  p.pilot_speed_dn_m_s = 0.0;  // 0: as PILOT_SPEED_UP
  for (int k = 0; k < 50; ++k) eta(2) = m.update(in, eta, deliv, p, 0.02).r(2);
  EXPECT_NEAR(m.reference()(2), 3.0 + 0.4, 1e-12);
  // Released with the controller's depth model at (3.5 m, 0.1 m/s), omega_0 0.5: the hold is
  // where that model comes to rest, 3.5 + 0.1 / 0.5.
  PilotModes::ReferenceState rs;
  rs.valid = PilotModes::kDepthDofs;
  rs.x_d(2) = 3.5;
  rs.xdot_d(2) = 0.1;
  rs.omega0(2) = 0.5;
  in.heave_up = 0.0;
  const auto out = m.update(in, eta, deliv, p, 0.02, rs);
  EXPECT_DOUBLE_EQ(out.r(2), 3.7);
  for (int k = 0; k < 100; ++k) m.update(in, eta, deliv, p, 0.02, rs);
  EXPECT_DOUBLE_EQ(m.reference()(2), 3.7) << "held";
  m.set_depth(10.0);
  EXPECT_DOUBLE_EQ(m.update(in, eta, deliv, p, 0.02, rs).r(2), 10.0) << "a set depth is not pulled back";
}

// The climb stick through the controller's reference model (34) (omega_0 0.4 rad/s, zeta 1,
// integrated here at 1 ms): x_d moves at the commanded rate as the closed form of a critically
// damped model driven by the lead-compensated ramp says, x_d' = v (1 - e^{-w t} (1 - w t));
// without the lead it would be v (1 - e^{-w t} (1 + w t)), 34 % of v after 3 s.
TEST(PilotModes, ClimbStickDrivesTheReferenceModelAtTheCommandedRate) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta(2) = 3.0;
  m.enter(FlightMode::kAltHold, eta);
  OperatorParams p;
  p.pilot_gain = 0.5;
  p.pilot_speed_up_m_s = 0.5;  // down at 0.25 m/s at full stick
  rov::fw::StickInput in;
  in.heave_up = -1.0;
  const double w = 0.4, v = 0.25;
  PilotModes::ReferenceState rs;
  rs.valid = PilotModes::kDepthDofs;
  rs.omega0(2) = w;
  rs.x_d(2) = 3.0;
  double worst = 0.0;
  for (int k = 1; k <= 150; ++k) {  // 3 s of 20 ms cycles
    const auto out = m.update(in, eta, Vec6::Zero(), p, 0.02, rs);
    EXPECT_NEAR(out.r(2) - m.reference()(2), 2.0 / w * v, 1e-12) << "the lead 2 zeta / omega_0 x rate";
    for (int j = 0; j < 20; ++j) {
      const double acc = w * w * (out.r(2) - rs.x_d(2)) - 2.0 * w * rs.xdot_d(2);
      rs.xdot_d(2) += acc * 1e-3;
      rs.x_d(2) += rs.xdot_d(2) * 1e-3;
    }
    eta(2) = rs.x_d(2);  // the vehicle follows x_d
    const double t = 0.02 * k;
    worst = std::max(worst, std::fabs(rs.xdot_d(2) - v * (1.0 - std::exp(-w * t) * (1.0 - w * t))));
  }
  EXPECT_LT(worst, 0.01 * v) << "x_d' against the closed form";
  EXPECT_GT(rs.xdot_d(2), 0.99 * v) << "the commanded rate after 3 s";
  // Released: no lead, the reference stops where the model comes to rest.
  in.heave_up = 0.0;
  const auto out = m.update(in, eta, Vec6::Zero(), p, 0.02, rs);
  EXPECT_DOUBLE_EQ(out.r(2), rs.x_d(2) + rs.xdot_d(2) / w);
  EXPECT_DOUBLE_EQ(out.r(2), m.reference()(2));
  // No lead without the model's state (DOF not controlled yet) or on a DOF without a stick.
  in.heave_up = -1.0;
  const auto out2 = m.update(in, eta, Vec6::Zero(), p, 0.02);
  EXPECT_DOUBLE_EQ(out2.r(2), m.reference()(2));
  EXPECT_DOUBLE_EQ(out2.r(0), eta(0));
}

TEST(PilotModes, ClimbStickCannotLeadAStuckVehicleByMoreThanOneMetre) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta(2) = 2.0;
  m.enter(FlightMode::kAltHold, eta);
  OperatorParams p;
  p.pilot_gain = 1.0;
  rov::fw::StickInput in;
  in.heave_up = -1.0;  // down, the vehicle sits on the bottom at 2 m
  for (int k = 0; k < 500; ++k) m.update(in, eta, Vec6::Zero(), p, 0.02);
  EXPECT_NEAR(m.reference()(2), 2.0 + PilotModes::kMaxDepthLeadM, 1e-12);
}

TEST(PilotModes, PosHoldTurnsBodyVelocitySticksIntoAnEarthFramePositionReference) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta << 10.0, -5.0, 4.0, 0.0, 0.0, kPi / 2.0;  // heading east
  m.enter(FlightMode::kPosHold, eta);
  OperatorParams p;
  p.pilot_gain = 0.5;
  p.pilot_speed_m_s = 0.8;  // 0.4 m/s at gain 0.5
  rov::fw::StickInput in;
  in.surge = 1.0;
  const Vec6 deliv = Vec6::Constant(50.0);
  for (int k = 0; k < 100; ++k) {  // 2 s, the vehicle holds still (lead limit 2 m not reached)
    const auto out = m.update(in, eta, deliv, p, 0.02);
    EXPECT_EQ(out.dofs, PilotModes::kPositionDofs);
    EXPECT_DOUBLE_EQ(out.feedforward(0), 0.0);
    EXPECT_DOUBLE_EQ(out.feedforward(1), 0.0);
  }
  EXPECT_NEAR(m.reference()(0), 10.0, 1e-12) << "forward while heading east moves east, not north";
  EXPECT_NEAR(m.reference()(1), -5.0 + 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(m.reference()(2), 4.0) << "depth held";
  in.surge = 0.0;
  in.sway = -1.0;  // left while heading east = north
  for (int k = 0; k < 50; ++k) m.update(in, eta, deliv, p, 0.02);
  EXPECT_NEAR(m.reference()(0), 10.0 + 0.4, 1e-12);
  in.sway = 0.0;
  const Vec6 held = m.reference();
  for (int k = 0; k < 50; ++k) m.update(in, eta, deliv, p, 0.02);
  EXPECT_DOUBLE_EQ(m.reference()(0), held(0));
  EXPECT_DOUBLE_EQ(m.reference()(1), held(1));
  // hold(): everything at the pose.
  m.hold(eta);
  EXPECT_DOUBLE_EQ(m.reference()(0), 10.0);
  EXPECT_DOUBLE_EQ(m.reference()(1), -5.0);
  // Out of POSHOLD the horizontal references follow the vehicle again.
  m.enter(FlightMode::kAltHold, eta);
  eta(0) = 12.0;
  EXPECT_DOUBLE_EQ(m.update(in, eta, deliv, p, 0.02).r(0), 12.0);
  EXPECT_EQ(m.update(in, eta, deliv, p, 0.02).dofs, PilotModes::kDepthDofs);
}

TEST(PilotModes, StabilizeClosesOnlyTheAttitude) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta(2) = 4.0;
  m.enter(FlightMode::kStabilize, eta);
  OperatorParams p;
  rov::fw::StickInput in;
  in.heave_up = 1.0;
  const auto out = m.update(in, eta, Vec6::Constant(10.0), p, 0.02);
  EXPECT_EQ(out.dofs, PilotModes::kAttitudeDofs);
  EXPECT_LT(out.feedforward(2), 0.0) << "heave open loop";
  EXPECT_DOUBLE_EQ(out.r(2), 4.0) << "the depth reference follows the vehicle";
  m.enter(FlightMode::kManual, eta);
  EXPECT_EQ(m.update(in, eta, Vec6::Constant(10.0), p, 0.02).dofs, 0U);
}

TEST(PilotModes, DepthAndPositionModesRefusedWithoutTheirSensors) {
  EXPECT_TRUE(PilotModes::can_enter(FlightMode::kManual).ok());
  EXPECT_TRUE(PilotModes::can_enter(FlightMode::kStabilize).ok());
  const auto a = PilotModes::can_enter(FlightMode::kAltHold);
  EXPECT_EQ(a.result, rov::fw::OpResult::kDenied);
  EXPECT_STRNE(a.why, "");
  EXPECT_EQ(PilotModes::can_enter(FlightMode::kPosHold).result, rov::fw::OpResult::kDenied);
  EXPECT_NE(PilotModes::can_enter(static_cast<FlightMode>(77)).result, rov::fw::OpResult::kAccepted);
  for (auto m : {FlightMode::kAltHold, FlightMode::kPosHold, FlightMode::kAcro, FlightMode::kSurface,
                 FlightMode::kMotorDetect}) {
    // As the app says it: "<MODE> refused: <why>" (every mode number: NavApp.EveryModeTextFitsAStatusText).
    EXPECT_LE(
        std::strlen(rov::fw::to_string(m)) + std::strlen(" refused: ") + std::strlen(PilotModes::can_enter(m).why),
        50U);
  }
}

TEST(PilotModes, ManualIsOpenLoopWrenchScaledByGainAndDeliverable) {
  PilotModes m;
  m.enter(FlightMode::kManual, Vec6::Zero());
  OperatorParams p;
  p.pilot_gain = 0.5;
  p.pilot_wrench_fraction = 0.8;
  Vec6 deliv;
  deliv << 100, 80, 120, 10, 10, 20;
  rov::fw::StickInput in;
  in.surge = 1.0;
  in.sway = -0.5;
  in.heave_up = 1.0;
  in.yaw = 0.25;
  const auto out = m.update(in, Vec6::Zero(), deliv, p, 0.02);
  EXPECT_FALSE(out.closed_loop);
  EXPECT_DOUBLE_EQ(out.feedforward(0), 0.4 * 100);
  EXPECT_DOUBLE_EQ(out.feedforward(1), -0.5 * 0.4 * 80);
  EXPECT_DOUBLE_EQ(out.feedforward(2), -0.4 * 120) << "stick up = ascend = -z body force";
  EXPECT_DOUBLE_EQ(out.feedforward(3), 0.0);
  EXPECT_DOUBLE_EQ(out.feedforward(4), 0.0);
  EXPECT_DOUBLE_EQ(out.feedforward(5), 0.25 * 0.4 * 20);
}

TEST(PilotModes, StabilizeIntegratesYawStickAndHoldsWhenReleased) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  eta(5) = 1.0;
  eta(3) = 0.1;
  m.enter(FlightMode::kStabilize, eta);
  EXPECT_DOUBLE_EQ(m.reference()(5), 1.0) << "bumpless: reference at the current heading";
  EXPECT_DOUBLE_EQ(m.reference()(3), 0.0) << "level";
  OperatorParams p;
  p.pilot_gain = 1.0;
  p.max_yaw_rate_deg_s = 30.0;
  rov::fw::StickInput in;
  in.yaw = 0.5;  // 15 deg/s
  in.surge = 1.0;
  Vec6 deliv = Vec6::Constant(50.0);
  for (int k = 0; k < 50; ++k) {  // 1 s; the vehicle follows the reference
    const auto out = m.update(in, eta, deliv, p, 0.02);
    EXPECT_TRUE(out.closed_loop);
    EXPECT_DOUBLE_EQ(out.feedforward(0), 50.0);
    EXPECT_DOUBLE_EQ(out.feedforward(5), 0.0) << "yaw is closed loop in STABILIZE";
    eta(5) = out.r(5);
  }
  EXPECT_NEAR(m.reference()(5), 1.0 + 15.0 * kPi / 180.0, 1e-12);
  in.yaw = 0.0;
  const double held = m.reference()(5);
  for (int k = 0; k < 50; ++k) m.update(in, eta, deliv, p, 0.02);
  EXPECT_DOUBLE_EQ(m.reference()(5), held);
  // Bad dt integrates nothing.
  in.yaw = 1.0;
  m.update(in, eta, deliv, p, std::nan(""));
  m.update(in, eta, deliv, p, -0.02);
  EXPECT_DOUBLE_EQ(m.reference()(5), held);
}

TEST(PilotModes, YawStickCannotLeadAStuckVehicleByMoreThan45Degrees) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  m.enter(FlightMode::kStabilize, eta);
  OperatorParams p;
  p.pilot_gain = 1.0;
  p.max_yaw_rate_deg_s = 90.0;
  rov::fw::StickInput in;
  in.yaw = 1.0;
  for (int k = 0; k < 500; ++k) m.update(in, eta, Vec6::Zero(), p, 0.02);  // 10 s, vehicle held at 0
  EXPECT_NEAR(m.reference()(5), PilotModes::kMaxYawLeadRad, 1e-12);
  // A heading set beyond the lead is not pulled back by the stick.
  m.set_heading(3.0);
  m.update(in, eta, Vec6::Zero(), p, 0.02);
  EXPECT_DOUBLE_EQ(m.reference()(5), 3.0);
  in.yaw = -1.0;
  m.update(in, eta, Vec6::Zero(), p, 0.02);
  EXPECT_NEAR(m.reference()(5), 3.0 - 90.0 * kPi / 180.0 * 0.02, 1e-12) << "turning back is always allowed";
}

TEST(PilotModes, ReleasedYawStickStopsTheTurnWhereTheReferenceModelComesToRest) {
  PilotModes m;
  Vec6 eta = Vec6::Zero();
  m.enter(FlightMode::kStabilize, eta);
  OperatorParams p;
  p.pilot_gain = 1.0;
  p.max_yaw_rate_deg_s = 20.0;
  rov::fw::StickInput in;
  in.yaw = 1.0;
  PilotModes::ReferenceState yr;
  yr.valid = 1U << 5;
  yr.x_d(5) = 0.2;
  yr.xdot_d(5) = 0.3;
  yr.omega0(5) = 1.0;
  for (int k = 0; k < 25; ++k) m.update(in, eta, Vec6::Zero(), p, 0.02, yr);
  const double ran_ahead = m.reference()(5);
  EXPECT_GT(ran_ahead, 0.0);
  in.yaw = 0.0;
  m.update(in, eta, Vec6::Zero(), p, 0.02, yr);
  EXPECT_DOUBLE_EQ(m.reference()(5), 0.2 + 0.3 / 1.0) << "psi_d + psi_d'/omega_0";
  yr.x_d(5) = 0.4;  // later cycles with the stick released change nothing
  m.update(in, eta, Vec6::Zero(), p, 0.02, yr);
  EXPECT_DOUBLE_EQ(m.reference()(5), 0.5);
}

// Critically damped reference model from (psi_d, psi_d') with r = psi_d + psi_d'/omega_0: no
// overshoot of r (the closed form (A + B t) e^{-omega t} with B = 0).
TEST(PilotModes, TheReleaseStopDoesNotOvershoot) {
  const double w = 1.0, v0 = 0.3;
  double x = 0.0, xd = v0;
  const double r = x + v0 / w;
  double maxx = x;
  for (int k = 0; k < 20000; ++k) {  // 20 s, semi-implicit Euler at 1 ms
    const double acc = w * w * (r - x) - 2.0 * w * xd;
    xd += acc * 1e-3;
    x += xd * 1e-3;
    maxx = std::max(maxx, x);
  }
  EXPECT_LE(maxx, r + 1e-4);
  EXPECT_NEAR(x, r, 1e-6);
}

// --- Link failsafes ---------------------------------------------------------------------

TEST(LinkFailsafe, NothingWithoutAGcsEverSeen) {
  LinkFailsafe f;
  OperatorParams p;
  f.on_arm(0);
  for (std::int64_t t = 0; t < 20 * kS; t += kS / 50) {
    const auto o = f.update(t, true, p);
    EXPECT_FALSE(o.disarm);
    EXPECT_FALSE(o.neutral_sticks);
  }
}

TEST(LinkFailsafe, PilotInputLostAtTimeoutNeutralAndDisarm) {
  LinkFailsafe f;
  OperatorParams p;  // 3 s, disarm
  f.on_heartbeat(0);
  f.on_arm(0);
  std::int64_t fired = -1;
  for (std::int64_t t = 0; t <= 5 * kS; t += kS / 50) {
    f.on_heartbeat(t);
    if (t <= kS) f.on_sticks(t);  // sticks stop after 1 s
    const auto o = f.update(t, true, p);
    if (o.pilot_lost_now) {
      fired = t;
      EXPECT_TRUE(o.disarm);
      EXPECT_TRUE(o.neutral_sticks);
      break;
    }
    EXPECT_FALSE(o.disarm);
  }
  EXPECT_EQ(fired, 4 * kS) << "3 s after the last MANUAL_CONTROL, on the cycle that reaches it";
}

TEST(LinkFailsafe, WarnOnlyHoldsNeutralAndRecovers) {
  LinkFailsafe f;
  OperatorParams p;
  p.fs_pilot_input = FailsafeAction::kWarn;
  p.fs_pilot_timeout_s = 1.0;
  f.on_sticks(0);
  f.on_arm(0);
  auto o = f.update(kS, true, p);
  EXPECT_TRUE(o.pilot_lost_now);
  EXPECT_FALSE(o.disarm);
  EXPECT_TRUE(o.neutral_sticks);
  o = f.update(kS + kS / 50, true, p);
  EXPECT_FALSE(o.pilot_lost_now) << "said once";
  EXPECT_TRUE(o.neutral_sticks);
  f.on_sticks(2 * kS);
  o = f.update(2 * kS, true, p);
  EXPECT_TRUE(o.pilot_back_now);
  EXPECT_FALSE(o.neutral_sticks);
}

TEST(LinkFailsafe, GcsHeartbeatLostAtFiveSeconds) {
  LinkFailsafe f;
  OperatorParams p;
  f.on_heartbeat(0);
  f.on_arm(0);
  std::int64_t fired = -1;
  for (std::int64_t t = 0; t <= 8 * kS; t += kS / 50) {
    f.on_sticks(t);  // the sticks keep coming: only the heartbeat is missing
    const auto o = f.update(t, true, p);
    if (o.gcs_lost_now) {
      fired = t;
      EXPECT_TRUE(o.disarm);
      break;
    }
  }
  EXPECT_EQ(fired, 5 * kS);
}

TEST(LinkFailsafe, TimersStartAtArmingAndDisabledMeansNothing) {
  LinkFailsafe f;
  OperatorParams p;
  f.on_heartbeat(0);
  f.on_sticks(0);
  // Disarmed for a minute without traffic: nothing, and arming then does not trip at once.
  for (std::int64_t t = 0; t < 60 * kS; t += kS) EXPECT_FALSE(f.update(t, false, p).disarm);
  f.on_arm(60 * kS);
  EXPECT_FALSE(f.update(60 * kS + kS / 50, true, p).disarm);
  EXPECT_TRUE(f.update(63 * kS, true, p).pilot_lost_now);
  p.fs_pilot_input = FailsafeAction::kDisabled;
  p.fs_gcs = FailsafeAction::kDisabled;
  LinkFailsafe g;
  g.on_heartbeat(0);
  g.on_arm(0);
  for (std::int64_t t = 0; t < 30 * kS; t += kS / 10) {
    const auto o = g.update(t, true, p);
    EXPECT_FALSE(o.disarm);
    EXPECT_FALSE(o.neutral_sticks);
  }
}

// --- Deliverable wrench of the BlueROV2 Heavy -------------------------------------------

TEST(Allocation, DeliverableWrenchFitsEveryThrusterBothWays) {
  rov::config::VehicleDescription v;
  std::string err;
  ASSERT_TRUE(rov::config::load_vehicle(std::string(ROV_SOURCE_DIR) + "/sim_host/vehicles/bluerov2_heavy.toml", v, err))
      << err;
  rov::config::SixDofAllocator a;
  ASSERT_EQ(rov::config::make_allocator(v, 0x38U, 0U, a), rov::core::AllocationError::kOk);
  const auto d = a.deliverable();
  for (int i = 0; i < 6; ++i) {
    ASSERT_GT(d(i), 0.0) << "DOF " << i;
    int saturating_sides = 0;
    for (double sign : {1.0, -1.0}) {
      rov::config::SixDofAllocator::Wrench w = rov::config::SixDofAllocator::Wrench::Zero();
      w(i) = sign * d(i);
      rov::config::SixDofAllocator::Thrusts f;
      EXPECT_NEAR(a.allocate(w, f), 1.0, 1e-12) << "DOF " << i << " at its deliverable needs no desaturation";
      w(i) = sign * d(i) * 1.01;
      if (a.allocate(w, f) < 1.0) ++saturating_sides;
    }
    EXPECT_GE(saturating_sides, 1) << "DOF " << i << ": 1 % more must saturate a thruster in the limiting direction";
  }
  // Heave: four vertical T200s, limited by the reverse maximum (39.9 N each) in one direction.
  EXPECT_NEAR(d(2), 4 * 39.9, 1e-6);
}

// --- The app's operator face on HAL fakes (OperatorPort) ----------------------------------

using rov::fw::OpResult;
using rov::fw::testing::kPeriod;
using rov::fw::testing::Rig;

using rov::fw::testing::drain_texts;

bool armed(const Rig& r) { return r.app->supervisor().state() == rov::fw::ArmState::kArmed; }

rov::config::SixDofAllocator::Wrench wrench_of(const Rig& r) {
  rov::config::SixDofAllocator a;
  EXPECT_EQ(rov::config::make_allocator(r.cfg.vehicle, r.cfg.controller.dof_mask, 0U, a),
            rov::core::AllocationError::kOk);
  rov::config::SixDofAllocator::Thrusts f = rov::config::SixDofAllocator::Thrusts::Zero();
  for (int j = 0; j < 8; ++j) f(j) = r.bus.last.thrust[static_cast<std::size_t>(j)];
  return a.wrench(f);
}

TEST(OperatorApp, BootsInTheConfiguredModeAndRefusesDepthModes) {
  Rig r;
  EXPECT_EQ(r.app->mode(), FlightMode::kStabilize);
  EXPECT_EQ(r.app->state().mode, FlightMode::kStabilize);
  const auto a = r.app->set_mode(2, true, r.now);
  EXPECT_EQ(a.result, OpResult::kDenied);
  EXPECT_EQ(r.app->mode(), FlightMode::kStabilize);
  EXPECT_NE(drain_texts(*r.app).find("ALT_HOLD refused"), std::string::npos);
  EXPECT_EQ(r.app->set_mode(12345, true, r.now).result, OpResult::kUnsupported);
  EXPECT_NE(drain_texts(*r.app).find("unknown mode"), std::string::npos);
  EXPECT_EQ(r.cmd("mode manual"), "ok mode MANUAL");
  EXPECT_EQ(r.app->mode(), FlightMode::kManual);
  EXPECT_NE(drain_texts(*r.app).find("Mode MANUAL"), std::string::npos);
}

TEST(OperatorApp, RefusedArmIsExplained) {
  Rig r;
  r.mru.silent = true;
  for (int k = 0; k < 5; ++k) r.tick();
  drain_texts(*r.app);
  const auto a = r.app->arm(true, false, true, r.now);
  EXPECT_EQ(a.result, OpResult::kFailed);
  EXPECT_STREQ(a.why, "no valid motion data");
  EXPECT_NE(drain_texts(*r.app).find("Arm refused: no valid motion data"), std::string::npos);
  EXPECT_FALSE(r.app->state().armed);
}

TEST(OperatorApp, ManualIsOpenLoopWithFrozenEstimates) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_TRUE(r.app->set_mode(19, true, r.now).ok());
  ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
  const auto theta0 = r.app->controller().theta_hat();
  rov::fw::PilotSticks s;
  s.x = 1000;  // full forward
  for (int k = 0; k < 20; ++k) {
    r.app->gcs_heartbeat(r.now);
    r.app->manual_control(s, r.now);
    r.tick();
  }
  EXPECT_TRUE(r.app->state().armed);
  EXPECT_EQ(r.app->controller().theta_hat(), theta0) << "the controller does not step in MANUAL";
  EXPECT_FALSE(r.app->state().adapting);
  const auto w = wrench_of(r);
  const double expect = r.cfg.pilot.pilot_gain * r.cfg.pilot.pilot_wrench_fraction * r.app->deliverable()(0);
  EXPECT_NEAR(w(0), expect, 1e-6 * expect) << "full forward stick = gain x fraction x deliverable surge";
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(w(i), 0.0, 1e-6) << "DOF " << i;
  for (int j = 0; j < 8; ++j) {
    EXPECT_GE(r.app->state().pwm_us[static_cast<std::size_t>(j)], 1100);
    EXPECT_LE(r.app->state().pwm_us[static_cast<std::size_t>(j)], 1900);
  }
}

TEST(OperatorApp, StabilizeYawStickTurnsTheReferenceAtTheCommandedRate) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
  const double psi0 = r.app->pilot_modes().reference()(5);
  EXPECT_NEAR(psi0, r.mru.heading_rad, 1e-12) << "armed at the current heading";
  rov::fw::PilotSticks s;
  s.r = 1000;
  s.x = 500;
  for (int k = 0; k < 50; ++k) {  // 1 s
    r.app->gcs_heartbeat(r.now);
    r.app->manual_control(s, r.now);
    r.tick();
  }
  const double rate = r.cfg.pilot.pilot_gain * r.cfg.pilot.max_yaw_rate_deg_s * kPi / 180.0;
  EXPECT_NEAR(r.app->pilot_modes().reference()(5) - psi0, rate * 1.0, 1e-9);
  EXPECT_TRUE(r.app->state().adapting);
  EXPECT_GT(wrench_of(r)(0), 0.0) << "forward stick adds surge force in STABILIZE";
}

TEST(OperatorApp, PilotInputLossDisarmsAtTheTimeout) {
  Rig r;
  r.arm_with_link();
  ASSERT_TRUE(armed(r));
  const std::int64_t last_sticks = r.now;
  drain_texts(*r.app);
  std::int64_t disarmed_at = 0;
  for (int k = 0; k < 300 && disarmed_at == 0; ++k) {
    r.app->gcs_heartbeat(r.now);  // heartbeats go on; the sticks stopped
    r.tick();
    if (!r.app->state().armed) disarmed_at = r.now;
  }
  ASSERT_NE(disarmed_at, 0);
  EXPECT_GE(disarmed_at - last_sticks, 3'000'000'000);
  EXPECT_LE(disarmed_at - last_sticks, 3'000'000'000 + kPeriod);
  const auto texts = drain_texts(*r.app);
  EXPECT_NE(texts.find("Lost manual control"), std::string::npos) << texts;
  EXPECT_EQ(r.bus.max_abs(), 0.0);
}

TEST(OperatorApp, ButtonsArmSwitchModeAndStepTheGain) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  rov::fw::PilotSticks s;
  s.buttons = 1U << 6;
  r.app->manual_control(s, r.now);
  EXPECT_TRUE(r.app->state().armed || r.app->supervisor().state() == rov::fw::ArmState::kArmed);
  s.buttons = 1U << 1;
  r.app->manual_control(s, r.now);
  EXPECT_EQ(r.app->mode(), FlightMode::kManual);
  s.buttons = 1U << 11;
  r.app->manual_control(s, r.now);
  EXPECT_DOUBLE_EQ(r.app->params().pilot_gain, 0.6875);
  EXPECT_NE(drain_texts(*r.app).find("#Gain is 69%"), std::string::npos);
  s.buttons = 1U << 4;
  r.app->manual_control(s, r.now);
  EXPECT_EQ(r.app->supervisor().state(), rov::fw::ArmState::kDisarmed);
}

TEST(OperatorApp, MotorTestSpinsOneThrusterOnlyWhileDisarmed) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_TRUE(r.app->motor_test(3, 20.0, 1.0, r.now).ok());
  r.tick();
  for (std::size_t j = 0; j < 8; ++j) {
    if (j == 2) {
      EXPECT_GT(r.bus.last.thrust[j], 0.0);
    } else {
      EXPECT_EQ(r.bus.last.thrust[j], 0.0) << j;
    }
  }
  for (int k = 0; k < 50; ++k) r.tick();
  EXPECT_EQ(r.bus.max_abs(), 0.0) << "ends at its deadline";
  EXPECT_EQ(r.app->motor_test(1, 99.0, 1.0, r.now).result, OpResult::kFailed) << "above MOT_TEST_MAX_PCT";
  ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
  const auto a = r.app->motor_test(1, 10.0, 1.0, r.now);
  EXPECT_EQ(a.result, OpResult::kDenied);
  EXPECT_NE(drain_texts(*r.app).find("Motor test refused"), std::string::npos);
  EXPECT_EQ(r.cmd("motor-test 1 10 1"), std::string("error ") + a.why);
}

// --- Every STATUSTEXT fits uncut --------------------------------------------------------
//
// STATUSTEXT.text holds 50 characters. The app formats "<prefix>: <reason>" texts; these
// tests make it say every arm refusal, disarm reason, motor-test refusal and failsafe of
// supervisor.cpp, motor_test.cpp and link_failsafe.cpp, numbers at their widest, and
// drain_texts fails on any text the app had to cut (status_texts_truncated()). Mode texts
// for every mode number: test_nav_source.cpp, NavApp.EveryModeTextFitsAStatusText.

/// With `fault(true)` arming is refused; without it the vehicle arms; with it again it
/// disarms. The texts said meanwhile.
template <typename Fault>
std::string refused_then_disarmed(Rig& r, Fault fault) {
  fault(true);
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_FALSE(r.app->arm(true, false, true, r.now).ok());
  fault(false);
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_TRUE(r.app->arm(true, false, true, r.now).ok());
  fault(true);
  for (int k = 0; k < 50 && armed(r); ++k) r.tick();
  EXPECT_FALSE(armed(r));
  return drain_texts(*r.app);
}

TEST(StatusTexts, EveryArmRefusalAndDisarmReasonFits) {
  std::string all;
  {
    Rig r;
    all += refused_then_disarmed(r, [&r](bool on) { r.mru.silent = on; });
  }
  {
    Rig r;
    all += refused_then_disarmed(r, [&r](bool on) { r.mru.frozen_values = on; });
  }
  {
    Rig r;
    rov::fw::testing::FakeBusHealth health;
    r.app = std::make_unique<rov::fw::FirmwareApp>(r.cfg, r.mru, r.bus, &r.bus, &health, nullptr);
    ASSERT_EQ(r.app->init(r.now), "");
    all += refused_then_disarmed(r, [&health](bool on) { health.off = on; });
  }
  {  // an ESC that never reported; then the horizontal four (all the yaw) silent long enough to be failed
    Rig r;
    for (int k = 0; k < 3; ++k) r.tick(1U << 7);
    EXPECT_FALSE(r.app->arm(true, false, true, r.now).ok());
    for (int k = 0; k < 50; ++k) r.tick(0x0FU);
    for (int k = 0; k < 3; ++k) r.tick();  // back, but failed until `clear`
    EXPECT_FALSE(r.app->arm(true, false, true, r.now).ok());
    all += drain_texts(*r.app);
    EXPECT_EQ(r.cmd("clear"), "ok cleared");
    for (int k = 0; k < 3; ++k) r.tick();
    ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
    for (int k = 0; k < 50 && armed(r); ++k) r.tick(0x0FU);
    all += drain_texts(*r.app);
  }
  for (const char* said :
       {"Arm refused: no valid motion data", "Disarmed: motion data stale", "Disarmed: motion data frozen",
        "Arm refused: an ESC is not reporting", "Arm refused: too few working thrusters",
        "Disarmed: too few working thrusters", "Arm refused: CAN bus-off", "Disarmed: CAN bus-off",
        "Alarm: motion_stale", "Alarm: mru_frozen", "Alarm: esc_silent", "Alarm: allocation", "Alarm: bus_off"}) {
    EXPECT_NE(all.find(said), std::string::npos) << said << " not said; texts:\n" << all;
  }
}

// Each of the supervisor's reasons alone, as the app says them ("Arm refused: <why>",
// "Disarmed: <why>", app.cpp): a frozen MRU also makes its samples stale, so through the app
// the arm refusal says "no valid motion data" and "motion data frozen" is reached only here.
TEST(StatusTexts, EverySupervisorReasonFitsWithTheAppsPrefix) {
  rov::fw::SupervisorConfig c;
  c.thrusters = 8;
  const auto fresh = [] {
    rov::fw::SupervisorInputs in;
    in.now_ns = 1'000'000'000;
    in.motion_stale = false;
    for (std::size_t j = 0; j < 8; ++j) {
      in.esc_ever_seen[j] = true;
      in.esc_last_seen_ns[j] = in.now_ns;
    }
    return in;
  };
  std::vector<rov::fw::SupervisorInputs> cases(5, fresh());
  cases[0].motion_stale = true;
  cases[1].motion_frozen = true;
  cases[2].esc_ever_seen[7] = false;
  cases[4].bus_off = true;  // cases[3]: the allocation, below
  int reasons = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    rov::fw::Supervisor sup(c);
    sup.start(0);
    sup.set_allocation_ok(k != 3);
    const char* why = sup.request_arm(cases[k]);
    ASSERT_NE(why, nullptr) << k;
    EXPECT_LE(std::strlen("Arm refused: ") + std::strlen(why), 50U) << why;
    rov::fw::Supervisor armed_sup(c);
    armed_sup.start(0);
    ASSERT_EQ(armed_sup.request_arm(fresh()), nullptr);
    armed_sup.set_allocation_ok(k != 3);
    if (armed_sup.update(cases[k]).disarmed_now) {
      EXPECT_LE(std::strlen("Disarmed: ") + std::strlen(armed_sup.last_disarm_reason()), 50U)
          << armed_sup.last_disarm_reason();
      ++reasons;
    }
  }
  EXPECT_EQ(reasons, 4) << "stale, frozen, allocation and bus-off disarm; a silent ESC is left out";
}

TEST(StatusTexts, EveryMotorTestTextFits) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  auto& p = r.app->params();
  p.motor_test_max_throttle_pct = 100.0;
  p.motor_test_max_s = 3600.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string all;
  struct Try {
    int motor;
    double pct, s;
  };
  for (const Try& t : {Try{0, 10, 1}, Try{9, 10, 1}, Try{std::numeric_limits<int>::min(), 10, 1}, Try{1, nan, 1},
                       Try{1, -100.5, 1}, Try{1, 10, 0}, Try{1, 10, 3600.5}, Try{8, -100, 3600}}) {
    (void)r.app->motor_test(t.motor, t.pct, t.s, r.now);
    all += drain_texts(*r.app);
  }
  p.motor_test_max_s = 0.0;
  (void)r.app->motor_test(1, 10, 1, r.now);
  p.motor_test_max_s = 10.0;
  ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
  (void)r.app->motor_test(1, 10, 1, r.now);
  all += drain_texts(*r.app);
  for (const char* said : {"Motor test refused: no such motor", "Motor test refused: throttle or time not finite",
                           "Motor test refused: throttle > MOT_TEST_MAX_PCT", "Motor test refused: time must be > 0 s",
                           "Motor test refused: time above MOT_TEST_MAX_S", "Motor test: motor 8 at -100% for 3600.0 s",
                           "Motor test refused: MOT_TEST_* limits invalid", "Motor test refused: vehicle is armed"}) {
    EXPECT_NE(all.find(said), std::string::npos) << said << " not said; texts:\n" << all;
  }
}

TEST(StatusTexts, LinkFailsafeTextsFit) {
  std::string all;
  {  // the sticks stop, come back, then stop until the disarm
    Rig r;
    r.arm_with_link();
    r.app->params().fs_pilot_input = FailsafeAction::kWarn;
    for (int k = 0; k < 200; ++k) {  // 4 s: lost at FS_PILOT_TIMEOUT (3 s), warned only
      r.app->gcs_heartbeat(r.now);
      r.tick();
    }
    r.app->manual_control(rov::fw::PilotSticks{}, r.now);
    r.app->gcs_heartbeat(r.now);
    r.tick();
    r.app->params().fs_pilot_input = FailsafeAction::kDisarm;
    for (int k = 0; k < 300 && armed(r); ++k) {
      r.app->gcs_heartbeat(r.now);
      r.tick();
    }
    all += drain_texts(*r.app);
  }
  {  // the heartbeat stops, the sticks go on
    Rig r;
    for (int k = 0; k < 3; ++k) r.tick();
    rov::fw::PilotSticks s;
    r.app->gcs_heartbeat(r.now);
    ASSERT_TRUE(r.app->arm(true, false, true, r.now).ok());
    for (int k = 0; k < 400 && armed(r); ++k) {
      r.app->manual_control(s, r.now);
      r.tick();
    }
    (void)r.app->arm(false, false, false, r.now);
    all += drain_texts(*r.app);
  }
  for (const char* said : {"Lost manual control", "Manual control regained", "Disarmed: pilot input failsafe",
                           "GCS heartbeat lost", "Disarmed: GCS failsafe"}) {
    EXPECT_NE(all.find(said), std::string::npos) << said << " not said; texts:\n" << all;
  }
}

// --- SERVO_OUTPUT_RAW: thrust -> PWM on the T200 curve ------------------------------------
//
// Reference data: sim_host/vehicles/BLUEROV2_HEAVY.md, section 5.6 "T200 static thrust curve":
//  - table (b), Blue Robotics bench data fitted by [T200-fit], row 16 V: deadband 1472-1528 us,
//    max forward 51.4 N, max reverse -39.9 N (the curve of sim_host/vehicles/bluerov2_heavy.toml);
//  - (c), the [MG] thrust-vs-rpm map: rpm = 3659.9 u + 345.21 (u > 0.075),
//    rpm = 3494.4 u - 433.50 (u < -0.075), |rpm| <= 3900; thrust [kgf] =
//    4.7368e-7 rpm^2 - 1.9275e-4 rpm + 0.084452 (rpm > 0),
//    -3.8442e-7 rpm^2 - 1.6186e-4 rpm - 0.039139 (rpm < 0). Its voltage and scale are not
//    stated, so only its shape is used: thrust at u as a share of its own thrust at u = +-1,
//    times the 16 V maxima of (b).
// PWM = 1500 + 400 u (5.4, [AS] mixer).

double mg_thrust_kgf(double u) {
  if (std::fabs(u) <= 0.075) return 0.0;
  if (u > 0.0) {
    const double rpm = std::min(3659.9 * u + 345.21, 3900.0);
    return 4.7368e-7 * rpm * rpm - 1.9275e-4 * rpm + 0.084452;
  }
  const double rpm = std::max(3494.4 * u - 433.50, -3900.0);
  return -3.8442e-7 * rpm * rpm - 1.6186e-4 * rpm - 0.039139;
}

TEST(ServoOutput, PwmFollowsTheT200CurveOfTheVehicleFile) {
  Rig r;
  const auto c = rov::config::thrust_curve(r.cfg.vehicle.thrusters[0]);
  ASSERT_DOUBLE_EQ(c.max_forward_n, 51.4) << "the 16 V row of 5.6 (b)";
  ASSERT_DOUBLE_EQ(c.max_reverse_n, 39.9);
  using rov::fw::esc_pwm_us;
  // Zero thrust: stop (1500 us), not the deadband edge.
  EXPECT_EQ(esc_pwm_us(c, false, 0.0), 1500);
  // The end points: full forward and full reverse thrust, and beyond (saturated).
  EXPECT_EQ(esc_pwm_us(c, false, 51.4), 1900);
  EXPECT_EQ(esc_pwm_us(c, false, -39.9), 1100);
  EXPECT_EQ(esc_pwm_us(c, false, 80.0), 1900);
  EXPECT_EQ(esc_pwm_us(c, false, -80.0), 1100);
  // The smallest thrust either way starts at the deadband's edge, 1528 / 1472 us at 16 V (b).
  EXPECT_EQ(esc_pwm_us(c, false, 1e-6), 1528);
  EXPECT_EQ(esc_pwm_us(c, false, -1e-6), 1472);
  // Intermediate points: [MG]'s thrust at u = +-0.5 and +-0.75 must come out within 30 us of
  // 1500 + 400 u. The firmware's quadratic-beyond-the-deadband curve differs from [MG]'s map
  // by 15-29 us at these points (+29 / -28 us at |u| 0.5); a PWM linear in thrust would be
  // 83 us off at u = 0.5.
  constexpr double kTolUs = 30.0;
  const double mg_fwd = mg_thrust_kgf(1.0), mg_rev = -mg_thrust_kgf(-1.0);
  for (const double u : {0.5, 0.75, -0.5, -0.75}) {
    const double f = u > 0.0 ? 51.4 * mg_thrust_kgf(u) / mg_fwd : 39.9 * mg_thrust_kgf(u) / mg_rev;
    EXPECT_NEAR(esc_pwm_us(c, false, f), 1500.0 + 400.0 * u, kTolUs) << "u " << u << ", thrust " << f << " N";
  }
  // Monotonic in thrust across the range.
  int last = 0;
  for (double f = -45.0; f <= 55.0; f += 0.25) {
    const int pwm = esc_pwm_us(c, false, f);
    EXPECT_GE(pwm, last) << f;
    last = pwm;
  }
  // A reversed thruster: the thruster bus sends the negated command for the same thrust
  // (dronecan_thruster_bus.cpp, write()), so its PWM is the mirror image about 1500 us.
  for (const double f : {0.0, 1e-6, -1e-6, 5.0, -5.0, 20.0, -20.0, 51.4, -39.9}) {
    const int u14 = static_cast<int>(std::lround(-c.command(f) * 8191.0));  // the bus's RawCommand
    EXPECT_EQ(esc_pwm_us(c, true, f), 3000 - esc_pwm_us(c, false, f)) << f;
    EXPECT_NEAR(esc_pwm_us(c, true, f), 1500.0 + 400.0 * u14 / 8191.0, 0.5 + 400.0 / 8191.0) << f;
  }
}

TEST(ServoOutput, TheStateCarriesEachThrustersPwmWithItsReversal) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(rov::fw::testing::kConfig, cfg, err)) << err;
  cfg.vehicle.thrusters[2].reversed = true;  // T3
  Rig r(cfg);
  for (int k = 0; k < 3; ++k) r.tick();
  r.app->params().motor_test_max_throttle_pct = 100.0;
  struct Case {
    int motor;
    double pct;
    int pwm;  ///< the tested motor's; every other one at 1500
  };
  for (const Case& k : {Case{1, 100, 1900}, Case{1, -100, 1100}, Case{3, 100, 1100}, Case{3, -100, 1900},
                        Case{3, 50, 1300}, Case{2, 50, 1700}}) {
    ASSERT_TRUE(r.app->motor_test(k.motor, k.pct, 1.0, r.now).ok());
    r.tick();
    const auto j = static_cast<std::size_t>(k.motor - 1);
    EXPECT_EQ(r.app->state().pwm_us[j], k.pwm) << "motor " << k.motor << " at " << k.pct << " %";
    EXPECT_EQ(r.app->state().pwm_us[j],
              rov::fw::esc_pwm_us(rov::config::thrust_curve(cfg.vehicle.thrusters[j]), j == 2, r.bus.last.thrust[j]));
    for (std::size_t i = 0; i < 8; ++i) {
      if (i == j) continue;
      EXPECT_EQ(r.app->state().pwm_us[i], 1500) << "motor " << i + 1;
    }
  }
}

}  // namespace
