// Common types of the motion reference unit (MRU) telegram parsers: the output sample in
// SI units, the per-field validity and quality, the error codes and the counters.
//
// Reference: hal/mru/PROTOCOL.md (Kongsberg Seatex telegrams): NMEA proprietary
// $PSXN,20/23/24 and the binary EM Attitude 3000 telegram; "Units and signs" for the mapping
// below.
//
// Conventions of the output (same as rov/hal/hal.hpp: NED earth frame, body x forward,
// y starboard, z down, zyx Euler angles):
//  - roll  [rad], positive starboard down. Seatex roll is "positive port side up", which
//    is the same rotation, so no sign change.
//  - pitch [rad], positive bow up (Seatex: "positive bow up"; no sign change).
//  - yaw   [rad], heading true, wrapped to [-pi, pi) like MotionSample::eta[5].
//  - heave [m], positive DOWN. $PSXN,23 heave is positive down already; EM3000 heave is
//    positive up and is negated.
//  - rates [rad/s] and vertical velocity [m/s, positive down] as reported by $PSXN,24.
//
// Everything here is plain data: no heap, no exceptions, no OS headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace rov::mru {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

/// Which telegram family a parser is configured for. One at a time.
enum class Protocol : std::uint8_t {
  kNmea = 0,    ///< $PSXN,20 / $PSXN,23 / $PSXN,24 text sentences
  kEm3000 = 1,  ///< 10-byte binary EM Attitude 3000 telegram
};

/// Quality reported by the sensor for a field ($PSXN,20 codes 0/1/2, or the EM3000
/// status byte). kUnreported: the sensor has not said anything (no $PSXN,20 seen yet);
/// such fields are used as normal.
enum class Quality : std::uint8_t {
  kNormal = 0,       ///< $PSXN,20 code 0; EM3000 status 0x00 or 0x90
  kReduced = 1,      ///< $PSXN,20 code 1; EM3000 status 0x91..0x99 (field still valid)
  kInvalid = 2,      ///< $PSXN,20 code 2; EM3000 status 0x9A..0x9F (field not valid)
  kSensorError = 3,  ///< EM3000 status 0xA0..0xAF (field not valid)
  kUnreported = 4,   ///< no quality information received (field valid if parsed)
};

/// The fields a sample can carry; the enum value is the bit index in MruSample::valid_mask.
enum class Field : std::uint8_t {
  kRoll = 0,
  kPitch = 1,
  kYaw = 2,
  kHeave = 3,
  kRollRate = 4,
  kPitchRate = 5,
  kYawRate = 6,
  kHeaveRate = 7,  ///< vertical velocity, positive down
};
inline constexpr std::size_t kFieldCount = 8;

/// Bit of a field in MruSample::valid_mask.
constexpr std::uint8_t field_bit(Field f) { return static_cast<std::uint8_t>(1U << static_cast<unsigned>(f)); }

/// Which telegram produced a sample.
enum class Source : std::uint8_t {
  kNone = 0,
  kPsxn23 = 1,  ///< roll, pitch, yaw, heave
  kPsxn24 = 2,  ///< roll rate, pitch rate, yaw rate, vertical velocity
  kEm3000 = 3,  ///< roll, pitch, yaw, heave
};

/// The fields a telegram of each source can carry (valid_mask is always a subset).
constexpr std::uint8_t source_fields(Source s) {
  switch (s) {
    case Source::kPsxn23:
    case Source::kEm3000:
      return static_cast<std::uint8_t>(field_bit(Field::kRoll) | field_bit(Field::kPitch) | field_bit(Field::kYaw) |
                                       field_bit(Field::kHeave));
    case Source::kPsxn24:
      return static_cast<std::uint8_t>(field_bit(Field::kRollRate) | field_bit(Field::kPitchRate) |
                                       field_bit(Field::kYawRate) | field_bit(Field::kHeaveRate));
    case Source::kNone:
      break;
  }
  return 0U;
}

/// One decoded telegram in SI units. A field whose valid bit is clear holds 0.0 and must
/// not be used (empty, unparsable, out of range, or marked invalid by the sensor).
struct MruSample {
  /// Stamp given to the push() call that delivered the telegram's last byte [ns].
  std::int64_t stamp_ns = 0;
  Source source = Source::kNone;
  double roll_rad = 0.0;          ///< positive starboard down (Seatex: port side up)
  double pitch_rad = 0.0;         ///< positive bow up
  double yaw_rad = 0.0;           ///< heading true, wrapped to [-pi, pi)
  double heave_m = 0.0;           ///< positive down
  double roll_rate_rad_s = 0.0;   ///< positive when the port side moves up
  double pitch_rate_rad_s = 0.0;  ///< positive when the bow moves up
  double yaw_rate_rad_s = 0.0;    ///< positive when the bow moves to starboard
  double heave_rate_m_s = 0.0;    ///< vertical velocity, positive down
  std::uint8_t valid_mask = 0U;   ///< bit field_bit(f) set: field f is valid
  std::uint8_t raw_status = 0U;   ///< EM3000 status byte (0 for NMEA samples)
  /// Quality per field, indexed by Field. Fields the source does not carry: kUnreported.
  std::array<Quality, kFieldCount> quality{Quality::kUnreported, Quality::kUnreported, Quality::kUnreported,
                                           Quality::kUnreported, Quality::kUnreported, Quality::kUnreported,
                                           Quality::kUnreported, Quality::kUnreported};

