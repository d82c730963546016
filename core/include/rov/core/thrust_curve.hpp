// Static thrust curve of an ESC-driven propeller thruster (Blue Robotics T200 by default):
// thrust [N] <-> normalized ESC command u in [-1, 1] (PWM = 1500 + 400 u us; DroneCAN
// RawCommand = u * 8191).
//
// Model: a deadband |u| <= u_db gives no thrust; beyond it thrust grows with the square of
// the command's distance from the deadband edge (rpm roughly linear in the command beyond
// the deadband and thrust roughly quadratic in rpm, the structure of the [MG] T200 model in
// sim_host/vehicles/BLUEROV2_HEAVY.md 5.6 c), reaching the forward maximum at u = 1 and the
// reverse maximum at u = -1:
//   F(u) =  F_fwd ((u - u_db) / (1 - u_db))^2   for u >  u_db
//   F(u) = -F_rev ((-u - u_db) / (1 - u_db))^2  for u < -u_db
// Defaults (BLUEROV2_HEAVY.md 5.6 b, Blue Robotics bench data at 16 V as fitted by
// [T200-fit]): deadband 1472-1528 us (u_db = 28/400 = 0.07), F_fwd = 51.4 N, F_rev = 39.9 N.
#pragma once

#include <cmath>

namespace rov::core {

template <typename S>
struct ThrustCurve {
  S deadband = S(0.07);       ///< u_db, half-width of the deadband in normalized command
  S max_forward_n = S(51.4);  ///< F_fwd at u = +1 [N]
  S max_reverse_n = S(39.9);  ///< F_rev at u = -1 [N], as a positive magnitude

  [[nodiscard]] bool valid() const {
    return std::isfinite(deadband) && deadband >= S(0) && deadband < S(1) && std::isfinite(max_forward_n) &&
           max_forward_n > S(0) && std::isfinite(max_reverse_n) && max_reverse_n > S(0);
  }

  /// Thrust for a command; u is clamped to [-1, 1]. Non-finite u gives 0.
  [[nodiscard]] S thrust(S u) const {
    if (!std::isfinite(u)) return S(0);
    if (u > S(1)) u = S(1);
    if (u < S(-1)) u = S(-1);
    const S span = S(1) - deadband;
    if (u > deadband) {
      const S x = (u - deadband) / span;
      return max_forward_n * x * x;
    }
    if (u < -deadband) {
      const S x = (-u - deadband) / span;
      return -max_reverse_n * x * x;
    }
    return S(0);
  }

  /// Command for a thrust [N], the inverse of thrust() on its range; thrust beyond the
  /// maxima saturates at +-1, zero (or non-finite) thrust gives 0, the smallest nonzero
  /// thrust jumps over the deadband.
  [[nodiscard]] S command(S thrust_n) const {
    if (!std::isfinite(thrust_n) || thrust_n == S(0)) return S(0);
    const S span = S(1) - deadband;
    if (thrust_n > S(0)) {
      const S x = thrust_n >= max_forward_n ? S(1) : std::sqrt(thrust_n / max_forward_n);
      return deadband + span * x;
    }
    const S x = -thrust_n >= max_reverse_n ? S(1) : std::sqrt(-thrust_n / max_reverse_n);
    return -(deadband + span * x);
  }
};

}  // namespace rov::core
