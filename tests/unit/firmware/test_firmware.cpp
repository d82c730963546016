// Firmware logic on HAL fakes and a fake clock: loop deadlines, failsafes and their timing,
// arming, operator commands, telemetry, configuration errors.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "app.hpp"
#include "app_fakes.hpp"
#include "commands.hpp"
#include "firmware_config.hpp"
#include "rt_loop.hpp"
#include "supervisor.hpp"
#include "telemetry.hpp"

namespace {

using rov::fw::ArmState;
using rov::fw::testing::FakeBus;
using rov::fw::testing::FakeMru;
using rov::fw::testing::kConfig;
using rov::fw::testing::kPeriod;
using rov::fw::testing::Rig;

class FakeClock final : public rov::fw::LoopClock {
 public:
  std::int64_t t = 1'000'000'000;
  std::int64_t work_ns = 1'000'000;  // each cycle's work advances the clock this much
  std::int64_t late_ns = 50'000;     // wake-up latency
  [[nodiscard]] std::int64_t now_ns() const override { return t; }
  void sleep_until_ns(std::int64_t d) override { t = std::max(t, d) + late_ns; }
};

TEST(PeriodicScheduler, KeepsTheGridAndCountsLatency) {
  FakeClock c;
  rov::fw::PeriodicScheduler s(c, kPeriod);
  s.start();
  const std::int64_t first = s.next_deadline_ns();
  for (int k = 0; k < 100; ++k) {
    const auto wake = s.wait();
    EXPECT_EQ(wake, first + k * kPeriod + c.late_ns);
    c.t += c.work_ns;
    EXPECT_FALSE(s.end_cycle(wake));
  }
  EXPECT_EQ(s.stats().cycles, 100U);
  EXPECT_EQ(s.stats().overruns, 0U);
  EXPECT_EQ(s.stats().missed_periods, 0U);
  EXPECT_EQ(s.stats().wake.percentile_ns(0.5), 60'000);  // 50 us in the 50-60 us bucket
}

TEST(PeriodicScheduler, OverrunBeyond120PercentIsCountedAndMissedPeriodsSkipped) {
  FakeClock c;
  rov::fw::PeriodicScheduler s(c, kPeriod);
  s.start();
  auto wake = s.wait();
  c.t += kPeriod * 23 / 20;  // 115 %: not an overrun, but the next deadline has passed
  EXPECT_FALSE(s.end_cycle(wake));
  EXPECT_EQ(s.stats().overruns, 0U);
  EXPECT_EQ(s.stats().missed_periods, 1U) << "the passed deadline is skipped, not run late";
  wake = s.wait();
  c.t += kPeriod * 35 / 10;  // 350 %: an overrun, and deadlines are past
  EXPECT_TRUE(s.end_cycle(wake));
  EXPECT_EQ(s.stats().overruns, 1U);
  EXPECT_GE(s.stats().missed_periods, 3U);
  // The next deadline is on the grid and in the future: no burst of catch-up cycles.
  EXPECT_GT(s.next_deadline_ns(), c.t);
  EXPECT_EQ((s.next_deadline_ns() - (1'000'000'000 + kPeriod)) % kPeriod, 0);
  const auto w3 = s.wait();
  c.t += c.work_ns;
  s.end_cycle(w3);
  const auto w4 = s.wait();
  EXPECT_EQ(w4 - w3, kPeriod) << "back to one cycle per period";
}

TEST(CommandServer, ALongReplyIsCutAndStillEndsWithANewline) {
  const std::string path = "/tmp/rov_cmd_test_" + std::to_string(::getpid()) + ".sock";
  rov::fw::CommandServer server;
  ASSERT_EQ(server.open(path), "");
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::send(fd, "status\n", 7, 0), 7);
  std::string got;
  for (int k = 0; k < 200 && got.find('\n') == std::string::npos; ++k) {
    server.service([](const rov::fw::Command&, char* reply, std::size_t n) {
      std::memset(reply, 'x', n - 1);  // the whole reply buffer: longer than any line
      reply[n - 1] = '\0';
    });
    char buf[4096];
    const ssize_t r = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (r > 0) got.append(buf, static_cast<std::size_t>(r));
    ::usleep(1000);
  }
  ::close(fd);
  server.close();
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back(), '\n');
  EXPECT_EQ(got.find('\0'), std::string::npos) << "no bytes from beyond the reply";
  EXPECT_EQ(got.size(), got.find('\n') + 1) << "one line";
  EXPECT_GE(got.size(), 2000U);
}

TEST(LatencyHistogram, Percentiles) {
  rov::fw::LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.record(i * 10'000);  // 10 us .. 1 ms
  EXPECT_EQ(h.count(), 100U);
  EXPECT_EQ(h.max_ns(), 1'000'000);
  EXPECT_NEAR(static_cast<double>(h.percentile_ns(0.5)), 510'000.0, 10'000.0);
  EXPECT_NEAR(static_cast<double>(h.percentile_ns(0.99)), 1'000'000.0, 10'000.0);
  h.record(1'000'000'000);  // beyond the histogram: overflow bucket, max kept exactly
  EXPECT_EQ(h.max_ns(), 1'000'000'000);
}

TEST(Commands, Parse) {
  auto p = [](const char* s) { return rov::fw::parse_command(s, std::strlen(s)); };
  EXPECT_EQ(p("arm").kind, rov::fw::CommandKind::kArm);
  EXPECT_EQ(p("  disarm \r").kind, rov::fw::CommandKind::kDisarm);
  EXPECT_EQ(p("status").kind, rov::fw::CommandKind::kStatus);
  EXPECT_EQ(p("clear").kind, rov::fw::CommandKind::kClear);
  const auto h = p("heading -12.5");
  EXPECT_EQ(h.kind, rov::fw::CommandKind::kHeading);
  EXPECT_DOUBLE_EQ(h.value, -12.5);
  EXPECT_DOUBLE_EQ(p("heading 270").value, 270.0);
  for (const char* bad : {"heading", "heading abc", "heading 1e3", "heading 12..5", "heading --1", "arm now", "launch",
                          "", "heading nan", "heading 1234567890123456789012345"}) {
    EXPECT_EQ(p(bad).kind, rov::fw::CommandKind::kInvalid) << bad;
  }
  const auto d = p("depth 2.75");
  EXPECT_EQ(d.kind, rov::fw::CommandKind::kDepth);
  EXPECT_DOUBLE_EQ(d.value, 2.75);
  EXPECT_EQ(p("hold").kind, rov::fw::CommandKind::kHold);
  for (const char* bad : {"depth", "depth -1", "depth 1001", "depth x", "hold 3", "depth nan"}) {
    EXPECT_EQ(p(bad).kind, rov::fw::CommandKind::kInvalid) << bad;
  }
  EXPECT_STREQ(p("depth -0.5").error, "depth must be 0..1000 m");
}

TEST(FirmwareApp, DepthAndHoldNeedADepthMode) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_EQ(r.cmd("depth 3"), "error depth needs ALT_HOLD or POSHOLD (mode is STABILIZE)");
  EXPECT_EQ(r.cmd("hold"), "ok hold");
  EXPECT_EQ(r.cmd("mode ALT_HOLD").rfind("error", 0), 0U) << "no depth source on this rig";
}

TEST(Commands, ParseMode) {
  using rov::fw::CommandKind;
  using rov::fw::FlightMode;
  auto p = [](const char* s) { return rov::fw::parse_command(s, std::strlen(s)); };
  const struct {
    const char* line;
    FlightMode mode;
  } good[] = {{"mode MANUAL", FlightMode::kManual},    {"mode stabilize", FlightMode::kStabilize},
              {"mode Alt_Hold", FlightMode::kAltHold}, {"  mode\tposhold \r", FlightMode::kPosHold},
              {"mode ACRO", FlightMode::kAcro},        {"mode AUTO", FlightMode::kAuto},
              {"mode GUIDED", FlightMode::kGuided},    {"mode CIRCLE", FlightMode::kCircle},
              {"mode SURFACE", FlightMode::kSurface},  {"mode MOTOR_DETECT", FlightMode::kMotorDetect},
              {"mode surftrak", FlightMode::kSurftrak}};
  for (const auto& g : good) {
    const auto c = p(g.line);
    EXPECT_EQ(c.kind, CommandKind::kMode) << g.line;
    EXPECT_EQ(c.mode, g.mode) << g.line;
  }
  for (const char* bad : {"mode", "mode ", "mode MANUALX", "mode MANUA", "mode MANUAL now", "mode 19", "mode ALT-HOLD",
                          "mode AVERYLONGMODENAMEINDEED", "MODE MANUAL"}) {
    const auto c = p(bad);
    EXPECT_EQ(c.kind, CommandKind::kInvalid) << bad;
    EXPECT_GT(std::strlen(c.error), 0U) << bad;
    EXPECT_EQ(std::strchr(c.error, '\n'), nullptr) << bad;
  }
  EXPECT_STREQ(p("mode").error, "mode needs one name, e.g. mode MANUAL");
  EXPECT_STREQ(p("mode FLY").error, "mode: unknown flight mode");
}

TEST(Commands, FlightModeNamesRoundTrip) {
  using rov::fw::FlightMode;
  for (FlightMode m : {FlightMode::kStabilize, FlightMode::kAcro, FlightMode::kAltHold, FlightMode::kAuto,
                       FlightMode::kGuided, FlightMode::kCircle, FlightMode::kSurface, FlightMode::kPosHold,
                       FlightMode::kManual, FlightMode::kMotorDetect, FlightMode::kSurftrak}) {
    FlightMode back = FlightMode::kAcro;
    ASSERT_TRUE(rov::fw::parse_flight_mode(rov::fw::to_string(m), back)) << rov::fw::to_string(m);
    EXPECT_EQ(back, m);
  }
  EXPECT_STREQ(rov::fw::to_string(FlightMode::kAltHold), "ALT_HOLD");
  EXPECT_STREQ(rov::fw::to_string(static_cast<FlightMode>(5)), "UNKNOWN");  // 5 is not an ArduSub mode here
  FlightMode m = FlightMode::kManual;
  EXPECT_FALSE(rov::fw::parse_flight_mode("UNKNOWN", m));
  EXPECT_FALSE(rov::fw::parse_flight_mode("", m));
  EXPECT_FALSE(rov::fw::parse_flight_mode(nullptr, m));
  EXPECT_EQ(m, FlightMode::kManual);
}

TEST(Commands, ParseMotorTest) {
  using rov::fw::CommandKind;
  auto p = [](const char* s) { return rov::fw::parse_command(s, std::strlen(s)); };
  auto c = p("motor-test 1 15 2");
  EXPECT_EQ(c.kind, CommandKind::kMotorTest);
  EXPECT_EQ(c.motor, 1);
  EXPECT_DOUBLE_EQ(c.throttle_pct, 15.0);
  EXPECT_DOUBLE_EQ(c.seconds, 2.0);
  c = p(" motor-test\t8  -12.5 0.25 \r");
  EXPECT_EQ(c.kind, CommandKind::kMotorTest);
  EXPECT_EQ(c.motor, 8);
  EXPECT_DOUBLE_EQ(c.throttle_pct, -12.5);
  EXPECT_DOUBLE_EQ(c.seconds, 0.25);
  c = p("motor-test 03 +100 3600");
  EXPECT_EQ(c.kind, CommandKind::kMotorTest);
  EXPECT_EQ(c.motor, 3);
  EXPECT_DOUBLE_EQ(c.throttle_pct, 100.0);
  EXPECT_DOUBLE_EQ(c.seconds, 3600.0);
  EXPECT_EQ(p("motor-test stop").kind, CommandKind::kMotorTestStop);
  EXPECT_EQ(p("motor-test 1 -100 1").kind, CommandKind::kMotorTest);

  const struct {
    const char* line;
    const char* error;
  } bad[] = {
      {"motor-test", "motor-test needs MOTOR THROTTLE_PCT SECONDS"},
      {"motor-test 1 15", "motor-test needs MOTOR THROTTLE_PCT SECONDS"},
      {"motor-test 1 15 2 4", "motor-test needs MOTOR THROTTLE_PCT SECONDS"},
      {"motor-test stop now", "motor-test needs MOTOR THROTTLE_PCT SECONDS"},
      {"motor-test 0 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test 100 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test -1 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test +1 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test 1.5 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test one 15 2", "motor-test: MOTOR must be a whole number 1..99"},
      {"motor-test 1 100.5 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 -101 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 15% 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 nan 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 1e1 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 -- 2", "motor-test: THROTTLE_PCT must be -100..100"},
      {"motor-test 1 15 0", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 0.0", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 -2", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 3600.5", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 2s", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 inf", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motor-test 1 15 1234567890123456789012345", "motor-test: SECONDS must be > 0 and <= 3600"},
      {"motortest 1 15 2", "unknown command"},
      {"motor-test1 15 2", "unknown command"},
  };
  for (const auto& b : bad) {
    const auto k = p(b.line);
    EXPECT_EQ(k.kind, CommandKind::kInvalid) << b.line;
    EXPECT_STREQ(k.error, b.error) << b.line;
    EXPECT_LE(std::strlen(k.error), 50U) << b.line;
  }
}

// --- The application on fakes -------------------------------------------------------------

TEST(FirmwareApp, DisarmedSendsZeroArmedControls) {
  Rig r;
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_EQ(r.bus.max_abs(), 0.0);
  EXPECT_EQ(r.bus.writes, 5);
  EXPECT_EQ(r.cmd("arm"), "ok armed");
  EXPECT_EQ(r.app->supervisor().state(), ArmState::kArmed);
  EXPECT_EQ(r.cmd("heading 90"), "ok heading 90.00");
  for (int k = 0; k < 10; ++k) r.tick();
  EXPECT_GT(r.bus.max_abs(), 0.0) << "a 73 deg heading error must command thrust";
  EXPECT_EQ(r.cmd("disarm"), "ok disarmed");
  r.tick();
  EXPECT_EQ(r.bus.max_abs(), 0.0);
}

TEST(FirmwareApp, ArmingRefusedWithoutMotionOrEscs) {
  Rig r;
  r.mru.silent = true;
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_EQ(r.cmd("arm"), "error no valid motion data");
  r.mru.silent = false;
  r.tick(0b100);  // ESC 3 never reported
  for (int k = 0; k < 20; ++k) r.tick(0b100);
  EXPECT_EQ(r.cmd("arm"), "error an ESC is not reporting");
}

TEST(FirmwareApp, MotionStaleGivesZeroThrustWithinThreePeriods) {
  Rig r;
  r.arm_and_turn(5);
  ASSERT_FALSE(::testing::Test::HasFailure());
  r.mru.silent = true;
  int periods_to_zero = 0;
  for (int k = 1; k <= 10; ++k) {
    r.tick();
    if (r.bus.max_abs() == 0.0) {
      periods_to_zero = k;
      break;
    }
  }
  EXPECT_GE(periods_to_zero, 1);
  EXPECT_LE(periods_to_zero, 3) << "zero thrust within 3 periods of the last sample";
  EXPECT_NE(r.app->supervisor().active() & rov::fw::kAlarmMotionStale, 0U);
  EXPECT_EQ(r.app->supervisor().state(), ArmState::kDisarmed);
  EXPECT_STREQ(r.app->supervisor().last_disarm_reason(), "motion data stale");
  r.mru.silent = false;
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_EQ(r.bus.max_abs(), 0.0) << "stays disarmed until the operator re-arms";
  EXPECT_NE(r.app->supervisor().latched() & rov::fw::kAlarmMotionStale, 0U) << "latched";
  EXPECT_EQ(r.cmd("clear"), "ok cleared");
  EXPECT_EQ(r.app->supervisor().latched() & rov::fw::kAlarmMotionStale, 0U);
}

// A frozen MRU (its backend's FreezeMonitor tripped): alarm mru_frozen and disarm in the same
// cycle, zero thrust, arming refused while it lasts, the alarm latched until `clear`.
TEST(FirmwareApp, FrozenMruDisarmsAtOnceAndRefusesArming) {
  Rig r;
  r.arm_and_turn(5);
  ASSERT_FALSE(::testing::Test::HasFailure());
  r.mru.frozen_values = true;
  r.tick();
  EXPECT_EQ(r.app->supervisor().state(), ArmState::kDisarmed) << "in the first cycle the backend says frozen";
  EXPECT_STREQ(r.app->supervisor().last_disarm_reason(), "motion data frozen");
  EXPECT_NE(r.app->supervisor().active() & rov::fw::kAlarmMruFrozen, 0U);
  EXPECT_EQ(r.bus.max_abs(), 0.0);
  EXPECT_NE(r.cmd("status").find("mru_frozen"), std::string::npos) << r.cmd("status");
  EXPECT_EQ(r.cmd("arm"), "error motion data frozen");
  r.mru.frozen_values = false;
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_EQ(r.app->supervisor().active() & rov::fw::kAlarmMruFrozen, 0U);
  EXPECT_NE(r.app->supervisor().latched() & rov::fw::kAlarmMruFrozen, 0U) << "latched";
  EXPECT_EQ(r.cmd("clear"), "ok cleared");
  EXPECT_EQ(r.cmd("arm"), "ok armed");
}

// A wind-up episode (the probe of issue 12: an MRU that did not respond to thrust, roll held
// at +10 deg) no longer carries into the next arm: a [controller.gate] error gate holds the
// estimates once the error has stayed large for window_s, and they change by a fraction of
// what the ungated law winds up; re-armed, the controller adapts again. The shipped file has
// the error gate off with its disturbance law (rov_firmware.toml says why); the gate is set
// here as a user who flies with it would: s_max 0.5 rad/s on the attitude (a 5.7 deg error
// held, lambda 5 rad/s), 2 s.
TEST(FirmwareApp, AWindUpEpisodeDoesNotCarryIntoTheNextArm) {
  auto episode = [](bool gate) {
    Rig r;
    if (gate) {
      r.cfg.controller.gate_s_max = {1.5, 1.5, 0.3, 0.5, 0.5, 0.5};
    } else {
      r.cfg.controller.gate_s_max.fill(0.0);
    }
    {
      r.app = std::make_unique<rov::fw::FirmwareApp>(r.cfg, r.mru, r.bus, &r.bus, nullptr, nullptr);
      EXPECT_EQ(r.app->init(r.now), "");
    }
    r.mru.heading_rad = 0.0;
    for (int k = 0; k < 3; ++k) r.tick();
    EXPECT_EQ(r.cmd("arm"), "ok armed");
    r.cmd("heading 0");
    const auto before = r.app->estimates();
    r.mru.roll_rad = 10.0 * M_PI / 180.0;  // held there, whatever is commanded
    bool closed = false;
    for (int k = 0; k < 1000; ++k) {  // 20 s
      r.tick();
      closed = closed || r.app->controller().error_gate_closed();
    }
    EXPECT_EQ(closed, gate);
    EXPECT_EQ(r.cmd("disarm"), "ok disarmed");
    const auto after = r.app->estimates();
    double change = 0.0;
    for (std::size_t j = 0; j < after.size(); ++j) change = std::max(change, std::fabs(after[j] - before[j]));
    // Next arm, the vehicle free again: the gate is open and the law adapts.
    r.mru.roll_rad = 0.0;
    r.tick();
    EXPECT_EQ(r.cmd("arm"), "ok armed");
    r.tick();
    EXPECT_FALSE(r.app->controller().error_gate_closed());
    return change;
  };
  const double free_change = episode(false);
  const double gated_change = episode(true);
  std::printf("MEASURED wind-up over 20 s held at +10 deg roll: max |delta theta^| %.4g ungated, %.4g gated\n",
              free_change, gated_change);
  ASSERT_GT(free_change, 0.0);
  EXPECT_LT(gated_change, 0.2 * free_change) << "gated " << gated_change << " ungated " << free_change;
}

TEST(FirmwareApp, OneSampleWithoutRollAmongGoodOnesIsDroppedAndCounted) {
  Rig r;
  r.arm_and_turn(5);
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (int round = 0; round < 3; ++round) {  // one bad sample, then good ones, three times
    r.mru.no_roll = true;
    r.tick();
    EXPECT_EQ(r.app->supervisor().state(), ArmState::kArmed) << "round " << round;
    EXPECT_GT(r.bus.max_abs(), 0.0) << "the last good sample is still fresh: keeps commanding";
    EXPECT_EQ(r.app->supervisor().active() & rov::fw::kAlarmMotionStale, 0U);
    r.mru.no_roll = false;
    for (int k = 0; k < 2; ++k) r.tick();
    EXPECT_EQ(r.app->supervisor().state(), ArmState::kArmed);
    EXPECT_GT(r.bus.max_abs(), 0.0);
  }
  EXPECT_EQ(r.app->state().mru_bad_frames, 3U) << "SYS_STATUS errors_count1";
  EXPECT_NE(r.cmd("status").find(" mru_unusable=3 "), std::string::npos) << r.reply;
  EXPECT_NE(std::string(r.reply).find(" stale_cycles=0 "), std::string::npos) << r.reply;
}

TEST(FirmwareApp, RunOfSamplesWithoutRollTripsTheStaleRuleWithinThreePeriods) {
  Rig r;
  r.arm_and_turn(5);
  ASSERT_FALSE(::testing::Test::HasFailure());
  r.mru.no_roll = true;
  int periods_to_zero = 0;
  for (int k = 1; k <= 10; ++k) {
    r.tick();
    if (r.bus.max_abs() == 0.0) {
      periods_to_zero = k;
      break;
    }
    EXPECT_EQ(r.app->supervisor().state(), ArmState::kArmed) << "period " << k;
  }
  EXPECT_EQ(periods_to_zero, 3) << "the stale rule: 3 periods without a usable sample";
  EXPECT_EQ(r.app->supervisor().state(), ArmState::kDisarmed);
  EXPECT_STREQ(r.app->supervisor().last_disarm_reason(), "motion data stale");
  EXPECT_EQ(r.app->state().mru_bad_frames, 3U);
  EXPECT_FALSE(r.app->state().motion_valid);
}

TEST(FirmwareApp, SilentEscIsMarkedFailedAfter300msAndLeftOutOfTheAllocation) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_EQ(r.cmd("arm"), "ok armed");
  r.cmd("heading 120");
  // ESC of thruster 1 (index 0) goes silent: its last report is at `silent_from`.
  const std::int64_t silent_from = r.now;
  int cycles = 0;
  while (r.app->supervisor().failed_mask() == 0U && cycles < 100) {
    r.tick(0b1);
    ++cycles;
  }
  const std::int64_t detected = r.now - silent_from;
  EXPECT_GT(detected, 300'000'000);
  EXPECT_LE(detected, 300'000'000 + kPeriod) << "within one period after the 300 ms timeout";
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0b1U);
  EXPECT_NE(r.app->supervisor().active() & rov::fw::kAlarmEscSilent, 0U);
  for (int k = 0; k < 5; ++k) r.tick(0b1);
  EXPECT_EQ(r.bus.last.thrust[0], 0.0) << "the failed thruster gets no share";
  EXPECT_GT(r.bus.max_abs(), 0.0) << "the others keep the heading";
  EXPECT_NE(r.cmd("status").find("esc1=silent"), std::string::npos) << r.reply;
  // The ESC reports again; after `clear` the thruster is back in the allocation.
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0b1U) << "failed marks latch until cleared";
  EXPECT_EQ(r.cmd("clear"), "ok cleared");
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0U);
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_NE(r.bus.last.thrust[0], 0.0) << "thruster 1 works again";
}

TEST(FirmwareApp, AnEscThatReportsButDoesNotFollowIsMarkedFailedAndLeftOutOfTheAllocation) {
  Rig r;
  r.arm_and_turn(50);
  ASSERT_FALSE(::testing::Test::HasFailure());
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0U) << "ESCs that follow (the fake's rpm model) are never judged";
  // Thruster 2's ESC keeps reporting, at -2053 rpm (15 N reverse on the simulator's telemetry
  // model) whatever it is commanded: the turn commands it forward, so the rpm predicted for its
  // command is far from it (a stuck forward rpm can sit inside the band of a forward command).
  r.bus.stuck_mask = 0b10;
  r.bus.escs[1].rpm = -2053;
  const std::int64_t from = r.now;
  int cycles = 0;
  while (r.app->supervisor().failed_mask() == 0U && cycles < 200) {
    r.tick();
    ++cycles;
  }
  const double detected_s = static_cast<double>(r.now - from) * 1e-9;
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0b10U);
  // follow_window_s 0.5 of the shipped configuration, plus the cycles where the command
  // happened to predict an rpm near -2053 (the score only grows outside the band).
  EXPECT_GE(detected_s, 0.5 - 1e-9);
  EXPECT_LE(detected_s, 1.5);
  EXPECT_NE(r.app->supervisor().active() & rov::fw::kAlarmEscNotFollowing, 0U);
  EXPECT_EQ(r.app->supervisor().active() & rov::fw::kAlarmEscSilent, 0U) << "it is not silent";
  EXPECT_EQ(r.app->supervisor().state(), ArmState::kArmed) << "7 thrusters still give the controlled DOFs";
  bool said = false;
  rov::fw::StatusText t;
  while (r.app->pop_status_text(t)) said = said || std::string(t.text) == "Thruster 2 failed: ESC not following";
  EXPECT_TRUE(said);
  for (int k = 0; k < 5; ++k) r.tick();
  EXPECT_EQ(r.bus.last.thrust[1], 0.0) << "the failed thruster gets no share";
  EXPECT_GT(r.bus.max_abs(), 0.0) << "the others keep the heading";
  EXPECT_NE(r.cmd("status").find("esc2=not_following,rpm=-2053"), std::string::npos) << r.reply;
  EXPECT_NE(r.cmd("status").find("alarms=esc_not_following"), std::string::npos) << r.reply;
  // Still stuck: `clear` puts it back, and it is judged again and failed again.
  EXPECT_EQ(r.cmd("clear"), "ok cleared");
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0U);
  for (int k = 0; k < 100 && r.app->supervisor().failed_mask() == 0U; ++k) r.tick();
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0b10U) << "still stuck: judged again";
  // Repaired (follows again): after `clear` it stays in service.
  r.bus.stuck_mask = 0;
  for (int k = 0; k < 3; ++k) r.tick();
  EXPECT_EQ(r.cmd("clear"), "ok cleared");
  for (int k = 0; k < 200; ++k) r.tick();
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0U);
  EXPECT_NE(r.bus.last.thrust[1], 0.0) << "thruster 2 works again";
}

