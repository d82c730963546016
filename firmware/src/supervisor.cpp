#include "supervisor.hpp"

#include <cstdio>
#include <cstring>

namespace rov::fw {

const char* alarm_names(std::uint32_t bits, char* buf, std::size_t n) {
  static constexpr const char* kNames[] = {"motion_stale", "esc_silent", "overrun",    "nonfinite",
                                           "bus_off",      "allocation", "mru_frozen", "esc_not_following"};
  if (n == 0) return buf;
  buf[0] = '\0';
  std::size_t used = 0;
  for (std::size_t i = 0; i < sizeof kNames / sizeof kNames[0]; ++i) {
    if ((bits & (1U << i)) == 0U) continue;
    const int w = std::snprintf(buf + used, n - used, "%s%s", used > 0 ? "," : "", kNames[i]);
    if (w < 0 || static_cast<std::size_t>(w) >= n - used) break;
    used += static_cast<std::size_t>(w);
  }
  if (used == 0) std::snprintf(buf, n, "none");
  return buf;
}

bool Supervisor::esc_alive(const SupervisorInputs& in, std::size_t j) const {
  return in.esc_ever_seen[j] && in.now_ns - in.esc_last_seen_ns[j] <= c_.esc_timeout_ns;
}

const char* Supervisor::request_arm(const SupervisorInputs& in) {
  if (in.motion_stale) return "no valid motion data";
  if (in.motion_frozen) return "motion data frozen";
  if (c_.escs_required) {
    for (std::size_t j = 0; j < c_.thrusters; ++j) {
      if (!esc_alive(in, j)) return "an ESC is not reporting";
    }
  }
  if (!allocation_ok_) return "too few working thrusters";
  if (in.bus_off) return "CAN bus-off";
  state_ = ArmState::kArmed;
  disarm_reason_ = "";
  return nullptr;
}

void Supervisor::clear(const SupervisorInputs& in) {
  for (std::size_t j = 0; j < c_.thrusters; ++j) {
    if (esc_alive(in, j) && !in.esc_not_following[j]) failed_ &= ~(1U << j);
  }
  latched_ = active_;
}

SupervisorOutput Supervisor::update(const SupervisorInputs& in) {
  SupervisorOutput out;
  std::uint32_t a = 0;
  if (in.motion_stale) a |= kAlarmMotionStale;
  if (in.motion_frozen) a |= kAlarmMruFrozen;
  if (in.overrun) {
    a |= kAlarmOverrun;
    ++overruns_;
  }
  if (in.nonfinite) a |= kAlarmNonFinite;
  if (in.bus_off) a |= kAlarmBusOff;
  if (c_.escs_required && in.now_ns - start_ns_ > c_.esc_timeout_ns) {
    for (std::size_t j = 0; j < c_.thrusters; ++j) {
      const bool silent = !esc_alive(in, j);
      if (silent) a |= kAlarmEscSilent;
      if (in.esc_not_following[j]) a |= kAlarmEscNotFollowing;
      if ((silent || in.esc_not_following[j]) && (failed_ & (1U << j)) == 0U) {
        failed_ |= 1U << j;
        out.failed_changed = true;
      }
    }
  }
  if (!allocation_ok_) a |= kAlarmAllocation;
  active_ = a;
  latched_ |= a;
  if (state_ == ArmState::kArmed) {
    const char* why = nullptr;
    if (in.motion_stale) why = "motion data stale";
    if (in.motion_frozen) why = "motion data frozen";
    if (!allocation_ok_) why = "too few working thrusters";
    if (in.bus_off) why = "CAN bus-off";
    if (why != nullptr) {
      state_ = ArmState::kDisarmed;
      disarm_reason_ = why;
      out.disarmed_now = true;
    }
  }
  out.control = state_ == ArmState::kArmed;
  return out;
}

}  // namespace rov::fw
