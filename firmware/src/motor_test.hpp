// Motor test: spin one thruster at a time on deck, for commissioning (which way each thruster
// pushes). QGroundControl's Motor Test screen (MAV_CMD_DO_MOTOR_TEST) and the command socket's
// `motor-test N THROTTLE SECONDS` both end up here.
//
// A pure state machine (no clock, no I/O, no heap): the caller passes the time and the arm state.
// - start(): refused (a static reason, <= 50 characters) while armed, for a motor outside
//   1..thruster count, a non-finite throttle or time, |throttle| > max_pct, seconds <= 0 or
//   > max_s (max_pct capped at 100, max_s at kHardMaxSeconds). A refused start also ends a running test; an accepted
//   one replaces it (one motor at a time).
// - Motor N is the vehicle file's N-th [[thruster]] (T1..T8 in the shipped BlueROV2 Heavy files).
// - While active, setpoints() gives motor N the thrust curve.thrust(u) with u = throttle_pct / 100,
//   i.e. the thrust whose ESC command the thruster bus computes back as u (times -1 for a
//   `reversed` thruster), and zero to every other thruster. So a positive throttle pushes along
//   the thruster's `direction` when the vehicle file's sign is right. |u| inside the curve's
//   deadband gives zero.
// - The test ends at its deadline (start + seconds), on stop(), and as soon as the vehicle is
//   armed (setpoints()/update() see armed).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/core/thrust_curve.hpp"
#include "rov/hal/hal.hpp"

namespace rov::fw {

/// Why the last test ended.
enum class MotorTestEnd : std::uint8_t { kNone, kTimeout, kStopped, kArmed, kReplaced, kRefused };
const char* to_string(MotorTestEnd e);

class MotorTest {
 public:
  static constexpr std::size_t kMaxThrusters = rov::hal::kMaxThrusters;
  /// max_s above this is taken as this [s].
  static constexpr double kHardMaxSeconds = 3600.0;

  /// The thrusters' curves in vehicle-file order (count <= kMaxThrusters; extra ones are ignored).
  /// Ends a running test.
  void configure(const rov::core::ThrustCurve<double>* curves, std::size_t count);

  /// Starts motor `motor` (1..thruster count) at throttle_pct percent of the ESC command range
  /// for `seconds`, from now_ns [ns]. max_pct (MOT_TEST_MAX_PCT, capped at 100) and max_s
  /// (MOT_TEST_MAX_S) bound the request. nullptr when accepted, else why not (static text,
  /// <= 50 characters, e.g. "vehicle is armed").
  /// Needs configure() first: without thrusters every motor is "no such motor".
  const char* start(int motor, double throttle_pct, double seconds, std::int64_t now_ns, bool armed, double max_pct,
                    double max_s);
  /// Ends the running test (no effect when none).
  void stop();
  /// Ends the test when its deadline has come or the vehicle is armed. True while it runs.
  bool update(std::int64_t now_ns, bool armed);
  /// update(), then the setpoints of every configured thruster (out.count = thruster count): the
  /// test thrust on the tested one, 0 on the others (all 0 when no test runs). True while a test runs.
  bool setpoints(std::int64_t now_ns, bool armed, rov::hal::ThrusterSetpoints& out);
  /// The same for a caller that ends the test itself on arming (stop()).
  bool setpoints(std::int64_t now_ns, rov::hal::ThrusterSetpoints& out) { return setpoints(now_ns, false, out); }

  /// A test was started and has not ended (update()/setpoints() end it at the deadline).
  [[nodiscard]] bool active() const { return active_; }
  /// A test runs at now_ns: started, not ended, deadline not reached.
  [[nodiscard]] bool active(std::int64_t now_ns) const { return active_ && now_ns < deadline_ns_; }
  [[nodiscard]] int motor() const { return active_ ? motor_ : 0; }  ///< 1-based, 0 when none
  [[nodiscard]] double throttle_pct() const { return active_ ? throttle_pct_ : 0.0; }
  [[nodiscard]] double thrust_n() const { return active_ ? thrust_n_ : 0.0; }  ///< of the tested motor
  [[nodiscard]] std::int64_t deadline_ns() const { return deadline_ns_; }
  [[nodiscard]] MotorTestEnd last_end() const { return last_end_; }
  [[nodiscard]] std::size_t thruster_count() const { return count_; }

 private:
  void end(MotorTestEnd why);

  std::array<rov::core::ThrustCurve<double>, kMaxThrusters> curves_{};
  std::size_t count_ = 0;
  bool active_ = false;
  int motor_ = 0;
  double throttle_pct_ = 0.0;
  double thrust_n_ = 0.0;
  std::int64_t deadline_ns_ = 0;
  MotorTestEnd last_end_ = MotorTestEnd::kNone;
};

}  // namespace rov::fw
