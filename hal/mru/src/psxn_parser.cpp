#include "rov/mru/psxn_parser.hpp"

#include <cmath>

#include "convert.hpp"
#include "rov/mru/decimal.hpp"

namespace rov::mru {
namespace {

constexpr std::uint8_t kCr = 0x0D;
constexpr std::uint8_t kLf = 0x0A;
constexpr std::size_t kDataFields = 4;  // fields after the message type in 20, 23 and 24

bool is_printable(std::uint8_t b) { return b >= 0x20U && b <= 0x7EU; }

bool equals(const char* begin, const char* end, const char* literal) {
  for (const char* p = begin; p != end; ++p, ++literal) {
    if (*literal == '\0' || *p != *literal) {
      return false;
    }
  }
  return *literal == '\0';
}

/// Per-field decode rule: range in wire units and the scale to SI.
struct FieldRule {
  Field field;
  double min;
  double max;
  bool max_inclusive;
  double scale;
};

constexpr FieldRule kAttitudeRules[kDataFields] = {
    {Field::kRoll, -Limits::kMaxAbsRollDeg, Limits::kMaxAbsRollDeg, true, kDegToRad},
    {Field::kPitch, -Limits::kMaxAbsPitchDeg, Limits::kMaxAbsPitchDeg, true, kDegToRad},
    {Field::kYaw, Limits::kMinHeadingDeg, Limits::kMaxHeadingDeg, false, 0.0},  // special: wrap
    {Field::kHeave, -Limits::kMaxAbsHeaveM, Limits::kMaxAbsHeaveM, true, 1.0},
};

constexpr FieldRule kRateRules[kDataFields] = {
    {Field::kRollRate, -Limits::kMaxAbsRateDegS, Limits::kMaxAbsRateDegS, true, kDegToRad},
    {Field::kPitchRate, -Limits::kMaxAbsRateDegS, Limits::kMaxAbsRateDegS, true, kDegToRad},
    {Field::kYawRate, -Limits::kMaxAbsRateDegS, Limits::kMaxAbsRateDegS, true, kDegToRad},
    {Field::kHeaveRate, -Limits::kMaxAbsHeaveRateMS, Limits::kMaxAbsHeaveRateMS, true, 1.0},
};

bool in_range(const FieldRule& r, double v) {
  if (!std::isfinite(v) || v < r.min) {
    return false;
  }
  return r.max_inclusive ? v <= r.max : v < r.max;
}

Quality quality_from_code(std::uint32_t code) {
  switch (code) {
    case 0U:
      return Quality::kNormal;
    case 1U:
      return Quality::kReduced;
    default:
      return Quality::kInvalid;
  }
}

}  // namespace

void PsxnParser::reset() {
  state_ = State::kIdle;
  len_ = 0U;
  quality_ = PsxnQuality{};
  last_error_ = FrameError::kNone;
}

void PsxnParser::start_sentence() {
  state_ = State::kBody;
  len_ = 0U;
}

bool PsxnParser::feed(std::uint8_t byte, std::int64_t stamp_ns, MruSample* out) {
  const bool eol = (byte == kCr || byte == kLf);
  switch (state_) {
    case State::kIdle:
      if (byte == '$') {
        start_sentence();
      } else if (!eol) {
        ++counters_.garbage_bytes;
      }
      return false;
    case State::kDiscard:
      // Rest of a rejected sentence: not counted again, byte by byte.
      if (byte == '$') {
        start_sentence();
      } else if (eol) {
        state_ = State::kIdle;
      }
      return false;
    case State::kBody:
      break;
  }
  if (byte == '$') {
    ++counters_.truncated;
    last_error_ = FrameError::kTruncated;
    start_sentence();
    return false;
  }
  if (eol) {
    state_ = State::kIdle;
    return finish_sentence(stamp_ns, out);
  }
  if (!is_printable(byte)) {
    ++counters_.malformed;
    last_error_ = FrameError::kMalformed;
    state_ = State::kDiscard;
    return false;
  }
  if (len_ >= kMaxBodyLength) {
    ++counters_.too_long;
    last_error_ = FrameError::kTooLong;
    state_ = State::kDiscard;
    return false;
  }
  body_[len_++] = static_cast<char>(byte);
  return false;
}

bool PsxnParser::finish_sentence(std::int64_t stamp_ns, MruSample* out) {
  const char* const body = body_.data();
  const char* const end = body + len_;
  // "<data>*hh": the '*' must be the third character from the end.
  if (len_ < 3U || body[len_ - 3U] != '*') {
    ++counters_.malformed;
    last_error_ = FrameError::kMalformed;
    return false;
  }
  const char* const star = end - 3;
  const int hi = hex_digit_value(star[1]);
  const int lo = hex_digit_value(star[2]);
  if (hi < 0 || lo < 0) {
    ++counters_.malformed;
    last_error_ = FrameError::kMalformed;
    return false;
  }
  unsigned sum = 0U;
  for (const char* p = body; p != star; ++p) {
    if (*p == '*') {  // a second '*' inside the data
      ++counters_.malformed;
      last_error_ = FrameError::kMalformed;
      return false;
    }
    sum ^= static_cast<unsigned char>(*p);
  }
  if (sum != static_cast<unsigned>(hi * 16 + lo)) {
    ++counters_.checksum_errors;
    last_error_ = FrameError::kChecksum;
    return false;
  }

  // Split "PSXN,<type>,f0,f1,f2,f3[,...]" into fields.
  constexpr std::size_t kMaxFields = 2U + kDataFields;
  const char* begins[kMaxFields] = {};
  const char* ends[kMaxFields] = {};
  std::size_t count = 0U;
  const char* field_start = body;
  for (const char* p = body;; ++p) {
    if (p == star || *p == ',') {
      if (count < kMaxFields) {
        begins[count] = field_start;
        ends[count] = p;
      }
      ++count;
      if (p == star) {
        break;
      }
      field_start = p + 1;
    }
  }
  const std::size_t used = count < kMaxFields ? count : kMaxFields;
  if (used < 2U || !equals(begins[0], ends[0], "PSXN")) {
    ++counters_.ignored;
    last_error_ = FrameError::kNone;
    return false;
  }
  const char* const* data_begins = begins + 2;
  const char* const* data_ends = ends + 2;
  const std::size_t data_count = used - 2U;
  if (equals(begins[1], ends[1], "20")) {
    ++counters_.frames_ok;
    handle_quality(data_begins, data_ends, data_count);
    return false;
  }
  const bool attitude = equals(begins[1], ends[1], "23");
  const bool rates = equals(begins[1], ends[1], "24");
  if (!attitude && !rates) {
    ++counters_.ignored;
    last_error_ = FrameError::kNone;
    return false;
  }
  ++counters_.frames_ok;
  return handle_data(rates, data_begins, data_ends, data_count, stamp_ns, out);
}

void PsxnParser::handle_quality(const char* const* begins, const char* const* ends, std::size_t count) {
  Quality q[kDataFields] = {Quality::kUnreported, Quality::kUnreported, Quality::kUnreported, Quality::kUnreported};
  last_error_ = FrameError::kNone;
  for (std::size_t i = 0U; i < count && i < kDataFields; ++i) {
    std::uint32_t code = 0U;
    const NumberError e = parse_unsigned(begins[i], ends[i], &code);
    if (e == NumberError::kEmpty) {
      continue;  // not reported
    }
    if (e != NumberError::kOk) {
      // Not a number: distrust the group rather than guess.
      ++counters_.bad_fields;
      last_error_ = FrameError::kBadField;
      q[i] = Quality::kInvalid;
    } else {
      if (code > 2U) {
        ++counters_.out_of_range;
        last_error_ = FrameError::kOutOfRange;
      }
      q[i] = quality_from_code(code);
    }
  }
  quality_.horizontal = q[0];
  quality_.height = q[1];
  quality_.heading = q[2];
  quality_.roll_pitch = q[3];
}

bool PsxnParser::handle_data(bool rates, const char* const* begins, const char* const* ends, std::size_t count,
                             std::int64_t stamp_ns, MruSample* out) {
  MruSample s;
  s.stamp_ns = stamp_ns;
  s.source = rates ? Source::kPsxn24 : Source::kPsxn23;
  const FieldRule* rules = rates ? kRateRules : kAttitudeRules;
  // Quality group per data field: roll/pitch, roll/pitch, heading, height.
  const Quality groups[kDataFields] = {quality_.roll_pitch, quality_.roll_pitch, quality_.heading, quality_.height};
  last_error_ = FrameError::kNone;
  bool status_invalidated = false;
  for (std::size_t i = 0U; i < kDataFields; ++i) {
    const FieldRule& r = rules[i];
    detail::set_quality(&s, r.field, groups[i]);
    if (i >= count) {
      continue;  // missing field
    }
    double v = 0.0;
    const NumberError e = parse_decimal(begins[i], ends[i], &v);
    if (e == NumberError::kEmpty) {
      continue;
    }
    if (e != NumberError::kOk) {
      ++counters_.bad_fields;
      last_error_ = FrameError::kBadField;
      continue;
    }
    if (!in_range(r, v)) {
      ++counters_.out_of_range;
      last_error_ = FrameError::kOutOfRange;
      continue;
    }
    if (groups[i] == Quality::kInvalid) {
      status_invalidated = true;
      continue;
    }
    const double si = (r.field == Field::kYaw) ? detail::heading_deg_to_yaw_rad(v) : v * r.scale;
    detail::set_field(&s, r.field, si);
    detail::set_valid(&s, r.field, true);
  }
  if (status_invalidated) {
    ++counters_.invalid_status;
    if (last_error_ == FrameError::kNone) {
      last_error_ = FrameError::kInvalidStatus;
    }
  }
  ++counters_.samples;
  *out = s;
  return true;
}

}  // namespace rov::mru
