// Does each ESC follow its command? A check of esc.Status rpm against the rpm the thrust
// curve predicts for the command we sent, as pure logic (no I/O, no clock, no allocation):
// the loop feeds it each cycle's command and the latest telemetry.
//
// An ESC that keeps reporting but does not follow (stuck at a speed, stalled by a line in
// the propeller, a motor that lost its drive) is invisible to the silence check; this one
// marks it failed so the allocation is rebuilt without it, as for a silent ESC.
//
// Prediction: rpm is taken linear in the command beyond the deadband (the structure of the
// T200 model [MG] in sim_host/vehicles/BLUEROV2_HEAVY.md 5.6 c, and of our thrust curve,
// core/thrust_curve.hpp, whose thrust is quadratic in that distance):
//   x = (|u| - u_db) / (1 - u_db) clamped to [0, 1],   rpm_pred = sign(u) max_rpm x   (1)
// max_rpm default 3900 rpm ([MG]: |rpm| <= 3900). The ESC and the telemetry lag the command
// (thruster dynamics, BLUEROV2_HEAVY.md 5.7: mean delay ~0.03 s [VB]; esc.Status at 10-50 Hz;
// one loop period), so the measured rpm is accepted anywhere in the band spanned by the
// prediction (1) and the prediction passed through a first-order lag lag_s, widened by
//   tol = tolerance_rpm + tolerance_share * max(|rpm_pred|, |rpm_lagged|).           (2)
// Persistence: a score grows by dt while the rpm is outside the band and shrinks by dt while
// inside (floor 0, ceiling window_s); at window_s the ESC is judged not following. The judgement latches until
// reset() (the operator's `clear`), as a silent ESC's failed mark does.
//
// What it cannot see: a propeller that is lost or fouled while the motor turns at the
// commanded speed (rpm as predicted, thrust not); that needs a thrust or current model.
#pragma once

#include <array>
#include <cstddef>

#include "rov/core/thrust_curve.hpp"

namespace rov::fw {

struct EscFollowConfig {
  bool enabled = true;
  double max_rpm = 3900.0;            ///< rpm at |u| = 1 [rpm] ([MG], BLUEROV2_HEAVY.md 5.6 c)
  double tolerance_rpm = 500.0;       ///< absolute part of the band (2) [rpm]
  double tolerance_share = 0.25;      ///< relative part of the band (2), of the predicted |rpm|
  double lag_s = 0.2;                 ///< first-order lag of the lagged prediction [s]
  double window_s = 0.5;              ///< persistence before an ESC is judged not following [s]
  double max_telemetry_age_s = 0.25;  ///< older telemetry is not judged (silence is another check) [s]

  [[nodiscard]] bool valid() const;
};

class EscFollowMonitor {
 public:
  static constexpr std::size_t kMax = 8;

  /// Thruster j's curve gives its deadband; count <= kMax. False (and disabled) for a bad
  /// configuration.
  bool configure(const EscFollowConfig& c, const rov::core::ThrustCurve<double>* curves, std::size_t count);

  /// One cycle for thruster j: `u` the normalized command sent (thruster frame, the thrust
  /// curve's command of the setpoint), `rpm` the last reported rpm in the same frame (negated
  /// for a reversed thruster), `telemetry_age_s` its age, `dt_s` since the last update.
  /// True in the cycle the ESC is first judged not following.
  bool update(std::size_t j, double u, double rpm, double telemetry_age_s, double dt_s);

  [[nodiscard]] double predicted_rpm(double u, std::size_t j) const;
  [[nodiscard]] bool not_following(std::size_t j) const { return j < kMax && tripped_[j]; }
  [[nodiscard]] double score_s(std::size_t j) const { return j < kMax ? score_[j] : 0.0; }
  [[nodiscard]] double lagged_rpm(std::size_t j) const { return j < kMax ? lagged_[j] : 0.0; }
  /// Clears thruster j's judgement and its score (the prediction's lag state is kept).
  void reset(std::size_t j);
  [[nodiscard]] const EscFollowConfig& config() const { return c_; }

 private:
  EscFollowConfig c_{};
  std::size_t count_ = 0;
  std::array<double, kMax> deadband_{};
  std::array<double, kMax> lagged_{};
  std::array<double, kMax> score_{};
  std::array<bool, kMax> tripped_{};
};

}  // namespace rov::fw
