#include "scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <optional>
#include <vector>

#include "app.hpp"
#include "atomic_file.hpp"
#include "csv_writer.hpp"
#include "esc_model.hpp"
#include "nav_feed.hpp"
#include "nav_source.hpp"
#include "noisy_sensor.hpp"
#include "rov/config/toml_reader.hpp"
#include "rov/core/allocation.hpp"
#include "rov/core/angle.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "rov/hal/control_cycle.hpp"
#include "rov/hal/six_dof_io.hpp"
#include "sim_backend.hpp"
#include "vehicle_plant.hpp"

namespace rov::sim {

namespace {

constexpr double kDeg = M_PI / 180.0;

using Model = core::FossenRegressorModel<double>;
using Alloc = core::ThrusterAllocator<double, 8>;
using Controller = config::SixDofController;
using Io = hal::SixDofIo<Controller, 8>;

/// The motion sample as a real sensor reports it: the true state plus MotionNoise (none when
/// `noise` is null), the heading wrapped again.
std::array<double, 6> pose_from(const std::vector<double>& v) {
  std::array<double, 6> p{};
  for (std::size_t i = 0; i < 6 && i < v.size(); ++i) p[i] = i < 3 ? v[i] : v[i] * kDeg;
  return p;
}

nav::Vec3 vec3_from(const std::vector<double>& v, double scale) {
  nav::Vec3 out = nav::Vec3::Zero();
  for (std::size_t i = 0; i < 3 && i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i] * scale;
  return out;
}

// [sensors], [sensors.depth], [sensors.dvl] (keys documented in scenario.hpp).
void read_motion_noise(config::TomlReader& r, const toml::table& t, MotionNoiseSpec& out) {
  if (const toml::table* m = r.ok() ? r.table(t, "sensors", "mru", false) : nullptr) {
    const std::string pre = "sensors.mru";
    r.only_keys(*m, pre,
                {"roll_pitch_noise_deg", "heading_noise_deg", "rate_noise_deg_s", "roll_pitch_bias_deg",
                 "heading_bias_deg", "rate_bias_deg_s", "attitude_resolution_deg", "rate_resolution_deg_s"});
    const double rp = r.number(*m, pre, "roll_pitch_noise_deg", 0.0, 0.0, 10.0) * kDeg;
    const double hd = r.number(*m, pre, "heading_noise_deg", 0.0, 0.0, 10.0) * kDeg;
    const double rt = r.number(*m, pre, "rate_noise_deg_s", 0.0, 0.0, 10.0) * kDeg;
    const auto rp_bias = r.numbers(*m, pre, "roll_pitch_bias_deg", 2, std::vector<double>(2, 0.0), -10.0, 10.0);
    const double hd_bias = r.number(*m, pre, "heading_bias_deg", 0.0, -180.0, 180.0) * kDeg;
    const auto rt_bias = r.numbers(*m, pre, "rate_bias_deg_s", 3, std::vector<double>(3, 0.0), -10.0, 10.0);
    const double att_res = r.number(*m, pre, "attitude_resolution_deg", 0.0, 0.0, 1.0) * kDeg;
    const double rate_res = r.number(*m, pre, "rate_resolution_deg_s", 0.0, 0.0, 1.0) * kDeg;
    if (r.ok()) {
      for (std::size_t i = 0; i < 3; ++i) {
        out.eta[3 + i].sigma = i < 2 ? rp : hd;
        out.eta[3 + i].bias = i < 2 ? rp_bias[i] * kDeg : hd_bias;
        out.eta[3 + i].resolution = att_res;
        out.nu[3 + i].sigma = rt;
        out.nu[3 + i].bias = rt_bias[i] * kDeg;
        out.nu[3 + i].resolution = rate_res;
      }
    }
  }
  if (const toml::table* p = r.ok() ? r.table(t, "sensors", "position", false) : nullptr) {
    const std::string pre = "sensors.position";
    r.only_keys(*p, pre, {"position_noise_m", "velocity_noise_m_s"});
    const double pn = r.number(*p, pre, "position_noise_m", 0.0, 0.0, 10.0);
    const double vn = r.number(*p, pre, "velocity_noise_m_s", 0.0, 0.0, 10.0);
    for (std::size_t i = 0; i < 3; ++i) {
      out.eta[i].sigma = pn;
      out.nu[i].sigma = vn;
    }
  }
}

// [sensors.esc] and the esc_stuck rows of [[fault]] (the rest of [[fault]] is rov_sim hil's;
// its loader checks every row's keys, this one what it uses).
void read_esc(config::TomlReader& r, const toml::table& root, ScenarioSpec& s) {
  const toml::table* sens = root.get_as<toml::table>("sensors");
  const toml::table* e = sens != nullptr && r.ok() ? r.table(*sens, "sensors", "esc", false) : nullptr;
  if (e != nullptr) {
    const std::string pre = "sensors.esc";
    std::vector<std::string> keys{"rate_hz", "rpm_noise"};
    keys.insert(keys.end(), std::begin(fw::kEscFollowKeys), std::end(fw::kEscFollowKeys));
    r.only_keys(*e, pre, keys);
    s.esc.enabled = true;
    s.esc.rate_hz = r.number(*e, pre, "rate_hz", s.esc.rate_hz, 1.0, 1000.0);
    s.esc.rpm_noise = r.number(*e, pre, "rpm_noise", 0.0, 0.0, 1000.0);
    fw::read_esc_follow(r, *e, pre, s.esc.follow);
  }
  const auto faults = r.ok() ? r.tables(root, "", "fault", false) : std::vector<const toml::table*>{};
  for (std::size_t i = 0; i < faults.size() && r.ok(); ++i) {
    const std::string pre = "fault[" + std::to_string(i) + "]";
    // Without [sensors.esc] the rows are rov_sim hil's alone (as the other kinds).
    if (e == nullptr || r.string(*faults[i], pre, "kind", std::nullopt) != "esc_stuck") continue;
    EscStuckFault f;
    f.t_s = r.number(*faults[i], pre, "t_s", std::nullopt, 0.0, 1e6);
    f.duration_s = r.number(*faults[i], pre, "duration_s", 0.0, 0.0, 1e6);
    f.thrust_n = r.number(*faults[i], pre, "thrust_n", std::nullopt, -1e3, 1e3);
    const auto esc = r.integer(*faults[i], pre, "esc", std::nullopt, 0, 127);
    bool found = false;
    for (std::size_t j = 0; j < s.vehicle.thrusters.size() && r.ok(); ++j) {
      if (s.vehicle.thrusters[j].esc_index == esc) {
        f.thruster = j;
        found = true;
      }
    }
    if (r.ok() && !found) r.fail(faults[i]->get("esc"), pre + ".esc", "no thruster of the vehicle has this ESC index");
    s.esc.stuck.push_back(f);
  }
}

void read_environment(config::TomlReader& r, const toml::table& t, ScenarioSpec& s) {
  r.only_keys(t, "environment", {"seed", "current", "thrusters"});
  s.environment_seed = static_cast<std::uint64_t>(r.integer(t, "environment", "seed", 1, 0, INT64_MAX));
  if (const toml::table* c = r.ok() ? r.table(t, "environment", "current", false) : nullptr) {
    const std::string pre = "environment.current";
    r.only_keys(
        *c, pre,
        {"speed_m_s", "direction_deg", "speed_std_m_s", "direction_std_deg", "time_constant_s", "speed_max_m_s"});
    auto& k = s.current;
    k.speed_m_s = r.number(*c, pre, "speed_m_s", 0.0, 0.0, 5.0);
    k.direction_deg = r.number(*c, pre, "direction_deg", 0.0, -360.0, 360.0);
    k.speed_std_m_s = r.number(*c, pre, "speed_std_m_s", 0.0, 0.0, 2.0);
    k.direction_std_deg = r.number(*c, pre, "direction_std_deg", 0.0, 0.0, 180.0);
    k.time_constant_s = r.number(*c, pre, "time_constant_s", k.time_constant_s, 1.0, 1e6);
    k.speed_max_m_s = r.number(*c, pre, "speed_max_m_s", k.speed_max_m_s, 0.0, 10.0);
  }
  if (const toml::table* th = r.ok() ? r.table(t, "environment", "thrusters", false) : nullptr) {
    const std::string pre = "environment.thrusters";
    r.only_keys(*th, pre, {"gain_std", "deadband_std"});
    s.thruster_spread.gain_std = r.number(*th, pre, "gain_std", 0.0, 0.0, 0.3);
    s.thruster_spread.deadband_std = r.number(*th, pre, "deadband_std", 0.0, 0.0, 0.1);
  }
}

void read_sensors(config::TomlReader& r, const toml::table& t, nav::NavSensorSpec& out) {
  r.only_keys(t, "sensors", {"seed", "depth", "dvl", "mru", "position", "esc"});
  out.seed = static_cast<std::uint64_t>(r.integer(t, "sensors", "seed", 1, 0, INT64_MAX));
  const std::vector<double> zero3(3, 0.0);
  if (const toml::table* d = r.ok() ? r.table(t, "sensors", "depth", false) : nullptr) {
    const std::string pre = "sensors.depth";
    r.only_keys(*d, pre,
                {"enabled", "rate_hz", "pressure_per_temperature", "noise_pa", "quantization_pa", "latency_s",
                 "offset_m", "surface_pressure_pa", "density_kg_m3", "temperature_c"});
    auto& c = out.depth;
    out.depth_enabled = r.boolean(*d, pre, "enabled", true);
    c.rate_hz = r.number(*d, pre, "rate_hz", c.rate_hz, 0.1, 1000.0);
    c.pressure_per_temperature =
        static_cast<int>(r.integer(*d, pre, "pressure_per_temperature", c.pressure_per_temperature, 0, 1000));
    c.noise_pa = r.number(*d, pre, "noise_pa", c.noise_pa, 0.0, 1e4);
    c.quantization_pa = r.number(*d, pre, "quantization_pa", c.quantization_pa, 0.0, 1e3);
    c.latency_s = r.number(*d, pre, "latency_s", c.latency_s, 0.0, 10.0);
    c.offset_m = vec3_from(r.numbers(*d, pre, "offset_m", 3, zero3, -10.0, 10.0), 1.0);
    c.surface_pressure_pa = r.number(*d, pre, "surface_pressure_pa", c.surface_pressure_pa, 5e4, 2e5);
    c.density_kg_m3 = r.number(*d, pre, "density_kg_m3", c.density_kg_m3, 900.0, 1100.0);
    // -20..+85 deg C: the sensor's range (hal/ms5837/DATASHEET.md, "Resolution and range").
    c.temperature_c = r.number(*d, pre, "temperature_c", c.temperature_c, -20.0, 85.0);
  }
  if (const toml::table* v = r.ok() ? r.table(t, "sensors", "dvl", false) : nullptr) {
    const std::string pre = "sensors.dvl";
    r.only_keys(*v, pre,
                {"enabled", "seabed_depth_m", "noise_m_s", "rate_hz", "search_rate_hz", "mounting_rpy_deg",
                 "lever_arm_m", "latency_s", "scale_error"});
    auto& c = out.dvl;
    out.dvl_enabled = r.boolean(*v, pre, "enabled", true);
    c.seabed_depth_m = r.number(*v, pre, "seabed_depth_m", c.seabed_depth_m, 0.0, 11000.0);
    c.noise_m_s = r.number(*v, pre, "noise_m_s", c.noise_m_s, 0.0, 1.0);
    c.rate_hz = r.number(*v, pre, "rate_hz", c.rate_hz, 0.0, 100.0);
    if (r.ok() && c.rate_hz > 0.0 && c.rate_hz < 0.1) {
      r.fail(v->get("rate_hz"), pre + ".rate_hz", "must be 0 (the A50's altitude law) or in [0.1, 100] Hz");
    }
    c.search_rate_hz = r.number(*v, pre, "search_rate_hz", c.search_rate_hz, 0.1, 100.0);
    c.mounting_rpy_rad = vec3_from(r.numbers(*v, pre, "mounting_rpy_deg", 3, zero3, -360.0, 360.0), kDeg);
    c.lever_arm_m = vec3_from(r.numbers(*v, pre, "lever_arm_m", 3, zero3, -10.0, 10.0), 1.0);
    c.latency_s = r.number(*v, pre, "latency_s", c.latency_s, 0.0, 10.0);
    c.scale_error = r.number(*v, pre, "scale_error", c.scale_error, -0.1, 0.1);
  }
}

}  // namespace

bool load_scenario(const std::string& path, ScenarioSpec& out, std::string& error) {
  config::TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  // [hil], [[fault]] and [[pilot]] belong to `rov_sim hil` (sim_host/hil/faults.hpp and pilot.hpp read
  // and check them).
  r.only_keys(
      root, "",
      {"scenario", "plant", "controller", "setpoint", "sensors", "nav", "hil", "fault", "pilot", "environment"});
  ScenarioSpec s;
  s.file = path;
  std::string vehicle_ref;
  const toml::table* sc = r.table(root, "", "scenario", true);
  if (sc != nullptr) {
    r.only_keys(*sc, "scenario", {"name", "vehicle", "duration_s", "dt_s", "substeps"});
    s.name = r.string(*sc, "scenario", "name", std::nullopt);
    vehicle_ref = r.string(*sc, "scenario", "vehicle", std::nullopt);
    s.duration_s = r.number(*sc, "scenario", "duration_s", std::nullopt, 0.02, 1e5);
    s.dt_s = r.number(*sc, "scenario", "dt_s", 0.02, 1e-3, 0.1);
    s.substeps = static_cast<int>(r.integer(*sc, "scenario", "substeps", 10, 1, 1000));
  }
  if (r.ok() && sc != nullptr) {
    const std::string vpath = config::resolve_relative(path, vehicle_ref);
    std::string verr;
    if (!config::load_vehicle(vpath, s.vehicle, verr)) {
      r.fail(sc->get("vehicle"), "scenario.vehicle", "in the vehicle file: " + verr);
    }
  }
  const std::size_t n_thr = s.vehicle.thrusters.size();
  s.thruster_time_constant_scale.assign(n_thr, 1.0);
  if (const toml::table* p = r.ok() ? r.table(root, "", "plant", false) : nullptr) {
    r.only_keys(*p, "plant", {"mass_scale", "thruster_time_constant_scale", "initial_pose"});
    s.plant_mass_scale = r.number(*p, "plant", "mass_scale", 1.0, 0.1, 10.0);
    s.thruster_time_constant_scale =
        r.numbers(*p, "plant", "thruster_time_constant_scale", n_thr, std::vector<double>(n_thr, 1.0), 0.0, 100.0);
    s.initial_pose = pose_from(r.numbers(*p, "plant", "initial_pose", 6, std::vector<double>(6, 0.0), -1e4, 1e4));
  }
  if (const toml::table* c = r.ok() ? r.table(root, "", "controller", true) : nullptr) {
    config::read_controller(r, *c, "controller", path, s.vehicle, s.controller);
  }
  const auto sps = r.ok() ? r.tables(root, "", "setpoint", true) : std::vector<const toml::table*>{};
  for (std::size_t i = 0; i < sps.size() && r.ok(); ++i) {
    const std::string pre = "setpoint[" + std::to_string(i) + "]";
    r.only_keys(*sps[i], pre, {"t_s", "pose"});
    Setpoint sp;
    sp.t_s = r.number(*sps[i], pre, "t_s", std::nullopt, 0.0, 1e5);
    sp.pose = pose_from(r.numbers(*sps[i], pre, "pose", 6, std::nullopt, -1e4, 1e4));
    if (r.ok() && !s.setpoints.empty() && !(sp.t_s > s.setpoints.back().t_s)) {
      r.fail(sps[i]->get("t_s"), pre + ".t_s", "set-points must be in increasing time order");
    }
    if (r.ok() && std::fabs(sp.pose[4]) >= 80.0 * kDeg) {
      r.fail(sps[i]->get("pose"), pre + ".pose", "pitch must stay within +-80 deg (Euler singularity at 90)");
    }
    s.setpoints.push_back(sp);
  }
  if (const toml::table* ns = r.ok() ? r.table(root, "", "sensors", false) : nullptr) {
    read_sensors(r, *ns, s.sensors);
    read_motion_noise(r, *ns, s.motion_noise);
  }
  if (const toml::table* env = r.ok() ? r.table(root, "", "environment", false) : nullptr) {
    read_environment(r, *env, s);
  }
  if (r.ok() && sc != nullptr) read_esc(r, root, s);
  if (const toml::table* nt = r.ok() ? r.table(root, "", "nav", false) : nullptr) {
    s.nav_feedback = true;
    fw::read_nav_settings(r, *nt, s.nav);
    const std::uint32_t m = s.controller.dof_mask;
    if (r.ok() && (m & 0x4U) != 0U && !s.sensors.depth_enabled) {
      r.fail(root.get("nav"), "nav", "the controller's z needs [sensors.depth] when it flies on the estimate");
    }
    if (r.ok() && (m & 0x3U) != 0U && !(s.sensors.depth_enabled && s.sensors.dvl_enabled)) {
      r.fail(root.get("nav"), "nav",
             "the controller's x and y need [sensors.depth] and [sensors.dvl] when it flies on the estimate");
    }
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  if (!hil::load_pilot_spec(path, s.pilot, error)) return false;
  out = std::move(s);
  return true;
}

namespace {

double wrap360(double deg) {
  double h = std::fmod(deg, 360.0);
  if (h < 0.0) h += 360.0;
  return h;
}

/// What reaches rov_firmware's application before its cycle at now_ns (scenario.hpp, "Pilot
/// flights"): everything rov_sim hil's operator and pilot sent before now_ns, in time order per
/// sender, stamped now_ns as the firmware stamps what its loop reads.
void piloted_inputs(fw::FirmwareApp& app, hil::PilotSchedule& pilot, const ScenarioSpec& spec, std::int64_t now_ns,
                    std::int64_t& next_tick, std::size_t& next_sp, double& heading_deg, fw::PilotSticks& held) {
  // The operator: each set-point's heading change as `heading DEG`, in steps of at most 170 deg
  // (rov_sim hil's Operator).
  while (next_sp < spec.setpoints.size() && std::llround(spec.setpoints[next_sp].t_s * 1e9) < now_ns) {
    const double yaw_deg = spec.setpoints[next_sp].pose[5] / kDeg;
    ++next_sp;
    const double delta = yaw_deg - heading_deg;
    if (std::fabs(delta) < 1e-9) continue;
    const int parts = static_cast<int>(std::ceil(std::fabs(delta) / 170.0));
    for (int j = 1; j <= parts; ++j) {
      fw::Command c;
      c.kind = fw::CommandKind::kHeading;
      c.value = wrap360(heading_deg + delta * j / parts);
      char reply[512];
      app.command(c, now_ns, reply, sizeof reply);
    }
    heading_deg = yaw_deg;
  }
  // The pilot's ticks (PilotSchedule::kTickNs apart from scenario time 0).
  for (; next_tick * hil::PilotSchedule::kTickNs < now_ns; ++next_tick) {
    std::array<hil::PilotDatagram, hil::PilotSchedule::kMaxPerTick> out{};
    const double t_tick = static_cast<double>(next_tick * hil::PilotSchedule::kTickNs) * 1e-9;
    const std::size_t n = pilot.tick(next_tick, t_tick, out.data(), out.size());
    for (std::size_t i = 0; i < n; ++i) {
      const hil::PilotDatagram& d = out[i];
      switch (d.kind) {
        case hil::PilotDatagram::kManualControl:
          held = fw::PilotSticks{d.in.x, d.in.y, d.in.z, d.in.r, d.in.buttons};
          app.manual_control(held, now_ns);
          break;
        case hil::PilotDatagram::kHeartbeat:
          app.gcs_heartbeat(now_ns);
          break;
        case hil::PilotDatagram::kCommandLong:
          // As rov_firmware's operator link dispatches them (operator_link.cpp).
          if (d.command == 176) {
            (void)app.set_mode(static_cast<std::uint32_t>(d.param2), true, now_ns);
          } else if (d.command == 400) {
            (void)app.arm(d.param1 > 0.5F, false, true, now_ns);
          }
          break;
      }
    }
  }
}

}  // namespace

ScenarioResult run_scenario(const ScenarioSpec& spec, const ScenarioOptions& opt) {
  ScenarioResult res;
  const auto& veh = spec.vehicle;
  const std::size_t p = veh.thrusters.size();

  // The simulated vehicle.
  core::VehicleParams<double> plant_params = veh.params;
  plant_params.mass_kg *= spec.plant_mass_scale;
  plant_params.weight_n *= spec.plant_mass_scale;
  std::vector<PlantThruster> pts;
  std::vector<core::ThrustCurve<double>> curves;
  for (std::size_t j = 0; j < p; ++j) {
    const auto& t = veh.thrusters[j];
    PlantThruster pt;
    pt.column = core::thruster_column<double>(Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]),
                                              Eigen::Vector3d(t.direction[0], t.direction[1], t.direction[2]));
    pt.curve = config::thrust_curve(t);
    pt.time_constant_s = t.time_constant_s * spec.thruster_time_constant_scale[j];
    curves.push_back(pt.curve);  // the controller's side allocates with the nominal curve
    pts.push_back(pt);
  }
  const ThrusterSpread spread = draw_thruster_spread(spec.thruster_spread, p, spec.environment_seed);
  for (std::size_t j = 0; j < p && j < spread.gain.size(); ++j) {
    pts[j].gain = spread.gain[j];
    pts[j].curve.deadband = std::clamp(pts[j].curve.deadband + spread.deadband_offset[j], 0.0, 0.5);
  }
  VehiclePlant plant(plant_params, pts);
  Eigen::Matrix<double, 6, 1> eta0;
  for (int i = 0; i < 6; ++i) eta0(i) = spec.initial_pose[static_cast<std::size_t>(i)];
  plant.set_state(eta0, Eigen::Matrix<double, 6, 1>::Zero());

