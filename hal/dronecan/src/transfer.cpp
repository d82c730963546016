#include "rov/dronecan/transfer.hpp"

#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

const char* to_string(EncodeError e) {
  switch (e) {
    case EncodeError::kOk:
      return "ok";
    case EncodeError::kBadPriority:
      return "priority outside 0..31";
    case EncodeError::kBadNodeId:
      return "node id outside 1..127";
    case EncodeError::kBadTransferId:
      return "transfer id outside 0..31";
    case EncodeError::kBadCount:
      return "array length out of range";
    case EncodeError::kPayloadTooLong:
      return "payload too long";
    case EncodeError::kBufferTooSmall:
      return "frame buffer too small";
  }
  return "unknown";
}

EncodeResult encode_transfer(const TxMeta& meta, std::uint16_t data_type_id, std::uint16_t crc_seed,
                             const std::uint8_t* payload, std::size_t payload_len, CanFrame* out,
                             std::size_t out_capacity) {
  if (meta.transfer_id > kTailTransferIdMask) return {EncodeError::kBadTransferId, 0};
  std::uint32_t can_id = 0;
  switch (compose_message_id(MessageId{meta.priority, data_type_id, meta.source_node_id}, can_id)) {
    case IdError::kOk:
      break;
    case IdError::kBadPriority:
      return {EncodeError::kBadPriority, 0};
    default:
      return {EncodeError::kBadNodeId, 0};
  }
  const std::size_t n_frames = frames_for_payload(payload_len);
  if (out == nullptr || n_frames > out_capacity) return {EncodeError::kBufferTooSmall, 0};

  if (n_frames == 1U) {
    if (payload_len >= kMaxFrameBytes)
      return {EncodeError::kPayloadTooLong, 0};  // unreachable; bounds for the compiler
    CanFrame& f = out[0];
    f.id = can_id;
    for (std::size_t i = 0; i < payload_len; ++i) f.data[i] = payload[i];
    f.data[payload_len] = make_tail(true, true, false, meta.transfer_id);
    f.len = static_cast<std::uint8_t>(payload_len + 1U);
    for (std::size_t i = f.len; i < kMaxFrameBytes; ++i) f.data[i] = 0U;
    return {EncodeError::kOk, 1};
  }

  const std::uint16_t crc = crc16_add(crc_seed, payload, payload_len);
  // Stream = CRC (little-endian) + payload; byte k of the stream:
  const std::size_t stream_len = payload_len + 2U;
  auto stream_byte = [&](std::size_t k) -> std::uint8_t {
    if (k == 0U) return static_cast<std::uint8_t>(crc & 0xFFU);
    if (k == 1U) return static_cast<std::uint8_t>(crc >> 8U);
    return payload[k - 2U];
  };
  std::size_t k = 0;
  bool toggle = false;
  for (std::size_t i = 0; i < n_frames; ++i) {
    CanFrame& f = out[i];
    f.id = can_id;
    std::size_t n = 0;
    while (n < 7U && k < stream_len) f.data[n++] = stream_byte(k++);
    f.data[n] = make_tail(i == 0U, i + 1U == n_frames, toggle, meta.transfer_id);
    f.len = static_cast<std::uint8_t>(n + 1U);
    for (std::size_t j = f.len; j < kMaxFrameBytes; ++j) f.data[j] = 0U;
    toggle = !toggle;
  }
  return {EncodeError::kOk, n_frames};
}

}  // namespace rov::dronecan
