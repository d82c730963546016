// The firmware's application: one control cycle of the vehicle per call, the operator
// commands, and the failsafes, over the HAL interfaces only (so tests drive it with fakes
// and a fake clock, and the target links the SocketCAN and serial backends).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "commands.hpp"
#include "esc_follow_monitor.hpp"
#include "estimate_store.hpp"
#include "firmware_config.hpp"
#include "link_failsafe.hpp"
#include "motor_test.hpp"
#include "nav_source.hpp"
#include "operator_port.hpp"
#include "pilot_modes.hpp"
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

class FirmwareApp final : public OperatorPort {
 public:
  using Controller = rov::config::SixDofController;
  using Io = rov::hal::SixDofIo<Controller, 8>;
  using Cycle = rov::hal::ControlCycle<Controller, Io>;

  /// escs, bus and log may be null (no telemetry / no bus state / no log).
  FirmwareApp(const FirmwareConfig& cfg, rov::hal::MotionSensor& sensor, rov::hal::ThrusterOutput& output,
              const rov::hal::EscMonitor* escs, const BusHealth* bus, TelemetryLog* log);

  /// Builds allocation and controller. Empty string or a one-line error.
  std::string init(std::int64_t now_ns);

  /// The navigation source in front of the controller (the same object as `sensor`), when a
  /// depth sensor or a DVL is fitted: each cycle starts with its update() and the pilot modes
  /// fall back on what it no longer offers. Null: attitude only.
  void set_nav(NavMotionSource* nav) { nav_ = nav; }
  /// What the navigation estimate offered in the last cycle.
  [[nodiscard]] NavAvailability nav_availability() const { return nav_avail_; }

  /// One cycle at `now_ns`; dt_s since the previous one; overran: the previous cycle took
  /// more than 120 % of the period; wake_latency_ns for the log.
  void cycle(std::int64_t now_ns, double dt_s, bool overran, std::int64_t wake_latency_ns);

  /// Executes an operator command; writes the one-line reply.
  void command(const Command& c, std::int64_t now_ns, char* reply, std::size_t n);

  // OperatorPort (operator_port.hpp): the MAVLink link and the maintenance socket.
  void gcs_heartbeat(std::int64_t now_ns) override { link_fs_.on_heartbeat(now_ns); }
  void manual_control(const PilotSticks& s, std::int64_t now_ns) override;
  OpReply arm(bool arm, bool force, bool from_link, std::int64_t now_ns) override;
  OpReply set_mode(std::uint32_t custom_mode, bool from_link, std::int64_t now_ns) override;
  OpReply motor_test(int motor, double throttle_pct, double seconds, std::int64_t now_ns) override;
  [[nodiscard]] const VehicleState& state() const override { return state_; }
  bool pop_status_text(StatusText& out) override;
  OperatorParams& params() override { return params_; }

  /// Queues a STATUSTEXT (printf-style). The oldest is dropped when the queue is full
  /// (counted). A text longer than 50 characters is cut and counted as truncated: every text
  /// the firmware says is worded to fit (test_pilot.cpp: StatusTexts.*).
  void say(Severity sev, const char* fmt, ...) __attribute__((format(printf, 3, 4)));
  [[nodiscard]] std::uint64_t status_texts_dropped() const { return texts_dropped_; }
  /// STATUSTEXTs that did not fit in 50 characters (or failed to format) and were cut.
  [[nodiscard]] std::uint64_t status_texts_truncated() const { return texts_truncated_; }
  [[nodiscard]] FlightMode mode() const { return modes_.mode(); }
  [[nodiscard]] const LinkFailsafe& link_failsafe() const { return link_fs_; }
  [[nodiscard]] const PilotModes& pilot_modes() const { return modes_; }
  /// Per-DOF wrench the working thrusters deliver (ThrusterAllocator::deliverable()).
  [[nodiscard]] const PilotModes::Vec6& deliverable() const { return deliverable_; }
  /// Work time of the loop as a share of the period [%], for SYS_STATUS.load (set by the loop's owner).
  void set_loop_load_pct(double pct) { state_.loop_load_pct = pct; }

  /// Sends zero thrust (shutdown, or before leaving the loop).
  rov::hal::Status send_zero();

