#include "operator_link.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace rov::fw {
namespace {

using rov::mavlink::Message;
using rov::mavlink::MsgKind;

constexpr std::uint16_t kForceArmMagic = 21196;
constexpr const char* kMassNames[6] = {"M_x", "M_y", "M_z", "M_roll", "M_pitch", "M_yaw"};
constexpr const char* kDampingNames[6] = {"D_x", "D_y", "D_z", "D_roll", "D_pitch", "D_yaw"};

std::uint16_t sat_u16(double v) {
  if (!(v > 0.0)) return 0;  // also NaN
  if (v >= 65535.0) return 65535;
  return static_cast<std::uint16_t>(std::lround(v));
}

std::uint16_t sat_u16(std::uint64_t v) { return v >= 65535U ? std::uint16_t{65535} : static_cast<std::uint16_t>(v); }

bool integral(float v) { return std::isfinite(v) && std::nearbyint(v) == v; }

}  // namespace

// ---- VehicleState -> payloads ----

mavlink_heartbeat_t make_heartbeat(const VehicleState& s) {
  mavlink_heartbeat_t m{};
  m.type = MAV_TYPE_SUBMARINE;
  m.autopilot = MAV_AUTOPILOT_ARDUPILOTMEGA;
  m.custom_mode = static_cast<std::uint32_t>(s.mode);
  unsigned base =
      MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MAV_MODE_FLAG_STABILIZE_ENABLED | MAV_MODE_FLAG_MANUAL_INPUT_ENABLED;
  if (s.mode == FlightMode::kAuto || s.mode == FlightMode::kGuided || s.mode == FlightMode::kCircle ||
      s.mode == FlightMode::kPosHold) {
    base |= MAV_MODE_FLAG_GUIDED_ENABLED;
  }
  if (s.armed) base |= MAV_MODE_FLAG_SAFETY_ARMED;
  m.base_mode = static_cast<std::uint8_t>(base);
  m.system_status = s.system_status;
  m.mavlink_version = 3;
  return m;
}

mavlink_sys_status_t make_sys_status(const VehicleState& s, const rov::mavlink::RxCounters& rx) {
  constexpr std::uint32_t kMru = MAV_SYS_STATUS_SENSOR_3D_GYRO | MAV_SYS_STATUS_SENSOR_3D_ACCEL | MAV_SYS_STATUS_AHRS;
  std::uint32_t present = kMru;
  std::uint32_t health = s.motion_valid ? kMru : 0U;
  if (s.thrusters > 0) {
    present |= MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS;
    if (s.thrusters_failed == 0) health |= MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS;
  }
  if (s.depth_present) {
    present |= MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE;
    if (s.depth_healthy) health |= MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE;
  }
  if (s.battery_voltage_v >= 0.0) {
    present |= MAV_SYS_STATUS_SENSOR_BATTERY;
    health |= MAV_SYS_STATUS_SENSOR_BATTERY;
  }
  mavlink_sys_status_t m{};
  m.onboard_control_sensors_present = present;
  m.onboard_control_sensors_enabled = present;
  m.onboard_control_sensors_health = health;
  m.load = static_cast<std::uint16_t>(std::min<std::uint16_t>(sat_u16(s.loop_load_pct * 10.0), 1000));
  m.voltage_battery = s.battery_voltage_v >= 0.0 ? sat_u16(s.battery_voltage_v * 1000.0) : UINT16_MAX;
  m.current_battery = s.battery_current_a >= 0.0
                          ? static_cast<std::int16_t>(std::min(std::lround(s.battery_current_a * 100.0), 32767L))
                          : std::int16_t{-1};
  m.battery_remaining = -1;
  const std::uint64_t total = rx.seq_lost + rx.accepted + rx.unhandled;
  m.drop_rate_comm = total == 0 ? 0 : sat_u16(static_cast<double>(rx.seq_lost) * 10000.0 / static_cast<double>(total));
  m.errors_comm = sat_u16(rx.crc_errors);
  m.errors_count1 = sat_u16(static_cast<std::uint64_t>(s.mru_bad_frames));
  m.errors_count2 = sat_u16(s.loop_overruns);
  return m;
}

