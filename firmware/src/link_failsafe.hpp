// The operator-link failsafes, ArduSub's semantics (hal/mavlink/README.md, "Failsafes", [FS],
// [PAR]), as pure logic fed with the times of accepted link traffic:
//
//  - pilot input: armed and no accepted MANUAL_CONTROL for FS_PILOT_TIMEOUT (3 s) ->
//    neutral sticks (hold attitude and heading) and FS_PILOT_INPUT (default disarm;
//    warn: keep holding, say so), STATUSTEXT "Lost manual control"; sticks again -> clear.
//  - GCS heartbeat: armed and no HEARTBEAT from the GCS sysid for FS_GCS_TIMEOUT (5 s) ->
//    FS_GCS_ENABLE (default disarm), STATUSTEXT "GCS heartbeat lost", once per loss.
//
// Only traffic the link accepted (the configured GCS sysid, addressed to us) feeds the
// timers; the local maintenance socket does not. Both timers are measured from the later
// of the last traffic and the arming, so arming is never followed by an instant failsafe.
//
// No GCS ever seen (no accepted heartbeat or sticks since start): neither failsafe acts,
// as in ArduSub's GCS failsafe. The vehicle was then armed from the maintenance socket
// (bench or tank work with a local operator), there is no link whose loss could be
// detected, and disarming it after 3 s would make that work impossible; the MRU, ESC,
// bus and non-finite failsafes still apply. Once a GCS has been seen, both failsafes stay
// in force until the firmware restarts, so a tether that drops is always caught.
#pragma once

#include <cstdint>

#include "operator_port.hpp"

namespace rov::fw {

class LinkFailsafe {
 public:
  struct Output {
    bool neutral_sticks = false;  ///< pilot input lost: use neutral sticks
    bool disarm = false;          ///< act now: disarm
    bool pilot_lost_now = false;  ///< the pilot-input failsafe fired this cycle
    bool pilot_back_now = false;  ///< sticks came back after a loss
    bool gcs_lost_now = false;    ///< the GCS failsafe fired this cycle
  };

  void on_heartbeat(std::int64_t now_ns) {
    last_hb_ns_ = now_ns;
    seen_ = true;
    hb_seen_ = true;
  }
  void on_sticks(std::int64_t now_ns) {
    last_sticks_ns_ = now_ns;
    seen_ = true;
    sticks_seen_ = true;
  }
  /// The vehicle armed at now_ns: the timers run from here at the earliest.
  void on_arm(std::int64_t now_ns) {
    armed_at_ns_ = now_ns;
    pilot_lost_ = false;
    gcs_lost_ = false;
  }

  Output update(std::int64_t now_ns, bool armed, const OperatorParams& p);

  [[nodiscard]] bool gcs_seen() const { return seen_; }
  [[nodiscard]] bool pilot_lost() const { return pilot_lost_; }
  [[nodiscard]] bool gcs_lost() const { return gcs_lost_; }
  /// Age of the last heartbeat / sticks [ns]; -1 if never.
  [[nodiscard]] std::int64_t heartbeat_age_ns(std::int64_t now_ns) const {
    return hb_seen_ ? now_ns - last_hb_ns_ : -1;
  }
  [[nodiscard]] std::int64_t sticks_age_ns(std::int64_t now_ns) const {
    return sticks_seen_ ? now_ns - last_sticks_ns_ : -1;
  }

 private:
  std::int64_t last_hb_ns_ = 0;
  std::int64_t last_sticks_ns_ = 0;
  std::int64_t armed_at_ns_ = 0;
  bool seen_ = false;
  bool hb_seen_ = false;
  bool sticks_seen_ = false;
  bool pilot_lost_ = false;
  bool gcs_lost_ = false;
};

}  // namespace rov::fw
