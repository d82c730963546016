// Vehicle description files (TOML): rigid body, hydrodynamics and the thruster layout.
// Format: sim_host/vehicles/bluerov2_heavy.toml is the documented example.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "rov/core/vehicle_model.hpp"

namespace rov::config {

struct ThrusterSpec {
  std::string name;
  std::array<double, 3> position_m{};  ///< body frame (x fwd, y stbd, z down)
  std::array<double, 3> direction{};   ///< unit vector of positive thrust
  double max_forward_n = 0.0;          ///< thrust at full forward command
  double max_reverse_n = 0.0;          ///< |thrust| at full reverse command
  double deadband = 0.0;               ///< normalized half-width (deadband_us / 400)
  double time_constant_s = 0.0;        ///< first-order lag of the thrust
  int esc_index = 0;                   ///< index in DroneCAN RawCommand
  double allocation_weight = 1.0;      ///< W_jj of the weighted pseudo-inverse (larger: used less)
  /// The ESC command sign: false, a positive ESC command pushes along `direction`; true
  /// (`reversed = true`), it pushes the other way (motor wiring or ESC direction setting), so
  /// the thruster bus sends the negated command. Geometry, allocation and the thrust curve
  /// (max_forward_n is thrust along `direction`) do not change.
  bool reversed = false;

  /// +1 or -1: ESC command = command_sign() * curve.command(thrust along direction).
  [[nodiscard]] double command_sign() const { return reversed ? -1.0 : 1.0; }
};

struct VehicleDescription {
  std::string file;
  std::string name;
  rov::core::VehicleParams<double> params;
  double water_density_kg_m3 = 1000.0;
  double gravity_m_s2 = 9.81;
  double displaced_volume_m3 = 0.0;
  std::vector<ThrusterSpec> thrusters;
};

/// Loads and validates a vehicle file. On failure returns false and a one-line error that
/// names the file, the line and the key.
bool load_vehicle(const std::string& path, VehicleDescription& out, std::string& error);

}  // namespace rov::config
