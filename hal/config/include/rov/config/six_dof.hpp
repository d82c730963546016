// The 6-DOF controller and thruster allocation as configured by a file: the [controller]
// table shared by scenarios and the firmware configuration, and builders that turn a
// vehicle description and those settings into the core objects.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rov/config/vehicle.hpp"
#include "rov/core/allocation.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/switched_law.hpp"
#include "rov/core/thrust_curve.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace rov::config {

class TomlReader;

using SixDofModel = rov::core::FossenRegressorModel<double>;
using SixDofAllocator = rov::core::ThrusterAllocator<double, 8>;
using SixDofController = rov::core::SwitchedLaw<SixDofModel, rov::core::AllocationSaturation<double, 8>>;

/// Names of the DOFs in files, in eta order.
inline constexpr const char* kDofNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/// [controller] law: which control law steps behind the seam (README "In a current").
enum class Law : std::uint8_t {
  kPaper,        ///< the paper's MRAC (eqs 16-49), no disturbance term
  kDisturbance,  ///< the paper's MRAC plus the disturbance bias of core/mrac.hpp ([controller.bias])
  kPid,          ///< ArduSub's cascaded PID structure, the baseline (core/pid_law.hpp, [controller.pid])
};

struct ControllerSettings {
  Law law = Law::kPaper;
  std::uint32_t dof_mask = 0x3F;
  std::array<double, 6> omega0{}, zeta{}, lambda{};
  // Rate limits of the reference input r (core/reference_model.hpp shape()), 0 = none: the
  // speed a set-point step is flown at in x, y, z [m/s] and the turn rate in roll, pitch, yaw
  // [deg/s] (ArduSub's WPNAV_SPEED / ATC rate limits play this part).
  std::array<double, 3> reference_speed_max_m_s{}, reference_rate_max_deg_s{};
  bool rmd = false, rma = false, normalize = true, projection = false;
  double rmd_t_m_s = 0.05, rmd_t_n_s = 0.05;
  std::array<double, 22> gamma_inv{};
  // [controller.robust]: robust modifications of the update law (core/mrac.hpp step 8), 0 = off
  double sigma_1_s = 0.0;             ///< sigma-modification leakage toward theta0, every adapted parameter [1/s]
  double e_mod_nu = 0.0;              ///< e-modification gain [1/s per unit of |s|]
  std::array<double, 6> dead_zone{};  ///< dead-zone half-width on s per DOF [m/s, rad/s]
  // [controller.gate]: adaptation gates (estimates held while the vehicle cannot respond as
  // the model says; core/mrac.hpp step 8 and the owners of the loop), 0 = off
  std::array<double, 6> gate_s_max{};  ///< |s_i| above this for window_s holds the estimates [m/s, rad/s]
  double gate_window_s = 2.0;          ///< [s]
  double gate_max_hold_s = 0.0;        ///< a gate closed this long reopens (0: only when the error is back) [s]
  double gate_min_depth_m = 0.0;       ///< held shallower than this (with a depth sensor) [m]
  double gate_min_desat_scale = 0.0;   ///< held while the allocation scaled the wrench below this
  // [controller.bias] (law = "disturbance"): gains and bounds of b^ (core/mrac.hpp)
  std::array<double, 6> bias_gamma_inv{};  ///< force n, e, d [N per m/s per s]; moment x, y, z [N m per rad/s per s]
  double bias_force_max_n = 100.0;         ///< |earth-fixed force bias| bound per axis [N]
  double bias_moment_max_n_m = 10.0;       ///< |body moment bias| bound per axis [N m]
  // [controller.integral] (law = "paper" or "disturbance", rmd off): integral action of
  // core/mrac.hpp, bounded by the force it may hold, M0_ii lambda_i^3 |int e_i dt| (0 = none)
  double integral_force_max_n = 0.0;     ///< x, y, z [N]
  double integral_moment_max_n_m = 0.0;  ///< roll, pitch, yaw [N m]
  // [controller.pid] (law = "pid"): core/pid_law.hpp, per DOF in eta order
  std::array<double, 6> pid_kp_outer{}, pid_outer_limit{}, pid_kp{}, pid_ki{}, pid_kd{}, pid_imax{};
  double pid_d_filter_hz = 5.0;
  // [controller.initial_estimate]: scales applied to the estimate vehicle's parameters
  double est_mass_scale = 1.0, est_added_mass_scale = 1.0, est_damping_scale = 1.0;
  VehicleDescription estimate;  ///< source of theta^(0)
};

/// Reads a [controller] table (keys: law, dofs, omega0_rad_s, zeta, reference_speed_max_m_s,
/// reference_rate_max_deg_s, lambda_rad_s, rmd, rmd_t_m_s,
/// rmd_t_n_s, rma, normalize, projection, [gamma_inv], [initial_estimate], [robust] with
/// sigma_1_s, e_mod_nu, dead_zone, [gate] with s_max, window_s, min_depth_m, min_desat_scale);
/// errors go to r.
/// `file` resolves a relative initial_estimate.vehicle; without one, `vehicle` is used.
void read_controller(TomlReader& r, const toml::table& c, const std::string& prefix, const std::string& file,
                     const VehicleDescription& vehicle, ControllerSettings& out);

/// Controller configuration: gains, theta^(0) from the (scaled) estimate vehicle, and the
/// projection bounds (inertia within [1/4, 4] of theta^(0), damping within [0, 4 theta^(0) +
/// 50], W - B within +-200 N, restoring moments within +-20 N m).
SixDofController::Config make_controller_config(const ControllerSettings& s, double dt_s);

/// The thrust configuration matrix and per-thruster limits of a vehicle, allocated over every
/// DOF the thrusters can produce (uncontrolled DOFs are then commanded zero), or over the
/// controlled ones alone when the layout cannot produce all six. `failed_mask` bit j: thruster
/// j is left out (its column zeroed).
rov::core::AllocationError make_allocator(const VehicleDescription& v, std::uint32_t dof_mask,
                                          std::uint32_t failed_mask, SixDofAllocator& out);

/// The ESC thrust curve of one thruster.
rov::core::ThrustCurve<double> thrust_curve(const ThrusterSpec& t);

}  // namespace rov::config
