// Pilot modes as pure policy: pilot sticks + vehicle pose + operator parameters -> the
// controller's reference and the open-loop (feed-forward) wrench. No I/O, no clock: the app
// calls update() once per cycle with dt. ArduSub's semantics where they exist
// (hal/mavlink/README.md, "Modes", [MAN], [STAB], [ALT], [PH]):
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
//  ALT_HOLD (2)  attitude as in STABILIZE; heave is closed loop on depth: the vertical stick
//                is a climb-rate reference (pilot_speed_up_m_s / pilot_speed_dn_m_s at full
//                stick and gain 1, ArduSub's PILOT_SPEED_UP/DN, [ALT]) that the depth
//                reference integrates, never leading the measured depth by more than
//                kMaxDepthLeadM; released, the depth reference stops where the reference model
//                comes to rest (z_d + z_d'/omega_0, as for yaw), so the vehicle holds the depth
//                it reached without the bounce-back ArduSub users report
//                (hal/mavlink/README.md, "Field reports", ardupilot#9797). Forward/lateral
//                sticks: open loop as in STABILIZE. Needs a valid depth.
//  POSHOLD (16)  as ALT_HOLD, and surge/sway are closed loop on the earth-frame position:
//                forward/lateral sticks are a body-frame velocity reference (pilot_speed_m_s
//                at full stick and gain 1, [PH]) rotated by the measured heading into north/
//                east and integrated into the position reference (lead <= kMaxPositionLeadM);
//                released, the position reference stops where the reference model comes to
//                rest. Needs a valid horizontal position (and depth).
//  The rest: not offered.
//
// Rate sticks (yaw; climb in ALT_HOLD/POSHOLD; forward/lateral in POSHOLD): while a stick is
// deflected the reference handed to the controller is the integrated one plus 2 zeta/omega_0
// x rate, the ramp lag of the controller's reference model, so x_d itself moves at the
// commanded rate after 1/omega_0 (2.5 s at the depth's 0.4 rad/s) instead of never catching
// up with the stick (with that lag, a 3 s pull at 0.25 m/s moved x_d by 0.1 m).
//
// Losing a source (fallback()): POSHOLD without position -> ALT_HOLD, ALT_HOLD or POSHOLD
// without depth -> STABILIZE. A fallback never zeroes the thrusters: attitude stays closed loop.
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

/// What the navigation estimate offers this cycle.
struct NavAvailability {
  bool depth = false;     ///< a valid depth (z) estimate
  bool position = false;  ///< a valid horizontal position (x, y) estimate
  bool velocity = false;  ///< a valid horizontal velocity (a DVL fitted and fused): the position may restart
};

class PilotModes {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  static constexpr double kMaxYawLeadRad = 0.7853981633974483;  ///< 45 deg
  static constexpr double kMaxDepthLeadM = 1.0;                 ///< depth reference - measured depth, at most [m]
  static constexpr double kMaxPositionLeadM = 2.0;              ///< |horizontal reference - position|, at most [m]
  /// DOF bits (eta order) each closed-loop mode asks the controller to control.
  static constexpr std::uint32_t kAttitudeDofs = 0b111000U;
  static constexpr std::uint32_t kDepthDofs = kAttitudeDofs | 0b000100U;
  static constexpr std::uint32_t kPositionDofs = kDepthDofs | 0b000011U;

  struct Output {
    Vec6 r = Vec6::Zero();            ///< controller reference input r (eta order) [m, rad]
    Vec6 feedforward = Vec6::Zero();  ///< body-frame open-loop wrench [N, N m]
    bool closed_loop = false;         ///< false: open loop (controller does not step)
    std::uint32_t dofs = 0U;          ///< DOFs the mode wants closed loop (bit i = eta(i)); 0 in MANUAL
  };

  /// Whether the mode can be entered with what the vehicle has (a static reason if not).
  static OpReply can_enter(FlightMode m, const NavAvailability& nav = NavAvailability{});
  /// The mode to fall back to when `nav` no longer supports m (m itself while it does).
  static FlightMode fallback(FlightMode m, const NavAvailability& nav);

  /// Enters a mode (after can_enter) at the current pose eta (continuous heading) [m, rad]:
  /// the references start at the pose (level attitude), so the change is bumpless.
  void enter(FlightMode m, const Vec6& eta);
  /// Sets the heading reference directly [rad] (continuous; STABILIZE, ALT_HOLD, POSHOLD).
  void set_heading(double psi_rad) { r_(5) = psi_rad; }
  /// Sets the depth reference directly [m, positive down] (ALT_HOLD, POSHOLD).
  void set_depth(double z_m) { r_(2) = z_m; }
  /// Holds the pose eta: position, depth and heading references there [m, rad].
  void hold(const Vec6& eta);

  /// The controller's reference-model state, for the stop at stick release.
  struct ReferenceState {
    std::uint32_t valid = 0U;    ///< bit i: x_d(i), x_d'(i) are the controller's (DOF i controlled)
    Vec6 x_d = Vec6::Zero();     ///< [m, rad]
    Vec6 xdot_d = Vec6::Zero();  ///< [m/s, rad/s]
    Vec6 omega0 = Vec6::Ones();  ///< the reference models' omega_0 [rad/s]
    Vec6 zeta = Vec6::Ones();    ///< ... and their zeta [-]
  };

  /// One cycle. deliverable: per-DOF wrench the thrusters can produce (ThrusterAllocator::
  /// deliverable()) [N, N m]; eta: current pose, heading continuous; dt_s: this cycle's
  /// period (a non-finite or non-positive dt integrates nothing).
  Output update(const StickInput& in, const Vec6& eta, const Vec6& deliverable, const OperatorParams& p, double dt_s,
                const ReferenceState& ref_state);
  /// The same without the reference-model state (no stop at release).
  Output update(const StickInput& in, const Vec6& eta, const Vec6& deliverable, const OperatorParams& p, double dt_s);

  [[nodiscard]] FlightMode mode() const { return mode_; }
  [[nodiscard]] const Vec6& reference() const { return r_; }

 private:
  /// One DOF driven by a rate stick: integrates rate into r_(i) (lead-limited against eta(i))
  /// and at release puts r_(i) where the reference model comes to rest. Returns the rate lead
  /// to add to the output while the stick is deflected (0 otherwise).
  double rate_stick(int i, double rate, bool deflected, const Vec6& eta, double lead, double dt_s,
                    const ReferenceState& rs);

  FlightMode mode_ = FlightMode::kStabilize;
  Vec6 r_ = Vec6::Zero();
  std::uint32_t stick_ = 0U;  ///< bit i: DOF i's rate stick was deflected in the last update
};

}  // namespace rov::fw