  // The controller's side: allocation, initial estimate, gains.
  // The controller's side: allocation over every DOF the thrusters can produce (an
  // uncontrolled DOF is commanded zero, its moment balanced rather than left free), the
  // initial estimate and the gains.
  const auto& cs = spec.controller;
  Alloc alloc;
  const auto aerr = config::make_allocator(veh, cs.dof_mask, 0U, alloc);
  if (aerr != core::AllocationError::kOk) {
    res.summary.failure = std::string("thruster allocation: ") + core::to_string(aerr);
    return res;
  }
  auto settings = cs;
  settings.rmd = opt.rmd.value_or(cs.rmd);
  settings.rma = opt.rma.value_or(cs.rma);
  const Controller::Config cfg = config::make_controller_config(settings, spec.dt_s);
  Controller ctrl(Model{}, core::AllocationSaturation<double, 8>(&alloc));
  if (const auto cerr = ctrl.configure(cfg); cerr != core::ConfigError::kOk) {
    res.summary.failure = std::string("controller configuration: ") + core::to_string(cerr);
    return res;
  }
  const auto theta_true = Model::theta_of(plant_params);
  for (int j = 0; j < Model::kParams; ++j) res.theta_true[static_cast<std::size_t>(j)] = theta_true(j);

  hal::sim::SimClock clock;
  hal::sim::SimVehicleSensor true_sensor(plant, clock);
  MotionNoise motion_noise(spec.motion_noise, spec.sensors.seed);
  NoisyMotionSensor sensor(true_sensor, spec.motion_noise.any() ? &motion_noise : nullptr);
  std::optional<OceanCurrent> current;
  if (spec.current.any()) current.emplace(spec.current, spec.environment_seed);
  hal::sim::SimThrusterBank bank(plant, curves);

