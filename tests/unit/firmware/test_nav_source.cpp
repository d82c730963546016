// NavMotionSource (firmware/src/nav_source.hpp) on fake sensors, and the app's depth and
// position modes with their fallbacks: depth stale in ALT_HOLD -> STABILIZE, DVL lost in
// POSHOLD -> ALT_HOLD, neither zeroing the thrusters of an armed vehicle with attitude.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <deque>
#include <string>

#include "app_fakes.hpp"
#include "nav_source.hpp"

namespace {

using rov::fw::testing::FakeBus;
using rov::fw::testing::FakeMru;
using rov::fw::testing::kPeriod;
using rov::hal::Status;
constexpr double kPi = 3.14159265358979323846;

class FakeDepth final : public rov::hal::DepthSensor {
 public:
  bool silent = false;
  double depth_m = 2.0;
  std::int64_t now = 0;
  int services = 0;
  void service(std::int64_t now_ns) override {
    now = now_ns;
    ++services;
  }
  Status read(rov::hal::DepthSample& out) override {
    if (silent) return Status::kNoData;
    out = rov::hal::DepthSample{};
    out.stamp_ns = now;
    out.depth_m = depth_m;
    out.pressure_pa = 101325.0 + 997.0 * 9.80665 * depth_m;
    out.valid = true;
    return Status::kOk;
  }
};

class FakeDvl final : public rov::hal::Dvl {
 public:
  bool silent = false;
  bool lock = true;
  double u_m_s = 0.0;  ///< forward velocity over the bottom, body axes
  std::int64_t now = 0;
  void service(std::int64_t now_ns) override { now = now_ns; }
  Status read_velocity(rov::hal::DvlVelocitySample& out) override {
    if (silent) return Status::kNoData;
    out = rov::hal::DvlVelocitySample{};
    out.stamp_ns = now - 5'000'000;  // time of validity before the report
    out.v_m_s = {u_m_s, 0.0, 0.0};
    out.cov_m2_s2 = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
    out.altitude_m = 3.0;
    out.valid = lock;
    return lock ? Status::kOk : Status::kInvalid;
  }
  Status read_position(rov::hal::DvlPositionSample&) override { return Status::kNoData; }
};

// The source alone: the MRU sample, the fused depth and position, the flags.
struct SourceRig {
  FakeMru mru;
  FakeDepth depth;
  FakeDvl dvl;
  rov::fw::NavMotionSource nav{mru, &depth, &dvl};
  std::int64_t now = 1'000'000'000;
  SourceRig() {
    rov::fw::NavSettings ns;
    rov::fw::DvlSettings ds;
    EXPECT_EQ(nav.configure(ns, ds), "");
  }
  rov::hal::MotionSample tick() {
    now += kPeriod;
    mru.t = now;
    EXPECT_EQ(nav.update(), Status::kOk);
    rov::hal::MotionSample s;
    EXPECT_EQ(nav.read(s), Status::kOk);
    rov::hal::MotionSample again;
    EXPECT_EQ(nav.read(again), Status::kNoData) << "the fused sample is handed out once";
    nav.service(now);
    return s;
  }
};

TEST(NavSource, DepthIsFusedIntoEtaZWithItsValidBit) {
  SourceRig r;
  r.dvl.silent = true;
  rov::hal::MotionSample s = r.tick();
  EXPECT_FALSE(r.nav.availability().depth) << "no depth sample yet";
  EXPECT_EQ(s.valid_mask & 0b111U, 0U);
  for (int k = 0; k < 25; ++k) s = r.tick();
  EXPECT_TRUE(r.nav.availability().depth);
  EXPECT_FALSE(r.nav.availability().position) << "no DVL report";
  EXPECT_NEAR(s.eta[2], 2.0, 1e-3);
  EXPECT_NE(s.valid_mask & (1U << 2), 0U);
  EXPECT_EQ(s.valid_mask & 0b011U, 0U);
  EXPECT_EQ(s.valid_mask & 0x38U, 0x38U) << "the MRU's attitude bits pass through";
  EXPECT_DOUBLE_EQ(s.eta[5], r.mru.heading_rad);
  // The depth stops: z is valid for depth_timeout_s (0.5 s) after the last accepted sample.
  r.depth.silent = true;
  int cycles = 0;
  while (r.nav.availability().depth && cycles < 100) {
    r.tick();
    ++cycles;
  }
  EXPECT_GE(cycles, 24);
  EXPECT_LE(cycles, 27) << "0.5 s at 50 Hz, give or take the sample in flight";
}

TEST(NavSource, DvlDeadReckoningMovesThePositionAlongTheHeading) {
  SourceRig r;
  r.mru.heading_rad = kPi / 2.0;  // east
  r.dvl.u_m_s = 0.5;
  for (int k = 0; k < 5; ++k) r.tick();
  r.mru.heading_rad = kPi / 2.0;
  rov::hal::MotionSample s;
  for (int k = 0; k < 250; ++k) s = r.tick();  // 5 s
  ASSERT_TRUE(r.nav.availability().position);
  EXPECT_NEAR(s.eta[0], 0.0, 0.05) << "north";
  EXPECT_NEAR(s.eta[1], 0.5 * 5.1, 0.15) << "east: 0.5 m/s for about 5 s";
  EXPECT_NEAR(s.nu[0], 0.5, 0.02) << "body forward velocity";
  EXPECT_NEAR(s.nu[1], 0.0, 0.02);
  EXPECT_EQ(s.valid_mask & 0x1C7U, 0x1C7U) << "x, y, z and u, v, w valid";
  // Bottom lock lost: the horizontal velocity's std grows (CV model) past v_std_max 0.2 m/s
  // after ~2 s: position control is no longer offered (it needs u, v), while the position's std
  // is still below xy_std_max; the fused sample then has no x, y, u, v.
  r.dvl.lock = false;
  int cycles = 0;
  while (r.nav.availability().position && cycles < 2000) {
    r.tick();
    ++cycles;
  }
  EXPECT_GE(cycles, 95);
  EXPECT_LE(cycles, 102);
  EXPECT_FALSE(r.nav.availability().velocity);
  EXPECT_LT(r.nav.horizontal_std_m(), 1.0);
  s = r.tick();
  EXPECT_EQ(s.valid_mask & 0x1C7U, 0x104U) << "z and w only";
  // On: the position's own std passes xy_std_max after ~5.3 s.
  for (int k = 0; k < 2000 && r.nav.filter().validity().horizontal_position(); ++k) r.tick();
  EXPECT_GT(r.nav.horizontal_std_m(), 1.0 - 1e-9);
  EXPECT_GT(r.nav.counters().dvl_no_lock, 0U);
  EXPECT_TRUE(r.nav.availability().depth) << "depth stays";
}

// The app with the source in front of the controller.
struct NavRig {
  rov::fw::FirmwareConfig cfg;
  FakeMru mru;
  FakeBus bus;
  FakeDepth depth;
  FakeDvl dvl;
  std::unique_ptr<rov::fw::NavMotionSource> nav;
  std::unique_ptr<rov::fw::FirmwareApp> app;
  std::int64_t now = 5'000'000'000;
  char reply[4096] = {};
  NavRig() {
    std::string err;
    EXPECT_TRUE(rov::fw::load_firmware_config(rov::fw::testing::kConfig, cfg, err)) << err;
    cfg.depth.enabled = true;
    cfg.dvl.enabled = true;
    cfg.controller.dof_mask = 0b111111U;  // all six: the modes hand x, y, z over
    nav = std::make_unique<rov::fw::NavMotionSource>(mru, &depth, &dvl);
    EXPECT_EQ(nav->configure(cfg.nav, cfg.dvl), "");
    app = std::make_unique<rov::fw::FirmwareApp>(cfg, *nav, bus, &bus, nullptr, nullptr);
    app->set_nav(nav.get());
    EXPECT_EQ(app->init(now), "");
  }
  void tick() {
    now += kPeriod;
    mru.t = now;
    bus.report(now, 0);
    app->cycle(now, 0.02, false, 0);
    nav->service(now);
  }
  std::string cmd(const char* line) {
    app->command(rov::fw::parse_command(line, std::strlen(line)), now, reply, sizeof reply);
    return reply;
  }
  std::string texts() { return rov::fw::testing::drain_texts(*app); }
};

TEST(NavApp, AltHoldHoldsTheDepthAndFallsBackToStabilizeWhenDepthGoesStale) {
  NavRig r;
  r.dvl.silent = true;
  r.depth.depth_m = 3.0;
  EXPECT_EQ(r.cmd("mode ALT_HOLD").rfind("error", 0), 0U) << "no depth sample yet";
  for (int k = 0; k < 10; ++k) r.tick();
  EXPECT_EQ(r.cmd("mode ALT_HOLD"), "ok mode ALT_HOLD");
  EXPECT_EQ(r.cmd("arm"), "ok armed");
  EXPECT_EQ(r.cmd("depth 4.5"), "ok depth 4.50");
  // The reference input ramps at the shipped 0.25 m/s (reference_speed_max_m_s): after 3 s it
  // is 0.75 m below the vehicle, which the fake depth holds at 3 m.
  for (int k = 0; k < 150; ++k) r.tick();
  EXPECT_EQ(r.app->mode(), rov::fw::FlightMode::kAltHold);
  EXPECT_GT(r.bus.max_abs(), 1.0) << "the reference below the vehicle: the controller drives heave";
  EXPECT_NE(r.cmd("status").find("nav_depth=ok"), std::string::npos);
  r.texts();
  r.depth.silent = true;
  int cycles = 0;
  while (r.app->mode() == rov::fw::FlightMode::kAltHold && cycles < 100) {
    r.tick();
    ++cycles;
  }
  EXPECT_EQ(r.app->mode(), rov::fw::FlightMode::kStabilize);
  EXPECT_GE(cycles, 20);
  EXPECT_LE(cycles, 28) << "depth_timeout_s 0.5 s";
  EXPECT_NE(r.texts().find("Depth sensor error: ALT_HOLD -> STABILIZE"), std::string::npos);
  EXPECT_TRUE(r.app->state().armed) << "a fallback never disarms";
  r.tick();
  EXPECT_FALSE(r.app->state().depth_healthy);
  EXPECT_EQ(r.cmd("mode ALT_HOLD").rfind("error", 0), 0U) << "refused while the depth is stale";
  EXPECT_NE(r.cmd("status").find("nav_fallbacks=1"), std::string::npos);
}

TEST(NavApp, PosHoldFallsBackToAltHoldWhenTheDvlLosesLock) {
  NavRig r;
  for (int k = 0; k < 20; ++k) r.tick();
  EXPECT_EQ(r.cmd("mode POSHOLD"), "ok mode POSHOLD");
  EXPECT_EQ(r.cmd("arm"), "ok armed");
  for (int k = 0; k < 20; ++k) r.tick();
  r.texts();
  r.dvl.lock = false;
  int cycles = 0;
  bool always_armed = true;
  while (r.app->mode() == rov::fw::FlightMode::kPosHold && cycles < 2000) {
    r.tick();
    ++cycles;
    always_armed = always_armed && r.app->state().armed;
  }
  EXPECT_EQ(r.app->mode(), rov::fw::FlightMode::kAltHold);
  EXPECT_NE(r.texts().find("Position lost: POSHOLD -> ALT_HOLD"), std::string::npos);
  EXPECT_TRUE(always_armed) << "POSHOLD's controller never stepped without u, v (that would be a stale sample)";
  EXPECT_TRUE(r.app->state().armed);
  // The horizontal velocity goes first: its std passes v_std_max 0.2 m/s after
  // (0.2^2 - P_vv) / q = 2 s of dead reckoning (q 0.02 m^2/s^3), before the position's
  // (q t^3 / 3 = 1 m^2 after 5.3 s); POSHOLD needs both.
  EXPECT_GE(cycles, 95);
  EXPECT_LE(cycles, 102);
  EXPECT_TRUE(r.app->nav_availability().depth);
}

TEST(NavApp, PosHoldAfterADvlOutageRestartsThePositionWhereTheEstimateIs) {
  NavRig r;
  r.dvl.u_m_s = 0.3;  // moving forward (north, heading 0) on the DVL: the estimate leaves the origin
  for (int k = 0; k < 50; ++k) r.tick();
  EXPECT_EQ(r.cmd("mode POSHOLD"), "ok mode POSHOLD");
  EXPECT_EQ(r.cmd("arm"), "ok armed");
  r.dvl.lock = false;
  for (int k = 0; k < 2000 && r.app->mode() == rov::fw::FlightMode::kPosHold; ++k) r.tick();
  ASSERT_EQ(r.app->mode(), rov::fw::FlightMode::kAltHold);
  // On for 10 s more: the CV model's P_pp = q t^3 / 3 drops to q t^3 / 12 when the DVL's velocity
  // returns (nav_filter.hpp), so only an outage longer than ~7.3 s keeps the position lost.
  for (int k = 0; k < 500; ++k) r.tick();
  EXPECT_EQ(r.cmd("mode POSHOLD").rfind("error", 0), 0U) << "no DVL: the position cannot restart";
  r.texts();
  r.dvl.u_m_s = 0.0;
  r.dvl.lock = true;
  for (int k = 0; k < 20; ++k) r.tick();
  ASSERT_FALSE(r.app->nav_availability().position) << "the DVL's velocity alone does not bring the position back";
  ASSERT_TRUE(r.app->nav_availability().velocity);
  const double x_est = r.nav->filter().position_m()(0);
  EXPECT_GT(x_est, 1.0) << "dead-reckoned forward at 0.3 m/s and on through the outage";
  EXPECT_EQ(r.cmd("mode POSHOLD"), "ok mode POSHOLD");
  EXPECT_NE(r.texts().find("Position estimate restarted"), std::string::npos);
  EXPECT_TRUE(r.app->nav_availability().position);
  EXPECT_LT(r.nav->horizontal_std_m(), 0.01) << "the std is the start's again (p0_std_xy_m 0)";
  EXPECT_NEAR(r.app->reference().r(0), x_est, 1e-9) << "POSHOLD holds where the estimate is, not at the origin";
  EXPECT_NEAR(r.app->reference().r(1), r.nav->filter().position_m()(1), 1e-9);
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_EQ(r.app->mode(), rov::fw::FlightMode::kPosHold);
  EXPECT_NE(r.cmd("status").find("nav_position_restarts=1"), std::string::npos);
  EXPECT_EQ(r.cmd("mode POSHOLD"), "ok mode POSHOLD") << "already in it: no second restart";
  EXPECT_NE(r.cmd("status").find("nav_position_restarts=1"), std::string::npos);
}

// Every mode number QGroundControl could send, refused or entered, in each state of the
// navigation sources, and the widest fallback text: each STATUSTEXT fits uncut (drain_texts
// fails on a text the app had to cut at 50 characters).
TEST(NavApp, EveryModeTextFitsAStatusText) {
  NavRig r;
  auto every_mode = [&r] {
    std::string all;
    for (std::uint32_t m = 0; m <= 256; ++m) {
      (void)r.app->set_mode(m, true, r.now);
      all += r.texts();  // after each: the app's queue holds 16
    }
    (void)r.app->set_mode(0xFFFFFFFFU, true, r.now);  // the widest unknown number
    all += r.texts();
    (void)r.app->set_mode(static_cast<std::uint32_t>(rov::fw::FlightMode::kStabilize), true, r.now);
    all += r.texts();
    return all;
  };
  // No depth sample and no DVL yet.
  r.dvl.silent = true;
  std::string t = every_mode();
  EXPECT_NE(t.find("ALT_HOLD refused: ALT_HOLD needs a valid depth"), std::string::npos) << t;
  EXPECT_NE(t.find("POSHOLD refused: POSHOLD needs a valid depth"), std::string::npos) << t;
  EXPECT_NE(t.find("SURFTRAK refused: SURFTRAK needs a rangefinder"), std::string::npos) << t;
  EXPECT_NE(t.find("MOTOR_DETECT refused: mode not supported"), std::string::npos) << t;
  EXPECT_NE(t.find("SURFACE refused: mode not supported"), std::string::npos) << t;
  EXPECT_NE(t.find("Mode 4294967295 refused: unknown mode"), std::string::npos) << t;
  EXPECT_NE(t.find("Mode MANUAL"), std::string::npos) << t;
  // Depth, no position.
  for (int k = 0; k < 10; ++k) r.tick();
  t = every_mode();
  EXPECT_NE(t.find("POSHOLD refused: POSHOLD needs a valid position"), std::string::npos) << t;
  EXPECT_NE(t.find("Mode ALT_HOLD"), std::string::npos) << t;
  // Depth and position.
  r.dvl.silent = false;
  for (int k = 0; k < 20; ++k) r.tick();
  t = every_mode();
  EXPECT_NE(t.find("Mode POSHOLD"), std::string::npos) << t;
  // The longest fallback: POSHOLD loses its depth.
  ASSERT_EQ(r.cmd("mode POSHOLD"), "ok mode POSHOLD");
  ASSERT_EQ(r.cmd("arm"), "ok armed");
  r.texts();
  r.depth.silent = true;
  for (int k = 0; k < 100 && r.app->mode() == rov::fw::FlightMode::kPosHold; ++k) r.tick();
  t = r.texts();
  EXPECT_NE(t.find("Depth sensor error: POSHOLD -> STABILIZE"), std::string::npos) << t;
}

}  // namespace
