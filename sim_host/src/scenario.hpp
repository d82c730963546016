// 6-DOF scenarios: a vehicle file, plant modifications, controller settings and a timed
// list of pose set-points, in TOML (sim_host/scenarios/*.toml are the documented examples).
// run_scenario flies it with the 6-DOF MRAC through the same ControlCycle as the firmware,
// the thruster allocation and the simulator HAL backend.
//
// Navigation sensors (optional, sim_host/plant/nav_sensor_models.hpp): a [sensors] table with
// [sensors.depth] (Bar30) and/or [sensors.dvl] (Water Linked A50) simulates their outputs from
// the true state. Alone they are logged only (the controller still uses the true state):
// NAME_depth.csv and NAME_dvl.csv next to NAME.csv. Without the tables nothing changes, number
// for number.
//
// Flying on the estimate: a [nav] table (keys and defaults as rov_firmware's [nav]) puts the
// firmware's navigation source (firmware/src/nav_source.hpp) between the simulated sensors and
// the controller: attitude and rates from the true state (a perfect MRU), position and
// velocity from its Kalman filter fed by the simulated depth sensor and DVL (sim_host/src/
// nav_feed.hpp), the horizontal origin at the initial pose. Controlling z needs
// [sensors.depth], x or y need [sensors.dvl] too. A cycle whose estimate lacks a controlled
// DOF (before the first samples; a DVL dropout past nav.xy_std_max_m) sends zero thrust and
// is counted (ScenarioSummary::nav_stale_cycles); the run goes on. Extra columns: x_est,
// y_est, z_est [m], u_est, v_est, w_est [m/s] (the sample the controller got; 0 when not
// valid), xy_std_m (filter's horizontal std), nav_valid (bit 0 depth, bit 1 position).
//
//   [nav]
//   q_xy_m2_s3 = 0.02       # as rov_firmware.toml's [nav]
//
//   [sensors]
//   seed = 1                        # noise seed (std::mt19937_64; one stream per sensor)
//   [sensors.depth]                 # present: enabled unless enabled = false
//   enabled = true
//   rate_hz = 50.0                  # conversion slots [Hz] (hal/ms5837 serviced at 50 Hz)
//   pressure_per_temperature = 10   # D1 slots per D2 slot (no pressure sample in a D2 slot); 0: none
//   noise_pa = 20.0                 # 1 sigma [Pa] (assumption: hal/ms5837/DATASHEET.md's 0.2 mbar headline)
//   quantization_pa = 10.0          # reported LSB [Pa] (0.1 mbar, DATASHEET.md); 0: none
//   latency_s = 0.0                 # sample instant -> available [s]
//   offset_m = [0.0, 0.0, 0.0]      # sensor from the vehicle origin, body axes [m]
//   surface_pressure_pa = 101325.0  # [Pa]
//   density_kg_m3 = 997.0           # fresh water (DATASHEET.md [MSPY]); sea water 1029
//   temperature_c = 15.0
//   [sensors.dvl]                   # present: enabled unless enabled = false
//   enabled = true
//   seabed_depth_m = 10.0           # flat seabed at this NED z [m]
//   noise_m_s = 0.001               # horizontal 1 sigma per axis [m/s] (vertical 0.293 of it)
//   rate_hz = 0.0                   # 0: the A50's altitude-dependent rate; > 0: fixed [Hz]
//   search_rate_hz = 2.0            # reports without bottom lock [Hz]
//   mounting_rpy_deg = [0.0, 0.0, 0.0]  # DVL axes relative to body axes, zyx roll, pitch, yaw [deg]
//   lever_arm_m = [0.0, 0.0, 0.0]   # DVL origin from the vehicle origin, body axes [m]
//   latency_s = 0.0                 # time of validity -> transmission [s]
//   scale_error = 0.0               # velocity scale error (A50: +-1.01 % Standard, +-0.1 % Performance)
//
// The sea (sim_host/plant/environment.hpp; all off unless given):
//
//   [environment]
//   seed = 1                        # current and thruster draws (one stream each)
//   [environment.current]           # earth-fixed, irrotational, horizontal (Fossen 2011, Sec. 8.3)
//   speed_m_s = 0.3                 # mean speed V_c [m/s]
//   direction_deg = 90.0            # flows towards, clockwise from north [deg]
//   speed_std_m_s = 0.05            # stationary std of the Gauss-Markov speed variation [m/s]
//   direction_std_deg = 10.0        # ... of the direction [deg]
//   time_constant_s = 600.0         # T = 1/mu0 of both processes [s]
//   speed_max_m_s = 3.0             # V_max [m/s]
//   [environment.thrusters]
//   gain_std = 0.05                 # each thruster's thrust = (1 + e) x curve, e ~ N(0, 0.05) within 3 std
//   deadband_std = 0.01             # each plant deadband moves by N(0, 0.01) within 3 std [normalized command]
//
//   [sensors.mru]                   # noise of the attitude and rates the controller sees
//   roll_pitch_noise_deg = 0.03     # 1 sigma; Seatex MRU 5: roll/pitch accuracy 0.03 deg RMS
//   heading_noise_deg = 0.1         # 1 sigma (the heading source's accuracy; assumption)
//   rate_noise_deg_s = 0.02         # 1 sigma per axis (assumption: no rate-noise figure published)
//   roll_pitch_bias_deg = [0.0, 0.0]
//   heading_bias_deg = 0.0
//   rate_bias_deg_s = [0.0, 0.0, 0.0]
//   attitude_resolution_deg = 0.01  # output LSB: $PSXN,23 with two decimals, EM3000 0.01 deg
//   rate_resolution_deg_s = 0.01
//   [sensors.position]              # scenarios without [nav]: the true-state x, y, z, u, v, w
//   position_noise_m = 0.02         # 1 sigma per axis (an idealized position reference; assumption)
//   velocity_noise_m_s = 0.01       # 1 sigma per axis
//   [sensors.esc]                   # ESC telemetry, and rov_firmware's follow check on it
//   rate_hz = 20.0                  # esc.Status per ESC [Hz] (rov_sim hil's [hil] esc_rate_hz)
//   rpm_noise = 30.0                # 1 sigma [rpm] on the model's rpm (sim_host/plant/esc_model.hpp;
//                                   # assumption: no ESC publishes a figure), reported as an integer
//   follow_check = true             # and the other follow_* keys of rov_firmware's [can], same
//   follow_window_s = 0.5           # defaults (firmware/src/esc_follow_monitor.hpp)
// With [sensors.esc] (without it they are rov_sim hil's alone), the [[fault]] rows of kind "esc_stuck"
// (sim_host/hil/faults.hpp: t_s, duration_s, esc, thrust_n) act here too: that ESC's thruster produces thrust_n
// whatever it is commanded and its telemetry says so. A thruster the check judges not following is left out of the
// allocation (rebuilt as rov_firmware does; the run fails if the rest cannot produce the controlled DOFs).
// ScenarioSummary: esc_false_trips (judged while not stuck), esc_detect_s (the first stuck fault's detection delay),
// esc_max_healthy_score_s (the margin: the largest persistence score of a thruster not stuck, against follow_window_s).
// Extra column: esc_failed (the failed mask). The ESC noise draws from [sensors] seed, its own stream. The motion noise
// draws from [sensors] seed (its own stream). The current enters the plant through the relative velocity
// (sim_host/plant/vehicle_plant.hpp); extra columns then: vc_n, vc_e [m/s] (the current, earth-fixed).
// With [controller] law = "disturbance" (core/mrac.hpp's bias): b_n, b_e, b_d [N] (earth-fixed force
// bias), b_K, b_M, b_N [N m] (body moment bias), after desat.
//
// Pilot flights: with [[pilot]] rows (sim_host/src/pilot_schedule.hpp, the table `rov_sim hil
// --mavlink` sends as QGroundControl would) the vehicle is flown by rov_firmware's own application
// (firmware/src/app.hpp, FirmwareApp) on the simulated sensor and thrusters: its supervisor, link
// failsafes, button decoder, pilot modes (firmware/src/pilot_modes.hpp) and controller, configured
// as rov_firmware with this file's vehicle and [controller], [firmware] rate_hz = 1 / dt_s and no
// [pilot] table (the operator parameters' defaults: JS_GAIN_DEFAULT 0.5, PILOT_YAW_RATE 45 deg/s,
// FS_PILOT_TIMEOUT 3 s, ...), as tests/hil runs it. What rov_sim hil does around the firmware is
// modelled in the same process:
//  - the command-socket operator arms at scenario time 0, after one disarmed cycle (the firmware
//    has a sample when it is armed; in rov_sim hil it has run for [hil] arm_at_s by then), and
//    sends each set-point's heading change as `heading DEG` ([hil] operator_mode is not modelled);
//  - the pilot (PilotSchedule: the same rows, commands, HEARTBEAT at 1 Hz and MANUAL_CONTROL at
//    25 Hz, tick k at scenario time k x 40 ms) is heard from before the arm (one HEARTBEAT and
//    neutral sticks);
//  - the link: no loss, no reordering; what is sent at time T reaches the application before the
//    first 50 Hz cycle after T (strictly: rov_firmware reads its socket after each cycle, so a
//    message waits for the next one), stamped with that cycle's time, and the latest sticks are
//    held until the next MANUAL_CONTROL (as the firmware holds them). rov_firmware's extra wait
//    of up to one period (a message that arrives while a cycle runs is read after it and used a
//    cycle later) is not modelled.
// [[setpoint]] rows then only give the operator's headings. Not with [sensors.esc] (the run fails).
// Extra columns: mode (ArduSub number), armed (0/1), pilot_x, pilot_y, pilot_z, pilot_r (the
// sticks the application holds, as sent).
//
// NAME_depth.csv, one row per pressure sample:
//   t_s,t_avail_s,pressure_pa,depth_m,temperature_c,true_pressure_pa,true_depth_m
// NAME_dvl.csv, one row per velocity report (valid or not):
//   t_s,t_tx_s,time_ms,valid,range_mode,vx,vy,vz,fom,cov_xx,cov_xy,cov_xz,cov_yx,cov_yy,cov_yz,
//   cov_zx,cov_zy,cov_zz,altitude_m,true_vx,true_vy,true_vz,true_altitude_m,
//   b0_velocity,b0_distance,b0_valid,...,b3_valid,dr_x,dr_y,dr_z,dr_std
// (t_s: the sample's instant on the scenario clock [s]; velocities in DVL axes [m/s]; true_*:
// the noiseless values; dr_*: the DVL's dead-reckoned position after the report [m]).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "environment.hpp"
#include "firmware_config.hpp"
#include "nav_sensor_models.hpp"
#include "pilot_schedule.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/config/vehicle.hpp"