mavlink_attitude_t make_attitude(const VehicleState& s) {
  mavlink_attitude_t m{};
  m.time_boot_ms = s.time_boot_ms;
  m.roll = static_cast<float>(s.roll_rad);
  m.pitch = static_cast<float>(s.pitch_rad);
  m.yaw = static_cast<float>(s.yaw_rad);
  m.rollspeed = static_cast<float>(s.roll_rate_rad_s);
  m.pitchspeed = static_cast<float>(s.pitch_rate_rad_s);
  m.yawspeed = static_cast<float>(s.yaw_rate_rad_s);
  return m;
}

mavlink_vfr_hud_t make_vfr_hud(const VehicleState& s) {
  mavlink_vfr_hud_t m{};
  double h = std::isfinite(s.heading_deg) ? std::fmod(s.heading_deg, 360.0) : 0.0;
  if (h < 0.0) h += 360.0;
  m.heading = static_cast<std::int16_t>(std::lround(h) % 360);
  m.alt = s.depth_present ? static_cast<float>(-s.depth_m) : 0.0F;
  m.throttle = std::min<std::uint16_t>(sat_u16(s.vertical_throttle_pct), 100);
  return m;
}

mavlink_servo_output_raw_t make_servo_output_raw(const VehicleState& s) {
  mavlink_servo_output_raw_t m{};
  m.time_usec = s.time_boot_ms * 1000U;  // wraps (uint32 us), as the field does
  std::uint16_t v[8] = {};
  for (std::size_t j = 0; j < 8 && j < s.thrusters; ++j) v[j] = s.pwm_us[j];
  // Field by field: the struct is packed (no pointers to its members).
  m.servo1_raw = v[0];
  m.servo2_raw = v[1];
  m.servo3_raw = v[2];
  m.servo4_raw = v[3];
  m.servo5_raw = v[4];
  m.servo6_raw = v[5];
  m.servo7_raw = v[6];
  m.servo8_raw = v[7];
  return m;
}

void make_esc_telemetry(const VehicleState& s, std::size_t first, std::uint16_t rpm[4], std::uint16_t voltage_cv[4],
                        std::uint16_t current_ca[4], std::uint8_t temperature_c[4]) {
  for (std::size_t k = 0; k < 4; ++k) {
    const std::size_t j = first + k;
    rpm[k] = voltage_cv[k] = current_ca[k] = 0;
    temperature_c[k] = 0;
    if (j >= s.thrusters || j >= s.esc.size() || !s.esc_alive[j]) continue;
    const auto& e = s.esc[j];
    rpm[k] = sat_u16(std::fabs(static_cast<double>(e.rpm)));
    voltage_cv[k] = sat_u16(static_cast<double>(e.voltage_v) * 100.0);
    current_ca[k] = sat_u16(static_cast<double>(e.current_a) * 100.0);
    const double c = static_cast<double>(e.temperature_k) - 273.15;
    temperature_c[k] = static_cast<std::uint8_t>(std::clamp(std::lround(std::isfinite(c) ? c : 0.0), 0L, 255L));
  }
}

std::size_t named_values(const VehicleState& s, const char* names[13], float values[13]) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    if (((s.dof_mask >> i) & 1U) == 0U) continue;
    names[n] = kMassNames[i];
    values[n++] = static_cast<float>(s.mass_hat[i]);
    names[n] = kDampingNames[i];
    values[n++] = static_cast<float>(s.damping_hat[i]);
  }
  if (((s.dof_mask >> 2) & 1U) != 0U) {
    names[n] = "W_B";
    values[n++] = static_cast<float>(s.net_weight_hat_n);
  }
  return n;
}

// ---- the link ----

