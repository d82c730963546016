// Firmware logic on HAL fakes and a fake clock: loop deadlines, failsafes and their timing,
// arming, operator commands, telemetry, configuration errors.
#include <gtest/gtest.h>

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
#include "commands.hpp"
#include "firmware_config.hpp"
#include "rt_loop.hpp"
#include "supervisor.hpp"
#include "telemetry.hpp"

namespace {

using rov::fw::ArmState;
constexpr std::int64_t kPeriod = 20'000'000;  // 50 Hz
const std::string kConfig = std::string(ROV_SOURCE_DIR) + "/firmware/rov_firmware.toml";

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
}

// --- The application on fakes -------------------------------------------------------------

class FakeMru final : public rov::hal::MotionSensor {
 public:
  bool silent = false;
  bool nan_heading = false;
  double heading_rad = 0.3;
  std::int64_t t = 0;
  rov::hal::Status read(rov::hal::MotionSample& out) override {
    if (silent) return rov::hal::Status::kNoData;
    out = rov::hal::MotionSample{};
    out.stamp_ns = t;
    out.eta[5] = nan_heading ? std::numeric_limits<double>::quiet_NaN() : heading_rad;
    out.valid_mask = (1U << 3) | (1U << 4) | (1U << 5) | (1U << 9) | (1U << 10) | (1U << 11);
    return rov::hal::Status::kOk;
  }
};

class FakeBus final : public rov::hal::ThrusterOutput, public rov::hal::EscMonitor {
 public:
  rov::hal::ThrusterSetpoints last{};
  int writes = 0;
  std::array<rov::hal::EscTelemetry, 8> escs{};
  rov::hal::Status write(const rov::hal::ThrusterSetpoints& sp) override {
    last = sp;
    ++writes;
    return rov::hal::Status::kOk;
  }
  [[nodiscard]] std::size_t thruster_count() const override { return 8; }
  [[nodiscard]] std::size_t esc_count() const override { return 8; }
  [[nodiscard]] rov::hal::EscTelemetry esc(std::size_t i) const override { return escs[i]; }
  void report(std::int64_t now, std::uint32_t silent_mask = 0) {
    for (std::size_t j = 0; j < 8; ++j) {
      if ((silent_mask >> j) & 1U) continue;
      escs[j].ever_seen = true;
      escs[j].last_seen_ns = now;
    }
  }
  [[nodiscard]] double max_abs() const {
    double m = 0;
    for (std::size_t j = 0; j < last.count; ++j) m = std::max(m, std::fabs(last.thrust[j]));
    return m;
  }
};

struct Rig {
  rov::fw::FirmwareConfig cfg;
  FakeMru mru;
  FakeBus bus;
  std::unique_ptr<rov::fw::FirmwareApp> app;
  std::int64_t now = 5'000'000'000;
  char reply[1024] = {};
  Rig() {
    std::string err;
    EXPECT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
    app = std::make_unique<rov::fw::FirmwareApp>(cfg, mru, bus, &bus, nullptr, nullptr);
    EXPECT_EQ(app->init(now), "");
  }
  void tick(std::uint32_t silent_escs = 0, bool overran = false) {
    now += kPeriod;
    mru.t = now;
    bus.report(now, silent_escs);
    app->cycle(now, 0.02, overran, 0);
  }
  std::string cmd(const char* line) {
    app->command(rov::fw::parse_command(line, std::strlen(line)), now, reply, sizeof reply);
    return reply;
  }
};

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
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_EQ(r.cmd("arm"), "ok armed");
  r.cmd("heading 120");
  for (int k = 0; k < 5; ++k) r.tick();
  ASSERT_GT(r.bus.max_abs(), 0.0);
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

TEST(FirmwareApp, NonFiniteMeasurementGivesZeroInTheSameCycle) {
  Rig r;
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_EQ(r.cmd("arm"), "ok armed");
  r.cmd("heading 120");
  for (int k = 0; k < 3; ++k) r.tick();
  ASSERT_GT(r.bus.max_abs(), 0.0);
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
  r.bus.escs[2].rpm = 1234;
  r.bus.escs[2].voltage_v = 15.5F;
  r.tick();
  const std::string s = r.cmd("status");
  EXPECT_EQ(s.rfind("status state=disarmed", 0), 0U) << s;
  EXPECT_NE(s.find("esc3=alive,rpm=1234,V=15.50"), std::string::npos) << s;
  EXPECT_EQ(r.cmd("fly"), "error unknown command");
}

TEST(Telemetry, NothingLostAtACleanStop) {
  const std::string path = std::filesystem::temp_directory_path() / "rov_telemetry_test.csv";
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
  const std::string path = std::filesystem::temp_directory_path() / "rov_telemetry_full.csv";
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
                             "position sensor"},
                      BadCfg{"rate_hz = 50.0", "rate_hz = 5000.0", "firmware.rate_hz", "out of range"},
                      BadCfg{"esc_timeout_ms = 300", "esc_timeout_msec = 300", "can.esc_timeout_msec", "unknown key"}));

TEST(FirmwareConfigFile, ShippedConfigLoads) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  EXPECT_EQ(cfg.vehicle.thrusters.size(), 8U);
  EXPECT_EQ(cfg.controller.dof_mask, 0b111000U);
  EXPECT_EQ(cfg.node_id, 10);
}

}  // namespace