TEST(FirmwareApp, TheFollowCheckCanBeSwitchedOff) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  cfg.esc_follow.enabled = false;
  Rig r(cfg);
  r.arm_and_turn(10);
  r.bus.stuck_mask = 0b10;
  r.bus.escs[1].rpm = 2053;
  for (int k = 0; k < 200; ++k) r.tick();
  EXPECT_EQ(r.app->supervisor().failed_mask(), 0U) << "[can] follow_check = false";
}

TEST(FirmwareApp, NonFiniteMeasurementGivesZeroInTheSameCycle) {
  Rig r;
  r.arm_and_turn(3);
  ASSERT_FALSE(::testing::Test::HasFailure());
  r.mru.nan_heading = true;
  r.tick();
  EXPECT_EQ(r.bus.max_abs(), 0.0) << "same cycle";
  r.mru.nan_heading = false;
  r.tick();
  EXPECT_NE(r.app->supervisor().latched() & rov::fw::kAlarmNonFinite, 0U);
}

TEST(FirmwareApp, OverrunIsCountedAndReported) {
  Rig r;
  r.tick();
  r.tick(0, true);
  r.tick(0, true);
  EXPECT_EQ(r.app->supervisor().overruns(), 2U);
  EXPECT_NE(r.app->supervisor().latched() & rov::fw::kAlarmOverrun, 0U);
  const std::string st = r.cmd("status");
  const auto at = st.find("latched=");
  ASSERT_NE(at, std::string::npos) << st;
  EXPECT_NE(st.substr(at, st.find(' ', at) - at).find("overrun"), std::string::npos) << st;
}

