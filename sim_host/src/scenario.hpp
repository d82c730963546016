// 6-DOF scenarios: a vehicle file, plant modifications, controller settings and a timed
// list of pose set-points, in TOML (sim_host/scenarios/*.toml are the documented examples).
// run_scenario flies it with the 6-DOF MRAC through the same ControlCycle as the firmware,
// the thruster allocation and the simulator HAL backend.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "rov/config/six_dof.hpp"
#include "rov/config/vehicle.hpp"

namespace rov::sim {

struct Setpoint {
  double t_s = 0.0;
  std::array<double, 6> pose{};  ///< x, y, z [m], roll, pitch, yaw [rad] (yaw continuous)
};

struct ScenarioSpec {
  std::string file;
  std::string name;
  rov::config::VehicleDescription vehicle;  ///< the simulated vehicle (before modifications)
  double duration_s = 60.0;
  double dt_s = 0.02;
  int substeps = 10;
  // [plant]: how the simulated vehicle differs from its file
  double plant_mass_scale = 1.0;  ///< rigid-body mass and weight
  std::vector<double> thruster_time_constant_scale;
  std::array<double, 6> initial_pose{};
  rov::config::ControllerSettings controller;  ///< [controller]
  std::vector<Setpoint> setpoints;
};

/// Loads and validates a scenario (and the vehicle files it names). On failure: false and
/// a one-line error naming the file, the line and the key.
bool load_scenario(const std::string& path, ScenarioSpec& out, std::string& error);

struct ScenarioOptions {
  std::optional<bool> rmd;  ///< override the file's [controller] rmd
  std::optional<bool> rma;
};

struct ScenarioSummary {
  /// RMS of eta - eta_d per DOF [m, rad]; for an uncontrolled DOF, of eta - eta(0).
  std::array<double, 6> rms_error{};
  std::array<double, 6> max_error{};
  double saturated_share = 0.0;  ///< share of steps with the allocation desaturating
  bool completed = false;
  std::string failure;  ///< why the run stopped early, if it did
};

struct ScenarioResult {
  std::vector<std::string> columns;  ///< CSV header names
  std::vector<std::vector<double>> rows;
  ScenarioSummary summary;
  std::array<double, 22> theta_final{};
  std::array<double, 22> theta_true{};  ///< the simulated vehicle's parameter vector
};

ScenarioResult run_scenario(const ScenarioSpec& spec, const ScenarioOptions& opt);

/// Atomic CSV write; empty string on success.
std::string write_scenario_csv(const std::string& path, const ScenarioResult& r);

}  // namespace rov::sim
