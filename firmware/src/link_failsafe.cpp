#include "link_failsafe.hpp"

#include <algorithm>
#include <cmath>

namespace rov::fw {

namespace {

std::int64_t to_ns(double s) {
  if (!std::isfinite(s) || s <= 0.0) return 0;
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

}  // namespace

LinkFailsafe::Output LinkFailsafe::update(std::int64_t now_ns, bool armed, const OperatorParams& p) {
  Output out;
  if (!armed || !seen_) {
    // Disarmed: nothing to protect; a loss is judged afresh at the next arming.
    if (pilot_lost_ && sticks_seen_ && now_ns - last_sticks_ns_ < to_ns(p.fs_pilot_timeout_s)) pilot_lost_ = false;
    gcs_lost_ = false;
    return out;
  }
  // Pilot input.
  if (p.fs_pilot_input != FailsafeAction::kDisabled) {
    const std::int64_t since = std::max(sticks_seen_ ? last_sticks_ns_ : armed_at_ns_, armed_at_ns_);
    const bool lost = now_ns - since >= to_ns(p.fs_pilot_timeout_s);
    if (lost && !pilot_lost_) {
      pilot_lost_ = true;
      out.pilot_lost_now = true;
      if (p.fs_pilot_input == FailsafeAction::kDisarm) out.disarm = true;
    } else if (!lost && pilot_lost_) {
      pilot_lost_ = false;
      out.pilot_back_now = true;
    }
    out.neutral_sticks = pilot_lost_;
  } else if (pilot_lost_) {
    pilot_lost_ = false;
  }
  // GCS heartbeat.
  if (p.fs_gcs != FailsafeAction::kDisabled) {
    const std::int64_t since = std::max(hb_seen_ ? last_hb_ns_ : armed_at_ns_, armed_at_ns_);
    const bool lost = now_ns - since >= to_ns(p.fs_gcs_timeout_s);
    if (lost && !gcs_lost_) {
      gcs_lost_ = true;
      out.gcs_lost_now = true;
      if (p.fs_gcs == FailsafeAction::kDisarm) out.disarm = true;
    } else if (!lost) {
      gcs_lost_ = false;
    }
  }
  return out;
}

}  // namespace rov::fw
