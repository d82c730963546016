// The operator link glue: MAVLink 2 over a datagram transport (hal/linux_udp on the vehicle,
// a fake in the tests) <-> OperatorPort (the app). The loop calls, every cycle:
//
//   link.service(now_ns);   // after commands.service, before app.cycle: this cycle's
//                           // datagrams (within the transport's budget) -> port calls, replies
//   link.send_due(now_ns);  // after app.cycle: streams due now from port.state(), STATUSTEXTs
//                           // (pop_status_text, bounded), the paced parameter list
//
// What is accepted (hal/mavlink receiver.hpp): MAVLink 2, unsigned, from the configured GCS
// sysid, addressed to us. Then:
//  - HEARTBEAT with type MAV_TYPE_GCS (6) -> port.gcs_heartbeat, and the datagram's source
//    becomes the reply address (unless [mavlink] topside is fixed). A HEARTBEAT of another
//    type from the GCS sysid (a camera, a companion process using sysid 255) is counted and
//    does NOT feed the GCS failsafe: only a ground station's heartbeat says an operator is
//    there (hal/mavlink/README.md, "Field reports": local processes kept ArduSub's failsafe from firing).
//  - MANUAL_CONTROL -> port.manual_control (x, y, z, r, buttons | buttons2 << 16).
//  - COMMAND_LONG, each answered by COMMAND_ACK (result = the port's reply or ours):
//      400 ARM_DISARM (param1 1 arm / 0 disarm, param2 21196 force), 176 DO_SET_MODE (param1
//      must have MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 the ArduSub mode number),
//      209 DO_MOTOR_TEST (param1 motor 1.., param2 throttle type 0 percent (-100..100) or 1 PWM
//      mapped by (pwm - 1500) / 4, param3 throttle, param4 seconds, param5 motor count 0 or 1;
//      param6 order ignored), 511 SET_MESSAGE_INTERVAL, 512 REQUEST_MESSAGE (our streams and
//      AUTOPILOT_VERSION), 520 REQUEST_AUTOPILOT_CAPABILITIES -> AUTOPILOT_VERSION; any other
//      command -> UNSUPPORTED. Bad parameters (not finite, out of range) -> DENIED plus a
//      STATUSTEXT from the link; refusals by the port come with the port's own STATUSTEXT
//      (pop_status_text).
//  - SET_MODE (11) -> port.set_mode, answered by COMMAND_ACK with command = 11 (as ArduPilot).
//  - PARAM_REQUEST_LIST (paced: kParamsPerCycle PARAM_VALUE per cycle), PARAM_REQUEST_READ
//    (by index, or by name when index is -1), PARAM_SET (params.cpp rules: accepted -> value
//    set and echoed; refused -> the unchanged value plus a STATUSTEXT why).
//
// Sent (when the transport has a peer): HEARTBEAT, SYS_STATUS, ATTITUDE, VFR_HUD,
// SERVO_OUTPUT_RAW, ESC_TELEMETRY_1_TO_4/5_TO_8, NAMED_VALUE_FLOAT at the stream scheduler's
// rates (hal/mavlink streams.hpp), packed several to a datagram (at most kMaxTxDatagramsPerCall
// datagrams per call; what does not fit is counted in tx_dropped_messages). Field mapping:
// the make_* functions below.
//
// No heap after construction, no exceptions, no OS header (the transport is an interface).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_config.hpp"
#include "operator_port.hpp"
#include "params.hpp"
#include "rov/mavlink/encoder.hpp"
#include "rov/mavlink/receiver.hpp"
#include "rov/mavlink/streams.hpp"
#include "rov/mavlink/transport.hpp"

