// Unit tests of the HIL pilot (sim_host/hil/pilot.hpp): the [[pilot]] loader's values and its
// "FILE:LINE: pilot[i].KEY" errors, the sticks in effect over time, the per-tick schedule
// (commands once, heartbeat every 25th tick, the stop_* drills) and the endpoint parser.
// The packets themselves are decoded by pymavlink in pilot_pymavlink.py.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pilot.hpp"
#include "scenario.hpp"

namespace {

using rov::sim::hil::PilotDatagram;
using rov::sim::hil::PilotSchedule;
using rov::sim::hil::PilotSpec;

std::string write_tmp(const std::string& name, const std::string& text) {
  // The process id keeps test cases that ctest runs in parallel off each other's files.
  const std::string path = ::testing::TempDir() + std::to_string(::getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

PilotSpec load_ok(const std::string& text) {
  PilotSpec s;
  std::string err;
  EXPECT_TRUE(rov::sim::hil::load_pilot_spec(write_tmp("pilot_ok.toml", text), s, err)) << err;
  return s;
}

/// The error after "FILE:".
std::string load_error(const std::string& text) {
  const std::string path = write_tmp("pilot_bad.toml", text);
  PilotSpec s;
  std::string err;
  EXPECT_FALSE(rov::sim::hil::load_pilot_spec(path, s, err));
  EXPECT_EQ(err.rfind(path + ":", 0), 0U) << err;
  return err.substr(path.size() + 1);
}

constexpr const char* kRows = R"([[pilot]]
t_s = 0.0
mode = "STABILIZE"
arm = true
[[pilot]]
t_s = 1.0
r = 500
x = -1000
y = 1000
z = 0
buttons = 65544
[[pilot]]
t_s = 2.0
stop_sticks = true
[[pilot]]
t_s = 3.0
mode = "MANUAL"
[[pilot]]
t_s = 4.0
stop_sticks = false
stop_heartbeat = true
arm = false
)";

TEST(HilPilot, ParsesRowsAndInheritsTheDrills) {
  const PilotSpec s = load_ok(kRows);
  ASSERT_EQ(s.rows.size(), 5U);
  EXPECT_TRUE(s.rows[0].has_mode);
  EXPECT_EQ(s.rows[0].mode, 0U);
  EXPECT_EQ(s.rows[0].arm, 1);
  EXPECT_EQ(s.rows[0].z, 500);  // neutral default
  EXPECT_FALSE(s.rows[1].has_mode);
  EXPECT_EQ(s.rows[1].arm, -1);
  EXPECT_EQ(s.rows[1].x, -1000);
  EXPECT_EQ(s.rows[1].y, 1000);
  EXPECT_EQ(s.rows[1].z, 0);
  EXPECT_EQ(s.rows[1].r, 500);
  EXPECT_EQ(s.rows[1].buttons, 65544U);
  EXPECT_TRUE(s.rows[2].stop_sticks);
  EXPECT_TRUE(s.rows[3].stop_sticks);  // inherited from the row before
  EXPECT_EQ(s.rows[3].mode, 19U);
  EXPECT_FALSE(s.rows[4].stop_sticks);
  EXPECT_TRUE(s.rows[4].stop_heartbeat);
  EXPECT_EQ(s.rows[4].arm, 0);
}

TEST(HilPilot, SticksInEffect) {
  const PilotSpec s = load_ok(kRows);
  auto in = rov::sim::hil::pilot_input_at(s, -1.0);  // before scenario time 0: neutral, link up
  EXPECT_EQ(in.x, 0);
  EXPECT_EQ(in.z, 500);
  EXPECT_TRUE(in.send_sticks);
  EXPECT_TRUE(in.send_heartbeat);
  in = rov::sim::hil::pilot_input_at(s, 1.5);
  EXPECT_EQ(in.r, 500);
  EXPECT_EQ(in.buttons, 65544U);
  in = rov::sim::hil::pilot_input_at(s, 0.999);  // steps, no interpolation
  EXPECT_EQ(in.r, 0);
  EXPECT_FALSE(rov::sim::hil::pilot_input_at(s, 2.0).send_sticks);
  EXPECT_TRUE(rov::sim::hil::pilot_input_at(s, 2.0).send_heartbeat);
  EXPECT_TRUE(rov::sim::hil::pilot_input_at(s, 4.5).send_sticks);
  EXPECT_FALSE(rov::sim::hil::pilot_input_at(s, 4.5).send_heartbeat);
}

TEST(HilPilot, ScheduleSendsCommandsOnceAndHeartbeatsAt1Hz) {
  const PilotSpec s = load_ok(kRows);
  PilotSchedule sched(s);
  PilotDatagram out[PilotSchedule::kMaxPerTick];
  int sticks = 0, beats = 0;
  std::vector<std::pair<double, std::uint16_t>> cmds;
  // Scenario time 0 at tick 10 (0.4 s after the start), 6 s of ticks.
  for (std::int64_t k = 0; k < 10 + 150; ++k) {
    const double t = k < 10 ? -1.0 : static_cast<double>(k - 10) * 0.04;
    const std::size_t n = sched.tick(k, t, out, PilotSchedule::kMaxPerTick);
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i].kind == PilotDatagram::kManualControl) {
        ++sticks;
        EXPECT_FALSE(t >= 2.0 && t < 4.0) << "sticks during stop_sticks at t=" << t;
      }
      if (out[i].kind == PilotDatagram::kHeartbeat) {
        ++beats;
        EXPECT_EQ(k % 25, 0);
        EXPECT_LT(t, 4.0) << "heartbeat after stop_heartbeat";
      }
      if (out[i].kind == PilotDatagram::kCommandLong) {
        cmds.emplace_back(t, out[i].command);
        if (out[i].command == 176) {
          EXPECT_FLOAT_EQ(out[i].param1, 1.0F);  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        }
      }
    }
  }
  // Commands: STABILIZE + arm at t 0 (mode first), MANUAL at 3, disarm at 4: once each.
  ASSERT_EQ(cmds.size(), 4U);
  EXPECT_EQ(cmds[0], std::make_pair(0.0, std::uint16_t{176}));
  EXPECT_EQ(cmds[1], std::make_pair(0.0, std::uint16_t{400}));
  EXPECT_EQ(cmds[2].second, 176);
  EXPECT_NEAR(cmds[2].first, 3.0, 0.04 + 1e-9);
  EXPECT_EQ(cmds[3].second, 400);
  // Sticks every tick except 2 s <= t < 4 s (50 ticks); heartbeats at ticks 0, 25, ..., 100
  // (t < 4 s = tick 110).
  EXPECT_EQ(sticks, 160 - 50);
  EXPECT_EQ(beats, 5);
}

