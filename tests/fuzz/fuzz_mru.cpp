// libFuzzer harness of the MRU telegram parsers (hal/mru), both protocols. Any violated
// invariant traps:
//  - push() consumes something whenever the queue has room, never more than given;
//  - every sample comes from the configured protocol, carries only its source's fields,
//    has finite values (0 when invalid), valid values within the documented ranges
//    (|roll| <= pi, |pitch| <= pi/2, yaw in [-pi, pi), |heave| <= 100 m, |rates| <=
//    1000 deg/s, |vertical velocity| <= 100 m/s), never a valid field of invalid quality,
//    and (NMEA) the stamp of the push() that completed it;
//  - counters never decrease and `samples` equals what was popped;
//  - the same bytes pushed in one piece give the same samples as in random chunks;
//  - the yaw-rate estimator fed with the samples stays finite and within its bound.
//
// Input layout: byte 0 = mode (bit 0: EM3000 else NMEA; bit 1: confirm_every_frame;
// bits 2..7 seed the chunking and the stamps), the rest is the byte stream.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "rov/mru/decimal.hpp"
#include "rov/mru/mru_parser.hpp"
#include "rov/mru/yaw_rate_estimator.hpp"

namespace {

using namespace rov::mru;

void check(bool ok) {
  if (!ok) {
    __builtin_trap();
  }
}

constexpr double kEps = 1e-12;
constexpr std::size_t kMaxKept = 2048;

double value_of(const MruSample& s, Field f) {
  switch (f) {
    case Field::kRoll:
      return s.roll_rad;
    case Field::kPitch:
      return s.pitch_rad;
    case Field::kYaw:
      return s.yaw_rad;
    case Field::kHeave:
      return s.heave_m;
    case Field::kRollRate:
      return s.roll_rate_rad_s;
    case Field::kPitchRate:
      return s.pitch_rate_rad_s;
    case Field::kYawRate:
      return s.yaw_rate_rad_s;
    case Field::kHeaveRate:
      return s.heave_rate_m_s;
  }
  return 0.0;
}

double bound_of(Field f) {
  switch (f) {
    case Field::kRoll:
      return Limits::kMaxAbsRollDeg * kDegToRad + kEps;
    case Field::kPitch:
      return Limits::kMaxAbsPitchDeg * kDegToRad + kEps;
    case Field::kYaw:
      return kPi;
    case Field::kHeave:
      return Limits::kMaxAbsHeaveM;
    case Field::kRollRate:
    case Field::kPitchRate:
    case Field::kYawRate:
      return Limits::kMaxAbsRateDegS * kDegToRad + kEps;
    case Field::kHeaveRate:
      return Limits::kMaxAbsHeaveRateMS;
  }
  return 0.0;
}

void check_sample(const MruSample& s, Protocol protocol, std::int64_t stamp_ns) {
  if (protocol == Protocol::kNmea) {
    check(s.stamp_ns == stamp_ns);  // EM3000 out of lock: the stamp of an earlier push() may apply
    check(s.source == Source::kPsxn23 || s.source == Source::kPsxn24);
    check(s.raw_status == 0U);
  } else {
    check(s.source == Source::kEm3000);
    check(Em3000Parser::is_status(s.raw_status));
  }
  check((s.valid_mask & ~source_fields(s.source)) == 0U);
  for (std::size_t i = 0; i < kFieldCount; ++i) {
    const auto f = static_cast<Field>(i);
    const double v = value_of(s, f);
    check(std::isfinite(v));
    if (!s.valid(f)) {
      check(v == 0.0);
      continue;
    }
    const Quality q = s.quality_of(f);
    check(q == Quality::kNormal || q == Quality::kReduced || q == Quality::kUnreported);
    if (f == Field::kYaw) {
      check(v >= -kPi && v < kPi);
    } else {
      check(std::fabs(v) <= bound_of(f));
    }
  }
}

bool counters_not_less(const MruCounters& now, const MruCounters& before) {
  return now.frames_ok >= before.frames_ok && now.samples >= before.samples &&
         now.checksum_errors >= before.checksum_errors && now.garbage_bytes >= before.garbage_bytes &&
         now.too_long >= before.too_long && now.malformed >= before.malformed && now.truncated >= before.truncated &&
         now.ignored >= before.ignored && now.bad_fields >= before.bad_fields &&
         now.out_of_range >= before.out_of_range && now.invalid_status >= before.invalid_status &&
         now.sensor_errors >= before.sensor_errors && now.sync_losses >= before.sync_losses;
}

bool same_sample(const MruSample& a, const MruSample& b) {
  if (a.source != b.source || a.valid_mask != b.valid_mask || a.raw_status != b.raw_status || a.quality != b.quality) {
    return false;
  }
  for (std::size_t i = 0; i < kFieldCount; ++i) {
    const auto f = static_cast<Field>(i);
    if (value_of(a, f) != value_of(b, f)) {
      return false;
    }
  }
  return true;
}

MruSample g_kept[kMaxKept];

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) {
    return 0;
  }
  const std::uint8_t mode = data[0];
  const std::uint8_t* stream = data + 1;
  const std::size_t n = size - 1;
  MruParserConfig cfg;
  cfg.protocol = (mode & 1U) != 0U ? Protocol::kEm3000 : Protocol::kNmea;
  cfg.em3000.confirm_every_frame = (mode & 2U) != 0U;

  // Reference: everything in one push() (draining the queue as needed).
  MruParser whole(cfg);
  std::size_t kept = 0;
  {
    std::size_t done = 0;
    while (done < n) {
      const std::size_t used = whole.push(stream + done, n - done, 0);
      check(used <= n - done);
      check(used > 0 || whole.full());
      done += used;
      MruSample s;
      while (whole.pop(&s)) {
        check_sample(s, cfg.protocol, 0);
        if (kept < kMaxKept) {
          g_kept[kept] = s;
        }
        ++kept;
      }
    }
  }
  check(whole.counters().samples == kept);

  // Random chunks with stamps that mostly advance, sometimes repeat or go back.
  MruParser chunked(cfg);
  YawRateEstimator est;
  std::uint32_t rng = 0x9E3779B9U ^ static_cast<std::uint32_t>(mode >> 2U);
  std::int64_t stamp = 1'000'000'000;
  std::size_t done = 0;
  std::size_t popped = 0;
  MruCounters before = chunked.counters();
  while (done < n) {
    rng = rng * 1664525U + 1013904223U;
    const std::size_t chunk_max = 1U + ((rng >> 24U) % 40U);
    const std::size_t chunk = (n - done) < chunk_max ? (n - done) : chunk_max;
    switch ((rng >> 8U) % 8U) {
      case 0:
        break;  // same stamp
      case 1:
        stamp -= 5'000'000;
        break;  // backwards
      case 2:
        stamp += 2'000'000'000;
        break;  // long gap
      default:
        stamp += 20'000'000;
        break;
    }
    std::size_t used_total = 0;
    while (used_total < chunk) {
      const bool was_full = chunked.full();
      const std::size_t used = chunked.push(stream + done + used_total, chunk - used_total, stamp);
      check(used <= chunk - used_total);
      check(used > 0 || was_full);
      used_total += used;
      MruSample s;
      while (chunked.pop(&s)) {
        check_sample(s, cfg.protocol, stamp);
        if (popped < kMaxKept && popped < kept) {
          check(same_sample(s, g_kept[popped]));
        }
        ++popped;
        (void)est.update(s);
        check(std::isfinite(est.rate_rad_s()));
        check(std::fabs(est.rate_rad_s()) <= est.config().max_rate_rad_s + kEps);
        check(std::isfinite(est.unwrapped_yaw_rad()));
      }
      check(counters_not_less(chunked.counters(), before));
      before = chunked.counters();
    }
    done += chunk;
  }
  check(popped == kept);
  check(chunked.counters().samples == popped);

  // The number parser on raw slices: no crash, finite results.
  for (std::size_t i = 0; i + 1 < n && i < 64; ++i) {
    const std::size_t len = stream[i] % 24U;
    if (i + 1 + len > n) {
      break;
    }
    double v = 0.0;
    const char* b = reinterpret_cast<const char*>(stream + i + 1);
    if (parse_decimal(b, b + len, &v) == NumberError::kOk) {
      check(std::isfinite(v));
    }
  }
  return 0;
}
