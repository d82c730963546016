#include "motor_test.hpp"

#include <cmath>

namespace rov::fw {

const char* to_string(MotorTestEnd e) {
  switch (e) {
    case MotorTestEnd::kNone:
      return "none";
    case MotorTestEnd::kTimeout:
      return "timeout";
    case MotorTestEnd::kStopped:
      return "stopped";
    case MotorTestEnd::kArmed:
      return "armed";
    case MotorTestEnd::kReplaced:
      return "replaced";
    case MotorTestEnd::kRefused:
      return "refused";
  }
  return "?";
}

void MotorTest::configure(const rov::core::ThrustCurve<double>* curves, std::size_t count) {
  if (active_) end(MotorTestEnd::kStopped);
  count_ = curves == nullptr ? 0 : (count > kMaxThrusters ? kMaxThrusters : count);
  for (std::size_t i = 0; i < count_; ++i) curves_[i] = curves[i];
}

void MotorTest::end(MotorTestEnd why) {
  active_ = false;
  motor_ = 0;
  throttle_pct_ = 0.0;
  thrust_n_ = 0.0;
  last_end_ = why;
}

const char* MotorTest::start(int motor, double throttle_pct, double seconds, std::int64_t now_ns, bool armed,
                             double max_pct, double max_s) {
  const char* why = nullptr;
  if (max_pct > 100.0) max_pct = 100.0;                  // the ESC command range
  if (max_s > kHardMaxSeconds) max_s = kHardMaxSeconds;  // keeps the deadline arithmetic in range
  if (armed) {
    why = "vehicle is armed";
  } else if (motor < 1 || static_cast<std::size_t>(motor) > count_) {
    why = "no such motor";
  } else if (!std::isfinite(throttle_pct) || !std::isfinite(seconds)) {
    why = "throttle or time not finite";
  } else if (!std::isfinite(max_pct) || !std::isfinite(max_s) || max_pct < 0.0 || max_s <= 0.0) {
    why = "MOT_TEST_* limits invalid";
  } else if (std::fabs(throttle_pct) > max_pct) {
    why = "throttle > MOT_TEST_MAX_PCT";
  } else if (seconds <= 0.0) {
    why = "time must be > 0 s";
  } else if (seconds > max_s) {
    why = "time above MOT_TEST_MAX_S";
  }
  if (why != nullptr) {
    if (active_) end(MotorTestEnd::kRefused);
    return why;
  }
  if (active_) end(MotorTestEnd::kReplaced);
  const auto j = static_cast<std::size_t>(motor - 1);
  active_ = true;
  motor_ = motor;
  throttle_pct_ = throttle_pct;
  thrust_n_ = curves_[j].thrust(throttle_pct / 100.0);
  deadline_ns_ = now_ns + static_cast<std::int64_t>(std::llround(seconds * 1e9));
  return nullptr;
}

void MotorTest::stop() {
  if (active_) end(MotorTestEnd::kStopped);
}

bool MotorTest::update(std::int64_t now_ns, bool armed) {
  if (!active_) return false;
  if (armed) {
    end(MotorTestEnd::kArmed);
  } else if (now_ns >= deadline_ns_) {
    end(MotorTestEnd::kTimeout);
  }
  return active_;
}

bool MotorTest::setpoints(std::int64_t now_ns, bool armed, rov::hal::ThrusterSetpoints& out) {
  const bool on = update(now_ns, armed);
  out.count = count_;
  for (auto& f : out.thrust) f = 0.0;
  if (on) out.thrust[static_cast<std::size_t>(motor_ - 1)] = thrust_n_;
  return on;
}

}  // namespace rov::fw