  // Navigation sensors (logged; with [nav] also fed to the controller through the
  // firmware's navigation source).
  std::optional<nav::NavSensorSuite> sensors;
  if (spec.sensors.any()) sensors.emplace(spec.sensors);
  std::optional<SimDepthFeed> depth_feed;
  std::optional<SimDvlFeed> dvl_feed;
  std::optional<fw::NavMotionSource> nav_src;
  if (spec.nav_feedback && sensors) {
    if (spec.sensors.depth_enabled) depth_feed.emplace(sensors->depth());
    if (spec.sensors.dvl_enabled) dvl_feed.emplace(sensors->dvl(), spec.sensors.dvl.mounting_rpy_rad);
    nav_src.emplace(sensor, depth_feed ? &*depth_feed : nullptr, dvl_feed ? &*dvl_feed : nullptr);
    fw::DvlSettings dvl_settings;
    for (int i = 0; i < 3; ++i) dvl_settings.lever_arm_m[i] = spec.sensors.dvl.lever_arm_m(i);
    if (const std::string e = nav_src->configure(spec.nav, dvl_settings); !e.empty()) {
      res.summary.failure = e;
      return res;
    }
    nav_src->set_origin_m(spec.initial_pose[0], spec.initial_pose[1]);
  }
  // Io: with the estimate, a sample must carry every controlled DOF's position and velocity
  // (and the attitude J(eta) needs); on the true state all 12 are always valid.
  std::uint16_t required = 0x0FFFU;
  if (nav_src) {
    required = (1U << 3) | (1U << 4) | (1U << 5);
    for (unsigned i = 0; i < 6; ++i) {
      if (((cs.dof_mask >> i) & 1U) != 0U)
        required = static_cast<std::uint16_t>(required | (1U << i) | (1U << (6U + i)));
    }
  }
  Io io(alloc, required);
  hal::MotionSensor& cycle_sensor = nav_src ? static_cast<hal::MotionSensor&>(*nav_src) : sensor;
  hal::ControlCycle<Controller, Io> cycle(ctrl, io, cycle_sensor, bank, 3);

