// Yaw rate from heading alone, for EM3000-only streams (PROTOCOL.md, "Yaw rate": the
// EM Attitude 3000 telegram carries no rates, so with it alone the yaw rate has to come from
// a filtered derivative of the heading).
//
// Method: unwrap the heading (each step taken as the shortest way round, |step| <= pi),
// take the finite difference over dt from the stamps, and pass it through a first-order
// low-pass y += (1 - exp(-dt/T)) * (x - y), exact for a piecewise-constant input, so a
// constant rate passes unchanged whatever the sample spacing. The first difference after
// a (re)start seeds the filter directly (no start-up transient from zero).
//
// Guards: dt < 0 (stamps went backwards), dt > max_gap_s, and a step implying a rate above
// max_rate_rad_s (a heading jump) restart the estimator from the new sample. dt == 0 (two
// telegrams delivered by one read share a stamp) ignores the new sample and keeps the
// state, so the next difference spans both intervals. Non-finite input is ignored.
//
// Caveat: the derivative of heading is the Euler-angle rate psi_dot, which equals the body
// rate r only at zero roll and pitch.
#pragma once

#include <cstdint>

#include "rov/mru/types.hpp"

namespace rov::mru {

struct YawRateEstimatorConfig {
  double time_constant_s = 0.1;                ///< T [s] of the low-pass; 0 = unfiltered
  double max_gap_s = 0.5;                      ///< a larger dt restarts the estimator [s]
  double max_rate_rad_s = 1000.0 * kDegToRad;  ///< a faster step restarts it [rad/s]
};

/// Why a configuration was rejected. kOk means it was accepted.
enum class YawRateConfigError : std::uint8_t {
  kOk = 0,
  kNonFinite,             ///< a field is NaN or infinite
  kTimeConstantNegative,  ///< time_constant_s < 0
  kMaxGapNotPositive,     ///< max_gap_s <= 0
  kMaxRateNotPositive,    ///< max_rate_rad_s <= 0
};

/// What an update did.
enum class YawRateUpdate : std::uint8_t {
  kRate = 0,        ///< a new rate estimate is available
  kStarted,         ///< first sample (or first after reset()): no rate yet
  kRestarted,       ///< dt < 0, dt > max_gap_s or a step above max_rate: restarted here, no rate
  kDuplicateStamp,  ///< dt == 0: sample ignored, estimate unchanged
  kNonFinite,       ///< yaw not finite: sample ignored, estimate unchanged
  kNoYaw,           ///< update(MruSample) without a valid yaw: ignored
};

class YawRateEstimator {
 public:
  YawRateEstimator() = default;

  /// Validates and applies a configuration, then resets. On error the old one is kept.
  YawRateConfigError configure(const YawRateEstimatorConfig& config);

  /// New heading sample: yaw [rad] (any wrapping), stamp [ns].
  YawRateUpdate update(double yaw_rad, std::int64_t stamp_ns);
  /// Convenience: uses s.yaw_rad and s.stamp_ns when the yaw field is valid.
  YawRateUpdate update(const MruSample& s);

  void reset();

  /// True once a rate has been estimated since the last (re)start.
  [[nodiscard]] bool valid() const { return valid_; }
  /// Filtered yaw rate [rad/s]; 0 while !valid().
  [[nodiscard]] double rate_rad_s() const { return valid_ ? rate_ : 0.0; }
  /// Continuous heading since the last (re)start [rad].
  [[nodiscard]] double unwrapped_yaw_rad() const { return unwrapped_; }
  [[nodiscard]] const YawRateEstimatorConfig& config() const { return config_; }

 private:
  void restart(double yaw_rad, std::int64_t stamp_ns);

  YawRateEstimatorConfig config_{};
  bool started_ = false;
  bool valid_ = false;
  double last_yaw_ = 0.0;   ///< last accepted raw yaw [rad]
  double unwrapped_ = 0.0;  ///< [rad]
  double rate_ = 0.0;       ///< [rad/s]
  std::int64_t last_stamp_ns_ = 0;
};

}  // namespace rov::mru