namespace {
template <class T>
T esc_payload(const VehicleState& s, std::size_t first) {
  std::uint16_t rpm[4], volt[4], cur[4];
  std::uint8_t temp[4];
  make_esc_telemetry(s, first, rpm, volt, cur, temp);
  T e{};
  for (std::size_t k = 0; k < 4; ++k) {  // element by element: the struct is packed
    e.rpm[k] = rpm[k];
    e.voltage[k] = volt[k];
    e.current[k] = cur[k];
    e.temperature[k] = temp[k];
  }
  return e;
}
}  // namespace

OperatorLink::OperatorLink(const MavlinkConfig& cfg, OperatorPort& port, rov::mavlink::DatagramTransport& transport,
                           const char* version, const char* commit)
    : cfg_(cfg),
      port_(port),
      transport_(transport),
      rx_(rov::mavlink::ReceiverConfig{static_cast<std::uint8_t>(cfg.sysid), static_cast<std::uint8_t>(cfg.compid),
                                       static_cast<std::uint8_t>(cfg.gcs_sysid)}),
      enc_(static_cast<std::uint8_t>(cfg.sysid), static_cast<std::uint8_t>(cfg.compid)),
      params_(static_cast<std::uint8_t>(cfg.gcs_sysid)) {
  unsigned a = 0, b = 0, c = 0;
  if (version != nullptr && std::sscanf(version, "%u.%u.%u", &a, &b, &c) == 3) {
    sw_version_ = ((a & 0xFFU) << 24U) | ((b & 0xFFU) << 16U) | ((c & 0xFFU) << 8U) | FIRMWARE_VERSION_TYPE_DEV;
  }
  for (std::size_t i = 0; commit != nullptr && i < 8 && commit[i] != '\0'; ++i) {
    custom_version_[i] = static_cast<std::uint8_t>(commit[i]);
  }
}

void OperatorLink::begin_call(std::int64_t now_ns) {
  now_ns_ = now_ns;
  datagrams_this_call_ = 0;
  tx_.clear();
}

template <class T>
void OperatorLink::emit(const T& m) {
  if (enc_.put(tx_, m)) return;
  flush();
  if (datagrams_this_call_ >= kMaxTxDatagramsPerCall || !enc_.put(tx_, m)) ++counters_.tx_dropped_messages;
}

void OperatorLink::flush() {
  if (tx_.len == 0) return;
  if (datagrams_this_call_ >= kMaxTxDatagramsPerCall) {
    counters_.tx_dropped_messages += tx_.packets;
  } else {
    ++datagrams_this_call_;
    if (transport_.send(tx_.data, tx_.len)) {
      ++counters_.tx_datagrams;
    } else {
      ++counters_.tx_failed;
    }
  }
  tx_.clear();
}

void OperatorLink::say(Severity sev, const char* a, const char* b) {
  StatusText& t = own_[(own_head_ + own_count_) % kOwnTexts];
  if (own_count_ == kOwnTexts) {
    ++counters_.own_texts_dropped;  // overwrite the oldest
    own_head_ = (own_head_ + 1) % kOwnTexts;
  } else {
    ++own_count_;
  }
  t.severity = sev;
  const int len = std::snprintf(t.text, sizeof t.text, "%s%s", a, b);
  if (len < 0 || static_cast<std::size_t>(len) >= sizeof t.text) ++counters_.own_texts_truncated;
}

void OperatorLink::service(std::int64_t now_ns, bool (*stop)(const void*), const void* ctx) {
  begin_call(now_ns);
  // Batches until the kernel queue is empty or this cycle's budget ([mavlink] rx_budget,
  // rounded up to whole batches) is spent: a flood is drained at up to rx_budget x 50
  // datagrams/s, so the ground station's own packets are not lost behind it in the queue.
  auto left = static_cast<std::size_t>(cfg_.rx_budget > 0 ? cfg_.rx_budget : 1);
  while (left > 0) {
    const std::size_t n = transport_.receive_batch();
    for (std::size_t i = 0; i < n; ++i) {
      const rov::mavlink::Datagram& d = transport_.datagram(i);
      from_ = &d.from;
      rx_.feed(d.data, d.len, *this);
    }
    if (n == 0 || n >= left) break;
    left -= n;
    if (stop != nullptr && stop(ctx)) {
      ++counters_.rx_time_budget;
      break;
    }
  }
  from_ = nullptr;
  flush();
}

