#include "pilot_modes.hpp"

#include <algorithm>
#include <cmath>

namespace rov::fw {

namespace {

double clamp1(double v) { return std::clamp(v, -1.0, 1.0); }

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

StickInput normalize_sticks(const PilotSticks& s) {
  StickInput in;
  in.surge = clamp1(static_cast<double>(s.x) / 1000.0);
  in.sway = clamp1(static_cast<double>(s.y) / 1000.0);
  in.heave_up = clamp1((static_cast<double>(s.z) - 500.0) / 500.0);
  in.yaw = clamp1(static_cast<double>(s.r) / 1000.0);
  return in;
}

ButtonEvents ButtonDecoder::update(std::uint32_t buttons) {
  const std::uint32_t pressed = buttons & ~last_;
  last_ = buttons;
  const bool shift = ((buttons >> kShift) & 1U) != 0U;
  auto edge = [&](unsigned b) { return ((pressed >> b) & 1U) != 0U; };
  ButtonEvents e;
  e.manual = edge(1);
  e.depth_hold = edge(2);
  e.stabilize = edge(3);
  e.disarm = edge(4);
  e.arm = edge(6);
  // With shift held, 11/12 are ArduSub's pitch trims: not implemented, so nothing.
  e.gain_up = edge(11) && !shift;
  e.gain_down = edge(12) && !shift;
  return e;
}

double step_gain(const OperatorParams& p, bool up) {
  const int steps = std::max(p.pilot_gain_steps, 1);
  const double step = (p.pilot_gain_max - p.pilot_gain_min) / static_cast<double>(steps);
  const double g = p.pilot_gain + (up ? step : -step);
  return std::clamp(g, p.pilot_gain_min, p.pilot_gain_max);
}

OpReply PilotModes::can_enter(FlightMode m, const NavAvailability& nav) {
  switch (m) {
    case FlightMode::kManual:
    case FlightMode::kStabilize:
      return {};
    case FlightMode::kAltHold:
      if (nav.depth) return {};
      return {OpResult::kDenied, "ALT_HOLD needs a valid depth"};
    case FlightMode::kPosHold:
      if (nav.depth && nav.position) return {};
      return {OpResult::kDenied, nav.depth ? "POSHOLD needs a valid position" : "POSHOLD needs a valid depth"};
    case FlightMode::kSurftrak:
      return {OpResult::kDenied, "SURFTRAK needs a rangefinder"};
    case FlightMode::kAuto:
    case FlightMode::kGuided:
    case FlightMode::kCircle:
    case FlightMode::kSurface:
    case FlightMode::kAcro:
    case FlightMode::kMotorDetect:
      // Short: the app says "<MODE> refused: <why>" and MOTOR_DETECT leaves 28 characters.
      return {OpResult::kUnsupported, "mode not supported"};
  }
  return {OpResult::kUnsupported, "unknown mode"};
}

FlightMode PilotModes::fallback(FlightMode m, const NavAvailability& nav) {
  if (m == FlightMode::kPosHold && !nav.position) m = FlightMode::kAltHold;
  if ((m == FlightMode::kAltHold || m == FlightMode::kPosHold) && !nav.depth) m = FlightMode::kStabilize;
  return m;
}

PilotModes::Output PilotModes::update(const StickInput& in, const Vec6& eta, const Vec6& deliverable,
                                      const OperatorParams& p, double dt_s) {
  return update(in, eta, deliverable, p, dt_s, ReferenceState{});
}

void PilotModes::enter(FlightMode m, const Vec6& eta) {
  mode_ = m;
  stick_ = 0U;
  r_ = eta;
  r_(3) = 0.0;  // level
  r_(4) = 0.0;
}

void PilotModes::hold(const Vec6& eta) {
  r_(0) = eta(0);
  r_(1) = eta(1);
  r_(2) = eta(2);
  r_(5) = eta(5);
  stick_ = 0U;
}

double PilotModes::rate_stick(int i, double rate, bool deflected, const Vec6& eta, double lead, double dt_s,
                              const ReferenceState& rs) {
  const std::uint32_t bit = 1U << static_cast<unsigned>(i);
  if (!deflected && (stick_ & bit) != 0U && (rs.valid & bit) != 0U && rs.omega0(i) > 0.0) {
    // Released: where the critically damped reference model comes to rest from (x_d, x_d')
    // without overshoot, x_d + x_d'/omega_0 (test_pilot.cpp: TheReleaseStopDoesNotOvershoot).
    const double stop = rs.x_d(i) + rs.xdot_d(i) / rs.omega0(i);
    if (std::isfinite(stop)) r_(i) = stop;
  }
  stick_ = deflected ? (stick_ | bit) : (stick_ & ~bit);
  if (!(std::isfinite(dt_s) && dt_s > 0.0) || !deflected || !std::isfinite(eta(i)) || !std::isfinite(rate)) return 0.0;
  // A critically damped reference model follows a ramp of slope `rate` 2 zeta / omega_0 x rate
  // behind it (the steady state of x_d'' = omega_0^2 (r - x_d) - 2 zeta omega_0 x_d'): with the
  // translational omega_0 of 0.3-0.4 rad/s that is 5 s of lag, and x_d reaches only a third of
  // the commanded rate in a 3 s stick pull. Putting the output that far ahead of the integrated
  // reference makes x_d follow the ramp itself: x_d' = rate (1 - e^{-w t} (1 - w t)), the
  // commanded rate at t = 1/omega_0 (peak 1.14 x at 2/omega_0). The integrator and its lead
  // limit are unchanged; the release stop above uses the model's own state.
  const bool model = (rs.valid & bit) != 0U && rs.omega0(i) > 0.0 && std::isfinite(rs.zeta(i)) && rs.zeta(i) > 0.0;
  const double rate_lead = model ? 2.0 * rs.zeta(i) / rs.omega0(i) * rate : 0.0;
  const double next = r_(i) + rate * dt_s;
  // The stick may not push the reference further than `lead` ahead of the vehicle; a
  // reference already further (set directly) is not pulled back.
  if (rate > 0.0) {
    r_(i) = std::max(r_(i), std::min(next, eta(i) + lead));
  } else {
    r_(i) = std::min(r_(i), std::max(next, eta(i) - lead));
  }
  return rate_lead;
}

PilotModes::Output PilotModes::update(const StickInput& in, const Vec6& eta, const Vec6& deliverable,
                                      const OperatorParams& p, double dt_s, const ReferenceState& rs) {
  Output out;
  Vec6 rate_lead = Vec6::Zero();
  const double gain = std::clamp(p.pilot_gain, 0.0, 1.0);
  const double scale = gain * std::clamp(p.pilot_wrench_fraction, 0.0, 1.0);
  out.feedforward(0) = in.surge * scale * deliverable(0);
  out.feedforward(1) = in.sway * scale * deliverable(1);
  out.feedforward(2) = -in.heave_up * scale * deliverable(2);
  if (mode_ == FlightMode::kManual) {
    out.feedforward(5) = in.yaw * scale * deliverable(5);
    out.closed_loop = false;
    r_ = eta;
    r_(3) = 0.0;
    r_(4) = 0.0;
    out.r = r_;
    return out;
  }
  const bool depth_mode = mode_ == FlightMode::kAltHold || mode_ == FlightMode::kPosHold;
  const bool position_mode = mode_ == FlightMode::kPosHold;
  // DOFs this mode does not control follow the vehicle (a reference there would only matter
  // if they were controlled, and this keeps a later mode change bumpless).
  if (!position_mode) {
    r_(0) = eta(0);
    r_(1) = eta(1);
  }
  if (!depth_mode) r_(2) = eta(2);
  r_(3) = 0.0;
  r_(4) = 0.0;
  rate_lead(5) =
      rate_stick(5, in.yaw * gain * p.max_yaw_rate_deg_s * kDegToRad, in.yaw != 0.0, eta, kMaxYawLeadRad, dt_s, rs);
  out.dofs = kAttitudeDofs;
  if (depth_mode) {
    // Climb rate: stick up = ascend = -z. PILOT_SPEED_DN 0 means "as PILOT_SPEED_UP" ([ALT]).
    const double up = std::max(p.pilot_speed_up_m_s, 0.0);
    const double dn = p.pilot_speed_dn_m_s > 0.0 ? p.pilot_speed_dn_m_s : up;
    const double z_rate = -in.heave_up * gain * (in.heave_up > 0.0 ? up : dn);
    rate_lead(2) = rate_stick(2, z_rate, in.heave_up != 0.0, eta, kMaxDepthLeadM, dt_s, rs);
    out.feedforward(2) = 0.0;
    out.dofs = kDepthDofs;
  }
  if (position_mode) {
    // Body-frame velocity request rotated by the measured heading into north/east ([PH]).
    const double v = std::max(p.pilot_speed_m_s, 0.0) * gain;
    const double u_b = in.surge * v, v_b = in.sway * v;
    const double c = std::cos(eta(5)), sn = std::sin(eta(5));
    const bool moving = in.surge != 0.0 || in.sway != 0.0;
    rate_lead(0) = rate_stick(0, c * u_b - sn * v_b, moving, eta, kMaxPositionLeadM, dt_s, rs);
    rate_lead(1) = rate_stick(1, sn * u_b + c * v_b, moving, eta, kMaxPositionLeadM, dt_s, rs);
    out.feedforward(0) = 0.0;
    out.feedforward(1) = 0.0;
    out.dofs = kPositionDofs;
  }
  out.r = r_ + rate_lead;
  out.closed_loop = true;
  return out;
}

}  // namespace rov::fw