namespace rov::sim {

struct Setpoint {
  double t_s = 0.0;
  std::array<double, 6> pose{};  ///< x, y, z [m], roll, pitch, yaw [rad] (yaw continuous)
};

/// An ESC stuck at a thrust ([[fault]] kind "esc_stuck"), by thruster.
struct EscStuckFault {
  std::size_t thruster = 0;  ///< 0-based thruster index (the fault names the ESC index)
  double t_s = 0.0;          ///< start [s]
  double duration_s = 0.0;   ///< [s]; 0: to the end
  double thrust_n = 0.0;     ///< what it produces [N]
  [[nodiscard]] bool active(double t) const { return t >= t_s && (duration_s <= 0.0 || t < t_s + duration_s); }
};

/// [sensors.esc]: simulated ESC telemetry and the firmware's follow check.
struct EscSimSpec {
  bool enabled = false;
  double rate_hz = 20.0;   ///< esc.Status per ESC [Hz]
  double rpm_noise = 0.0;  ///< 1 sigma [rpm]
  rov::fw::EscFollowConfig follow{};
  std::vector<EscStuckFault> stuck;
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
  nav::NavSensorSpec sensors;    ///< [sensors]: simulated navigation sensors
  MotionNoiseSpec motion_noise;  ///< [sensors.mru], [sensors.position]: noise of the motion sample
  // [environment]
  std::uint64_t environment_seed = 1;
  CurrentSpec current;                 ///< [environment.current]
  ThrusterSpreadSpec thruster_spread;  ///< [environment.thrusters]
  EscSimSpec esc;                      ///< [sensors.esc] and the esc_stuck [[fault]] rows
  bool nav_feedback = false;           ///< [nav] present: the controller flies on the estimate
  rov::fw::NavSettings nav;            ///< [nav]
  hil::PilotSpec pilot;                ///< [[pilot]]: flown by the firmware's application (above)
};

/// Loads and validates a scenario (and the vehicle files it names). On failure: false and
/// a one-line error naming the file, the line and the key.
bool load_scenario(const std::string& path, ScenarioSpec& out, std::string& error);

struct ScenarioOptions {
  std::optional<bool> rmd;  ///< override the file's [controller] rmd
  std::optional<bool> rma;
  int row_stride = 1;     ///< keep every row_stride-th row in ScenarioResult::rows (statistics use all)
  double split_s = -1.0;  ///< > 0: statistics before and after this time too (ScenarioSummary::late_*)
};

struct ScenarioSummary {
  /// RMS of eta - eta_d per DOF [m, rad]; for an uncontrolled DOF, of eta - eta(0).
  std::array<double, 6> rms_error{};
  std::array<double, 6> max_error{};
  double saturated_share = 0.0;          ///< share of steps with the allocation desaturating
  long nav_stale_cycles = 0;             ///< [nav]: cycles without a usable estimate (zero thrust sent)
  double nav_first_controlled_s = -1.0;  ///< [nav]: time of the first controlled cycle [s]
  bool completed = false;
  std::string failure;  ///< why the run stopped early, if it did
  // With ScenarioOptions::split_s > 0 (else zero):
  std::array<double, 6> early_max_error{};  ///< max |eta - eta_d| before split_s
  std::array<double, 6> late_rms_error{};   ///< RMS of eta - eta_d from split_s on
  std::array<double, 6> late_max_error{};   ///< max from split_s on
  std::array<double, 22> theta_at_split{};  ///< theta^ at split_s
  double late_saturated_share = 0.0;        ///< saturated_share from split_s on
  // [sensors.esc]:
  long esc_false_trips = 0;      ///< thrusters judged not following while they were not stuck
  double esc_detect_s = -1.0;    ///< first stuck fault: judged this long after its start [s]; -1 never
  std::uint32_t esc_failed = 0;  ///< thrusters failed at the end (mask)
  double esc_max_healthy_score_s =
      0.0;  ///< largest follow score of a thruster not stuck [s] (trips at follow_window_s)
  // [[pilot]]:
  double pilot_disarm_s = -1.0;  ///< the first cycle the firmware's application was disarmed in [s]; -1 never
  // Over the whole run:
  std::array<double, 22> theta_min{};  ///< smallest theta^_j seen
  std::array<double, 22> theta_max{};  ///< largest theta^_j seen
};

struct ScenarioResult {
  std::vector<std::string> columns;  ///< CSV header names
  std::vector<std::vector<double>> rows;
  ScenarioSummary summary;
  std::array<double, 22> theta_final{};
  std::array<double, 22> theta_true{};  ///< the simulated vehicle's parameter vector
  std::array<double, 6> bias_final{};   ///< disturbance bias b^ at the end (law = "disturbance"; else 0)
  bool depth_logged = false;            ///< [sensors.depth] enabled: `depth` is written as NAME_depth.csv
  bool dvl_logged = false;              ///< [sensors.dvl] enabled: `dvl` is written as NAME_dvl.csv
  std::vector<nav::DepthMeasurement> depth;
  std::vector<nav::DvlMeasurement> dvl;
};

ScenarioResult run_scenario(const ScenarioSpec& spec, const ScenarioOptions& opt);

/// Atomic CSV write; empty string on success. With sensors logged, also PATH_depth.csv and
/// PATH_dvl.csv (PATH without its ".csv").
std::string write_scenario_csv(const std::string& path, const ScenarioResult& r);
/// The sensor logs alone (the schemas above).
std::string write_depth_csv(const std::string& path, const std::vector<nav::DepthMeasurement>& rows);
std::string write_dvl_csv(const std::string& path, const std::vector<nav::DvlMeasurement>& rows);

}  // namespace rov::sim