TEST(FirmwareApp, StatusReportsEscTelemetry) {
  Rig r;
  r.bus.stuck_mask = 0b100;  // the test sets the rpm
  r.bus.escs[2].rpm = 1234;
  r.bus.escs[2].voltage_v = 15.5F;
  r.tick();
  const std::string s = r.cmd("status");
  EXPECT_EQ(s.rfind("status state=disarmed", 0), 0U) << s;
  EXPECT_NE(s.find("esc3=alive,rpm=1234,V=15.50"), std::string::npos) << s;
  EXPECT_EQ(r.cmd("fly"), "error unknown command");
}

TEST(Telemetry, NothingLostAtACleanStop) {
  const std::string path =
      std::filesystem::temp_directory_path() / ("rov_telemetry_test-" + std::to_string(::getpid()) + ".csv");
  std::filesystem::remove(path);
  {
    rov::fw::TelemetryLog log;
    ASSERT_EQ(log.start(path, 0), "");
    for (int k = 0; k < 5000; ++k) {
      rov::fw::TelemetryRecord rec;
      rec.t_ns = k * kPeriod;
      rec.eta[5] = static_cast<float>(k);
      ASSERT_TRUE(log.push(rec));
    }
    log.stop();
    EXPECT_EQ(log.written(), 5000U);
    EXPECT_EQ(log.dropped(), 0U);
  }
  std::ifstream f(path);
  std::string line, last;
  int lines = 0;
  while (std::getline(f, line)) {
    ++lines;
    last = line;
  }
  EXPECT_EQ(lines, 5001);  // header + every record
  EXPECT_EQ(last.rfind("99.980,0,0", 0), 0U) << last;
  std::filesystem::remove(path);
}