void OperatorLink::on_message(const Message& m) {
  switch (m.kind) {
    case MsgKind::kHeartbeat:
      if (m.heartbeat.type != MAV_TYPE_GCS) {
        ++counters_.heartbeats_not_gcs;
        return;
      }
      ++counters_.gcs_heartbeats;
      last_gcs_hb_ns_ = now_ns_;
      if (from_ != nullptr) transport_.set_gcs_peer(*from_);
      port_.gcs_heartbeat(now_ns_);
      return;
    case MsgKind::kManualControl: {
      ++counters_.manual_controls;
      last_sticks_ns_ = now_ns_;
      PilotSticks s;
      s.x = m.manual.x;
      s.y = m.manual.y;
      s.z = m.manual.z;
      s.r = m.manual.r;
      s.buttons = m.manual.buttons;
      port_.manual_control(s, now_ns_);
      return;
    }
    case MsgKind::kCommandLong:
      on_command(m);
      return;
    case MsgKind::kSetMode: {
      ++counters_.commands;
      std::uint8_t result = MAV_RESULT_DENIED;
      if ((m.set_mode.base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) == 0U) {
        result = refuse("SET_MODE: needs CUSTOM_MODE_ENABLED");
      } else {
        result = static_cast<std::uint8_t>(port_.set_mode(m.set_mode.custom_mode, true, now_ns_).result);
      }
      if (result != MAV_RESULT_ACCEPTED) ++counters_.commands_refused;
      mavlink_command_ack_t ack{};
      ack.command = MAVLINK_MSG_ID_SET_MODE;
      ack.result = result;
      ack.target_system = m.sysid;
      ack.target_component = m.compid;
      emit(ack);
      return;
    }
    case MsgKind::kParamRequestList:
      ++counters_.param_reads;
      param_next_ = 0;
      return;
    case MsgKind::kParamRequestRead: {
      const int i = m.param_read.index == -1 ? find_param(m.param_read.id) : m.param_read.index;
      if (i < 0 || static_cast<std::size_t>(i) >= kParamCount) {
        ++counters_.param_unknown;
        return;
      }
      ++counters_.param_reads;
      send_param(static_cast<std::size_t>(i));
      return;
    }
    case MsgKind::kParamSet:
      on_param_set(m.param_set);
      return;
  }
}

std::uint8_t OperatorLink::refuse(const char* why) {
  ++counters_.bad_values;
  say(Severity::kWarning, why);
  return MAV_RESULT_DENIED;
}

