#include "rov/dronecan/messages.hpp"

#include <cmath>

#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

namespace {

template <typename T>
constexpr T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// Saturated float16 (DSDL cast mode "saturated"): finite values beyond the largest finite half are
// clamped to it; NaN and the infinities pass through unchanged.
std::uint16_t saturated_float16(float x) {
  constexpr float kMax = 65504.0F;
  if (std::isfinite(x)) x = clamp(x, -kMax, kMax);
  return float16_from_float(x);
}

// CRC seed of a data type (8 bytes of CRC per transfer; cheap enough not to cache).
std::uint16_t seed_of(const DataTypeSpec& t) { return crc16_signature_seed(t.signature); }

}  // namespace

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kOk:
      return "ok";
    case DecodeError::kTooShort:
      return "payload too short";
    case DecodeError::kTooLong:
      return "payload too long";
    case DecodeError::kBadPadding:
      return "payload is not a whole number of elements";
  }
  return "unknown";
}

EncodeResult encode_raw_command(const std::int32_t* cmd, std::size_t count, const TxMeta& meta, CanFrame* out,
                                std::size_t out_capacity) {
  if (cmd == nullptr || count == 0U || count > kRawCommandMaxCount) return {EncodeError::kBadCount, 0};
  std::uint8_t payload[kRawCommandType.max_payload];
  BitWriter w(payload, sizeof payload);
  for (std::size_t i = 0; i < count; ++i) w.write_signed(clamp(cmd[i], kRawCommandMin, kRawCommandMax), 14U);
  if (w.overflow()) return {EncodeError::kPayloadTooLong, 0};  // unreachable: sized for 20
  return encode_transfer(meta, kRawCommandType.id, seed_of(kRawCommandType), payload, w.byte_count(), out,
                         out_capacity);
}

EncodeResult encode_node_status(const NodeStatus& msg, const TxMeta& meta, CanFrame* out, std::size_t out_capacity) {
  std::uint8_t payload[kNodeStatusType.max_payload];
  BitWriter w(payload, sizeof payload);
  w.write_unsigned(msg.uptime_sec, 32U);
  w.write_unsigned(clamp<std::uint8_t>(msg.health, 0U, 3U), 2U);
  w.write_unsigned(clamp<std::uint8_t>(msg.mode, 0U, 7U), 3U);
  w.write_unsigned(clamp<std::uint8_t>(msg.sub_mode, 0U, 7U), 3U);
  w.write_unsigned(msg.vendor_specific_status_code, 16U);
  return encode_transfer(meta, kNodeStatusType.id, seed_of(kNodeStatusType), payload, w.byte_count(), out,
                         out_capacity);
}

EncodeResult encode_esc_status(const EscStatus& msg, const TxMeta& meta, CanFrame* out, std::size_t out_capacity) {
  std::uint8_t payload[kEscStatusType.max_payload];
  BitWriter w(payload, sizeof payload);
  w.write_unsigned(msg.error_count, 32U);
  w.write_unsigned(saturated_float16(msg.voltage_v), 16U);
  w.write_unsigned(saturated_float16(msg.current_a), 16U);
  w.write_unsigned(saturated_float16(msg.temperature_k), 16U);
  w.write_signed(clamp<std::int32_t>(msg.rpm, -131072, 131071), 18U);
  w.write_unsigned(clamp<std::uint8_t>(msg.power_rating_pct, 0U, 127U), 7U);
  w.write_unsigned(clamp<std::uint8_t>(msg.esc_index, 0U, 31U), 5U);
  return encode_transfer(meta, kEscStatusType.id, seed_of(kEscStatusType), payload, w.byte_count(), out, out_capacity);
}

DecodeError decode_raw_command(const std::uint8_t* payload, std::size_t len, RawCommand& out) {
  if (len > kRawCommandType.max_payload) return DecodeError::kTooLong;
  const std::size_t bits = len * 8U;
  const std::size_t count = bits / 14U;
  if (bits - count * 14U >= 8U) return DecodeError::kBadPadding;  // a valid encoder pads < 8 bits
  BitReader r(payload, len);
  RawCommand m;
  m.count = static_cast<std::uint8_t>(count);
  for (std::size_t i = 0; i < count; ++i) m.cmd[i] = static_cast<std::int16_t>(r.read_signed(14U));
  out = m;
  return DecodeError::kOk;
}

DecodeError decode_node_status(const std::uint8_t* payload, std::size_t len, NodeStatus& out) {
  if (len < kNodeStatusType.max_payload) return DecodeError::kTooShort;
  if (len > kNodeStatusType.max_payload) return DecodeError::kTooLong;
  BitReader r(payload, len);
  NodeStatus m;
  m.uptime_sec = static_cast<std::uint32_t>(r.read_unsigned(32U));
  m.health = static_cast<std::uint8_t>(r.read_unsigned(2U));
  m.mode = static_cast<std::uint8_t>(r.read_unsigned(3U));
  m.sub_mode = static_cast<std::uint8_t>(r.read_unsigned(3U));
  m.vendor_specific_status_code = static_cast<std::uint16_t>(r.read_unsigned(16U));
  out = m;
  return DecodeError::kOk;
}

DecodeError decode_esc_status(const std::uint8_t* payload, std::size_t len, EscStatus& out) {
  if (len < kEscStatusType.max_payload) return DecodeError::kTooShort;
  if (len > kEscStatusType.max_payload) return DecodeError::kTooLong;
  BitReader r(payload, len);
  EscStatus m;
  m.error_count = static_cast<std::uint32_t>(r.read_unsigned(32U));
  m.voltage_v = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16U)));
  m.current_a = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16U)));
  m.temperature_k = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16U)));
  m.rpm = static_cast<std::int32_t>(r.read_signed(18U));
  m.power_rating_pct = static_cast<std::uint8_t>(r.read_unsigned(7U));
  m.esc_index = static_cast<std::uint8_t>(r.read_unsigned(5U));
  m.nonfinite = 0U;
  if (!std::isfinite(m.voltage_v)) m.nonfinite |= kEscVoltageNonFinite;
  if (!std::isfinite(m.current_a)) m.nonfinite |= kEscCurrentNonFinite;
  if (!std::isfinite(m.temperature_k)) m.nonfinite |= kEscTemperatureNonFinite;
  out = m;
  return DecodeError::kOk;
}

}  // namespace rov::dronecan
