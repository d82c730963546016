// The host-in-the-loop additions to a scenario file: a [hil] table and [[fault]] tables,
// read with the same "FILE:LINE: KEY: what is wrong" errors as the rest of the loader
// (rov_sim scenario ignores both tables). Keys:
//
//   [hil]
//   arm_at_s = 1.0          # wall-clock seconds after start at which the simulator arms the
//                           # firmware (with --command-socket); scenario time 0 is that arm
//   esc_node_base = 30      # DroneCAN node id of ESC index 0 (index i: base + i), 1..127
//   esc_rate_hz = 20.0      # esc.Status rate per ESC node
//   esc_timeout_s = 0.5     # no RawCommand for this long: the ESC stops (thrust 0)
//
//   [[fault]]               # at scenario time t_s [s], for duration_s [s] (0: to the end)
//   t_s = 10.0
//   duration_s = 2.0
//   kind = "mru_silent"     # no telegrams
//        | "mru_garbage"    # random bytes (and sentences with bad checksums) instead of telegrams
//        | "mru_frozen"     # telegrams keep the values of the fault's start
//        | "esc_silent"     # ESC `esc` (index) publishes nothing and its motor stops
//        | "esc_stuck"      # ESC `esc` holds thrust_n [N], whatever it is commanded
//        | "bus_flood"      # rate_hz [Hz] frames of priority `priority` (default 0, highest)
//        | "dvl_lost_lock"  # the simulated DVL (--dvl) reports velocity_valid false
//        | "dvl_disconnect" # the DVL's TCP server closes its connections and refuses new ones
//                           # (listening socket closed) until the window ends
//        | "depth_silent"   # the simulated Bar30 (--depth-i2c, depth_i2c.hpp) reads ADC 0, the
//                           # MS5837's "no conversion result": the firmware's depth goes stale
//                           # (without --depth-i2c: no effect)
//   esc = 2                 # esc_silent, esc_stuck: ESC index (0-based, RawCommand index)
//   thrust_n = 10.0         # esc_stuck
//   rate_hz = 2000.0        # bus_flood (default 2000)
//   priority = 0            # bus_flood
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rov::sim::hil {

enum class FaultKind : std::uint8_t {
  kMruSilent,
  kMruGarbage,
  kMruFrozen,
  kEscSilent,
  kEscStuck,
  kBusFlood,
  kDvlLostLock,
  kDvlDisconnect,
  kDepthSilent,
};

const char* to_string(FaultKind k);

struct Fault {
  FaultKind kind = FaultKind::kMruSilent;
  double t_s = 0.0;         ///< start, scenario time [s]
  double duration_s = 0.0;  ///< [s]; 0: until the end of the run
  int esc = -1;             ///< ESC index for esc_silent / esc_stuck
  double thrust_n = 0.0;    ///< esc_stuck [N]
  double rate_hz = 2000.0;  ///< bus_flood [Hz]
  int priority = 0;         ///< bus_flood CAN priority (0 = highest)

  [[nodiscard]] bool active(double t) const { return t >= t_s && (duration_s <= 0.0 || t < t_s + duration_s); }
};

struct HilSpec {
  double arm_at_s = 1.0;
  int esc_node_base = 30;
  double esc_rate_hz = 20.0;
  double esc_timeout_s = 0.5;
  /// [hil] operator_mode: the flight mode the command-socket operator selects right after the
  /// arm ("" none; MANUAL, STABILIZE, ALT_HOLD, POSHOLD). With ALT_HOLD or POSHOLD it arms only
  /// once the firmware has the depth (position) the mode needs, and sends the first set-point's
  /// depth and each later change (`depth M`), as it sends the headings.
  std::string operator_mode;
  std::vector<Fault> faults;
};

/// Reads [hil] and [[fault]] of a scenario file (both optional). `esc_count`: the number of
/// ESC indices of the vehicle (an `esc` index must be below it). False and a one-line error
/// naming the file, the line and the key.
bool load_hil_spec(const std::string& path, std::size_t esc_count, HilSpec& out, std::string& error);

}  // namespace rov::sim::hil