  // Learned parameters (estimate_store.hpp). The owner of the loop loads the state file after
  // init() (estimate_hash(), controller_config()), then hands over the store: the app posts
  // the estimates at each disarm, every save_interval_s while armed, at reset-estimates and
  // when save_estimates() is called (shutdown). Posting never blocks the cycle.
  void set_estimate_store(EstimateStore* store, double save_interval_s) {
    store_ = store;
    save_interval_ns_ = static_cast<std::int64_t>(save_interval_s * 1e9);
  }
  [[nodiscard]] std::uint64_t estimate_hash() const;
  [[nodiscard]] const Controller::Config& controller_config() const { return ctrl_.config(); }
  /// Starts from learned estimates (loaded from the state file). False: refused by the controller.
  bool set_estimates(const EstimateVec& theta);
  /// Posts the current estimates to the store in the next cycle (retried while the writer is busy).
  void save_estimates();
  /// The controller's estimates now.
  [[nodiscard]] EstimateVec estimates() const;
  /// The estimates back to theta0 (disarmed only), and saved.
  OpReply reset_estimates();
  [[nodiscard]] std::uint64_t estimate_saves_posted() const { return saves_posted_; }

  [[nodiscard]] const Supervisor& supervisor() const { return sup_; }
  [[nodiscard]] const Controller& controller() const { return ctrl_; }
  [[nodiscard]] const rov::hal::CycleReport& last_report() const { return last_; }
  [[nodiscard]] const Cycle& control_cycle() const { return cycle_; }
  [[nodiscard]] const Io& io() const { return io_; }
  [[nodiscard]] const rov::config::SixDofAllocator& allocator() const { return alloc_; }
  [[nodiscard]] const Controller::Reference& reference() const { return ref_; }
  /// Extra status text (loop statistics) appended by the owner of the loop.
  void set_status_extra(const char* s) { extra_ = s; }

 private:
  SupervisorInputs inputs(std::int64_t now_ns) const;
  void rebuild_allocation();
  [[nodiscard]] bool armed() const { return sup_.state() == ArmState::kArmed; }
  /// The pose of the last sample, heading continuous [m, rad].
  [[nodiscard]] PilotModes::Vec6 pose() const;
  void announce_alarms(std::int64_t now_ns);
  void fill_state(std::int64_t now_ns);
  void log_cycle(std::int64_t now_ns, std::int64_t wake_latency_ns);

  const FirmwareConfig& cfg_;
  rov::hal::MotionSensor& sensor_;
  NavMotionSource* nav_ = nullptr;
  NavAvailability nav_avail_{};
  std::uint64_t nav_fallbacks_ = 0;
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
  OperatorParams params_;
  PilotModes modes_;
  LinkFailsafe link_fs_;
  ButtonDecoder buttons_;
  PilotSticks sticks_{};
  MotorTest motor_test_;
  EscFollowMonitor esc_follow_;
  std::int64_t follow_last_ns_ = 0;  ///< the follow monitor's last update (0: none yet)
  void judge_escs(std::int64_t now_ns);
  PilotModes::Vec6 deliverable_ = PilotModes::Vec6::Zero();
  std::array<rov::core::ThrustCurve<double>, 8> curves_{};
  VehicleState state_{};
  std::int64_t start_ns_ = 0;
  std::uint32_t announced_ = 0;                 ///< alarm bits announced and still active
  std::array<std::int64_t, 8> announced_ns_{};  ///< when each alarm bit was last announced
  std::array<StatusText, 16> texts_{};
  std::size_t text_head_ = 0, text_count_ = 0;
  std::uint64_t texts_dropped_ = 0;
  std::uint64_t texts_truncated_ = 0;
  rov::hal::CycleReport last_{};
  bool last_stale_ = true;
  bool last_nonfinite_ = false;
  const char* extra_ = "";
  EstimateStore* store_ = nullptr;
  std::int64_t save_interval_ns_ = 0;
  std::int64_t last_save_ns_ = 0;
  bool save_pending_ = false;
  bool was_armed_ = false;
  std::uint64_t saves_posted_ = 0;
  void service_estimate_store(std::int64_t now_ns);
};

/// The valid_mask bits the controller needs from the MRU: attitude always (J(eta)), and the
/// rate of every controlled rotational DOF.
std::uint16_t required_motion_mask(std::uint32_t dof_mask);

/// SERVO_OUTPUT_RAW's value for one thruster [us]: the ESC command the thruster bus sends for
/// `thrust_n` [N] on the thruster's curve (negated for a `reversed` thruster), as its
/// PWM-equivalent 1500 + 400 u, rounded and clamped to 1100..1900.
std::uint16_t esc_pwm_us(const rov::core::ThrustCurve<double>& curve, bool reversed, double thrust_n);

}  // namespace rov::fw
