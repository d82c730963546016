// Pressure -> depth, the surface reference and the plausibility gate of the depth sensor.
//
// Depth (DATASHEET.md, "Pressure to depth", [MSPY]): depth = (P - P_surface) / (rho g),
// g = 9.80665 m/s^2, positive down. rho from the configuration: fresh water 997 kg/m^3, sea
// water 1029 kg/m^3 ([MSPY] DENSITY_FRESHWATER / DENSITY_SALTWATER; ArduPilot's SPEC_GRAV
// 1.0 / 1.024 [APBARO] is the same idea). No temperature or salinity model of the density (ArduPilot has none either).
//
// Surface reference: surface_pressure_pa > 0 is used as is; 0 means "calibrate": the mean of
// the first surface_calibration_samples samples that pass the gate (the vehicle must be on
// deck or at the surface when the sensor starts, as ArduPilot's ground-pressure calibration
// assumes [APBARO]). Until then samples are kCalibrating (pressure and temperature are
// known, depth is not). recalibrate() starts a new calibration.
//
// Gate (each failure counted, the sample is published but marked invalid):
//  - pressure outside [min_pressure_pa, max_pressure_pa] (default 0..30 bar, the sensor's
//    range [DS]) or temperature outside [min_temperature_c, max_temperature_c] (default
//    -20..+85 degC, the operating range [DS]);
//  - a jump: |P - P_ref| > rho g (max_vertical_speed_m_s * dt + jump_allowance_m), where P_ref
//    and its stamp are those of the last accepted sample and dt the time since it. The bound
//    grows with the time since the last accepted sample, so a gap never locks the gate.
//    If the reference itself was wrong (or the depth really stepped), reanchor_samples
//    consecutive rejected samples that agree with each other (each within the bound of the
//    previous one) are taken as the truth: the reference moves to the newest (counted as a
//    re-anchor) and that sample is accepted.
#pragma once

#include <cstdint>

namespace rov::ms5837 {

inline constexpr double kStandardGravity_m_s2 = 9.80665;   ///< [MSPY], DATASHEET.md
inline constexpr double kFreshWaterDensity_kg_m3 = 997.0;  ///< [MSPY] DENSITY_FRESHWATER
inline constexpr double kSeaWaterDensity_kg_m3 = 1029.0;   ///< [MSPY] DENSITY_SALTWATER

struct DepthConfig {
  double fluid_density_kg_m3 = kFreshWaterDensity_kg_m3;  ///< rho [kg/m^3]
  double surface_pressure_pa = 0.0;                       ///< > 0: fixed reference [Pa]; 0: calibrate at start
  std::uint32_t surface_calibration_samples = 50;         ///< good samples averaged (50 = 1 s at 50 Hz)
  double max_vertical_speed_m_s = 3.0;                    ///< gate: fastest plausible depth change [m/s]
  double jump_allowance_m = 0.05;                         ///< gate: allowed on top of speed * dt [m]
  std::uint32_t reanchor_samples = 5;                     ///< consistent rejected samples that move the reference
  double min_pressure_pa = 0.0;                           ///< gate: lowest plausible absolute pressure [Pa]
  double max_pressure_pa = 30.0e5;                        ///< gate: highest plausible absolute pressure [Pa] (30 bar)
  double min_temperature_c = -20.0;                       ///< gate [degC]
  double max_temperature_c = 85.0;                        ///< gate [degC]
};

enum class DepthConfigError : std::uint8_t {
  kOk = 0,
  kNonFinite,           ///< a field is NaN or infinite
  kDensityNotPositive,  ///< fluid_density_kg_m3 <= 0
  kSurfacePressureNegative,
  kNoCalibrationSamples,  ///< surface_pressure_pa == 0 and surface_calibration_samples == 0
  kSpeedNotPositive,      ///< max_vertical_speed_m_s <= 0
  kAllowanceNegative,     ///< jump_allowance_m < 0
  kNoReanchorSamples,     ///< reanchor_samples == 0
  kPressureRange,         ///< min_pressure_pa >= max_pressure_pa
  kTemperatureRange,      ///< min_temperature_c >= max_temperature_c
};

[[nodiscard]] DepthConfigError validate(const DepthConfig& config);

/// What the gate said about a sample.
enum class Verdict : std::uint8_t {
  kValid = 0,              ///< depth usable
  kCalibrating,            ///< passed the gate, taken into the surface calibration; no depth yet
  kPressureOutOfRange,     ///< outside [min_pressure_pa, max_pressure_pa]
  kTemperatureOutOfRange,  ///< outside [min_temperature_c, max_temperature_c]
  kImplausibleJump,        ///< faster than max_vertical_speed_m_s from the last accepted sample
};

struct DepthResult {
  Verdict verdict = Verdict::kCalibrating;
  double depth_m = 0.0;  ///< (P - P_surface) / (rho g) [m]; 0 unless kValid or a rejected
                         ///< sample with a known surface pressure (for diagnostics)
};

struct DepthConverterCounters {
  std::uint64_t accepted = 0;  ///< samples that passed the gate (valid or calibrating)
  std::uint64_t pressure_out_of_range = 0;
  std::uint64_t temperature_out_of_range = 0;
  std::uint64_t implausible_jumps = 0;
  std::uint64_t reanchors = 0;     ///< reference moved after reanchor_samples
  std::uint64_t calibrations = 0;  ///< surface calibrations completed
};

class DepthConverter {
 public:
  /// The configuration must have passed validate(); an invalid one is replaced by defaults.
  explicit DepthConverter(const DepthConfig& config = DepthConfig{});

  /// One compensated sample: absolute pressure [Pa], temperature [degC], stamp [ns].
  DepthResult update(double pressure_pa, double temperature_c, std::int64_t stamp_ns);

  /// Forgets the surface reference (unless it is configured) and calibrates again.
  void recalibrate();
  /// Forgets the gate's reference (after a re-initialisation of the sensor).
  void reset_gate();

  [[nodiscard]] bool calibrated() const { return surface_known_; }
  /// Surface pressure in use [Pa] (0 while calibrating).
  [[nodiscard]] double surface_pressure_pa() const { return surface_known_ ? surface_pa_ : 0.0; }
  [[nodiscard]] const DepthConverterCounters& counters() const { return counters_; }
  [[nodiscard]] const DepthConfig& config() const { return config_; }

 private:
  [[nodiscard]] double allowed_dp_pa(std::int64_t dt_ns) const;

  DepthConfig config_;
  double rho_g_ = 0.0;
  bool surface_known_ = false;
  double surface_pa_ = 0.0;
  double calib_sum_pa_ = 0.0;
  std::uint32_t calib_n_ = 0;
  bool have_ref_ = false;
  double ref_pa_ = 0.0;
  std::int64_t ref_ns_ = 0;
  bool have_last_rejected_ = false;
  double last_rejected_pa_ = 0.0;
  std::int64_t last_rejected_ns_ = 0;
  std::uint32_t consistent_rejects_ = 0;
  DepthConverterCounters counters_{};
};

}  // namespace rov::ms5837