  [[nodiscard]] constexpr bool valid(Field f) const { return (valid_mask & field_bit(f)) != 0U; }
  [[nodiscard]] constexpr Quality quality_of(Field f) const { return quality[static_cast<std::size_t>(f)]; }
};

/// Why the last telegram (or candidate telegram) was not accepted in full.
enum class FrameError : std::uint8_t {
  kNone = 0,
  kChecksum,       ///< NMEA checksum mismatch
  kTooLong,        ///< NMEA sentence longer than 82 characters including '$' and CR LF
  kMalformed,      ///< NMEA syntax: no '*', bad hex digits, bad character, characters after the checksum
  kTruncated,      ///< NMEA sentence cut short by a new '$'
  kOutOfRange,     ///< a value outside the documented range (field or frame rejected)
  kBadField,       ///< a NMEA field that is not a number
  kInvalidStatus,  ///< the sensor marked the data invalid (EM3000 0x9A..0x9F, $PSXN,20 code 2)
  kSensorError,    ///< EM3000 status 0xA0..0xAF
  kSyncLost,       ///< EM3000 header missing where the next telegram should start
};

/// A short, stable, human-readable name for a FrameError (no allocation).
constexpr const char* to_string(FrameError e) {
  switch (e) {
    case FrameError::kNone:
      return "none";
    case FrameError::kChecksum:
      return "checksum mismatch";
    case FrameError::kTooLong:
      return "sentence too long";
    case FrameError::kMalformed:
      return "malformed sentence";
    case FrameError::kTruncated:
      return "truncated sentence";
    case FrameError::kOutOfRange:
      return "value out of range";
    case FrameError::kBadField:
      return "field is not a number";
    case FrameError::kInvalidStatus:
      return "sensor status invalid";
    case FrameError::kSensorError:
      return "sensor error";
    case FrameError::kSyncLost:
      return "EM3000 sync lost";
  }
  return "unknown";
}

/// Event counters. They only ever increase (until reset()); 64-bit so they never wrap.
struct MruCounters {
  std::uint64_t frames_ok = 0;        ///< telegrams accepted (checksum/framing good), incl. $PSXN,20
  std::uint64_t samples = 0;          ///< samples emitted (23, 24, EM3000)
  std::uint64_t checksum_errors = 0;  ///< NMEA sentences with a checksum mismatch
  std::uint64_t garbage_bytes = 0;    ///< bytes skipped while hunting for a telegram start
  std::uint64_t too_long = 0;         ///< NMEA sentences dropped for exceeding 82 characters
  std::uint64_t malformed = 0;        ///< NMEA sentences with bad syntax (see FrameError::kMalformed)
  std::uint64_t truncated = 0;        ///< NMEA sentences cut short by a new '$'
  std::uint64_t ignored = 0;          ///< good NMEA sentences of other types (e.g. $GPGGA, $PSXN,21)
  std::uint64_t bad_fields = 0;       ///< NMEA fields that are not numbers (field made invalid)
  std::uint64_t out_of_range = 0;     ///< NMEA fields / EM3000 frames rejected for range
  std::uint64_t invalid_status = 0;   ///< samples with fields invalidated by sensor status/quality
  std::uint64_t sensor_errors = 0;    ///< EM3000 telegrams with status 0xA0..0xAF
  std::uint64_t sync_losses = 0;      ///< EM3000: locked stream lost its header
};

/// Documented ranges; a value outside is rejected (PROTOCOL.md, "Value ranges": the sensor's
/// documented ranges and the project limits). Angles in degrees as on the wire; bounds are inclusive unless stated.
struct Limits {
  static constexpr double kMaxAbsRollDeg = 180.0;
  static constexpr double kMaxAbsPitchDeg = 90.0;
  static constexpr double kMinHeadingDeg = 0.0;    ///< inclusive
  static constexpr double kMaxHeadingDeg = 360.0;  ///< exclusive
  static constexpr double kMaxAbsHeaveM = 100.0;
  static constexpr double kMaxAbsRateDegS = 1000.0;
  /// Not given by the spec: our own bound on |vertical velocity| [m/s].
  static constexpr double kMaxAbsHeaveRateMS = 100.0;
  static constexpr std::uint16_t kMaxEm3000HeadingCentiDeg = 35999U;
};

}  // namespace rov::mru
