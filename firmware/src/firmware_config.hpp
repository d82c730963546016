// rov_firmware's configuration file (TOML). firmware/rov_firmware.toml is the documented
// example (and, with the installed vehicle path, the package's
// /etc/rov-firmware/rov_firmware.toml). Every error names the file, the line and the key;
// the firmware does not start on any error.
#pragma once

#include <cstdint>
#include <string>

#include "operator_port.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/config/vehicle.hpp"

namespace rov::fw {

/// [mavlink]: the operator link (MAVLink 2 over UDP; firmware/src/operator_link.hpp).
struct MavlinkConfig {
  bool enabled = true;
  std::string bind = "0.0.0.0";  ///< numeric IPv4 or IPv6 address to listen on
  int port = 14550;              ///< UDP port (BlueOS's "GCS Server Link" is 0.0.0.0:14550)
  std::string topside;           ///< "" or "IP:PORT": fixed destination (BlueOS: "192.168.2.1:14550")
  int sysid = 1;                 ///< our MAVLink system id (MAV_SYSTEM_ID)
  int compid = 1;                ///< our component id (MAV_COMP_ID_AUTOPILOT1)
  int gcs_sysid = 255;           ///< the only system obeyed (SYSID_MYGCS)
  int rx_budget = 256;           ///< datagrams taken per cycle; the rest wait in the kernel
};

/// [firmware] trigger: what starts a control cycle (firmware/src/rt_loop.hpp).
enum class CycleTrigger : std::uint8_t {
  kMru = 0,    ///< the arrival of a complete MRU sample; the timer only as the fallback
  kTimer = 1,  ///< the free-running period grid (the MRU sample waits for the next deadline)
};

struct FirmwareConfig {
  std::string file;
  rov::config::VehicleDescription vehicle;
  double rate_hz = 50.0;
  CycleTrigger trigger = CycleTrigger::kMru;
  /// mru trigger: a cycle runs on the timer when no sample came this long after the expected
  /// one (the previous sample + one period) [periods].
  double fallback_margin_periods = 0.5;
  /// The telemetry CSV is renamed to FILE.1 (replacing it) and started anew past this size
  /// [bytes]; 0: no limit (logrotate with SIGHUP, firmware/packaging/rov-firmware.logrotate).
  std::uint64_t telemetry_max_bytes = 256ULL << 20;
  int realtime_priority = 80;  ///< SCHED_FIFO priority; 0: do not ask
  std::string command_socket = "/run/rov-firmware/command.sock";
  std::string telemetry_log = "/var/log/rov-firmware/telemetry.csv";
  // [can]
  std::string can_interface = "can0";
  int node_id = 10;
  int command_priority = 7;
  std::int64_t esc_timeout_ns = 300'000'000;
  bool require_escs = true;
  // [mru]
  std::string mru_device = "/dev/ttyUSB0";
  std::uint32_t mru_baud = 115200;
  bool mru_em3000 = false;       ///< false: Seatex NMEA $PSXN,23/24
  bool mru_euler_rates = false;  ///< $PSXN,24 carries Euler-angle rates, not body rates
  // [controller]
  rov::config::ControllerSettings controller;
  // [pilot]: the operator parameters' values at start, and the mode at start.
  OperatorParams pilot;
  FlightMode initial_mode = FlightMode::kStabilize;
  // [mavlink]
  MavlinkConfig mavlink;
};

/// Loads and validates. On failure: false and one line "FILE:LINE: KEY: what is wrong".
bool load_firmware_config(const std::string& path, FirmwareConfig& out, std::string& error);

}  // namespace rov::fw
