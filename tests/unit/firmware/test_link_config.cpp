// The configuration file's [pilot] and [mavlink] tables: defaults, the shipped values, and
// errors naming file, line and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware_config.hpp"

namespace {

const std::string kConfig = std::string(ROV_SOURCE_DIR) + "/firmware/rov_firmware.toml";

TEST(LinkConfig, ShippedValues) {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  ASSERT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  EXPECT_TRUE(cfg.mavlink.enabled);
  EXPECT_EQ(cfg.mavlink.bind, "0.0.0.0");
  EXPECT_EQ(cfg.mavlink.port, 14550);
  EXPECT_EQ(cfg.mavlink.topside, "");
  EXPECT_EQ(cfg.mavlink.sysid, 1);
  EXPECT_EQ(cfg.mavlink.compid, 1);
  EXPECT_EQ(cfg.mavlink.gcs_sysid, 255);
  EXPECT_EQ(cfg.mavlink.rx_budget, 256);
  const rov::fw::OperatorParams d;
  EXPECT_EQ(cfg.initial_mode, rov::fw::FlightMode::kStabilize);
  EXPECT_DOUBLE_EQ(cfg.pilot.pilot_gain, d.pilot_gain);
  EXPECT_DOUBLE_EQ(cfg.pilot.pilot_gain_min, d.pilot_gain_min);
  EXPECT_DOUBLE_EQ(cfg.pilot.pilot_gain_max, d.pilot_gain_max);
  EXPECT_EQ(cfg.pilot.pilot_gain_steps, d.pilot_gain_steps);
  EXPECT_DOUBLE_EQ(cfg.pilot.max_yaw_rate_deg_s, d.max_yaw_rate_deg_s);
  EXPECT_EQ(cfg.pilot.fs_pilot_input, rov::fw::FailsafeAction::kDisarm);
  EXPECT_EQ(cfg.pilot.fs_gcs, rov::fw::FailsafeAction::kDisarm);
  EXPECT_DOUBLE_EQ(cfg.pilot.fs_gcs_timeout_s, 5.0);
  EXPECT_DOUBLE_EQ(cfg.pilot.motor_test_max_throttle_pct, 30.0);
}

std::string write_variant(const char* from, const char* to, long& line) {
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at == std::string::npos) return "";
  text.replace(at, std::strlen(from), to);
  line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  const std::string p = std::string(ROV_SOURCE_DIR) + "/firmware/.test_link_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(p) << text;
  return p;
}

TEST(LinkConfig, ValuesAreRead) {
  long line = 0;
  const std::string p = write_variant("topside = \"\"", "topside = \"192.168.2.1:14550\"\nport = 0", line);
  const std::string p2 = p;  // same file, more edits below
  {
    std::ifstream in(p);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("port = 14550"), 12, "#");
    text.replace(text.find("fs_gcs = \"disarm\""), 17, "fs_gcs = \"warn\"");
    text.replace(text.find("initial_mode = \"stabilize\""), 26, "initial_mode = \"MANUAL\"");
    std::ofstream(p2) << text;
  }
  rov::fw::FirmwareConfig cfg;
  std::string err;
  const bool ok = rov::fw::load_firmware_config(p2, cfg, err);
  std::filesystem::remove(p2);
  ASSERT_TRUE(ok) << err;
  EXPECT_EQ(cfg.mavlink.topside, "192.168.2.1:14550");
  EXPECT_EQ(cfg.mavlink.port, 0);
  EXPECT_EQ(cfg.pilot.fs_gcs, rov::fw::FailsafeAction::kWarn);
  EXPECT_EQ(cfg.initial_mode, rov::fw::FlightMode::kManual);
}

struct Bad {
  const char* from;
  const char* to;
  const char* key;
  const char* says;
};
class BrokenLinkConfig : public ::testing::TestWithParam<Bad> {};

TEST_P(BrokenLinkConfig, NamesFileLineAndKey) {
  const Bad c = GetParam();
  long line = 0;
  const std::string p = write_variant(c.from, c.to, line);
  ASSERT_FALSE(p.empty());
  rov::fw::FirmwareConfig cfg;
  std::string err;
  const bool ok = rov::fw::load_firmware_config(p, cfg, err);
  std::filesystem::remove(p);
  ASSERT_FALSE(ok);
  EXPECT_EQ(err.rfind(p + ":" + std::to_string(line) + ": " + c.key + ": ", 0), 0U) << err;
  EXPECT_NE(err.find(c.says), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenLinkConfig,
    ::testing::Values(
        Bad{"gain = 0.5 ", "gain = 2.0 ", "pilot.gain", "out of range"},
        Bad{"gain = 0.5 ", "gain = 0.2 ", "pilot.gain", "within"},
        Bad{"gain_min = 0.25", "gain_min = 0.9", "pilot.gain_min", "out of range"},
        Bad{"gain_steps = 4", "gain_steps = 2.5", "pilot.gain_steps", ""},
        Bad{"fs_pilot_input = \"disarm\"", "fs_pilot_input = \"surface\"", "pilot.fs_pilot_input",
            "\"disarm\", \"warn\" or \"disabled\""},
        Bad{"fs_pilot_timeout_s = 3.0", "fs_pilot_timeout_s = 10.0", "pilot.fs_pilot_timeout_s", "out of range"},
        Bad{"motor_test_max_throttle_pct = 30.0", "motor_test_max_throttle_pct = 150.0",
            "pilot.motor_test_max_throttle_pct", "out of range"},
        Bad{"initial_mode = \"stabilize\"", "initial_mode = \"hover\"", "pilot.initial_mode", "unknown flight mode"},
        Bad{"port = 14550", "port = 70000", "mavlink.port", "out of range"},
        Bad{"bind = \"0.0.0.0\"", "bind = \"localhost\"", "mavlink.bind", "numeric"},
        Bad{"topside = \"\"", "topside = \"192.168.2.1\"", "mavlink.topside", "IP:PORT"},
        Bad{"topside = \"\"", "topside = \"192.168.2.1:0\"", "mavlink.topside", "IP:PORT"},
        Bad{"gcs_sysid = 255", "gcs_sysid = 1", "mavlink.gcs_sysid", "differ"},
        Bad{"rx_budget = 256", "rx_budget = 1025", "mavlink.rx_budget", "out of range"},
        Bad{"rx_budget = 256", "rx_budgets = 32", "mavlink.rx_budgets", "unknown key"}));

}  // namespace