TEST(HilPilot, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\nmode = \"DEPTH\"\n").rfind("3: pilot[0].mode: unknown mode 'DEPTH'", 0),
            0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\nx = 1001\n").rfind("3: pilot[0].x", 0), 0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\nz = -1\n").rfind("3: pilot[0].z", 0), 0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\nthrottle = 3\n").rfind("3: pilot[0].throttle", 0), 0U);
  EXPECT_EQ(load_error("[[pilot]]\nmode = \"MANUAL\"\n").rfind("1: pilot[0].t_s", 0), 0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\narm = 1\n").rfind("3: pilot[0].arm", 0), 0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 2.0\n[[pilot]]\nt_s = 2.0\n").rfind("4: pilot[1].t_s: pilot rows must be", 0),
            0U);
  EXPECT_EQ(load_error("[[pilot]]\nt_s = 1.0\nbuttons = -1\n").rfind("3: pilot[0].buttons", 0), 0U);
}

TEST(HilPilot, ScenarioLoaderAcceptsPilotTables) {
  // rov_sim scenario and rov_sim hil read the same file: the scenario loader must let
  // [[pilot]] through (and still refuse an unknown table).
  std::ifstream in(std::string(ROV_TEST_SOURCE_DIR) + "/sim_host/scenarios/hil_attitude.toml");
  std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string rel = "\"../vehicles/";
  ASSERT_NE(base.find(rel), std::string::npos);
  base.replace(base.find(rel), rel.size(), "\"" + std::string(ROV_TEST_SOURCE_DIR) + "/sim_host/vehicles/");
  rov::sim::ScenarioSpec spec;
  std::string err;
  EXPECT_TRUE(
      rov::sim::load_scenario(write_tmp("pilot_scen.toml", base + "[[pilot]]\nt_s = 0.0\nx = 100\n"), spec, err))
      << err;
  EXPECT_FALSE(rov::sim::load_scenario(write_tmp("pilot_scen2.toml", base + "[[pilots]]\nt_s = 0.0\n"), spec, err));
}

TEST(HilPilot, UdpEndpoint) {
  sockaddr_in a{};
  EXPECT_EQ(rov::sim::hil::parse_udp_endpoint("127.0.0.1:14550", a), "");
  EXPECT_EQ(ntohs(a.sin_port), 14550);
  EXPECT_EQ(ntohl(a.sin_addr.s_addr), 0x7F000001U);
  EXPECT_NE(rov::sim::hil::parse_udp_endpoint("127.0.0.1", a), "");
  EXPECT_NE(rov::sim::hil::parse_udp_endpoint("127.0.0.1:0", a), "");
  EXPECT_NE(rov::sim::hil::parse_udp_endpoint(":14550", a), "");
  EXPECT_NE(rov::sim::hil::parse_udp_endpoint("127.0.0.1:14550x", a), "");
}

}  // namespace