TEST(Telemetry, AFullRingDropsAndCountsInsteadOfBlocking) {
  const std::string path =
      std::filesystem::temp_directory_path() / ("rov_telemetry_full-" + std::to_string(::getpid()) + ".csv");
  std::filesystem::remove(path);
  rov::fw::TelemetryLog log;
  ASSERT_EQ(log.start(path, 0), "");
  int dropped = 0;
  for (int k = 0; k < 3 * static_cast<int>(rov::fw::TelemetryLog::kCapacity); ++k) {
    dropped += log.push(rov::fw::TelemetryRecord{}) ? 0 : 1;
  }
  log.stop();
  EXPECT_EQ(log.dropped(), static_cast<std::uint64_t>(dropped));
  EXPECT_EQ(log.written() + log.dropped(), 3U * rov::fw::TelemetryLog::kCapacity);
  std::filesystem::remove(path);
}

struct BadCfg {
  const char* from;
  const char* to;
  const char* key;
  const char* says;
};
class BrokenFirmwareConfig : public ::testing::TestWithParam<BadCfg> {};

TEST_P(BrokenFirmwareConfig, NamesFileLineAndKey) {
  const BadCfg c = GetParam();
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(c.from);
  ASSERT_NE(at, std::string::npos) << c.from;
  text.replace(at, std::strlen(c.from), c.to);
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  // Same folder as the shipped file, so its relative vehicle path resolves.
  const std::string p = std::string(ROV_SOURCE_DIR) + "/firmware/.test_broken_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(p) << text;
  rov::fw::FirmwareConfig cfg;
  std::string err;
  const bool ok = rov::fw::load_firmware_config(p, cfg, err);
  std::filesystem::remove(p);
  ASSERT_FALSE(ok);
  EXPECT_EQ(err.rfind(p + ":" + std::to_string(line) + ": " + c.key + ": ", 0), 0U) << err;
  EXPECT_NE(err.find(c.says), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenFirmwareConfig,
    ::testing::Values(BadCfg{"node_id = 10 ", "node_id = 300 ", "can.node_id", "out of range"},
                      BadCfg{"protocol = \"psxn\"", "protocol = \"nmea\"", "mru.protocol", "psxn"},
                      BadCfg{"baud = 115200", "baud = 100000", "mru.baud", "standard rate"},
                      BadCfg{"dofs = [\"roll\", \"pitch\", \"yaw\"]", "dofs = [\"z\", \"yaw\"]", "controller.dofs",
                             "z needs a depth sensor"},
                      BadCfg{"dofs = [\"roll\", \"pitch\", \"yaw\"]", "dofs = [\"x\", \"y\", \"yaw\"]",
                             "controller.dofs", "x and y need a DVL"},
                      BadCfg{"rate_hz = 50.0", "rate_hz = 5000.0", "firmware.rate_hz", "out of range"},
                      BadCfg{"esc_timeout_ms = 300", "esc_timeout_msec = 300", "can.esc_timeout_msec", "unknown key"},
                      BadCfg{"freeze_window_s = 1.0", "freeze_window_s = 5.0", "mru.freeze_window_s", "out of range"},
                      BadCfg{"freeze_tolerance_deg = 1.0", "freeze_tolerance_deg = 0", "mru.freeze_tolerance_deg",
                             "out of range"},
                      BadCfg{"sigma_1_s = 0.001", "sigma_1_s = -0.001", "controller.robust.sigma_1_s", "out of range"},
                      BadCfg{"follow_window_s = 0.5", "follow_window_s = 0.0", "can.follow_window_s", "out of range"},
                      BadCfg{"follow_max_rpm = 3900", "follow_max_rpm = -1", "can.follow_max_rpm", "out of range"},
                      BadCfg{"follow_check = true", "follow_check = 1", "can.follow_check", "true or false"},
                      BadCfg{"follow_lag_s = 0.2", "follow_lags = 0.2", "can.follow_lags", "unknown key"}));

TEST(FirmwareConfigFile, TheShippedFollowCheckIsTheDocumentedOne) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  const rov::fw::EscFollowConfig dflt;
  EXPECT_TRUE(cfg.esc_follow.enabled);
  EXPECT_DOUBLE_EQ(cfg.esc_follow.max_rpm, dflt.max_rpm);
  EXPECT_DOUBLE_EQ(cfg.esc_follow.tolerance_rpm, dflt.tolerance_rpm);
  EXPECT_DOUBLE_EQ(cfg.esc_follow.tolerance_share, dflt.tolerance_share);
  EXPECT_DOUBLE_EQ(cfg.esc_follow.lag_s, dflt.lag_s);
  EXPECT_DOUBLE_EQ(cfg.esc_follow.window_s, dflt.window_s);
}

