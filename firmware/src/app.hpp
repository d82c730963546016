// The firmware's application: one control cycle of the vehicle per call, the operator
// commands, and the failsafes, over the HAL interfaces only (so tests drive it with fakes
// and a fake clock, and the target links the SocketCAN and serial backends).
#pragma once

#include <cstdint>
#include <string>

#include "commands.hpp"
#include "firmware_config.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/hal/control_cycle.hpp"
#include "rov/hal/esc.hpp"
#include "rov/hal/hal.hpp"
#include "rov/hal/six_dof_io.hpp"
#include "supervisor.hpp"
#include "telemetry.hpp"

namespace rov::fw {

/// Bus state beyond the ESC telemetry (bus-off).
class BusHealth {
 public:
  virtual ~BusHealth() = default;
  [[nodiscard]] virtual bool bus_off() const = 0;
};

class FirmwareApp {
 public:
  using Controller = rov::config::SixDofController;
  using Io = rov::hal::SixDofIo<Controller, 8>;
  using Cycle = rov::hal::ControlCycle<Controller, Io>;

  /// escs, bus and log may be null (no telemetry / no bus state / no log).
  FirmwareApp(const FirmwareConfig& cfg, rov::hal::MotionSensor& sensor, rov::hal::ThrusterOutput& output,
              const rov::hal::EscMonitor* escs, const BusHealth* bus, TelemetryLog* log);

  /// Builds allocation and controller. Empty string or a one-line error.
  std::string init(std::int64_t now_ns);

  /// One cycle at `now_ns`; dt_s since the previous one; overran: the previous cycle took
  /// more than 120 % of the period; wake_latency_ns for the log.
  void cycle(std::int64_t now_ns, double dt_s, bool overran, std::int64_t wake_latency_ns);

  /// Executes an operator command; writes the one-line reply.
  void command(const Command& c, std::int64_t now_ns, char* reply, std::size_t n);

  /// Sends zero thrust (shutdown, or before leaving the loop).
  rov::hal::Status send_zero();

  [[nodiscard]] const Supervisor& supervisor() const { return sup_; }
  [[nodiscard]] const Controller& controller() const { return ctrl_; }
  [[nodiscard]] const rov::hal::CycleReport& last_report() const { return last_; }
  [[nodiscard]] const Cycle& control_cycle() const { return cycle_; }
  [[nodiscard]] const Controller::Reference& reference() const { return ref_; }
  /// Extra status text (loop statistics) appended by the owner of the loop.
  void set_status_extra(const char* s) { extra_ = s; }

 private:
  SupervisorInputs inputs(std::int64_t now_ns) const;
  void rebuild_allocation();

  const FirmwareConfig& cfg_;
  rov::hal::MotionSensor& sensor_;
  rov::hal::ThrusterOutput& output_;
  const rov::hal::EscMonitor* escs_;
  const BusHealth* bus_;
  TelemetryLog* log_;
  rov::config::SixDofAllocator alloc_;
  Controller ctrl_;
  Io io_;
  Cycle cycle_;
  Supervisor sup_;
  Controller::Reference ref_;
  rov::hal::CycleReport last_{};
  bool last_stale_ = true;
  bool last_nonfinite_ = false;
  const char* extra_ = "";
};

/// The valid_mask bits the controller needs from the MRU: attitude always (J(eta)), and the
/// rate of every controlled rotational DOF.
std::uint16_t required_motion_mask(std::uint32_t dof_mask);

}  // namespace rov::fw
