// Test helpers: packets made with the generated MAVLink library (as a ground station would
// send them), and a splitter that decodes what our side sent.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "rov/mavlink/mavlink_c.hpp"

namespace mavtest {

using Bytes = std::vector<std::uint8_t>;

inline Bytes hex(const std::string& s) {
  Bytes out;
  for (std::size_t i = 0; i + 1 < s.size();) {
    if (s[i] == ' ') {
      ++i;
      continue;
    }
    out.push_back(static_cast<std::uint8_t>(std::stoul(s.substr(i, 2), nullptr, 16)));
    i += 2;
  }
  return out;
}

struct Packer {
  std::uint8_t sysid = 255;
  std::uint8_t compid = 190;
  bool v1 = false;
  bool sign = false;
  mavlink_status_t status{};
  mavlink_signing_t signing{};

  Bytes finish(mavlink_message_t& m) {
    Bytes b(MAVLINK_MAX_PACKET_LEN);
    b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
    return b;
  }
  void prepare() {
    status.flags = v1 ? MAVLINK_STATUS_FLAG_OUT_MAVLINK1 : 0;
    if (sign) {
      signing.flags = MAVLINK_SIGNING_FLAG_SIGN_OUTGOING;
      status.signing = &signing;
    } else {
      status.signing = nullptr;
    }
  }
  Bytes heartbeat(std::uint8_t type = MAV_TYPE_GCS) {
    prepare();
    mavlink_message_t m{};
    mavlink_msg_heartbeat_pack_status(sysid, compid, &status, &m, type, MAV_AUTOPILOT_INVALID, 0, 0, 0);
    return finish(m);
  }
  Bytes manual(std::uint8_t target, std::int16_t x, std::int16_t y, std::int16_t z, std::int16_t r,
               std::uint16_t buttons = 0, std::uint16_t buttons2 = 0) {
    prepare();
    mavlink_manual_control_t p{};
    p.target = target;
    p.x = x;
    p.y = y;
    p.z = z;
    p.r = r;
    p.buttons = buttons;
    p.buttons2 = buttons2;
    mavlink_message_t m{};
    mavlink_msg_manual_control_encode_status(sysid, compid, &status, &m, &p);
    return finish(m);
  }
  Bytes command(std::uint16_t cmd, float p1 = 0, float p2 = 0, float p3 = 0, float p4 = 0, float p5 = 0, float p6 = 0,
                float p7 = 0, std::uint8_t ts = 1, std::uint8_t tc = 1) {
    prepare();
    mavlink_message_t m{};
    mavlink_msg_command_long_pack_status(sysid, compid, &status, &m, ts, tc, cmd, 0, p1, p2, p3, p4, p5, p6, p7);
    return finish(m);
  }
  Bytes set_mode(std::uint32_t custom, std::uint8_t base = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, std::uint8_t ts = 1) {
    prepare();
    mavlink_message_t m{};
    mavlink_msg_set_mode_pack_status(sysid, compid, &status, &m, ts, base, custom);
    return finish(m);
  }
  Bytes param_list(std::uint8_t ts = 1, std::uint8_t tc = 1) {
    prepare();
    mavlink_message_t m{};
    mavlink_msg_param_request_list_pack_status(sysid, compid, &status, &m, ts, tc);
    return finish(m);
  }
  Bytes param_read(const char* id, std::int16_t index, std::uint8_t ts = 1, std::uint8_t tc = 1) {
    prepare();
    char name[16] = {};
    for (std::size_t i = 0; i < sizeof name && id[i] != '\0'; ++i) name[i] = id[i];
    mavlink_message_t m{};
    mavlink_msg_param_request_read_pack_status(sysid, compid, &status, &m, ts, tc, name, index);
    return finish(m);
  }
  Bytes param_set(const char* id, float v, std::uint8_t type = MAV_PARAM_TYPE_REAL32, std::uint8_t ts = 1,
                  std::uint8_t tc = 1) {
    prepare();
    char name[16] = {};
    for (std::size_t i = 0; i < sizeof name && id[i] != '\0'; ++i) name[i] = id[i];
    mavlink_message_t m{};
    mavlink_msg_param_set_pack_status(sysid, compid, &status, &m, ts, tc, name, v, type);
    return finish(m);
  }
};

inline Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

/// Every good-CRC frame in a byte stream (our output), decoded by the library.
inline std::vector<mavlink_message_t> split(const std::uint8_t* d, std::size_t n) {
  std::vector<mavlink_message_t> out;
  mavlink_message_t rx{}, msg{};
  mavlink_status_t st{};
  for (std::size_t i = 0; i < n; ++i) {
    if (mavlink_frame_char_buffer(&rx, &st, d[i], &msg, nullptr) == MAVLINK_FRAMING_OK) out.push_back(msg);
  }
  return out;
}

}  // namespace mavtest
