// A scenario's [[pilot]] rows and the pilot's decisions per 25 Hz tick, without a clock, a
// socket or a MAVLink encoder: `rov_sim hil --mavlink` (pilot.hpp) sends them over UDP to a
// real rov_firmware, `rov_sim scenario` (scenario.hpp) hands them to the firmware's application
// in the same process.
//
//   [[pilot]]                 # from scenario time t_s [s] until the next row
//   t_s = 2.0                 # rows in increasing time order
//   mode = "STABILIZE"        # optional: one COMMAND_LONG MAV_CMD_DO_SET_MODE (176, param1 =
//                             # CUSTOM_MODE_ENABLED, param2 = ArduSub mode number) when the row
//                             # starts. MANUAL, STABILIZE, ACRO, ALT_HOLD, AUTO, GUIDED, CIRCLE,
//                             # SURFACE, POSHOLD, MOTOR_DETECT, SURFTRAK
//   arm = true                # optional: one COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM (400),
//                             # param1 1 (arm) / 0 (disarm), after the mode command
//   x = 0                     # sticks as QGroundControl sends them: x forward, y right,
//   y = 0                     # r yaw right in [-1000, 1000]; z 0..1000, 500 = neutral
//   z = 500                   # (each row gives all sticks; an absent one is neutral)
//   r = 0
//   buttons = 0               # bit i = joystick button i (0..31: 0-15 in buttons, 16-31 in
//                             # buttons2), held for the row (the firmware acts on press edges)
//   stop_sticks = false       # true: no MANUAL_CONTROL from this row on (a later row may set
//   stop_heartbeat = false    # false again); likewise no HEARTBEAT (failsafe drills)
//
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rov::sim::hil {

struct PilotRow {
  double t_s = 0.0;
  bool has_mode = false;
  std::uint32_t mode = 0;  ///< ArduSub custom mode number
  std::string mode_name;   ///< as written
  int arm = -1;            ///< -1 no command, 0 disarm, 1 arm
  std::int16_t x = 0, y = 0, z = 500, r = 0;
  std::uint32_t buttons = 0;
  bool stop_sticks = false;  ///< in effect for this row (inherited unless the row says)
  bool stop_heartbeat = false;
};

struct PilotSpec {
  std::vector<PilotRow> rows;
};

/// ArduSub mode name (upper case, as in QGroundControl's list) -> number. False if unknown.
bool ardusub_mode(const std::string& name, std::uint32_t& out);

/// Reads the [[pilot]] tables of a scenario file (optional). False and a one-line error
/// "FILE:LINE: pilot[i].KEY: what is wrong".
bool load_pilot_spec(const std::string& path, PilotSpec& out, std::string& error);

/// What the pilot sends at scenario time t (t < 0: before scenario time 0).
struct PilotInput {
  std::int16_t x = 0, y = 0, z = 500, r = 0;
  std::uint32_t buttons = 0;
  bool send_sticks = true;
  bool send_heartbeat = true;
};
PilotInput pilot_input_at(const PilotSpec& spec, double t);

/// The pilot's decisions per 25 Hz tick, without a clock or a socket (Pilot::run and the unit
/// tests drive it): tick k (from 0 at the start of the run) at scenario time t (< 0 before
/// scenario time 0) sends, in this order, the mode and arm commands of every row that started
/// since the last tick (t >= 0 only), a HEARTBEAT when k % 25 == 0 (unless stop_heartbeat),
/// then MANUAL_CONTROL (unless stop_sticks).
struct PilotDatagram {
  enum Kind : std::uint8_t { kManualControl = 0, kHeartbeat = 1, kCommandLong = 2 };
  Kind kind = kManualControl;
  PilotInput in;              ///< the sticks in effect (all kinds)
  std::uint16_t command = 0;  ///< kCommandLong: 176 DO_SET_MODE or 400 COMPONENT_ARM_DISARM
  float param1 = 0.0F, param2 = 0.0F;
  const PilotRow* row = nullptr;  ///< kCommandLong: the row it came from
};
class PilotSchedule {
 public:
  static constexpr std::int64_t kTickNs = 40'000'000;  ///< QGroundControl's 25 Hz joystick rate
  static constexpr int kTicksPerHeartbeat = 25;        ///< 1 Hz
  static constexpr std::size_t kMaxPerTick = 16;
  explicit PilotSchedule(const PilotSpec& spec) : spec_(spec) {}
  /// Fills out[0..n) (n <= cap; rows beyond cap wait for the next tick); returns n.
  std::size_t tick(std::int64_t k, double t, PilotDatagram* out, std::size_t cap);

 private:
  const PilotSpec& spec_;
  std::size_t next_row_ = 0;  ///< first row whose commands have not gone out
};

}  // namespace rov::sim::hil