std::uint8_t OperatorLink::command_result(const rov::mavlink::CommandLong& c) {
  const float* p = c.param;
  switch (c.command) {
    case MAV_CMD_COMPONENT_ARM_DISARM: {
      if (!(p[0] == 0.0F || p[0] == 1.0F)) return refuse("Arm: param1 must be 1 (arm) or 0 (disarm)");
      const bool force = std::isfinite(p[1]) && std::lround(p[1]) == kForceArmMagic;
      return static_cast<std::uint8_t>(port_.arm(p[0] == 1.0F, force, true, now_ns_).result);
    }
    case MAV_CMD_DO_SET_MODE: {
      if (!integral(p[0]) || (static_cast<long>(p[0]) & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) == 0) {
        return refuse("Mode: param1 needs CUSTOM_MODE_ENABLED");
      }
      if (!integral(p[1]) || p[1] < 0.0F || p[1] > 255.0F) return refuse("Mode: bad custom mode");
      return static_cast<std::uint8_t>(port_.set_mode(static_cast<std::uint32_t>(p[1]), true, now_ns_).result);
    }
    case MAV_CMD_DO_MOTOR_TEST: {
      if (!integral(p[0]) || p[0] < 1.0F || p[0] > 255.0F) return refuse("Motor test: bad motor number");
      double pct = 0.0;
      if (p[1] == static_cast<float>(MOTOR_TEST_THROTTLE_PERCENT)) {
        if (!std::isfinite(p[2]) || p[2] < -100.0F || p[2] > 100.0F)
          return refuse("Motor test: throttle not -100..100 %");
        pct = static_cast<double>(p[2]);
      } else if (p[1] == static_cast<float>(MOTOR_TEST_THROTTLE_PWM)) {
        if (!std::isfinite(p[2]) || p[2] < 1100.0F || p[2] > 1900.0F) return refuse("Motor test: PWM not 1100..1900");
        pct = (static_cast<double>(p[2]) - 1500.0) / 4.0;
      } else {
        return refuse("Motor test: throttle type not percent or PWM");
      }
      if (!std::isfinite(p[3]) || p[3] <= 0.0F) return refuse("Motor test: timeout must be > 0 s");
      if (!(p[4] == 0.0F || p[4] == 1.0F)) return refuse("Motor test: one motor at a time");
      return static_cast<std::uint8_t>(
          port_.motor_test(static_cast<int>(p[0]), pct, static_cast<double>(p[3]), now_ns_).result);
    }
    case MAV_CMD_SET_MESSAGE_INTERVAL: {
      if (!integral(p[0]) || p[0] < 0.0F) return refuse("Interval: bad message id");
      const std::uint8_t r = streams_.set_interval(static_cast<std::uint32_t>(p[0]), p[1], now_ns_);
      if (r != MAV_RESULT_ACCEPTED) ++counters_.bad_values;
      return r;
    }
    case MAV_CMD_REQUEST_MESSAGE: {
      if (!integral(p[0]) || p[0] < 0.0F) return refuse("Request: bad message id");
      const auto id = static_cast<std::uint32_t>(p[0]);
      if (id == MAVLINK_MSG_ID_AUTOPILOT_VERSION) {
        autopilot_version_due_ = true;
        return MAV_RESULT_ACCEPTED;
      }
      return streams_.request_once(id) ? std::uint8_t{MAV_RESULT_ACCEPTED} : std::uint8_t{MAV_RESULT_DENIED};
    }
    case MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
      autopilot_version_due_ = true;
      return MAV_RESULT_ACCEPTED;
    default:
      ++counters_.commands_unsupported;
      return MAV_RESULT_UNSUPPORTED;
  }
}

void OperatorLink::on_command(const Message& m) {
  ++counters_.commands;
  const std::uint8_t result = command_result(m.command);
  if (result != MAV_RESULT_ACCEPTED) ++counters_.commands_refused;
  mavlink_command_ack_t ack{};
  ack.command = m.command.command;
  ack.result = result;
  ack.target_system = m.sysid;
  ack.target_component = m.compid;
  emit(ack);
}

void OperatorLink::send_param(std::size_t index) {
  const ParamSpec& s = param_spec(index);
  emit(rov::mavlink::make_param_value(s.name, params_.value(port_.params(), index), static_cast<std::uint8_t>(s.type),
                                      static_cast<std::uint16_t>(kParamCount), static_cast<std::uint16_t>(index)));
}

void OperatorLink::on_param_set(const rov::mavlink::ParamSet& p) {
  const int i = find_param(p.id);
  if (i < 0) {
    ++counters_.param_unknown;
    return;
  }
  const auto idx = static_cast<std::size_t>(i);
  const ParamSetResult r = params_.set(port_.params(), idx, p.value, p.type, port_.state().armed);
  if (r.accepted) {
    ++counters_.param_sets;
  } else {
    ++counters_.param_sets_refused;
    char head[24];
    std::snprintf(head, sizeof head, "%s: ", param_spec(idx).name);
    say(Severity::kWarning, head, r.why);
  }
  send_param(idx);  // the new value, or the unchanged one: the protocol's answer either way
}

