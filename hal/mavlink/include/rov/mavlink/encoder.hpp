// MAVLink 2 send path of the operator link: packets of the vehicle's messages appended to a
// fixed datagram buffer. Pure protocol code (no OS header, no heap). The payloads are the
// generated library's structs (mavlink_*_t, wire units: see the XML); packing, trailing-zero
// truncation and the CRC are the library's (mavlink_msg_*_encode_status with this encoder's
// own status, so the sequence number is per encoder, never the global channels). Unsigned,
// MAVLink 2 only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/mavlink/mavlink_c.hpp"

namespace rov::mavlink {

/// One outgoing datagram: 1400 bytes keeps it within a 1500-byte Ethernet MTU with IPv6 and
/// UDP headers (and tunnels with some overhead), and holds over 20 of our packets.
inline constexpr std::size_t kTxDatagramBytes = 1400;

struct TxBuffer {
  std::uint8_t data[kTxDatagramBytes] = {};
  std::size_t len = 0;
  std::size_t packets = 0;
  [[nodiscard]] std::size_t room() const { return kTxDatagramBytes - len; }
  void clear() {
    len = 0;
    packets = 0;
  }
};

class Encoder {
 public:
  Encoder(std::uint8_t sysid, std::uint8_t compid);

  // Each appends one packet to `b`. False (and nothing written, the sequence number not
  // used) when the largest form of the packet does not fit.
  bool put(TxBuffer& b, const mavlink_heartbeat_t& m);
  bool put(TxBuffer& b, const mavlink_sys_status_t& m);
  bool put(TxBuffer& b, const mavlink_attitude_t& m);
  bool put(TxBuffer& b, const mavlink_vfr_hud_t& m);
  bool put(TxBuffer& b, const mavlink_servo_output_raw_t& m);
  bool put(TxBuffer& b, const mavlink_esc_telemetry_1_to_4_t& m);
  bool put(TxBuffer& b, const mavlink_esc_telemetry_5_to_8_t& m);
  bool put(TxBuffer& b, const mavlink_statustext_t& m);
  bool put(TxBuffer& b, const mavlink_named_value_float_t& m);
  bool put(TxBuffer& b, const mavlink_param_value_t& m);
  bool put(TxBuffer& b, const mavlink_command_ack_t& m);
  bool put(TxBuffer& b, const mavlink_autopilot_version_t& m);

  [[nodiscard]] std::uint8_t sysid() const { return sysid_; }
  [[nodiscard]] std::uint8_t compid() const { return compid_; }
  /// Sequence number of the next packet.
  [[nodiscard]] std::uint8_t next_seq() const { return status_.current_tx_seq; }
  [[nodiscard]] std::uint64_t packets() const { return packets_; }

 private:
  bool finish(TxBuffer& b);

  std::uint8_t sysid_;
  std::uint8_t compid_;
  mavlink_status_t status_{};
  mavlink_message_t msg_{};
  std::uint64_t packets_ = 0;
};

/// STATUSTEXT payload from a NUL-terminated text (cut at 50 characters; no NUL on the wire
/// when it has 50).
mavlink_statustext_t make_statustext(std::uint8_t severity, const char* text);
/// NAMED_VALUE_FLOAT payload; `name` is cut at 10 characters.
mavlink_named_value_float_t make_named_value_float(std::uint32_t time_boot_ms, const char* name, float value);
/// PARAM_VALUE payload; `name` is cut at 16 characters.
mavlink_param_value_t make_param_value(const char* name, float value, std::uint8_t type, std::uint16_t count,
                                       std::uint16_t index);

}  // namespace rov::mavlink
