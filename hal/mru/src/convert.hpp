// Internal unit conversions shared by the parsers (not installed).
#pragma once

#include "rov/mru/types.hpp"

namespace rov::mru::detail {

/// Heading [deg, 0..360) -> yaw [rad] wrapped to [-pi, pi).
inline double heading_deg_to_yaw_rad(double heading_deg) {
  const double wrapped_deg = heading_deg >= 180.0 ? heading_deg - 360.0 : heading_deg;
  if (wrapped_deg <= -180.0) {
    return -kPi;
  }
  const double yaw = wrapped_deg * kDegToRad;
  // A heading a hair below 180 deg can round up to pi; keep the half-open interval.
  return yaw >= kPi ? -kPi : yaw;
}

inline void set_field(MruSample* s, Field f, double value) {
  switch (f) {
    case Field::kRoll:
      s->roll_rad = value;
      break;
    case Field::kPitch:
      s->pitch_rad = value;
      break;
    case Field::kYaw:
      s->yaw_rad = value;
      break;
    case Field::kHeave:
      s->heave_m = value;
      break;
    case Field::kRollRate:
      s->roll_rate_rad_s = value;
      break;
    case Field::kPitchRate:
      s->pitch_rate_rad_s = value;
      break;
    case Field::kYawRate:
      s->yaw_rate_rad_s = value;
      break;
    case Field::kHeaveRate:
      s->heave_rate_m_s = value;
      break;
  }
}

inline void set_quality(MruSample* s, Field f, Quality q) { s->quality[static_cast<std::size_t>(f)] = q; }

inline void set_valid(MruSample* s, Field f, bool valid) {
  if (valid) {
    s->valid_mask = static_cast<std::uint8_t>(s->valid_mask | field_bit(f));
  } else {
    s->valid_mask = static_cast<std::uint8_t>(s->valid_mask & ~field_bit(f));
  }
}

}  // namespace rov::mru::detail