namespace rov::fw {

struct LinkCounters {
  std::uint64_t gcs_heartbeats = 0;      ///< HEARTBEAT type GCS accepted (-> gcs_heartbeat)
  std::uint64_t rx_time_budget = 0;      ///< service() calls ended by the loop's time budget
  std::uint64_t heartbeats_not_gcs = 0;  ///< HEARTBEAT from the GCS sysid of another type (ignored)
  std::uint64_t manual_controls = 0;
  std::uint64_t commands = 0;              ///< COMMAND_LONG and SET_MODE answered
  std::uint64_t commands_refused = 0;      ///< answered with anything but ACCEPTED
  std::uint64_t commands_unsupported = 0;  ///< answered UNSUPPORTED
  std::uint64_t bad_values = 0;            ///< non-finite / out-of-range command parameters
  std::uint64_t param_reads = 0;           ///< PARAM_REQUEST_LIST and _READ served
  std::uint64_t param_sets = 0;            ///< accepted
  std::uint64_t param_sets_refused = 0;
  std::uint64_t param_unknown = 0;  ///< READ/SET of a name or index we do not have (no answer)
  std::uint64_t status_texts = 0;   ///< STATUSTEXT sent
  std::uint64_t own_texts_dropped = 0;
  std::uint64_t own_texts_truncated = 0;  ///< own STATUSTEXTs longer than 50 characters, cut (a wording defect)
  std::uint64_t tx_datagrams = 0;
  std::uint64_t tx_failed = 0;            ///< transport refused (no peer, EAGAIN, error)
  std::uint64_t tx_dropped_messages = 0;  ///< over the per-call datagram budget
};

// VehicleState -> message payloads (wire units). Public for the tests.
/// type SUBMARINE, autopilot ARDUPILOTMEGA, custom_mode = mode, base_mode CUSTOM_MODE_ENABLED |
/// STABILIZE_ENABLED | MANUAL_INPUT_ENABLED (| GUIDED_ENABLED in AUTO, GUIDED, CIRCLE, POSHOLD
/// as ArduSub) (| SAFETY_ARMED), system_status = state's MAV_STATE.
mavlink_heartbeat_t make_heartbeat(const VehicleState& s);
/// Sensor bits: MRU = 3D_GYRO | 3D_ACCEL | AHRS (present and enabled always, healthy when
/// motion_valid); thrusters = MOTOR_OUTPUTS (present when any, healthy when none failed);
/// depth = ABSOLUTE_PRESSURE (present only when depth_present, healthy when depth_healthy);
/// BATTERY present when the ESC voltage is known. load = loop load [d%]; voltage [mV] or
/// UINT16_MAX, current [cA] or -1, battery_remaining -1; drop_rate_comm = lost / (lost +
/// accepted) of the GCS's packets [c%], errors_comm = CRC errors; errors_count1 = MRU bad
/// frames, errors_count2 = loop overruns (saturated at 65535).
mavlink_sys_status_t make_sys_status(const VehicleState& s, const rov::mavlink::RxCounters& rx);
mavlink_attitude_t make_attitude(const VehicleState& s);
/// heading [deg], alt = -depth [m] (0 without a depth sensor), throttle = vertical throttle [%].
mavlink_vfr_hud_t make_vfr_hud(const VehicleState& s);
/// servo1..8_raw = the thrusters' PWM-equivalent [us] (0 beyond the thruster count).
mavlink_servo_output_raw_t make_servo_output_raw(const VehicleState& s);
/// ESCs first..first+3: rpm (|rpm|, saturated), voltage [cV], current [cA], temperature
/// [degC] from K; count and totalcurrent 0 (not measured). Zeros for a silent ESC.
void make_esc_telemetry(const VehicleState& s, std::size_t first, std::uint16_t rpm[4], std::uint16_t voltage_cv[4],
                        std::uint16_t current_ca[4], std::uint8_t temperature_c[4]);
/// NAMED_VALUE_FLOAT names of the adaptive estimates: "M_<dof>" (M^_ii), "D_<dof>" (D^_ii) for
/// each controlled DOF of dof_mask (dof = x, y, z, roll, pitch, yaw), and "W_B" ((W - B)^ [N])
/// when z is controlled. Returns how many (<= 13); names[i] points to static text.
std::size_t named_values(const VehicleState& s, const char* names[13], float values[13]);

class OperatorLink final : private rov::mavlink::MessageSink {
 public:
  static constexpr std::size_t kMaxTxDatagramsPerCall = 4;
  static constexpr std::size_t kStatusTextsPerCycle = 4;
  static constexpr std::size_t kParamsPerCycle = 4;
  static constexpr std::size_t kOwnTexts = 4;

  /// `version` "MAJOR.MINOR.PATCH" and `commit` (first 8 characters used) go into
  /// AUTOPILOT_VERSION.
  OperatorLink(const MavlinkConfig& cfg, OperatorPort& port, rov::mavlink::DatagramTransport& transport,
               const char* version = "0.0.0", const char* commit = "");

  /// Takes the datagrams waiting, up to [mavlink] rx_budget. stop(ctx), when given, is asked
  /// after each batch of datagrams: true ends this call's receiving (the loop's time budget,
  /// so the next MRU sample is not kept waiting; the rest stays in the kernel queue).
  void service(std::int64_t now_ns, bool (*stop)(const void*) = nullptr, const void* ctx = nullptr);
  void send_due(std::int64_t now_ns);

  /// "link=gcs_seen|none gcs_hb_age_ms=N sticks_age_ms=N link_rx=N link_crc_err=N
  /// link_dropped=N link_lost=N link_tx=N link_tx_fail=N" (ages -1 when never; times from the
  /// last service/send_due call). Returns the length written (snprintf-like, cut at n).
  std::size_t status_text(char* out, std::size_t n) const;

  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  [[nodiscard]] const rov::mavlink::RxCounters& rx_counters() const { return rx_.counters(); }
  [[nodiscard]] const rov::mavlink::StreamScheduler& streams() const { return streams_; }
  [[nodiscard]] bool gcs_seen() const { return last_gcs_hb_ns_ >= 0; }

 private:
  void on_message(const rov::mavlink::Message& m) override;
  void on_command(const rov::mavlink::Message& m);
  std::uint8_t command_result(const rov::mavlink::CommandLong& c);
  void on_param_set(const rov::mavlink::ParamSet& p);
  void send_param(std::size_t index);
  void say(Severity sev, const char* a, const char* b = "");
  template <class T>
  void emit(const T& m);
  void flush();
  void begin_call(std::int64_t now_ns);
  std::uint8_t refuse(const char* why);

  MavlinkConfig cfg_;
  OperatorPort& port_;
  rov::mavlink::DatagramTransport& transport_;
  rov::mavlink::Receiver rx_;
  rov::mavlink::Encoder enc_;
  rov::mavlink::StreamScheduler streams_;
  ParamTable params_;
  rov::mavlink::TxBuffer tx_;
  LinkCounters counters_;
  std::uint32_t sw_version_ = 0;
  std::uint8_t custom_version_[8] = {};
  std::int64_t now_ns_ = 0;
  std::int64_t last_gcs_hb_ns_ = -1;
  std::int64_t last_sticks_ns_ = -1;
  const rov::mavlink::PeerAddress* from_ = nullptr;  // source of the datagram being decoded
  std::size_t datagrams_this_call_ = 0;
  std::size_t param_next_ = kParamCount;  // kParamCount: no list in progress
  bool autopilot_version_due_ = false;
  StatusText own_[kOwnTexts];
  std::size_t own_head_ = 0;
  std::size_t own_count_ = 0;
};

}  // namespace rov::fw
