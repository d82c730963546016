#include "rov/mavlink/encoder.hpp"

#include <cstring>

namespace rov::mavlink {

Encoder::Encoder(std::uint8_t sysid, std::uint8_t compid) : sysid_(sysid), compid_(compid) {}

bool Encoder::finish(TxBuffer& b) {
  const std::uint16_t n = mavlink_msg_to_send_buffer(b.data + b.len, &msg_);
  b.len += n;
  ++b.packets;
  ++packets_;
  return true;
}

// The generated structs are packed in wire order, so sizeof is the untruncated payload.
#define ROV_MAVLINK_PUT(type, fn)                                              \
  bool Encoder::put(TxBuffer& b, const type& m) {                              \
    if (b.room() < sizeof(type) + MAVLINK_NUM_NON_PAYLOAD_BYTES) return false; \
    fn(sysid_, compid_, &status_, &msg_, &m);                                  \
    return finish(b);                                                          \
  }

ROV_MAVLINK_PUT(mavlink_heartbeat_t, mavlink_msg_heartbeat_encode_status)
ROV_MAVLINK_PUT(mavlink_sys_status_t, mavlink_msg_sys_status_encode_status)
ROV_MAVLINK_PUT(mavlink_attitude_t, mavlink_msg_attitude_encode_status)
ROV_MAVLINK_PUT(mavlink_vfr_hud_t, mavlink_msg_vfr_hud_encode_status)
ROV_MAVLINK_PUT(mavlink_servo_output_raw_t, mavlink_msg_servo_output_raw_encode_status)
ROV_MAVLINK_PUT(mavlink_esc_telemetry_1_to_4_t, mavlink_msg_esc_telemetry_1_to_4_encode_status)
ROV_MAVLINK_PUT(mavlink_esc_telemetry_5_to_8_t, mavlink_msg_esc_telemetry_5_to_8_encode_status)
ROV_MAVLINK_PUT(mavlink_statustext_t, mavlink_msg_statustext_encode_status)
ROV_MAVLINK_PUT(mavlink_named_value_float_t, mavlink_msg_named_value_float_encode_status)
ROV_MAVLINK_PUT(mavlink_param_value_t, mavlink_msg_param_value_encode_status)
ROV_MAVLINK_PUT(mavlink_command_ack_t, mavlink_msg_command_ack_encode_status)
ROV_MAVLINK_PUT(mavlink_autopilot_version_t, mavlink_msg_autopilot_version_encode_status)

#undef ROV_MAVLINK_PUT

namespace {
void copy_cut(char* dst, std::size_t n, const char* src) {
  std::memset(dst, 0, n);
  if (src == nullptr) return;
  for (std::size_t i = 0; i < n && src[i] != '\0'; ++i) dst[i] = src[i];
}
}  // namespace

mavlink_statustext_t make_statustext(std::uint8_t severity, const char* text) {
  mavlink_statustext_t m{};
  m.severity = severity;
  copy_cut(m.text, sizeof m.text, text);
  return m;
}

mavlink_named_value_float_t make_named_value_float(std::uint32_t time_boot_ms, const char* name, float value) {
  mavlink_named_value_float_t m{};
  m.time_boot_ms = time_boot_ms;
  m.value = value;
  copy_cut(m.name, sizeof m.name, name);
  return m;
}

mavlink_param_value_t make_param_value(const char* name, float value, std::uint8_t type, std::uint16_t count,
                                       std::uint16_t index) {
  mavlink_param_value_t m{};
  m.param_value = value;
  m.param_count = count;
  m.param_index = index;
  m.param_type = type;
  copy_cut(m.param_id, sizeof m.param_id, name);
  return m;
}

}  // namespace rov::mavlink
