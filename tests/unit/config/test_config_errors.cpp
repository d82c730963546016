// Vehicle and scenario files: the shipped ones load; a broken one gives one error line that
// names the file, the line and the key.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "rov/config/vehicle.hpp"
#include "scenario.hpp"

namespace {

const std::string kVehicle = std::string(ROV_SOURCE_DIR) + "/sim_host/vehicles/bluerov2_heavy.toml";
const std::string kScenarios = std::string(ROV_SOURCE_DIR) + "/sim_host/scenarios";

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/rov_cfg_XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string read(const std::string& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << "fixture text not found: " << from;
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}

TEST(VehicleFile, ShippedHeavyLoadsWithTheSheetsNumbers) {
  rov::config::VehicleDescription v;
  std::string err;
  ASSERT_TRUE(rov::config::load_vehicle(kVehicle, v, err)) << err;
  EXPECT_EQ(v.thrusters.size(), 8U);
  EXPECT_DOUBLE_EQ(v.params.mass_kg, 13.5);
  EXPECT_NEAR(v.params.weight_n, 132.57, 0.01);    // 13.5 x 9.82
  EXPECT_NEAR(v.params.buoyancy_n, 131.59, 0.01);  // 1000 x 9.82 x 0.0134
  EXPECT_DOUBLE_EQ(v.thrusters[0].max_forward_n, 51.4);
  EXPECT_DOUBLE_EQ(v.thrusters[7].max_reverse_n, 39.9);
  EXPECT_DOUBLE_EQ(v.thrusters[3].deadband, 0.07);
  EXPECT_EQ(v.thrusters[5].esc_index, 5);
}

struct BadCase {
  const char* what;
  const char* from;
  const char* to;
  const char* key;  // expected key in the message
  const char* says;
};

class BrokenVehicle : public ::testing::TestWithParam<BadCase> {};

TEST_P(BrokenVehicle, NamesFileLineAndKey) {
  const BadCase c = GetParam();
  TempDir d;
  const std::string text = replace(read(kVehicle), c.from, c.to);
  const std::string p = d.write("v.toml", text);
  // Line of the changed text in the broken file.
  const auto pos = text.find(c.to);
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n');
  rov::config::VehicleDescription v;
  std::string err;
  ASSERT_FALSE(rov::config::load_vehicle(p, v, err)) << c.what;
  EXPECT_EQ(err.find('\n'), std::string::npos) << "one line: " << err;
  EXPECT_EQ(err.rfind(p + ":" + std::to_string(line) + ": ", 0), 0U) << c.what << ": " << err;
  EXPECT_NE(err.find(c.key), std::string::npos) << err;
  EXPECT_NE(err.find(c.says), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenVehicle,
    ::testing::Values(BadCase{"negative mass", "mass_kg = 13.5", "mass_kg = -13.5", "vehicle.mass_kg", "out of range"},
                      BadCase{"string for number", "mass_kg = 13.5", "mass_kg = \"heavy\"", "vehicle.mass_kg",
                              "must be a number"},
                      BadCase{"short array", "inertia_kg_m2 = [0.26, 0.23, 0.37]", "inertia_kg_m2 = [0.26, 0.23]",
                              "vehicle.inertia_kg_m2", "array of 3"},
                      BadCase{"typo key", "displaced_volume_m3 = 0.0134", "displaced_volme_m3 = 0.0134",
                              "vehicle.displaced_volme_m3", "unknown key"},
                      BadCase{"not a unit vector", "direction = [0.0, 0.0, -1.0]\nesc_index = 5",
                              "direction = [0.0, 0.0, -2.0]\nesc_index = 5", "thruster[5].direction", "out of range"},
                      BadCase{"duplicate esc", "esc_index = 7", "esc_index = 6  # duplicate", "thruster[7].esc_index",
                              "already used"},
                      BadCase{"syntax", "mass_kg = 13.5", "mass_kg = = 13.5", "syntax error", ""},
                      BadCase{"nan", "mass_kg = 13.5", "mass_kg = nan", "vehicle.mass_kg", "out of range"},
                      BadCase{"reversed not a bool", "esc_index = 7", "reversed = 1\nesc_index = 7",
                              "thruster[7].reversed", "must be true or false"},
                      BadCase{"reversed as a string", "esc_index = 2", "reversed = \"yes\"\nesc_index = 2",
                              "thruster[2].reversed", "must be true or false"},
                      BadCase{"reversed misspelt", "esc_index = 4", "reverse = true\nesc_index = 4",
                              "thruster[4].reverse", "unknown key"},
                      BadCase{"reversed is per thruster only", "max_forward_n = 51.4", "reversed = true",
                              "thruster_defaults.reversed", "unknown key"}));

TEST(VehicleFile, ReversedDefaultsToFalseAndIsReadPerThruster) {
  rov::config::VehicleDescription v;
  std::string err;
  ASSERT_TRUE(rov::config::load_vehicle(kVehicle, v, err)) << err;
  for (const auto& t : v.thrusters) {
    EXPECT_FALSE(t.reversed) << t.name;
    EXPECT_EQ(t.command_sign(), 1.0) << t.name;
  }
  TempDir d;
  std::string text = read(kVehicle);
  text = replace(text, "esc_index = 2", "reversed = true\nesc_index = 2");
  text = replace(text, "esc_index = 6", "reversed = false\nesc_index = 6");
  const std::string p = d.write("v.toml", text);
  rov::config::VehicleDescription w;
  ASSERT_TRUE(rov::config::load_vehicle(p, w, err)) << err;
  for (std::size_t j = 0; j < w.thrusters.size(); ++j) {
    EXPECT_EQ(w.thrusters[j].reversed, j == 2) << j;
    EXPECT_EQ(w.thrusters[j].command_sign(), j == 2 ? -1.0 : 1.0) << j;
    // Geometry is untouched by the key.
    EXPECT_EQ(w.thrusters[j].direction, v.thrusters[j].direction) << j;
  }
}

TEST(VehicleFile, MissingFileIsOneLine) {
  rov::config::VehicleDescription v;
  std::string err;
  EXPECT_FALSE(rov::config::load_vehicle("/nonexistent/v.toml", v, err));
  EXPECT_EQ(err, "/nonexistent/v.toml: cannot read: no such file");
}

TEST(ScenarioFile, ShippedScenariosLoad) {
  for (const char* n : {"lawnmower", "attitude_6dof", "lawnmower_degraded"}) {
    rov::sim::ScenarioSpec s;
    std::string err;
    ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/" + n + ".toml", s, err)) << err;
    EXPECT_EQ(s.name, n);
    EXPECT_GE(s.setpoints.size(), 5U);
  }
}

class BrokenScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BrokenScenario, NamesFileLineAndKey) {
  const BadCase c = GetParam();
  TempDir d;
  std::string text = replace(read(kScenarios + "/lawnmower.toml"), "../vehicles/bluerov2_heavy.toml", kVehicle);
  text = replace(text, c.from, c.to);
  const std::string p = d.write("s.toml", text);
  // The error names the line of the key (the last part of c.key) inside the replacement.
  const std::string key = std::string(c.key).substr(std::string(c.key).rfind('.') + 1);
  const auto pos = text.find(c.to) + std::string(c.to).find(key);
  const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n');
  rov::sim::ScenarioSpec s;
  std::string err;
  ASSERT_FALSE(rov::sim::load_scenario(p, s, err)) << c.what;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  EXPECT_EQ(err.rfind(p + ":" + std::to_string(line) + ": ", 0), 0U) << c.what << ": " << err;
  EXPECT_NE(err.find(c.key), std::string::npos) << err;
  EXPECT_NE(err.find(c.says), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenScenario,
    ::testing::Values(
        BadCase{"unknown dof", "dofs = [\"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\"]",
                "dofs = [\"x\", \"y\", \"heave\"]", "controller.dofs", "unknown DOF 'heave'"},
        BadCase{"time order", "t_s = 35.0", "t_s = 2.0", "setpoint[2].t_s", "increasing time"},
        BadCase{"pitch singular", "pose = [5.0, 0.0, 1.0, 0.0, 0.0, 90.0]", "pose = [5.0, 0.0, 1.0, 0.0, 89.0, 90.0]",
                "setpoint[2].pose", "pitch"},
        BadCase{"gamma negative", "net_weight = 1000.0", "net_weight = -1.0", "controller.gamma_inv.net_weight",
                "out of range"},
        BadCase{"bad duration", "duration_s = 200.0", "duration_s = 0", "scenario.duration_s", "out of range"},
        BadCase{"wrong type", "rma = true", "rma = 1", "controller.rma", "true or false"},
        BadCase{"estimate without sensors", "[controller.initial_estimate]", "[nav]\n[controller.initial_estimate]",
                "nav", "needs [sensors.depth]"},
        BadCase{"robust unknown key", "[controller.initial_estimate]",
                "[controller.robust]\nsigma = 0.1\n[controller.initial_estimate]", "controller.robust.sigma",
                "unknown key"},
        BadCase{"robust negative", "[controller.initial_estimate]",
                "[controller.robust]\ne_mod_nu = -0.1\n[controller.initial_estimate]", "controller.robust.e_mod_nu",
                "out of range"},
        BadCase{"dead-zone size", "[controller.initial_estimate]",
                "[controller.robust]\ndead_zone = [0.1, 0.1]\n[controller.initial_estimate]",
                "controller.robust.dead_zone", "6"},
        BadCase{"current unknown key", "[[setpoint]]\nt_s = 0.0",
                "[environment.current]\nspeed_knots = 1.0\n[[setpoint]]\nt_s = 0.0", "environment.current.speed_knots",
                "unknown key"},
        BadCase{"current too fast", "[[setpoint]]\nt_s = 0.0",
                "[environment.current]\nspeed_m_s = 9.0\n[[setpoint]]\nt_s = 0.0", "environment.current.speed_m_s",
                "out of range"},
        BadCase{"mru noise negative", "[[setpoint]]\nt_s = 0.0",
                "[sensors.mru]\nroll_pitch_noise_deg = -1.0\n[[setpoint]]\nt_s = 0.0",
                "sensors.mru.roll_pitch_noise_deg", "out of range"},
        BadCase{"thruster spread key", "[[setpoint]]\nt_s = 0.0",
                "[environment.thrusters]\ndeadband_spread = 0.1\n[[setpoint]]\nt_s = 0.0",
                "environment.thrusters.deadband_spread", "unknown key"},
        BadCase{"esc unknown key", "[[setpoint]]\nt_s = 0.0", "[sensors.esc]\nrpm_sigma = 1.0\n[[setpoint]]\nt_s = 0.0",
                "sensors.esc.rpm_sigma", "unknown key"},
        BadCase{"esc window", "[[setpoint]]\nt_s = 0.0",
                "[sensors.esc]\nfollow_window_s = 0.0\n[[setpoint]]\nt_s = 0.0", "sensors.esc.follow_window_s",
                "out of range"},
        BadCase{"unknown law", "rma = true", "rma = true\nlaw = \"lqr\"", "controller.law", "unknown law 'lqr'"},
        BadCase{"bias without its law", "[controller.initial_estimate]",
                "[controller.bias]\ngamma_force = [1.0, 1.0, 0.0]\ngamma_moment = [0.0, 0.0, 1.0]\n"
                "[controller.initial_estimate]",
                "controller.bias", "needs law = \"disturbance\""},
        BadCase{"bias gain negative", "projection = true\n",
                "projection = true\nlaw = \"disturbance\"\n[controller.bias]\ngamma_force = [1.0, -1.0, 0.0]\n"
                "gamma_moment = [0.0, 0.0, 1.0]\n",
                "controller.bias.gamma_force", "out of range"},
        BadCase{"reference speed negative", "rma = true", "rma = true\nreference_speed_max_m_s = [0.25, -0.1, 0.25]",
                "controller.reference_speed_max_m_s", "out of range"},
        BadCase{"reference rate size", "rma = true", "rma = true\nreference_rate_max_deg_s = [20.0, 20.0]",
                "controller.reference_rate_max_deg_s", "3"},
        BadCase{"integral with rmd", "projection = true\n",
                "projection = true\n[controller.integral]\nforce_max_n = 100.0\nmoment_max_n_m = 10.0\n",
                "controller.integral", "needs rmd = false"},
        BadCase{"integral with the pid", "projection = true\n",
                "projection = true\nlaw = \"pid\"\n[controller.integral]\nforce_max_n = 100.0\nmoment_max_n_m = 10.0\n",
                "controller.integral", "needs law = \"paper\" or \"disturbance\""},
        BadCase{"pid gains missing", "projection = true\n",
                "projection = true\nlaw = \"pid\"\n[controller.pid]\nkp_outer = [1.0, 1.0]\n",
                "controller.pid.kp_outer", "6"},
        BadCase{"stuck no such esc", "[[setpoint]]\nt_s = 0.0",
                "[[fault]]\nesc = 9\nkind = \"esc_stuck\"\nt_s = 1.0\nthrust_n = 5.0\n[sensors.esc]\n"
                "[[setpoint]]\nt_s = 0.0",
                "fault[0].esc", "no thruster"}));

TEST(ScenarioFile, EnvironmentAndRobustTablesAreRead) {
  rov::sim::ScenarioSpec s;
  std::string err;
  ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/station_keeping_current.toml", s, err)) << err;
  EXPECT_DOUBLE_EQ(s.current.speed_m_s, 0.3);
  EXPECT_DOUBLE_EQ(s.current.direction_deg, 90.0);
  EXPECT_DOUBLE_EQ(s.current.time_constant_s, 300.0);
  EXPECT_DOUBLE_EQ(s.thruster_spread.gain_std, 0.05);
  EXPECT_NEAR(s.motion_noise.eta[3].sigma, 0.03 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(s.motion_noise.eta[5].sigma, 0.1 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(s.motion_noise.nu[4].resolution, 0.01 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.motion_noise.eta[0].sigma, 0.02);
  EXPECT_EQ(s.controller.sigma_1_s, 0.0) << "robust modifications are off unless configured";
  TempDir d;
  std::string text =
      replace(read(kScenarios + "/station_keeping_current.toml"), "../vehicles/bluerov2_heavy.toml", kVehicle);
  text = replace(text, "[environment]\n",
                 "[controller.robust]\nsigma_1_s = 0.002\ne_mod_nu = 0.5\n"
                 "dead_zone = [0.01, 0.02, 0.03, 0.004, 0.005, 0.006]\n[environment]\n");
  ASSERT_TRUE(rov::sim::load_scenario(d.write("s.toml", text), s, err)) << err;
  const auto cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  EXPECT_TRUE((cfg.sigma_1_s.array() == 0.002).all());
  EXPECT_DOUBLE_EQ(cfg.e_mod_nu, 0.5);
  EXPECT_DOUBLE_EQ(cfg.dead_zone(2), 0.03);
  EXPECT_DOUBLE_EQ(cfg.dead_zone(5), 0.006);
  // Without the tables nothing of the sea is on.
  ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/lawnmower.toml", s, err)) << err;
  EXPECT_FALSE(s.current.any());
  EXPECT_FALSE(s.motion_noise.any());
  EXPECT_EQ(s.thruster_spread.gain_std, 0.0);
}

TEST(ScenarioFile, LawTablesAreRead) {
  rov::sim::ScenarioSpec s;
  std::string err;
  TempDir d;
  const std::string base = replace(read(kScenarios + "/lawnmower.toml"), "../vehicles/bluerov2_heavy.toml", kVehicle);
  ASSERT_TRUE(rov::sim::load_scenario(d.write("p.toml", base), s, err)) << err;
  EXPECT_EQ(s.controller.law, rov::config::Law::kPaper) << "the paper's law unless configured";
  auto cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  EXPECT_TRUE((cfg.bias_gamma_inv.array() == 0.0).all());
  EXPECT_TRUE((cfg.ref_rate_max.array() == 0.0).all()) << "the reference input is not rate limited unless configured";
  EXPECT_FALSE(cfg.pid_law);
  // The reference limits: m/s as written for x, y, z; deg/s to rad/s for roll, pitch, yaw.
  ASSERT_TRUE(rov::sim::load_scenario(
      d.write("r.toml", replace(base, "projection = true\n",
                                "projection = true\nreference_speed_max_m_s = [0.25, 0.3, 0.1]\n"
                                "reference_rate_max_deg_s = [10.0, 0.0, 20.0]\n")),
      s, err))
      << err;
  cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  EXPECT_DOUBLE_EQ(cfg.ref_rate_max(0), 0.25);
  EXPECT_DOUBLE_EQ(cfg.ref_rate_max(1), 0.3);
  EXPECT_DOUBLE_EQ(cfg.ref_rate_max(2), 0.1);
  EXPECT_NEAR(cfg.ref_rate_max(3), 10.0 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(cfg.ref_rate_max(4), 0.0);
  EXPECT_NEAR(cfg.ref_rate_max(5), 20.0 * M_PI / 180.0, 1e-15);
  EXPECT_TRUE((cfg.integral_max.array() == 0.0).all()) << "no integral action unless configured";
  ASSERT_TRUE(rov::sim::load_scenario(
      d.write("i.toml",
              replace(replace(base, "rmd = true", "rmd = false"), "projection = true\n",
                      "projection = true\n[controller.integral]\nforce_max_n = 50.0\nmoment_max_n_m = 0.0\n")),
      s, err))
      << err;
  cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  for (int i = 0; i < 3; ++i) {  // M0_ii lambda_i^3 I_max = 50 N
    const double l = cfg.lambda_rad_s(i);
    EXPECT_NEAR(cfg.theta0(rov::config::SixDofModel::kMass + i) * l * l * l * cfg.integral_max(i), 50.0, 1e-9) << i;
  }
  EXPECT_EQ(cfg.integral_max(3), 0.0) << "moment_max_n_m 0: no integral in roll, pitch, yaw";
  std::string text =
      replace(base, "projection = true\n",
              "projection = true\nlaw = \"disturbance\"\n[controller.bias]\ngamma_force = [3000.0, 2000.0, 0.0]\n"
              "gamma_moment = [20.0, 10.0, 50.0]\nforce_max_n = 60.0\nmoment_max_n_m = 6.0\n");
  ASSERT_TRUE(rov::sim::load_scenario(d.write("d.toml", text), s, err)) << err;
  EXPECT_EQ(s.controller.law, rov::config::Law::kDisturbance);
  cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  EXPECT_DOUBLE_EQ(cfg.bias_gamma_inv(0), 3000.0);
  EXPECT_DOUBLE_EQ(cfg.bias_gamma_inv(1), 2000.0);
  EXPECT_DOUBLE_EQ(cfg.bias_gamma_inv(2), 0.0);
  EXPECT_DOUBLE_EQ(cfg.bias_gamma_inv(5), 50.0);
  EXPECT_DOUBLE_EQ(cfg.bias_max(0), 60.0);
  EXPECT_DOUBLE_EQ(cfg.bias_min(4), -6.0);
  text = replace(base, "projection = true\n",
                 "projection = true\nlaw = \"pid\"\n[controller.pid]\nkp_outer = [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]\n"
                 "outer_limit = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\nkp = [100.0, 100.0, 160.0, 2.0, 2.0, 3.0]\n"
                 "ki = [10.0, 10.0, 10.0, 1.0, 1.0, 1.0]\nkd = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\n"
                 "imax = [40.0, 40.0, 40.0, 4.0, 4.0, 4.0]\n");
  ASSERT_TRUE(rov::sim::load_scenario(d.write("q.toml", text), s, err)) << err;
  cfg = rov::config::make_controller_config(s.controller, s.dt_s);
  EXPECT_TRUE(cfg.pid_law);
  EXPECT_DOUBLE_EQ(cfg.pid.kp(2), 160.0);
  EXPECT_DOUBLE_EQ(cfg.pid.kp_outer(3), 2.0);
  EXPECT_DOUBLE_EQ(cfg.pid.d_filter_hz, 5.0);
  rov::config::SixDofController c;
  EXPECT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  EXPECT_TRUE(c.pid_law());
}

TEST(ScenarioFile, EscTableAndStuckFaultsAreRead) {
  rov::sim::ScenarioSpec s;
  std::string err;
  ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/station_keeping_current.toml", s, err)) << err;
  EXPECT_TRUE(s.esc.enabled);
  EXPECT_DOUBLE_EQ(s.esc.rate_hz, 20.0);
  EXPECT_DOUBLE_EQ(s.esc.rpm_noise, 30.0);
  EXPECT_TRUE(s.esc.follow.enabled);
  EXPECT_DOUBLE_EQ(s.esc.follow.window_s, 0.5) << "rov_firmware's default";
  EXPECT_TRUE(s.esc.stuck.empty());
  TempDir d;
  std::string text =
      replace(read(kScenarios + "/station_keeping_current.toml"), "../vehicles/bluerov2_heavy.toml", kVehicle);
  text = replace(text, "rpm_noise = 30.0", "rpm_noise = 10.0\nfollow_window_s = 0.3\nfollow_max_rpm = 3700.0");
  text +=
      "\n[[fault]]\nt_s = 5.0\nduration_s = 2.0\nkind = \"esc_stuck\"\nesc = 6\nthrust_n = -4.5\n"
      "[[fault]]\nt_s = 1.0\nkind = \"mru_silent\"\n";
  ASSERT_TRUE(rov::sim::load_scenario(d.write("s.toml", text), s, err)) << err;
  EXPECT_DOUBLE_EQ(s.esc.rpm_noise, 10.0);
  EXPECT_DOUBLE_EQ(s.esc.follow.window_s, 0.3);
  EXPECT_DOUBLE_EQ(s.esc.follow.max_rpm, 3700.0);
  ASSERT_EQ(s.esc.stuck.size(), 1U) << "only esc_stuck rows act in rov_sim scenario";
  EXPECT_EQ(s.esc.stuck[0].thruster, 6U) << "ESC index 6 is thruster 7 of this vehicle (0-based 6)";
  EXPECT_DOUBLE_EQ(s.esc.stuck[0].t_s, 5.0);
  EXPECT_DOUBLE_EQ(s.esc.stuck[0].duration_s, 2.0);
  EXPECT_DOUBLE_EQ(s.esc.stuck[0].thrust_n, -4.5);
  EXPECT_TRUE(s.esc.stuck[0].active(6.9));
  EXPECT_FALSE(s.esc.stuck[0].active(7.0));
  ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/lawnmower.toml", s, err)) << err;
  EXPECT_FALSE(s.esc.enabled) << "no [sensors.esc], no ESC telemetry";
  // Without [sensors.esc] an esc_stuck row is rov_sim hil's alone (its own loader checks it).
  ASSERT_TRUE(rov::sim::load_scenario(std::string(ROV_SOURCE_DIR) + "/tests/hil/hil_faults.toml", s, err)) << err;
  EXPECT_FALSE(s.esc.enabled);
  EXPECT_TRUE(s.esc.stuck.empty());
}

TEST(ScenarioFile, NavTableIsReadWithTheFirmwaresKeys) {
  rov::sim::ScenarioSpec s;
  std::string err;
  ASSERT_TRUE(rov::sim::load_scenario(kScenarios + "/poshold_nav.toml", s, err)) << err;
  EXPECT_TRUE(s.nav_feedback);
  EXPECT_TRUE(s.sensors.depth_enabled);
  EXPECT_TRUE(s.sensors.dvl_enabled);
  EXPECT_DOUBLE_EQ(s.nav.xy_std_max_m, 1.0);  // rov_firmware's default
  EXPECT_NEAR(s.sensors.dvl.latency_s, 0.189, 1e-12);
  // A [nav] key out of the firmware's range is refused with its line.
  TempDir d;
  std::string text = replace(read(kScenarios + "/poshold_nav.toml"), "../vehicles/bluerov2_heavy.toml", kVehicle);
  text = replace(text, "[nav]", "[nav]\nxy_std_max_m = 0.5\nxy_std_resume_m = 0.9");
  const std::string p = d.write("s.toml", text);
  ASSERT_FALSE(rov::sim::load_scenario(p, s, err));
  EXPECT_NE(err.find("nav.xy_std_resume_m"), std::string::npos) << err;
  EXPECT_NE(err.find("must not exceed xy_std_max_m"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
}

TEST(ScenarioFile, BrokenVehicleReferenceNamesBothFiles) {
  TempDir d;
  const std::string bad_vehicle = d.write("v.toml", replace(read(kVehicle), "mass_kg = 13.5", "mass_kg = 0"));
  const std::string text =
      replace(read(kScenarios + "/lawnmower.toml"), "../vehicles/bluerov2_heavy.toml", bad_vehicle);
  const std::string p = d.write("s.toml", text);
  rov::sim::ScenarioSpec s;
  std::string err;
  ASSERT_FALSE(rov::sim::load_scenario(p, s, err));
  EXPECT_NE(err.find(p + ":"), std::string::npos) << err;
  EXPECT_NE(err.find(bad_vehicle + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("vehicle.mass_kg"), std::string::npos) << err;
}

}  // namespace
