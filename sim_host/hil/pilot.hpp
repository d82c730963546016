// The pilot of `rov_sim hil --mavlink HOST:PORT`: a ground station as QGroundControl is one
// for ArduSub (/work/shared/operator-and-navigation.md A1), flying the firmware from the
// scenario file's [[pilot]] tables over MAVLink 2 on UDP. Messages are encoded by the C
// library generated from the pinned pymavlink (target rov_mavlink_c), not by the
// firmware's own code.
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
// Timing: on the simulator's CLOCK_MONOTONIC, from the start of `rov_sim hil`: MANUAL_CONTROL
// at QGroundControl's 25 Hz (start + k * 40 ms), HEARTBEAT (MAV_TYPE_GCS 6, MAV_AUTOPILOT_INVALID
// 8, base_mode MAV_MODE_MANUAL_ARMED 192 like QGroundControl, system_status ACTIVE) at 1 Hz
// (every 25th tick), from system 255 component 190 (QGroundControl's ids), addressed to
// system 1 component 1. Before scenario time 0 (the arm by the command-socket operator, or
// the start without --command-socket) the sticks are neutral. A row's commands go out at
// the first tick at or after its t_s. The vehicle's replies (to the pilot's UDP port) are
// parsed: HEARTBEAT, COMMAND_ACK, STATUSTEXT and NAMED_VALUE_FLOAT are logged, everything is
// counted.
//
// Logs (in --out, written at the end): NAME_pilot.csv, one row per datagram sent:
//   mono_ns,real_ns,t,msg,x,y,z,r,buttons,command,param1,param2,len
// (t: scenario time, nan before 0; msg MANUAL_CONTROL | HEARTBEAT | COMMAND_LONG), and
// NAME_pilot_rx.csv, one row per logged message received:
//   mono_ns,real_ns,t,sysid,compid,msg,a,b,c,text
// HEARTBEAT a=base_mode b=custom_mode c=system_status; COMMAND_ACK a=command b=result;
// STATUSTEXT a=severity text; NAMED_VALUE_FLOAT a=value text=name (text CSV-quoted).
#pragma once

#include <netinet/in.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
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

/// MAVLink 2 framing with the generated C library (one sequence counter per encoder).
/// Each returns the datagram's length (0 if it does not fit in `cap`).
struct PilotIds {
  std::uint8_t gcs_sysid = 255;
  std::uint8_t gcs_compid = 190;  ///< MAV_COMP_ID_MISSIONPLANNER, QGroundControl's
  std::uint8_t target_sysid = 1;
  std::uint8_t target_compid = 1;
};
class PilotEncoder {
 public:
  explicit PilotEncoder(PilotIds ids = {}) : ids_(ids) {}
  std::size_t manual_control(const PilotInput& in, std::uint8_t* buf, std::size_t cap);
  std::size_t heartbeat(std::uint8_t* buf, std::size_t cap);
  std::size_t command_long(std::uint16_t command, float param1, float param2, std::uint8_t* buf, std::size_t cap);
  std::size_t set_mode(std::uint32_t custom_mode, std::uint8_t* buf, std::size_t cap) {
    return command_long(176, 1.0F, static_cast<float>(custom_mode), buf, cap);  // MAV_CMD_DO_SET_MODE
  }
  std::size_t arm_disarm(bool arm, std::uint8_t* buf, std::size_t cap) {
    return command_long(400, arm ? 1.0F : 0.0F, 0.0F, buf, cap);  // MAV_CMD_COMPONENT_ARM_DISARM
  }
  /// Any datagram of the schedule.
  std::size_t encode(const PilotDatagram& d, std::uint8_t* buf, std::size_t cap);
  [[nodiscard]] const PilotIds& ids() const { return ids_; }

 private:
  std::size_t finish(void* msg, std::uint8_t* buf, std::size_t cap);
  PilotIds ids_;
  std::uint8_t seq_ = 0;
};

/// "HOST:PORT" (IPv4 address or name) -> address. Empty string on success, else why not.
std::string parse_udp_endpoint(const std::string& text, sockaddr_in& out);

/// The pilot's thread body and logs (see the top of this file).
class Pilot {
 public:
  Pilot(const PilotSpec& spec, sockaddr_in dest, std::string dest_text);
  ~Pilot();
  Pilot(const Pilot&) = delete;
  Pilot& operator=(const Pilot&) = delete;

  /// Opens the UDP socket and reserves the logs for `max_run_s` seconds. Empty on success.
  std::string open(double max_run_s);
  /// Runs until stop(): ticks on start_ns + k * 40 ms; `t0_ns()` gives scenario time 0
  /// (0 while unknown).
  void run(std::int64_t start_ns, const std::function<std::int64_t()>& t0_ns);
  void stop() { stop_.store(true); }
  /// One summary line (no newline).
  [[nodiscard]] std::string summary() const;
  /// Writes BASE_pilot.csv and BASE_pilot_rx.csv. Empty string on success.
  [[nodiscard]] std::string write_logs(const std::string& base) const;

 private:
  struct TxRow {
    std::int64_t mono_ns;
    double t;
    PilotDatagram d;
    std::uint16_t len;
  };
  struct RxRow {
    std::int64_t mono_ns;
    double t;
    std::uint8_t sysid, compid;
    std::uint32_t msgid;
    double a, b, c;
    char text[51];
  };
  void send(const PilotDatagram& d, std::int64_t now, double t);
  void receive(std::int64_t now, double t);

  const PilotSpec& spec_;
  sockaddr_in dest_;
  std::string dest_text_;
  int fd_ = -1;
  PilotEncoder enc_;
  PilotSchedule sched_;
  std::atomic<bool> stop_{false};
  std::int64_t real_offset_ = 0;
  std::vector<TxRow> tx_;
  std::vector<RxRow> rx_;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> rx_counts_;  // msgid -> count (first 64 ids)
  std::uint64_t n_sticks_ = 0, n_heartbeats_ = 0, n_commands_ = 0, send_errors_ = 0;
  std::uint64_t rx_datagrams_ = 0, rx_messages_ = 0, rx_other_sysid_ = 0, rx_parse_errors_ = 0;
  std::uint64_t rx_log_full_ = 0;
  std::uint8_t last_base_mode_ = 0xFF;
  std::uint32_t last_custom_mode_ = 0xFFFFFFFFU;
};

}  // namespace rov::sim::hil
