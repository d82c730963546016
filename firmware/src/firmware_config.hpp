// rov_firmware's configuration file (TOML). firmware/rov_firmware.toml is the documented
// example (and, with the installed vehicle path, the package's
// /etc/rov-firmware/rov_firmware.toml). Every error names the file, the line and the key;
// the firmware does not start on any error.
#pragma once

#include <cstdint>
#include <string>

#include "esc_follow_monitor.hpp"
#include "operator_port.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/config/toml_reader.hpp"
#include "rov/config/vehicle.hpp"
#include "rov/mru/freeze_monitor.hpp"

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

/// [depth]: the Blue Robotics Bar30 (MS5837-30BA) on Linux I2C (hal/linux_i2c, hal/ms5837).
struct DepthSettings {
  bool enabled = false;
  std::string device = "/dev/i2c-1";    ///< i2c-dev node of the sensor's bus
  int address = 0x76;                   ///< 7-bit I2C address (hal/ms5837/DATASHEET.md, "I2C interface and commands")
  bool smbus = true;                    ///< I2C_SMBUS transfers (true) or plain I2C_RDWR (false)
  int osr = 1024;                       ///< oversampling 256..8192 (ArduPilot uses 1024, same section)
  double fluid_density_kg_m3 = 997.0;   ///< fresh 997, sea 1029 (DATASHEET.md, "Pressure to depth")
  double surface_pressure_pa = 0.0;     ///< > 0: fixed surface pressure; 0: the mean of the first second on deck [Pa]
  double max_vertical_speed_m_s = 3.0;  ///< faster depth changes are implausible and not used [m/s]
};

/// [dvl]: the Water Linked DVL A50 (hal/linux_tcp, hal/dvl).
struct DvlSettings {
  bool enabled = false;
  bool serial = false;                     ///< transport: "tcp" (JSON, port 16171) or "serial" (wrz)
  std::string address = "192.168.194.95";  ///< numeric IPv4/IPv6 (A50 static fallback, hal/dvl/PROTOCOL.md)
  int port = 16171;
  std::string device;                            ///< serial transport: the tty
  std::uint32_t baud = 115200;                   ///< serial transport (hal/dvl/PROTOCOL.md, "Serial protocol")
  double mounting_rpy_deg[3] = {0.0, 0.0, 0.0};  ///< DVL axes in body axes [deg]
  double lever_arm_m[3] = {0.0, 0.0, 0.0};       ///< DVL head from the vehicle origin, body axes [m]
  double receive_timeout_s = 3.0;                ///< silent this long: reconnect [s] (BlueOS 3 s: core/NAVIGATION.md)
};

/// [nav]: the navigation filter (core/include/rov/core/nav_filter.hpp).
struct NavSettings {
  double q_xy_m2_s3 = 0.02;      ///< horizontal white-acceleration PSD [m^2/s^3]
  double q_z_m2_s3 = 0.02;       ///< vertical white-acceleration PSD [m^2/s^3]
  double depth_std_m = 0.01;     ///< depth measurement std [m]
  double depth_timeout_s = 0.5;  ///< depth invalid this long after the last accepted sample [s]
  double xy_std_max_m = 1.0;     ///< position control offered while the horizontal std <= this [m]
  double xy_std_resume_m = 0.8;  ///< ... and again only once it is back below this [m]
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
  /// Learned estimates (estimate_store.hpp); empty: not kept across restarts.
  std::string state_file = "/var/lib/rov-firmware/estimates.txt";
  double state_save_interval_s = 300.0;  ///< while armed, the estimates are saved this often [s]
  // [can]
  std::string can_interface = "can0";
  int node_id = 10;
  int command_priority = 7;
  std::int64_t esc_timeout_ns = 300'000'000;
  bool require_escs = true;
  /// [can] follow_*: does each ESC follow its command (esc_follow_monitor.hpp)?
  EscFollowConfig esc_follow{};
  // [mru]
  std::string mru_device = "/dev/ttyUSB0";
  std::uint32_t mru_baud = 115200;
  bool mru_em3000 = false;       ///< false: Seatex NMEA $PSXN,23/24
  bool mru_euler_rates = false;  ///< $PSXN,24 carries Euler-angle rates, not body rates
  /// Frozen-MRU detection ([mru] freeze_*; hal/mru/freeze_monitor.hpp).
  rov::mru::FreezeMonitorConfig mru_freeze{};
  // [depth], [dvl], [nav]
  DepthSettings depth;
  DvlSettings dvl;
  NavSettings nav;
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

/// A [nav] table into `n` (keys and ranges as in rov_firmware.toml); errors go to `r`. Also
/// read by `rov_sim scenario`, whose [nav] table flies the controller on this estimate.
void read_nav_settings(rov::config::TomlReader& r, const toml::table& t, NavSettings& n);

/// The follow_* keys of table `t` (named `p` in errors): rov_firmware's [can], a scenario's
/// [sensors.esc]. Keys are follow_check, follow_max_rpm, follow_tolerance_rpm,
/// follow_tolerance_share, follow_lag_s, follow_window_s; absent keys keep c's values. The
/// caller's only_keys must list them (kEscFollowKeys).
void read_esc_follow(rov::config::TomlReader& r, const toml::table& t, const std::string& p, EscFollowConfig& c);
inline constexpr const char* kEscFollowKeys[] = {"follow_check",           "follow_max_rpm", "follow_tolerance_rpm",
                                                 "follow_tolerance_share", "follow_lag_s",   "follow_window_s"};

}  // namespace rov::fw