// [depth], [dvl], [nav] appended to the shipped file: values taken, errors named.
std::string load_with(const std::string& extra, const char* dofs_from, const char* dofs_to,
                      rov::fw::FirmwareConfig& cfg) {
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (dofs_from != nullptr) text.replace(text.find(dofs_from), std::strlen(dofs_from), dofs_to);
  text += "\n" + extra;
  const std::string p = std::string(ROV_SOURCE_DIR) + "/firmware/.test_nav_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(p) << text;
  std::string err;
  const bool ok = rov::fw::load_firmware_config(p, cfg, err);
  std::filesystem::remove(p);
  return ok ? "" : err;
}

TEST(FirmwareConfigFile, DepthDvlAndNavSections) {
  rov::fw::FirmwareConfig cfg;
  const char* dofs = "dofs = [\"roll\", \"pitch\", \"yaw\"]";
  EXPECT_EQ(load_with("[depth]\ndevice = \"/dev/i2c-3\"\nosr = 4096\nfluid_density_kg_m3 = 1029.0\n"
                      "[dvl]\naddress = \"10.0.0.5\"\nlever_arm_m = [0.1, 0.0, 0.2]\nmounting_rpy_deg = [0, 0, 45]\n"
                      "[nav]\nxy_std_max_m = 2.0\n",
                      dofs, "dofs = [\"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\"]", cfg),
            "");
  EXPECT_TRUE(cfg.depth.enabled);
  EXPECT_EQ(cfg.depth.device, "/dev/i2c-3");
  EXPECT_EQ(cfg.depth.osr, 4096);
  EXPECT_DOUBLE_EQ(cfg.depth.fluid_density_kg_m3, 1029.0);
  EXPECT_TRUE(cfg.dvl.enabled);
  EXPECT_FALSE(cfg.dvl.serial);
  EXPECT_EQ(cfg.dvl.address, "10.0.0.5");
  EXPECT_DOUBLE_EQ(cfg.dvl.lever_arm_m[2], 0.2);
  EXPECT_DOUBLE_EQ(cfg.dvl.mounting_rpy_deg[2], 45.0);
  EXPECT_DOUBLE_EQ(cfg.nav.xy_std_max_m, 2.0);
  EXPECT_EQ(cfg.controller.dof_mask, 0b111111U);
  const struct {
    const char* extra;
    const char* says;
  } bad[] = {
      {"[depth]\nosr = 1000\n", "depth.osr: must be 256"},
      {"[depth]\ndevice = \"\"\n", "depth.device: must not be empty"},
      {"[depth]\ntransfers = \"spi\"\n", "depth.transfers"},
      {"[depth]\nfluid_density = 997\n", "unknown key"},
      {"[dvl]\naddress = \"waterlinked-dvl.local\"\n", "dvl.address: must be a numeric"},
      {"[dvl]\ntransport = \"serial\"\n", "dvl.device: needed with transport"},
      {"[dvl]\nlever_arm_m = [0.1, 0.2]\n", "dvl.lever_arm_m"},
      {"[nav]\nxy_std_max_m = 1.0\nxy_std_resume_m = 1.5\n", "nav.xy_std_resume_m: must not exceed"},
  };
  for (const auto& b : bad) {
    rov::fw::FirmwareConfig c;
    const std::string err = load_with(b.extra, nullptr, nullptr, c);
    EXPECT_NE(err.find(b.says), std::string::npos) << b.extra << " -> " << err;
  }
  // z with a depth sensor but x, y without a DVL: refused.
  rov::fw::FirmwareConfig c2;
  EXPECT_NE(load_with("[depth]\n", dofs, "dofs = [\"x\", \"y\", \"z\", \"yaw\"]", c2).find("x and y need a DVL"),
            std::string::npos);
  rov::fw::FirmwareConfig c3;
  EXPECT_EQ(load_with("[depth]\n", dofs, "dofs = [\"z\", \"roll\", \"pitch\", \"yaw\"]", c3), "");
  EXPECT_EQ(c3.controller.dof_mask, 0b111100U);
}

TEST(FirmwareConfigFile, ShippedConfigLoads) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  EXPECT_EQ(cfg.vehicle.thrusters.size(), 8U);
  EXPECT_EQ(cfg.controller.dof_mask, 0b111000U);
  EXPECT_EQ(cfg.node_id, 10);
  EXPECT_DOUBLE_EQ(cfg.controller.sigma_1_s, 0.001) << "the default chosen from the one-hour table (README)";
  EXPECT_DOUBLE_EQ(cfg.mru_freeze.window_s, 1.0);
  EXPECT_NEAR(cfg.mru_freeze.abs_tol_rad, M_PI / 180.0, 1e-15);
  EXPECT_EQ(cfg.mru_freeze.stuck_samples, 0U);
}

}  // namespace