  // [[pilot]]: rov_firmware's application flies instead (scenario.hpp, "Pilot flights"); the
  // rows below read its controller, Io and allocation.
  const bool piloted = !spec.pilot.rows.empty();
  fw::FirmwareConfig fw_cfg;
  std::optional<fw::FirmwareApp> app;
  std::optional<hil::PilotSchedule> pilot;
  const auto dt_ns = static_cast<std::int64_t>(std::llround(spec.dt_s * 1e9));
  if (piloted) {
    if (spec.esc.enabled) {
      res.summary.failure = "[[pilot]] rows are not flown with [sensors.esc]";
      return res;
    }
    fw_cfg.vehicle = veh;
    fw_cfg.rate_hz = 1.0 / spec.dt_s;
    fw_cfg.controller = settings;
    fw_cfg.require_escs = false;
    app.emplace(fw_cfg, cycle_sensor, bank, nullptr, nullptr, nullptr);
    if (nav_src) app->set_nav(&*nav_src);
    if (const std::string e = app->init(-dt_ns); !e.empty()) {
      res.summary.failure = "rov_firmware: " + e;
      return res;
    }
    pilot.emplace(spec.pilot);
    // Before scenario time 0: the pilot is heard (a HEARTBEAT, neutral sticks) and the firmware
    // runs one disarmed cycle, so the operator's arm at 0 finds a sample.
    app->gcs_heartbeat(-dt_ns);
    app->manual_control(fw::PilotSticks{}, -dt_ns);
    app->cycle(-dt_ns, spec.dt_s, false, 0);
    if (const fw::OpReply a = app->arm(true, false, false, 0); !a.ok()) {
      res.summary.failure = std::string("rov_firmware refused to arm: ") + a.why;
      return res;
    }
  }
  const Controller& rc = piloted ? app->controller() : ctrl;
  const Io& ri = piloted ? app->io() : io;
  const Alloc& ra = piloted ? app->allocator() : alloc;

