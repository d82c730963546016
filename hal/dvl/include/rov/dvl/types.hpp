// Plain data of the Water Linked DVL A50 protocol code: the reports as the DVL sends them
// (its own axes and clock), the reasons a report is rejected, and small helpers.
//
// Facts: hal/dvl/PROTOCOL.md ([WLJ] dvl-json-protocol.md, [WLS] dvl-serial-protocol.md,
// [overview.md], [axes.md] of waterlinked/docs@1039f3da).
// DVL axes: x forward, y right (starboard), z down toward the transducers [axes.md].
//
// Everything here is plain data: no heap, no exceptions, no OS headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace rov::dvl {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

/// A50 velocity-and-transducer report (`"type": "velocity"` over TCP/JSON, `wrz` over
/// serial), as sent: DVL axes (or the DVL's vehicle frame when its own
/// mounting_rotation_offset is set), DVL clock. Transducer details are not kept.
struct VelocityReport {
  double vx_m_s = 0.0;                       ///< `vx` [m/s]
  double vy_m_s = 0.0;                       ///< `vy` [m/s]
  double vz_m_s = 0.0;                       ///< `vz` [m/s]
  double fom_m_s = 0.0;                      ///< `fom`, figure of merit [m/s]
  std::array<double, 9> cov_m2_s2{};         ///< `covariance`, row-major 3x3 [(m/s)^2]
  double altitude_m = 0.0;                   ///< `altitude`, to the reflecting surface along z [m]
  bool velocity_valid = false;               ///< `velocity_valid`: bottom lock, altitude and velocities valid
  std::int64_t status = 0;                   ///< `status`, 8 bits; bit 0 = high temperature
  std::int64_t time_of_validity_us = 0;      ///< centre of the ping, Unix [us] of the DVL clock
  std::int64_t time_of_transmission_us = 0;  ///< just before sending, Unix [us] of the DVL clock
  double time_ms = 0.0;                      ///< `time`, since the previous velocity report [ms]
};

/// A50 dead-reckoning report (`"type": "position_local"` / serial `wrp`), as sent.
struct PositionReport {
  double ts_s = 0.0;  ///< `ts` (JSON: Unix [s]; serial `time_stamp` [s])
  double x_m = 0.0;   ///< in the frame fixed at the last reset, z down [m]
  double y_m = 0.0;
  double z_m = 0.0;
  double std_m = 0.0;     ///< `std` / `pos_std` [m]
  double roll_deg = 0.0;  ///< [deg]
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  std::int64_t status = 0;  ///< 0 ok, 1 issue
};

/// Why a line or a report was not used. kNone: it was. The value indexes the counters.
enum class RejectReason : std::uint8_t {
  kNone = 0,
  kSyntax,          ///< not JSON / not a `w...*xx` sentence / trailing garbage
  kNumberGuard,     ///< a JSON number with an exponent of 4+ digits (RapidJSON 1.1.0 guard, see json_parser.hpp)
  kTooDeep,         ///< JSON nested deeper than kMaxJsonDepth
  kNotObject,       ///< the JSON document is not an object
  kNoType,          ///< no `type` member
  kMissingField,    ///< a required field is absent
  kWrongType,       ///< a field has the wrong JSON type / a serial flag is not y|n / not an integer
  kDuplicateField,  ///< a member appears twice
  kNoChecksum,      ///< serial sentence without `*xx`
  kBadChecksum,     ///< serial CRC-8 mismatch
  kFieldCount,      ///< serial sentence with the wrong number of fields
  kBadNumber,       ///< serial field that is not a number (empty, nan, inf, junk)
  kNotFinite,       ///< a value that is NaN or infinite
  kVelocityRange,   ///< |v| above max_speed * margin in a valid report
  kAltitudeRange,   ///< altitude outside [min, max] in a valid report
  kCovariance,      ///< covariance not finite, or a negative variance in a valid report
  kFomRange,        ///< negative figure of merit in a valid report
  kTimeRange,       ///< time stamps negative, beyond year 2100, or transmission before validity / too late
  kStatusRange,     ///< status outside 0..255
  kPositionRange,   ///< dead-reckoning position beyond max_position_m, negative std
  kAngleRange,      ///< dead-reckoning angle beyond +-360 deg
};
inline constexpr std::size_t kRejectReasonCount = 22;

/// Short name of a reason, e.g. "missing_field" (for counters and logs).
const char* reject_reason_name(RejectReason r);

/// Rejections by reason, indexed by RejectReason.
struct RejectCounters {
  std::array<std::uint64_t, kRejectReasonCount> by_reason{};
  std::uint64_t total = 0;

  void add(RejectReason r) {
    const auto i = static_cast<std::size_t>(r);
    if (i < by_reason.size()) {
      ++by_reason[i];
    }
    ++total;
  }
  [[nodiscard]] std::uint64_t operator[](RejectReason r) const { return by_reason[static_cast<std::size_t>(r)]; }
};

}  // namespace rov::dvl
