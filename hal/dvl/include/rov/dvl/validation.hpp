// Value checks of the A50 reports, shared by the JSON and the serial parsers. A report that
// fails is not used at all (counted by reason); one that passes with velocity_valid false
// is still handed on, marked invalid.
//
// Limits (PROTOCOL.md, "Device", [overview.md]): A50 maximum velocity 3.75 m/s,
// altitude 0.05..50 m. Checks:
//  - every number finite (kNotFinite; the covariance: kCovariance);
//  - status 0..255 (8 bits, kStatusRange);
//  - time_of_validity and time_of_transmission in [0, kMaxUnixUs] (year 2100),
//    transmission not before validity and at most max_processing_delay_us after it,
//    time (since the previous report) >= 0 (kTimeRange);
//  - only when velocity_valid: |v| <= max_speed_m_s * speed_margin (kVelocityRange),
//    altitude in [min_altitude_m, max_altitude_m] (kAltitudeRange), fom >= 0 (kFomRange),
//    covariance diagonal >= 0 (kCovariance). An invalid report may carry anything finite
//    there (the A50 sends zeros, altitude -1).
//  - position: |x|,|y|,|z| <= max_position_m and std >= 0 (kPositionRange), |roll|,
//    |pitch|, |yaw| <= 360 deg (kAngleRange), ts in [0, kMaxUnixS] (kTimeRange),
//    status 0..255.
#pragma once

#include <cstdint>

#include "rov/dvl/types.hpp"

namespace rov::dvl {

/// 2100-01-01T00:00:00Z in Unix seconds / microseconds: later stamps are garbage, and the
/// bound keeps every stamp in nanoseconds inside int64.
inline constexpr std::int64_t kMaxUnixS = 4102444800LL;
inline constexpr std::int64_t kMaxUnixUs = kMaxUnixS * 1'000'000LL;

struct ValidationLimits {
  double max_speed_m_s = 3.75;   ///< A50 maximum velocity [overview.md]
  double speed_margin = 1.5;     ///< factor on max_speed_m_s before a valid report is absurd
  double min_altitude_m = 0.05;  ///< A50 altitude range [overview.md]
  double max_altitude_m = 50.0;
  double max_position_m = 100000.0;  ///< dead-reckoning position bound [m]
  /// time_of_transmission - time_of_validity above this is garbage [us].
  std::int64_t max_processing_delay_us = 1'000'000;
};

/// True when the limits themselves are usable (finite, positive, ordered).
[[nodiscard]] bool limits_ok(const ValidationLimits& l);

[[nodiscard]] RejectReason validate_velocity(const VelocityReport& r, const ValidationLimits& l);
[[nodiscard]] RejectReason validate_position(const PositionReport& r, const ValidationLimits& l);

}  // namespace rov::dvl