  // Columns.
  auto& cols = res.columns;
  cols.push_back("t");
  const char* eta_names[6] = {"x", "y", "z", "phi", "theta", "psi"};
  const char* nu_names[6] = {"u", "v", "w", "p", "q", "r"};
  const char* w_names[6] = {"X", "Y", "Z", "K", "M", "N"};
  for (auto n : eta_names) cols.emplace_back(n);
  for (auto n : eta_names) cols.push_back(std::string(n) + "_d");
  for (auto n : nu_names) cols.emplace_back(n);
  for (auto n : w_names) cols.push_back(std::string("tau_c_") + n);
  for (auto n : w_names) cols.push_back(std::string("tau_") + n);
  for (std::size_t j = 0; j < p; ++j) cols.push_back("f_c_" + std::to_string(j + 1));
  for (std::size_t j = 0; j < p; ++j) cols.push_back("f_" + std::to_string(j + 1));
  const char* groups[3] = {"M", "DL", "DQ"};
  for (auto g : groups) {
    for (int i = 1; i <= 6; ++i) cols.push_back(std::string("th_") + g + std::to_string(i) + std::to_string(i));
  }
  cols.emplace_back("th_WmB");
  cols.emplace_back("th_BGx");
  cols.emplace_back("th_BGy");
  cols.emplace_back("th_BGz");
  for (auto n : w_names) cols.push_back(std::string("f_a_") + n);
  cols.emplace_back("desat");
  const bool bias_logged = spec.controller.law == config::Law::kDisturbance;
  if (bias_logged) {
    for (const char* n : {"b_n", "b_e", "b_d", "b_K", "b_M", "b_N"}) cols.emplace_back(n);
  }
  if (current) {
    cols.emplace_back("vc_n");
    cols.emplace_back("vc_e");
  }
  if (spec.esc.enabled) cols.emplace_back("esc_failed");
  if (nav_src) {
    for (const char* c : {"x_est", "y_est", "z_est", "u_est", "v_est", "w_est", "xy_std_m", "nav_valid"})
      cols.emplace_back(c);
  }
  if (piloted) {
    for (const char* c : {"mode", "armed", "pilot_x", "pilot_y", "pilot_z", "pilot_r"}) cols.emplace_back(c);
  }

