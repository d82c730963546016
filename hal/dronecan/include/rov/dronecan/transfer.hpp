// Splitting a serialized message into CAN frames (hal/dronecan/PROTOCOL.md, "Tail byte",
// "Single-frame transfers", "Multi-frame transfers", "Transfer CRC"):
// - payload <= 7 bytes: one frame, payload then tail 0xC0 | transfer_id, no CRC;
// - otherwise: transfer CRC = CRC-16/CCITT-FALSE seeded with the data type signature (see
//   crc16_signature_seed) over the payload, little-endian in front of the payload; the stream is cut
//   into 7-byte chunks, each followed by a tail byte: start on the first, end on the last, toggle
//   0 on the first and alternating.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/dronecan/can.hpp"

namespace rov::dronecan {

/// Per-transfer header data of an outgoing message.
struct TxMeta {
  std::uint8_t priority = kPriorityEscCommand;  ///< 0..31, 0 = highest
  std::uint8_t source_node_id = 0;              ///< 1..127 (this node)
  std::uint8_t transfer_id = 0;                 ///< 0..31, from a TransferIdCounter
};

/// Why an encoder produced no frames. kOk means success.
enum class EncodeError : std::uint8_t {
  kOk = 0,
  kBadPriority,     ///< priority > 31
  kBadNodeId,       ///< source node id outside 1..127
  kBadTransferId,   ///< transfer id > 31
  kBadCount,        ///< array length outside what the message allows
  kPayloadTooLong,  ///< serialized payload larger than this library's limit
  kBufferTooSmall,  ///< the caller's frame array cannot hold the transfer; nothing written
};

const char* to_string(EncodeError e);

/// Result of an encoder: an error, or the number of frames written (>= 1 on success).
struct EncodeResult {
  EncodeError error = EncodeError::kOk;
  std::size_t frame_count = 0;
  [[nodiscard]] bool ok() const { return error == EncodeError::kOk; }
};

/// Number of CAN frames a transfer with `payload_len` payload bytes needs.
constexpr std::size_t frames_for_payload(std::size_t payload_len) {
  return payload_len <= 7U ? 1U : (payload_len + 2U + 6U) / 7U;
}

/// Frames a serialized payload. `crc_seed` is crc16_signature_seed(signature) of the data type
/// (used only when the transfer needs several frames). Writes nothing unless it succeeds.
EncodeResult encode_transfer(const TxMeta& meta, std::uint16_t data_type_id, std::uint16_t crc_seed,
                             const std::uint8_t* payload, std::size_t payload_len, CanFrame* out,
                             std::size_t out_capacity);

/// The transfer id of one subject (data type) published by this node: 0..31, incremented per
/// transfer, wrapping 31 -> 0. Keep one per published data type.
class TransferIdCounter {
 public:
  constexpr TransferIdCounter() = default;
  constexpr explicit TransferIdCounter(std::uint8_t first) : next_(first & kTailTransferIdMask) {}
  /// The id to use for this transfer; advances the counter.
  constexpr std::uint8_t take() {
    const std::uint8_t id = next_;
    next_ = static_cast<std::uint8_t>((next_ + 1U) % kTransferIdModulo);
    return id;
  }
  [[nodiscard]] constexpr std::uint8_t peek() const { return next_; }

 private:
  std::uint8_t next_ = 0;
};

}  // namespace rov::dronecan