void OperatorLink::send_due(std::int64_t now_ns) {
  begin_call(now_ns);
  if (!transport_.has_peer()) return;  // nobody to tell yet: STATUSTEXTs stay queued in the app
  using rov::mavlink::Stream;
  const VehicleState& s = port_.state();
  if (streams_.due(Stream::kHeartbeat, now_ns)) emit(make_heartbeat(s));
  // STATUSTEXT: the link's own first, then the app's, bounded per cycle.
  std::size_t texts = 0;
  while (own_count_ > 0 && texts < kStatusTextsPerCycle) {
    const StatusText& t = own_[own_head_];
    emit(rov::mavlink::make_statustext(static_cast<std::uint8_t>(t.severity), t.text));
    own_head_ = (own_head_ + 1) % kOwnTexts;
    --own_count_;
    ++texts;
  }
  StatusText t;
  while (texts < kStatusTextsPerCycle && port_.pop_status_text(t)) {
    emit(rov::mavlink::make_statustext(static_cast<std::uint8_t>(t.severity), t.text));
    ++texts;
  }
  counters_.status_texts += texts;
  if (autopilot_version_due_) {
    autopilot_version_due_ = false;
    mavlink_autopilot_version_t v{};
    v.capabilities = MAV_PROTOCOL_CAPABILITY_MAVLINK2 | MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST;
    v.flight_sw_version = sw_version_;
    std::memcpy(v.flight_custom_version, custom_version_, sizeof v.flight_custom_version);
    emit(v);
  }
  if (streams_.due(Stream::kSysStatus, now_ns)) emit(make_sys_status(s, rx_.counters()));
  if (streams_.due(Stream::kAttitude, now_ns)) emit(make_attitude(s));
  if (streams_.due(Stream::kVfrHud, now_ns)) emit(make_vfr_hud(s));
  if (streams_.due(Stream::kServoOutputRaw, now_ns) && s.thrusters > 0) emit(make_servo_output_raw(s));
  if (streams_.due(Stream::kEscTelemetry1To4, now_ns) && s.escs_present && s.thrusters > 0) {
    emit(esc_payload<mavlink_esc_telemetry_1_to_4_t>(s, 0));
  }
  if (streams_.due(Stream::kEscTelemetry5To8, now_ns) && s.escs_present && s.thrusters > 4) {
    emit(esc_payload<mavlink_esc_telemetry_5_to_8_t>(s, 4));
  }
  if (streams_.due(Stream::kNamedValueFloat, now_ns)) {
    const char* names[13];
    float values[13];
    const std::size_t n = named_values(s, names, values);
    for (std::size_t i = 0; i < n; ++i) emit(rov::mavlink::make_named_value_float(s.time_boot_ms, names[i], values[i]));
  }
  for (std::size_t k = 0; k < kParamsPerCycle && param_next_ < kParamCount; ++k) send_param(param_next_++);
  flush();
}

std::size_t OperatorLink::status_text(char* out, std::size_t n) const {
  if (out == nullptr || n == 0) return 0;
  const auto age_ms = [this](std::int64_t t) -> long long { return t < 0 ? -1 : (now_ns_ - t) / 1'000'000; };
  const auto& rc = rx_.counters();
  const int w =
      std::snprintf(out, n,
                    "link=%s gcs_hb_age_ms=%lld sticks_age_ms=%lld link_rx=%llu link_crc_err=%llu link_dropped=%llu "
                    "link_lost=%llu link_tx=%llu link_tx_fail=%llu link_rx_time_budget=%llu",
                    gcs_seen() ? "gcs_seen" : "none", age_ms(last_gcs_hb_ns_), age_ms(last_sticks_ns_),
                    static_cast<unsigned long long>(rc.accepted), static_cast<unsigned long long>(rc.crc_errors),
                    static_cast<unsigned long long>(rc.dropped()), static_cast<unsigned long long>(rc.seq_lost),
                    static_cast<unsigned long long>(counters_.tx_datagrams),
                    static_cast<unsigned long long>(counters_.tx_failed + counters_.tx_dropped_messages),
                    static_cast<unsigned long long>(counters_.rx_time_budget));
  if (w < 0) return 0;
  return std::min(static_cast<std::size_t>(w), n - 1);
}

}  // namespace rov::fw