  const auto steps = static_cast<long>(std::llround(spec.duration_s / spec.dt_s));
  res.rows.reserve(static_cast<std::size_t>(steps / std::max(1, opt.row_stride) + 1));
  std::array<double, 6> sum_e2{};
  std::array<double, 6> sum_e2_late{};
  long late_cycles = 0, late_saturated = 0;
  const bool split = opt.split_s > 0.0;
  bool split_taken = false;
  const int stride = std::max(1, opt.row_stride);
  for (int j = 0; j < Model::kParams; ++j) {
    res.summary.theta_min[static_cast<std::size_t>(j)] = rc.theta_hat()(j);
    res.summary.theta_max[static_cast<std::size_t>(j)] = rc.theta_hat()(j);
  }
  long saturated = 0;
  long error_cycles = 0;
  std::size_t next_sp = 0;
  Controller::Reference ref;
  for (int i = 0; i < 6; ++i) ref.r(i) = spec.initial_pose[static_cast<std::size_t>(i)];
  // [sensors.esc]: the ESCs' telemetry (sim_host/plant/esc_model.hpp), and rov_firmware's
  // follow check on it (the command of the last cycle against the rpm reported since).
  fw::EscFollowMonitor follow;
  if (spec.esc.enabled && !follow.configure(spec.esc.follow, curves.data(), p)) {
    res.summary.failure = "[sensors.esc] follow_*: invalid";
    return res;
  }
  nav::NormalStream esc_noise(spec.sensors.seed, kEscTelemetryStream);
  std::array<double, 8> esc_rpm{}, esc_report_t{}, esc_next_t{};
  for (std::size_t j = 0; j < p && j < 8; ++j) {
    esc_next_t[j] = static_cast<double>(j) / (static_cast<double>(p) * spec.esc.rate_hz);  // staggered, as rov_sim hil
    esc_report_t[j] = -1e9;
  }
  std::uint32_t failed_mask = 0;
  std::int64_t next_tick = 0;                        // the pilot's next 25 Hz tick
  double heading_deg = spec.initial_pose[5] / kDeg;  // the operator's last heading
  fw::PilotSticks held{};                            // what the application holds
  long k = 0;
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * spec.dt_s;
    while (!piloted && next_sp < spec.setpoints.size() && spec.setpoints[next_sp].t_s <= t + 1e-9) {
      for (int i = 0; i < 6; ++i) ref.r(i) = spec.setpoints[next_sp].pose[static_cast<std::size_t>(i)];
      ++next_sp;
    }
    const auto theta = rc.theta_hat();
    for (int j = 0; j < Model::kParams; ++j) {
      auto& lo = res.summary.theta_min[static_cast<std::size_t>(j)];
      auto& hi = res.summary.theta_max[static_cast<std::size_t>(j)];
      lo = std::min(lo, theta(j));
      hi = std::max(hi, theta(j));
    }
    const bool late = split && t >= opt.split_s - 1e-9;
    if (late && !split_taken) {
      for (int j = 0; j < Model::kParams; ++j) res.summary.theta_at_split[static_cast<std::size_t>(j)] = theta(j);
      split_taken = true;
    }
    hal::CycleReport rep;
    if (piloted) {
      const std::int64_t now_ns = static_cast<std::int64_t>(k) * dt_ns;
      piloted_inputs(*app, *pilot, spec, now_ns, next_tick, next_sp, heading_deg, held);
      app->cycle(now_ns, spec.dt_s, false, 0);
      fw::StatusText text;
      while (app->pop_status_text(text)) {
      }
      rep = app->last_report();
      if (!app->state().armed && res.summary.pilot_disarm_s < 0.0) res.summary.pilot_disarm_s = t;
    }
    if (!piloted && nav_src) (void)nav_src->update();
    // The loop owner's adaptation gates, as rov_firmware applies them ([controller.gate]).
    const bool shallow = cs.gate_min_depth_m > 0.0 && plant.eta()(2) < cs.gate_min_depth_m;
    const bool desat = cs.gate_min_desat_scale > 0.0 && io.last_scale() < cs.gate_min_desat_scale;
    if (!piloted) ctrl.set_adaptation_enabled(!shallow && !desat);
    if (spec.esc.enabled && k > 0) {
      for (std::size_t j = 0; j < p && j < 8; ++j) {
        const bool tripped = follow.update(j, bank.last_command(j), esc_rpm[j], t - esc_report_t[j], spec.dt_s);
        const bool stuck = std::any_of(spec.esc.stuck.begin(), spec.esc.stuck.end(),
                                       [&](const EscStuckFault& f) { return f.thruster == j && f.active(t); });
        if (!stuck && (failed_mask & (1U << j)) == 0U) {
          res.summary.esc_max_healthy_score_s = std::max(res.summary.esc_max_healthy_score_s, follow.score_s(j));
        }
        if (!tripped) continue;
        if (!stuck) ++res.summary.esc_false_trips;
        if (stuck && res.summary.esc_detect_s < 0.0 && spec.esc.stuck.front().thruster == j) {
          res.summary.esc_detect_s = t - spec.esc.stuck.front().t_s;
        }
        failed_mask |= 1U << j;
        if (config::make_allocator(veh, cs.dof_mask, failed_mask, alloc) != core::AllocationError::kOk) {
          res.summary.failure = "allocation impossible without the failed thrusters at t = " + std::to_string(t) + " s";
          break;
        }
      }
      if (!res.summary.failure.empty()) break;
    }
    if (!piloted) rep = cycle.run_once(ref, spec.dt_s);
    if (!spec.esc.stuck.empty()) {  // a stuck ESC ignores its command
      std::array<double, VehiclePlant::kMaxThrusters> u{};
      bool any = false;
      for (std::size_t j = 0; j < p; ++j) u[j] = bank.last_command(j);
      for (const auto& f : spec.esc.stuck) {
        if (!f.active(t)) continue;
        u[f.thruster] = pts[f.thruster].curve.command(f.thrust_n / pts[f.thruster].gain);
        any = true;
      }
      if (any) plant.command(u);
    }
    if (nav_src) nav_src->service(clock.now_ns());
    if (nav_src && rep.stale) {
      ++res.summary.nav_stale_cycles;
    } else if (nav_src && rep.controlled && res.summary.nav_first_controlled_s < 0.0) {
      res.summary.nav_first_controlled_s = t;
    }
    if (piloted) {
      // Open loop in MANUAL and zero thrust once disarmed are the firmware's decisions; a
      // closed-loop mode of an armed vehicle that did not step is a failure as without a pilot.
      if (app->state().armed && app->mode() != fw::FlightMode::kManual && !rep.controlled && !rep.stale) {
        res.summary.failure = "the controller refused a step at t = " + std::to_string(t) + " s (fault bits " +
                              std::to_string(rep.faults.bits()) + ")";
        break;
      }
    } else if (!rep.controlled && !(nav_src && rep.stale)) {
      res.summary.failure = "the controller refused a step at t = " + std::to_string(t) + " s (fault bits " +
                            std::to_string(rep.faults.bits()) + ")";
      break;
    }
    std::vector<double> row;
    row.reserve(cols.size());
    row.push_back(t);
    double psi = plant.eta()(5);
    for (int i = 0; i < 6; ++i) row.push_back(i == 5 ? psi : plant.eta()(i));
    for (int i = 0; i < 6; ++i) row.push_back(rc.x_d()(i));
    for (int i = 0; i < 6; ++i) row.push_back(plant.nu()(i));
    // Commanded wrench: what the allocation asked of the thrusters (after desaturation).
    Alloc::Thrusts fc = Alloc::Thrusts::Zero();
    for (std::size_t j = 0; j < p; ++j) fc(static_cast<int>(j)) = bank.last_setpoints().thrust[j];
    const auto tau_c = ra.wrench(fc);
    for (int i = 0; i < 6; ++i) row.push_back(tau_c(i));
    const auto tau = plant.wrench();
    for (int i = 0; i < 6; ++i) row.push_back(tau(i));
    for (std::size_t j = 0; j < p; ++j) row.push_back(fc(static_cast<int>(j)));
    for (std::size_t j = 0; j < p; ++j) row.push_back(plant.thrust(j));
    for (int j = 0; j < Model::kParams; ++j) row.push_back(theta(j));
    for (int i = 0; i < 6; ++i) row.push_back(rc.f_a()(i));
    row.push_back(ri.last_scale());
    if (bias_logged) {
      for (int i = 0; i < 6; ++i) row.push_back(rc.bias_hat()(i));
    }
    if (current) {
      const Eigen::Vector3d v_c = current->velocity_ned();
      row.push_back(v_c(0));
      row.push_back(v_c(1));
      current->step(spec.dt_s);
      const Eigen::Vector3d v_c_next = current->velocity_ned();
      plant.set_current(v_c, (v_c_next - v_c) / spec.dt_s);
    }
    if (spec.esc.enabled) row.push_back(static_cast<double>(failed_mask));
    if (nav_src) {
      const hal::MotionSample& fs = nav_src->fused();
      for (std::size_t i = 0; i < 3; ++i) row.push_back(fs.eta_valid(i) ? fs.eta[i] : 0.0);
      for (std::size_t i = 0; i < 3; ++i) row.push_back(fs.nu_valid(i) ? fs.nu[i] : 0.0);
      row.push_back(nav_src->horizontal_std_m());
      const fw::NavAvailability a = nav_src->availability();
      row.push_back((a.depth ? 1.0 : 0.0) + (a.position ? 2.0 : 0.0));
    }
    if (piloted) {
      row.push_back(static_cast<double>(static_cast<std::uint32_t>(app->mode())));
      row.push_back(app->state().armed ? 1.0 : 0.0);
      for (const std::int16_t v : {held.x, held.y, held.z, held.r}) row.push_back(static_cast<double>(v));
    }
    // Error statistics over the cycles the controller stepped (with [nav], the first cycles
    // wait for the estimate and the reference model has not started yet).
    if (rep.controlled) ++error_cycles;
    for (int i = 0; i < 6 && rep.controlled; ++i) {
      // Controlled DOF: tracking error against the reference model. Uncontrolled DOF (its
      // reference model follows the measurement): excursion from the initial pose.
      const bool controlled = ((cs.dof_mask >> i) & 1U) != 0U;
      const double e = plant.eta()(i) - (controlled ? rc.x_d()(i) : eta0(i));
      const auto ki = static_cast<std::size_t>(i);
      sum_e2[ki] += e * e;
      res.summary.max_error[ki] = std::max(res.summary.max_error[ki], std::fabs(e));
      if (late) {
        sum_e2_late[ki] += e * e;
        res.summary.late_max_error[ki] = std::max(res.summary.late_max_error[ki], std::fabs(e));
      } else if (split) {
        res.summary.early_max_error[ki] = std::max(res.summary.early_max_error[ki], std::fabs(e));
      }
    }
    if (late && rep.controlled) ++late_cycles;
    if (ri.last_scale() < 1.0) {
      ++saturated;
      if (late) ++late_saturated;
    }
    if (k % stride == 0) res.rows.push_back(std::move(row));
    if (sensors) {
      // The same RK4 steps one at a time (advance(h, 1) n times is advance(n h, n) bit for
      // bit), the sensors sampled along them.
      const int n_sub = std::max(1, spec.substeps);
      const double h = spec.dt_s / n_sub;
      for (int sub = 0; sub < n_sub; ++sub) {
        const Eigen::Matrix<double, 6, 1> eta_a = plant.eta(), nu_a = plant.nu();
        plant.advance(h, 1);
        sensors->advance(t + sub * h, eta_a, nu_a, t + (sub + 1) * h, plant.eta(), plant.nu());
      }
    } else {
      plant.advance(spec.dt_s, spec.substeps);
    }
    clock.advance_ns(dt_ns);
    if (spec.esc.enabled) {  // esc.Status of the thrust at the end of the step
      const double t_end = t + spec.dt_s;
      for (std::size_t j = 0; j < p && j < 8; ++j) {
        if (t_end + 1e-9 < esc_next_t[j]) continue;
        esc_next_t[j] += 1.0 / spec.esc.rate_hz;
        esc_rpm[j] = std::round(esc_model_rpm(plant.thrust(j), curves[j]) + spec.esc.rpm_noise * esc_noise.next());
        esc_report_t[j] = t_end;
      }
    }
    if (plant.singular()) {
      res.summary.failure = "the simulated vehicle reached pitch +-90 deg at t = " + std::to_string(t) + " s";
      break;
    }
    if (!plant.eta().allFinite() || !plant.nu().allFinite()) {
      res.summary.failure = "the simulation diverged at t = " + std::to_string(t) + " s";
      break;
    }
  }
  const double n = static_cast<double>(k > 0 ? k : 1);
  const double n_err = static_cast<double>(error_cycles > 0 ? error_cycles : 1);
  for (std::size_t i = 0; i < 6; ++i) res.summary.rms_error[i] = std::sqrt(sum_e2[i] / n_err);
  res.summary.saturated_share = static_cast<double>(saturated) / n;
  if (late_cycles > 0) {
    for (std::size_t i = 0; i < 6; ++i) {
      res.summary.late_rms_error[i] = std::sqrt(sum_e2_late[i] / static_cast<double>(late_cycles));
    }
    res.summary.late_saturated_share = static_cast<double>(late_saturated) / static_cast<double>(late_cycles);
  }
  res.summary.completed = res.summary.failure.empty();
  res.summary.esc_failed = failed_mask;
  for (int j = 0; j < Model::kParams; ++j) res.theta_final[static_cast<std::size_t>(j)] = rc.theta_hat()(j);
  for (int i = 0; i < 6; ++i) res.bias_final[static_cast<std::size_t>(i)] = rc.bias_hat()(i);
  if (sensors) {
    res.depth_logged = spec.sensors.depth_enabled;
    res.dvl_logged = spec.sensors.dvl_enabled;
    res.depth = sensors->depth();
    res.dvl = sensors->dvl();
  }
  return res;
}

