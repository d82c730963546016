// Simulator backend of the HAL: a motion sensor that samples the simulated plant, a
// thruster output that feeds the plant's thrusters, and a clock that runs on simulated
// time. Used by rov_sim; never linked into rov_firmware.
#pragma once

#include <cstdint>

#include <vector>
#include "rov/hal/hal.hpp"

#include "rov/core/thrust_curve.hpp"
#include "vehicle_plant.hpp"
#include "yaw_plant.hpp"

namespace rov::hal::sim {

/// Simulated time, advanced by the simulation loop.
class SimClock final : public Clock {
 public:
  [[nodiscard]] std::int64_t now_ns() const override { return now_ns_; }
  void advance_ns(std::int64_t dt_ns) { now_ns_ += dt_ns; }

 private:
  std::int64_t now_ns_ = 0;
};

/// Heading and yaw rate of the yaw plant, as a heading sensor reports them (heading
/// wrapped to [-pi, pi)). Delivers one sample per read unless silenced.
class SimYawSensor final : public MotionSensor {
 public:
  SimYawSensor(const rov::sim::YawPlant& plant, const SimClock& clock) : plant_(plant), clock_(clock) {}
  Status read(MotionSample& out) override;
  /// Fault injection: a silent sensor returns kNoData.
  void set_silent(bool silent) { silent_ = silent; }

 private:
  const rov::sim::YawPlant& plant_;
  const SimClock& clock_;
  bool silent_ = false;
};

/// One yaw actuator: the setpoint becomes the plant's commanded torque tau_c.
class SimYawActuator final : public ThrusterOutput {
 public:
  Status write(const ThrusterSetpoints& sp) override;
  [[nodiscard]] std::size_t thruster_count() const override { return 1; }
  /// Commanded torque of the last write [N m].
  [[nodiscard]] double commanded() const { return tau_c_; }

 private:
  double tau_c_ = 0.0;
};

/// Pose and body velocity of the 6-DOF plant, as a motion sensor reports them (heading
/// wrapped to [-pi, pi)). All 12 components are marked valid.
class SimVehicleSensor final : public MotionSensor {
 public:
  SimVehicleSensor(const rov::sim::VehiclePlant& plant, const SimClock& clock) : plant_(plant), clock_(clock) {}
  Status read(MotionSample& out) override;
  void set_silent(bool silent) { silent_ = silent; }

 private:
  const rov::sim::VehiclePlant& plant_;
  const SimClock& clock_;
  bool silent_ = false;
};

/// The thruster bus of the simulated vehicle: each setpoint [N] becomes the normalized ESC
/// command of that thruster's curve (as the firmware's ESC output does), which the plant
/// turns back into thrust through the same curve, deadband included.
class SimThrusterBank final : public ThrusterOutput {
 public:
  SimThrusterBank(rov::sim::VehiclePlant& plant, std::vector<rov::core::ThrustCurve<double>> curves)
      : plant_(plant), curves_(std::move(curves)) {}
  Status write(const ThrusterSetpoints& sp) override;
  [[nodiscard]] std::size_t thruster_count() const override { return curves_.size(); }
  /// Setpoints of the last write [N] and the commands sent [-1, 1].
  [[nodiscard]] const ThrusterSetpoints& last_setpoints() const { return last_; }
  [[nodiscard]] double last_command(std::size_t j) const { return u_[j]; }

 private:
  rov::sim::VehiclePlant& plant_;
  std::vector<rov::core::ThrustCurve<double>> curves_;
  ThrusterSetpoints last_{};
  std::array<double, kMaxThrusters> u_{};
};

}  // namespace rov::hal::sim
