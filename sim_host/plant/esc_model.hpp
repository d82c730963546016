// The simulated ESC's telemetry model, shared by `rov_sim hil` (esc.Status on the bus,
// sim_host/hil/esc_bus.hpp) and `rov_sim scenario` ([sensors.esc]): illustrative, not a
// motor model. rpm linear in the distance from the deadband, as thrust is quadratic in it
// (core/thrust_curve.hpp; the structure of [MG], sim_host/vehicles/BLUEROV2_HEAVY.md 5.6 c):
//   rpm = sign(F) kEscModelMaxRpm sqrt(|F| / F_max)   [rpm]
// with F the thruster's actual thrust and F_max the curve's maximum in that direction.
#pragma once

#include <cmath>

#include "rov/core/thrust_curve.hpp"

namespace rov::sim {

/// rpm at full thrust of the simulated ESC [rpm] (below [MG]'s 3900 rpm ceiling).
inline constexpr double kEscModelMaxRpm = 3800.0;

/// |F| / F_max clamped to [0, 1] for actual thrust thrust_n [N].
inline double esc_model_load(double thrust_n, const rov::core::ThrustCurve<double>& curve) {
  const double fmax = thrust_n >= 0.0 ? curve.max_forward_n : curve.max_reverse_n;
  return fmax > 0.0 && std::isfinite(thrust_n) ? std::fmin(std::fabs(thrust_n) / fmax, 1.0) : 0.0;
}

/// The rpm the simulated ESC reports for actual thrust thrust_n [N].
inline double esc_model_rpm(double thrust_n, const rov::core::ThrustCurve<double>& curve) {
  return (thrust_n < 0.0 ? -1.0 : 1.0) * kEscModelMaxRpm * std::sqrt(esc_model_load(thrust_n, curve));
}

}  // namespace rov::sim