std::string write_scenario_csv(const std::string& path, const ScenarioResult& r) {
  AtomicFile f(path);
  if (!f.ok()) return f.error();
  CsvWriter w(f.get());
  for (const auto& c : r.columns) w.field(c);
  w.end_row();
  for (const auto& row : r.rows) {
    for (const double v : row) w.num(v);
    w.end_row();
  }
  (void)w.flush();  // a short write stays in ferror(), which commit() reports
  std::string err = f.commit();
  const std::string stem =
      path.size() > 4 && path.compare(path.size() - 4, 4, ".csv") == 0 ? path.substr(0, path.size() - 4) : path;
  if (err.empty() && r.depth_logged) err = write_depth_csv(stem + "_depth.csv", r.depth);
  if (err.empty() && r.dvl_logged) err = write_dvl_csv(stem + "_dvl.csv", r.dvl);
  return err;
}

std::string write_depth_csv(const std::string& path, const std::vector<nav::DepthMeasurement>& rows) {
  AtomicFile f(path);
  if (!f.ok()) return f.error();
  CsvWriter w(f.get());
  w.text("t_s,t_avail_s,pressure_pa,depth_m,temperature_c,true_pressure_pa,true_depth_m").end_row();
  for (const auto& m : rows) {
    w.num(m.t_s).num(m.t_avail_s).num(m.pressure_pa).num(m.depth_m).num(m.temperature_c).num(m.true_pressure_pa);
    w.num(m.true_depth_m).end_row();
  }
  (void)w.flush();
  return f.commit();
}

