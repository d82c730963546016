// Fault and error codes of the controller core.
//
// Errors are values: nothing in core/ throws. A step reports the faults it saw in its
// command; the controller also keeps a latched copy until clear_faults() is called, so a
// fault that lasted a single cycle is still visible to the supervisor afterwards.
#pragma once

#include <cmath>
#include <cstdint>

namespace rov::core {

/// One bit per fault condition a controller step can detect.
enum class Fault : std::uint16_t {
  kDtNonPositive = 1U << 0,         ///< dt <= 0
  kDtNonFinite = 1U << 1,           ///< dt is NaN or infinite
  kDtTooLarge = 1U << 2,            ///< dt above Config::dt_max_s
  kMeasurementNonFinite = 1U << 3,  ///< a NaN/inf in the measured state
  kReferenceNonFinite = 1U << 4,    ///< a NaN/inf in the reference input
  kKinematicsSingular = 1U << 5,    ///< J(x) not invertible (e.g. pitch near +-90 deg)
  kCommandNonFinite = 1U << 6,      ///< the computed command was not finite
  kEstimateNonFinite = 1U << 7,     ///< the parameter update produced NaN/inf (rejected)
  kNotConfigured = 1U << 8,         ///< step() before a successful configure()
};

/// A small set of Fault bits.
class FaultSet {
 public:
  constexpr FaultSet() = default;
  constexpr void set(Fault f) { bits_ = static_cast<std::uint16_t>(bits_ | static_cast<std::uint16_t>(f)); }
  constexpr void merge(FaultSet other) { bits_ = static_cast<std::uint16_t>(bits_ | other.bits_); }
  [[nodiscard]] constexpr bool has(Fault f) const { return (bits_ & static_cast<std::uint16_t>(f)) != 0U; }
  [[nodiscard]] constexpr bool any() const { return bits_ != 0U; }
  [[nodiscard]] constexpr std::uint16_t bits() const { return bits_; }
  constexpr void clear() { bits_ = 0U; }

 private:
  std::uint16_t bits_ = 0U;
};

/// Why a configuration was rejected. kOk means it was accepted.
enum class ConfigError : std::uint8_t {
  kOk = 0,
  kNonFinite,            ///< some field is NaN or infinite
  kOmegaNotPositive,     ///< omega_0 <= 0
  kZetaNotPositive,      ///< zeta <= 0
  kLambdaNotPositive,    ///< lambda <= 0 (eq 22 needs lambda > 0)
  kGammaNotPositive,     ///< a diagonal entry of Gamma^-1 is negative
  kRmdTimeConstant,      ///< RMD on with T_m < 0 or T_n <= 0
  kRmaLimitNotPositive,  ///< RMA on with tau_max <= 0
  kProjectionBounds,     ///< projection on with min > max, or theta0 outside the bounds
  kDtMaxNotPositive,     ///< dt_max <= 0
  kDofMask,              ///< no DOF controlled, or a bit beyond the model's DOFs
  kRobustNegative,       ///< a sigma, e-modification, dead-zone, gate or integral bound is negative (gate window <= 0)
  kPidGainNegative,      ///< a PID gain, limit or integrator bound is negative, or its D filter <= 0
  kRateLimitNegative,    ///< a reference-input rate limit is negative
  kIntegralWithRmd,      ///< integral action and RMD both on (RMD's filter is built for s of (23))
};

/// The input guards every control law's step applies before it computes anything: dt in
/// (0, dt_max], a finite measurement (x, q') and reference r. Sets the faults seen in f.
template <class S, class Vx, class Vq, class Vr>
void check_step_inputs(S dt_s, S dt_max_s, const Vx& x, const Vq& qdot, const Vr& r, FaultSet& f) {
  if (!std::isfinite(dt_s)) {
    f.set(Fault::kDtNonFinite);
  } else if (!(dt_s > S(0))) {
    f.set(Fault::kDtNonPositive);
  } else if (dt_s > dt_max_s) {
    f.set(Fault::kDtTooLarge);
  }
  if (!x.allFinite() || !qdot.allFinite()) f.set(Fault::kMeasurementNonFinite);
  if (!r.allFinite()) f.set(Fault::kReferenceNonFinite);
}

/// A short, stable, human-readable name for a ConfigError (no allocation).
constexpr const char* to_string(ConfigError e) {
  switch (e) {
    case ConfigError::kOk:
      return "ok";
    case ConfigError::kNonFinite:
      return "a value is not finite";
    case ConfigError::kOmegaNotPositive:
      return "omega_0 must be > 0";
    case ConfigError::kZetaNotPositive:
      return "zeta must be > 0";
    case ConfigError::kLambdaNotPositive:
      return "lambda must be > 0";
    case ConfigError::kGammaNotPositive:
      return "Gamma^-1 entries must be >= 0";
    case ConfigError::kRmdTimeConstant:
      return "RMD needs T_m >= 0 and T_n > 0";
    case ConfigError::kRmaLimitNotPositive:
      return "RMA needs tau_max > 0";
    case ConfigError::kProjectionBounds:
      return "projection bounds empty or theta0 outside them";
    case ConfigError::kDtMaxNotPositive:
      return "dt_max must be > 0";
    case ConfigError::kDofMask:
      return "controlled DOFs: none set, or one the model does not have";
    case ConfigError::kRobustNegative:
      return "sigma, e-modification, dead-zone, gate and integral values must be >= 0, gate window > 0";
    case ConfigError::kPidGainNegative:
      return "PID gains, limits and IMAX must be >= 0, the D filter > 0";
    case ConfigError::kRateLimitNegative:
      return "reference rate limits must be >= 0";
    case ConfigError::kIntegralWithRmd:
      return "integral action needs RMD off";
  }
  return "unknown";
}

}  // namespace rov::core
