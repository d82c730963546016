// HAL fakes and a fake-clocked rig around FirmwareApp, shared by the firmware unit tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "app.hpp"
#include "commands.hpp"
#include "firmware_config.hpp"
#include "rov/core/thrust_curve.hpp"

namespace rov::fw::testing {

constexpr std::int64_t kPeriod = 20'000'000;  // 50 Hz
inline const std::string kConfig = std::string(ROV_SOURCE_DIR) + "/firmware/rov_firmware.toml";

class FakeMru final : public rov::hal::MotionSensor {
 public:
  bool silent = false;
  bool nan_heading = false;
  bool no_roll = false;  ///< the sample's roll is not valid (an MRU telegram with a bad roll field)
  double heading_rad = 0.3;
  double roll_rad = 0.0;  ///< held whatever is commanded (a vehicle that does not respond)
  std::int64_t t = 0;
  bool frozen_values = false;  ///< as the serial backend when its FreezeMonitor trips: kInvalid, frozen()
  [[nodiscard]] bool frozen() const override { return frozen_values; }
  rov::hal::Status read(rov::hal::MotionSample& out) override {
    if (silent) return rov::hal::Status::kNoData;
    if (frozen_values) return rov::hal::Status::kInvalid;
    out = rov::hal::MotionSample{};
    out.stamp_ns = t;
    out.eta[5] = nan_heading ? std::numeric_limits<double>::quiet_NaN() : heading_rad;
    out.eta[3] = roll_rad;
    out.valid_mask = (1U << 3) | (1U << 4) | (1U << 5) | (1U << 9) | (1U << 10) | (1U << 11);
    if (no_roll) out.valid_mask = static_cast<std::uint16_t>(out.valid_mask & ~(1U << 3));
    return rov::hal::Status::kOk;
  }
};

class FakeBus final : public rov::hal::ThrusterOutput, public rov::hal::EscMonitor {
 public:
  rov::hal::ThrusterSetpoints last{};
  int writes = 0;
  std::array<rov::hal::EscTelemetry, 8> escs{};
  /// Each report carries the rpm of the last command (rpm linear in the command beyond the
  /// T200's deadband, 3900 rpm at full: sim_host/vehicles/BLUEROV2_HEAVY.md 5.6 c), as an ESC
  /// that follows; a bit set here: that ESC keeps the rpm the test put in `escs` (stuck).
  std::uint32_t stuck_mask = 0;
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
      if ((stuck_mask >> j) & 1U) continue;
      const double u = j < last.count ? rov::core::ThrustCurve<double>{}.command(last.thrust[j]) : 0.0;
      const double x = std::clamp((std::fabs(u) - 0.07) / 0.93, 0.0, 1.0);
      escs[j].rpm = static_cast<std::int32_t>(std::lround((u < 0.0 ? -3900.0 : 3900.0) * x));
    }
  }
  [[nodiscard]] double max_abs() const {
    double m = 0;
    for (std::size_t j = 0; j < last.count; ++j) m = std::max(m, std::fabs(last.thrust[j]));
    return m;
  }
};

/// Bus state for the supervisor (FirmwareApp's `bus`): bus-off when the test says so.
class FakeBusHealth final : public rov::fw::BusHealth {
 public:
  bool off = false;
  [[nodiscard]] bool bus_off() const override { return off; }
};

/// Pops every queued STATUSTEXT, newline-separated. Each must fit STATUSTEXT.text's 50
/// characters uncut: the app counts a text its formatting had to cut (the text buffer holds
/// 50, so the length of what comes out cannot show it).
inline std::string drain_texts(rov::fw::FirmwareApp& app) {
  std::string all;
  rov::fw::StatusText t;
  while (app.pop_status_text(t)) {
    EXPECT_LE(std::strlen(t.text), 50U);
    all += t.text;
    all += '\n';
  }
  EXPECT_EQ(app.status_texts_truncated(), 0U) << "a STATUSTEXT longer than 50 characters was cut; texts:\n" << all;
  return all;
}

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
  /// With a configuration of the test's (loaded from kConfig and changed).
  explicit Rig(const rov::fw::FirmwareConfig& c) : cfg(c) {
    app = std::make_unique<rov::fw::FirmwareApp>(cfg, mru, bus, &bus, nullptr, nullptr);
    EXPECT_EQ(app->init(now), "");
  }
  void tick(std::uint32_t silent_escs = 0, bool overran = false) {
    now += kPeriod;
    mru.t = now;
    bus.report(now, silent_escs);
    app->cycle(now, 0.02, overran, 0);
  }
  /// Armed and turning to heading 120 for `ticks` cycles, with thrust on the bus.
  void arm_and_turn(int ticks) {
    for (int k = 0; k < 3; ++k) tick();
    EXPECT_EQ(cmd("arm"), "ok armed");
    cmd("heading 120");
    for (int k = 0; k < ticks; ++k) tick();
    EXPECT_GT(bus.max_abs(), 0.0);
  }
  /// Armed after a GCS heartbeat and neutral sticks: the link failsafes are in force.
  void arm_with_link() {
    for (int k = 0; k < 3; ++k) tick();
    app->gcs_heartbeat(now);
    app->manual_control(rov::fw::PilotSticks{}, now);
    EXPECT_TRUE(app->arm(true, false, true, now).ok());
  }
  std::string cmd(const char* line) {
    app->command(rov::fw::parse_command(line, std::strlen(line)), now, reply, sizeof reply);
    return reply;
  }
};

}  // namespace rov::fw::testing
