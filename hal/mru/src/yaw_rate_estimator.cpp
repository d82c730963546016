#include "rov/mru/yaw_rate_estimator.hpp"

#include <cmath>

namespace rov::mru {
namespace {

/// Wraps an angle difference to [-pi, pi) [rad].
double wrap_pi(double a) {
  constexpr double kTwoPi = 2.0 * kPi;
  double w = std::fmod(a + kPi, kTwoPi);
  if (w < 0.0) {
    w += kTwoPi;
  }
  return w - kPi;
}

}  // namespace

YawRateConfigError YawRateEstimator::configure(const YawRateEstimatorConfig& config) {
  if (!std::isfinite(config.time_constant_s) || !std::isfinite(config.max_gap_s) ||
      !std::isfinite(config.max_rate_rad_s)) {
    return YawRateConfigError::kNonFinite;
  }
  if (config.time_constant_s < 0.0) {
    return YawRateConfigError::kTimeConstantNegative;
  }
  if (config.max_gap_s <= 0.0) {
    return YawRateConfigError::kMaxGapNotPositive;
  }
  if (config.max_rate_rad_s <= 0.0) {
    return YawRateConfigError::kMaxRateNotPositive;
  }
  config_ = config;
  reset();
  return YawRateConfigError::kOk;
}

void YawRateEstimator::reset() {
  started_ = false;
  valid_ = false;
  rate_ = 0.0;
  unwrapped_ = 0.0;
  last_yaw_ = 0.0;
  last_stamp_ns_ = 0;
}

void YawRateEstimator::restart(double yaw_rad, std::int64_t stamp_ns) {
  started_ = true;
  valid_ = false;
  rate_ = 0.0;
  last_yaw_ = yaw_rad;
  unwrapped_ = yaw_rad;
  last_stamp_ns_ = stamp_ns;
}

YawRateUpdate YawRateEstimator::update(const MruSample& s) {
  if (!s.valid(Field::kYaw)) {
    return YawRateUpdate::kNoYaw;
  }
  return update(s.yaw_rad, s.stamp_ns);
}

YawRateUpdate YawRateEstimator::update(double yaw_rad, std::int64_t stamp_ns) {
  if (!std::isfinite(yaw_rad)) {
    return YawRateUpdate::kNonFinite;
  }
  if (!started_) {
    restart(yaw_rad, stamp_ns);
    return YawRateUpdate::kStarted;
  }
  if (stamp_ns == last_stamp_ns_) {
    return YawRateUpdate::kDuplicateStamp;
  }
  if (stamp_ns < last_stamp_ns_) {
    restart(yaw_rad, stamp_ns);
    return YawRateUpdate::kRestarted;
  }
  // Unsigned difference: no signed overflow whatever the stamps.
  const std::uint64_t dt_ns = static_cast<std::uint64_t>(stamp_ns) - static_cast<std::uint64_t>(last_stamp_ns_);
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  if (dt_s > config_.max_gap_s) {
    restart(yaw_rad, stamp_ns);
    return YawRateUpdate::kRestarted;
  }
  const double step = wrap_pi(yaw_rad - last_yaw_);
  const double raw_rate = step / dt_s;
  if (!std::isfinite(raw_rate) || std::fabs(raw_rate) > config_.max_rate_rad_s) {
    restart(yaw_rad, stamp_ns);
    return YawRateUpdate::kRestarted;
  }
  if (!valid_) {
    rate_ = raw_rate;
    valid_ = true;
  } else {
    const double alpha = config_.time_constant_s > 0.0 ? -std::expm1(-dt_s / config_.time_constant_s) : 1.0;
    rate_ += alpha * (raw_rate - rate_);
  }
  unwrapped_ += step;
  last_yaw_ = yaw_rad;
  last_stamp_ns_ = stamp_ns;
  return YawRateUpdate::kRate;
}

}  // namespace rov::mru