std::string write_dvl_csv(const std::string& path, const std::vector<nav::DvlMeasurement>& rows) {
  AtomicFile f(path);
  if (!f.ok()) return f.error();
  CsvWriter w(f.get());
  w.text("t_s,t_tx_s,time_ms,valid,range_mode,vx,vy,vz,fom");
  for (const char* c : {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"}) w.text(",cov_").text(c);
  w.text(",altitude_m,true_vx,true_vy,true_vz,true_altitude_m");
  for (int b = 0; b < 4; ++b) {
    const std::string p = ",b" + std::to_string(b);
    w.text(p + "_velocity").text(p + "_distance").text(p + "_valid");
  }
  w.text(",dr_x,dr_y,dr_z,dr_std").end_row();
  for (const auto& m : rows) {
    w.num(m.t_s).num(m.t_tx_s).num(m.time_ms).num(m.valid ? 1 : 0).num(m.range_mode);
    for (int i = 0; i < 3; ++i) w.num(m.v_m_s(i));
    w.num(m.fom_m_s);
    for (const double c : m.cov_m2_s2) w.num(c);
    w.num(m.altitude_m);
    for (int i = 0; i < 3; ++i) w.num(m.true_v_m_s(i));
    w.num(m.true_altitude_m);
    for (const auto& b : m.beams) w.num(b.velocity_m_s).num(b.distance_m).num(b.valid ? 1 : 0);
    for (int i = 0; i < 3; ++i) w.num(m.dr_position_m(i));
    w.num(m.dr_std_m).end_row();
  }
  (void)w.flush();
  return f.commit();
}

}  // namespace rov::sim
