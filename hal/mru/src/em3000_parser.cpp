#include "rov/mru/em3000_parser.hpp"

#include "convert.hpp"

namespace rov::mru {
namespace {

std::uint16_t le_u16(std::uint8_t lo, std::uint8_t hi) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(lo) | (static_cast<unsigned>(hi) << 8U));
}

std::int32_t le_i16(std::uint8_t lo, std::uint8_t hi) {
  // Two's complement by arithmetic, so no implementation-defined narrowing is involved.
  const std::int32_t u = le_u16(lo, hi);
  return u >= 0x8000 ? u - 0x10000 : u;
}

Quality quality_from_status(std::uint8_t status) {
  if (status == 0x00U || status == 0x90U) {
    return Quality::kNormal;
  }
  if (status <= 0x99U) {
    return Quality::kReduced;
  }
  if (status <= 0x9FU) {
    return Quality::kInvalid;
  }
  return Quality::kSensorError;
}

constexpr Field kFields[] = {Field::kRoll, Field::kPitch, Field::kYaw, Field::kHeave};

}  // namespace

void Em3000Parser::reset() {
  len_ = 0U;
  locked_ = false;
  last_error_ = FrameError::kNone;
}

void Em3000Parser::drop_front(std::size_t n) {
  for (std::size_t i = n; i < len_; ++i) {
    buf_[i - n] = buf_[i];
    stamps_[i - n] = stamps_[i];
  }
  len_ -= n;
}

bool Em3000Parser::feed(std::uint8_t byte, std::int64_t stamp_ns, MruSample* out) {
  buf_[len_] = byte;
  stamps_[len_] = stamp_ns;
  ++len_;
  if (locked_ && !config_.confirm_every_frame) {
    if (len_ == 2U && !is_header(buf_[0], buf_[1])) {
      locked_ = false;
      ++counters_.sync_losses;
      last_error_ = FrameError::kSyncLost;
      return hunt(out);
    }
    if (len_ < kFrameSize) {
      return false;
    }
    if (decode(buf_.data(), stamps_[kFrameSize - 1U], out)) {
      len_ = 0U;
      return true;
    }
    // Rejected: maybe misframed. Search again from the telegram's second byte.
    locked_ = false;
    drop_front(1U);
    ++counters_.garbage_bytes;
    return hunt(out);
  }
  return hunt(out);
}

bool Em3000Parser::hunt(MruSample* out) {
  for (;;) {
    // Skip bytes that cannot start a telegram.
    while (len_ >= 1U && !is_status(buf_[0])) {
      drop_front(1U);
      ++counters_.garbage_bytes;
    }
    if (len_ >= 2U && buf_[1] != kSync) {
      drop_front(1U);
      ++counters_.garbage_bytes;
      continue;
    }
    if (len_ < kFrameSize + 2U) {
      return false;
    }
    // A candidate header at 0 and the full telegram: confirm with the header 10 bytes on.
    if (!is_header(buf_[kFrameSize], buf_[kFrameSize + 1U])) {
      drop_front(1U);
      ++counters_.garbage_bytes;
      if (locked_) {  // confirm_every_frame: a telegram in lock failed its confirmation
        locked_ = false;
        ++counters_.sync_losses;
        last_error_ = FrameError::kSyncLost;
      }
      continue;
    }
    // "00 90 90": a heading high byte of 0 (heading < 2.56 deg) followed by a real
    // "90 90" header forms a confirmed "00 90" candidate one byte early in every telegram.
    // Wait for one more byte; if the "90 90" one byte later is confirmed and plausible
    // too, prefer it.
    if (!locked_ && buf_[0] == 0x00U && buf_[2] == kSync) {
      if (len_ < kFrameSize + 3U) {
        return false;
      }
      if (is_header(buf_[kFrameSize + 1U], buf_[kFrameSize + 2U]) && plausible(buf_.data() + 1)) {
        drop_front(1U);
        ++counters_.garbage_bytes;
        continue;
      }
    }
    if (!decode(buf_.data(), stamps_[kFrameSize - 1U], out)) {
      locked_ = false;
      drop_front(1U);
      ++counters_.garbage_bytes;
      continue;
    }
    drop_front(kFrameSize);  // the next header stays in the buffer
    locked_ = true;
    return true;
  }
}

bool Em3000Parser::plausible(const std::uint8_t* f) {
  const std::int32_t roll_cdeg = le_i16(f[2], f[3]);
  const std::int32_t pitch_cdeg = le_i16(f[4], f[5]);
  const std::int32_t heave_up_cm = le_i16(f[6], f[7]);
  const std::uint16_t heading_cdeg = le_u16(f[8], f[9]);
  return roll_cdeg >= -18000 && roll_cdeg <= 18000 && pitch_cdeg >= -9000 && pitch_cdeg <= 9000 &&
         heave_up_cm >= -10000 && heave_up_cm <= 10000 && heading_cdeg <= Limits::kMaxEm3000HeadingCentiDeg;
}

bool Em3000Parser::decode(const std::uint8_t* f, std::int64_t stamp_ns, MruSample* out) {
  const std::uint8_t status = f[0];
  MruSample s;
  s.stamp_ns = stamp_ns;
  s.source = Source::kEm3000;
  s.raw_status = status;
  const Quality q = quality_from_status(status);
  for (const Field field : kFields) {
    detail::set_quality(&s, field, q);
  }
  if (q == Quality::kInvalid || q == Quality::kSensorError) {
    // Not used, so not range checked; emitted so the caller can tell "invalid" from "none".
    ++counters_.frames_ok;
    ++counters_.invalid_status;
    if (q == Quality::kSensorError) {
      ++counters_.sensor_errors;
    }
    last_error_ = q == Quality::kSensorError ? FrameError::kSensorError : FrameError::kInvalidStatus;
    ++counters_.samples;
    *out = s;
    return true;
  }
  if (!plausible(f)) {
    ++counters_.out_of_range;
    last_error_ = FrameError::kOutOfRange;
    return false;
  }
  s.roll_rad = static_cast<double>(le_i16(f[2], f[3])) / 100.0 * kDegToRad;
  s.pitch_rad = static_cast<double>(le_i16(f[4], f[5])) / 100.0 * kDegToRad;
  s.heave_m = -static_cast<double>(le_i16(f[6], f[7])) / 100.0;  // wire: positive up
  s.yaw_rad = detail::heading_deg_to_yaw_rad(static_cast<double>(le_u16(f[8], f[9])) / 100.0);
  s.valid_mask = source_fields(Source::kEm3000);
  ++counters_.frames_ok;
  ++counters_.samples;
  last_error_ = FrameError::kNone;
  *out = s;
  return true;
}

}  // namespace rov::mru
