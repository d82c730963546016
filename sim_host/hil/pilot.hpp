// The pilot of `rov_sim hil --mavlink HOST:PORT`: a ground station as QGroundControl is one
// for ArduSub (hal/mavlink/README.md, "What the ground station sends"), flying the firmware from the
// scenario file's [[pilot]] tables over MAVLink 2 on UDP. Messages are encoded by the C
// library generated from the pinned pymavlink (target rov_mavlink_c), not by the
// firmware's own code.
//
// The [[pilot]] rows and the 25 Hz schedule: pilot_schedule.hpp (also flown by `rov_sim scenario`).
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

#include "pilot_schedule.hpp"

namespace rov::sim::hil {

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
