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

OpReply PilotModes::can_enter(FlightMode m) {
  switch (m) {
    case FlightMode::kManual:
    case FlightMode::kStabilize:
      return {};
    case FlightMode::kAltHold:
      return {OpResult::kDenied, "ALT_HOLD needs a depth sensor"};
    case FlightMode::kPosHold:
      return {OpResult::kDenied, "POSHOLD needs a position source"};
    case FlightMode::kSurftrak:
      return {OpResult::kDenied, "SURFTRAK needs a rangefinder"};
    case FlightMode::kAuto:
    case FlightMode::kGuided:
    case FlightMode::kCircle:
      return {OpResult::kDenied, "mode needs a position source"};
    case FlightMode::kSurface:
      return {OpResult::kDenied, "SURFACE needs a depth sensor"};
    case FlightMode::kAcro:
    case FlightMode::kMotorDetect:
      return {OpResult::kUnsupported, "mode not supported by this firmware"};
  }
  return {OpResult::kUnsupported, "unknown mode"};
}

PilotModes::Output PilotModes::update(const StickInput& in, const Vec6& eta, const Vec6& deliverable,
                                      const OperatorParams& p, double dt_s) {
  return update(in, eta, deliverable, p, dt_s, YawReferenceState{});
}

void PilotModes::enter(FlightMode m, const Vec6& eta) {
  mode_ = m;
  yaw_stick_ = false;
  r_ = eta;
  r_(3) = 0.0;  // level
  r_(4) = 0.0;
}

PilotModes::Output PilotModes::update(const StickInput& in, const Vec6& eta, const Vec6& deliverable,
                                      const OperatorParams& p, double dt_s, const YawReferenceState& yaw_ref) {
  Output out;
  const double scale = std::clamp(p.pilot_gain, 0.0, 1.0) * std::clamp(p.pilot_wrench_fraction, 0.0, 1.0);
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
  // STABILIZE: the translational DOFs follow the vehicle (they are not controlled by the
  // attitude controller; a reference there would only matter if they were).
  r_(0) = eta(0);
  r_(1) = eta(1);
  r_(2) = eta(2);
  r_(3) = 0.0;
  r_(4) = 0.0;
  const bool stick = in.yaw != 0.0;
  if (!stick && yaw_stick_ && yaw_ref.valid && yaw_ref.omega0_rad_s > 0.0) {
    const double stop = yaw_ref.psi_d_rad + yaw_ref.psi_dot_d_rad_s / yaw_ref.omega0_rad_s;
    if (std::isfinite(stop)) r_(5) = stop;
  }
  yaw_stick_ = stick;
  if (std::isfinite(dt_s) && dt_s > 0.0 && stick && std::isfinite(eta(5))) {
    const double rate = in.yaw * std::clamp(p.pilot_gain, 0.0, 1.0) * p.max_yaw_rate_deg_s * kDegToRad;
    const double next = r_(5) + rate * dt_s;
    // The stick may not push the reference further than kMaxYawLeadRad ahead of the
    // vehicle; a reference already further (set by `heading`) is not pulled back.
    if (rate > 0.0) {
      r_(5) = std::max(r_(5), std::min(next, eta(5) + kMaxYawLeadRad));
    } else {
      r_(5) = std::min(r_(5), std::max(next, eta(5) - kMaxYawLeadRad));
    }
  }
  out.r = r_;
  out.closed_loop = true;
  return out;
}

}  // namespace rov::fw
