// Pilot modes as pure policy: pilot sticks + vehicle pose + operator parameters -> the
// controller's reference and the open-loop (feed-forward) wrench. No I/O, no clock: the app
// calls update() once per cycle with dt. ArduSub's semantics where they exist
// (shared/operator-and-navigation.md A1, [MAN], [STAB]):
//
//  MANUAL (19)   sticks -> body-frame wrench, open loop; the adaptive controller does not
//                step (estimates frozen). Full stick at gain 1 = pilot_wrench_fraction of
//                what the thrusters deliver along that DOF alone (ThrusterAllocator::
//                deliverable()); allocation and desaturation still keep every thruster in
//                its limits.
//  STABILIZE (0) roll and pitch references level (0), yaw stick -> yaw-rate reference
//                (max_yaw_rate_deg_s at full stick and gain 1): the heading reference
//                integrates it and stays where it is when the stick is released; it never
//                leads the measured heading by more than kMaxYawLeadRad (a vehicle held
//                against a wall does not wind up a turn it cannot make). When the stick is
//                released the reference is put where the controller's reference model
//                (psi_d, psi_d', omega_0) comes to rest without overshoot, psi_d +
//                psi_d'/omega_0, instead of leaving it where the integration had run ahead
//                (about 2 psi_d'/omega_0 ahead of psi_d): the turn stops as soon as it can.
//                Forward, lateral
//                and vertical sticks -> open-loop force as in MANUAL, added to the
//                controller's command before allocation (and seen by RMA). The heading
//                reference may also be set directly (`heading DEG` on the command socket).
//  ALT_HOLD, POSHOLD and the rest: not offered (no depth or position source yet).
//
// Stick mapping (QGroundControl's MANUAL_CONTROL, [DG]): x forward +, y right +, r yaw
// right +, each /1000; z 0..1000 with 500 neutral, up = ascend. Body frame x fwd, y stbd,
// z down: surge = x, sway = y, heave = -(z - 500) / 500, yaw moment = r.
// Mode changes are bumpless: the heading reference restarts at the measured heading, the
// controller's reference model restarts from the next measurement (the app calls
// restart_reference()), estimates are kept.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "operator_port.hpp"

namespace rov::fw {

/// Normalized sticks in [-1, 1] (heave_up: + = ascend).
struct StickInput {
  double surge = 0.0, sway = 0.0, heave_up = 0.0, yaw = 0.0;
};

/// MANUAL_CONTROL -> [-1, 1] each, clamped (out-of-range values saturate, never wrap).
StickInput normalize_sticks(const PilotSticks& s);

/// ArduSub's default joystick buttons ([JOY] default_js_buttons), press edges only.
struct ButtonEvents {
  bool manual = false;      ///< button 1
  bool depth_hold = false;  ///< button 2
  bool stabilize = false;   ///< button 3
  bool disarm = false;      ///< button 4
  bool arm = false;         ///< button 6
  bool gain_up = false;     ///< button 11 (without shift)
  bool gain_down = false;   ///< button 12 (without shift)
  [[nodiscard]] bool any() const { return manual || depth_hold || stabilize || disarm || arm || gain_up || gain_down; }
};

class ButtonDecoder {
 public:
  static constexpr unsigned kShift = 5;  ///< ArduSub's default shift button
  /// Events for the buttons pressed since the last call (bit set now, clear before).
  ButtonEvents update(std::uint32_t buttons);
  void reset() { last_ = 0; }

 private:
  std::uint32_t last_ = 0;
};

/// The next pilot gain after a gain button: +-(max - min) / steps, clamped to [min, max].
double step_gain(const OperatorParams& p, bool up);

class PilotModes {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  static constexpr double kMaxYawLeadRad = 0.7853981633974483;  ///< 45 deg

  struct Output {
    Vec6 r = Vec6::Zero();            ///< controller reference input r (eta order) [m, rad]
    Vec6 feedforward = Vec6::Zero();  ///< body-frame open-loop wrench [N, N m]
    bool closed_loop = false;         ///< false: open loop (controller does not step)
  };

  /// Whether the mode can be entered with what the vehicle has (a static reason if not).
  static OpReply can_enter(FlightMode m);

  /// Enters a mode (after can_enter) at the current pose eta (continuous heading) [m, rad].
  void enter(FlightMode m, const Vec6& eta);
  /// Sets the heading reference directly [rad] (continuous; STABILIZE).
  void set_heading(double psi_rad) { r_(5) = psi_rad; }

  /// The controller's yaw reference-model state, for the stop at stick release.
  struct YawReferenceState {
    bool valid = false;
    double psi_d_rad = 0.0;        ///< x_d(5) [rad]
    double psi_dot_d_rad_s = 0.0;  ///< x_d'(5) [rad/s]
    double omega0_rad_s = 1.0;     ///< the yaw reference model's omega_0 [rad/s]
  };

  /// One cycle. deliverable: per-DOF wrench the thrusters can produce (ThrusterAllocator::
  /// deliverable()) [N, N m]; eta: current pose, heading continuous; dt_s: this cycle's
  /// period (a non-finite or non-positive dt integrates nothing).
  Output update(const StickInput& in, const Vec6& eta, const Vec6& deliverable, const OperatorParams& p, double dt_s,
                const YawReferenceState& yaw_ref);
  /// The same without the reference-model state (no stop at release).
  Output update(const StickInput& in, const Vec6& eta, const Vec6& deliverable, const OperatorParams& p, double dt_s);

  [[nodiscard]] FlightMode mode() const { return mode_; }
  [[nodiscard]] const Vec6& reference() const { return r_; }

 private:
  FlightMode mode_ = FlightMode::kStabilize;
  Vec6 r_ = Vec6::Zero();
  bool yaw_stick_ = false;  ///< the yaw stick was deflected in the last update
};

}  // namespace rov::fw
