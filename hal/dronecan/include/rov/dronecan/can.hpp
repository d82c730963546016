// CAN frame and 29-bit identifier of a DroneCAN (UAVCAN v0) message broadcast.
//
// Identifier layout (hal/dronecan/PROTOCOL.md, "CAN identifier"):
//   bits 28..24  priority, 0 = highest, 31 = lowest
//   bits 23..8   data type id (16 bits)
//   bit  7       service-not-message, 0 for a message
//   bits 6..0    source node id, 1..127 (0 would be an anonymous message, whose bits 23..8
//                carry a discriminator instead of the full data type id)
// Pure functions, no allocation, no exceptions.
#pragma once

#include <cstdint>

namespace rov::dronecan {

/// One classic CAN 2.0B data frame. `id` is the bare 29-bit extended identifier: no
/// EFF/RTR/ERR flag bits (a SocketCAN backend strips CAN_EFF_FLAG on receive and sets it on send).
struct CanFrame {
  std::uint32_t id;      ///< 29-bit extended identifier
  std::uint8_t len;      ///< number of valid bytes in data[], 0..8
  std::uint8_t data[8];  ///< payload; the last valid byte is the DroneCAN tail byte
};

inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;  ///< 29 bits
inline constexpr std::uint8_t kMaxFrameBytes = 8;              ///< classic CAN
inline constexpr std::uint8_t kMaxPriority = 31;               ///< 5-bit field, 31 = lowest
inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;
inline constexpr std::uint8_t kPriorityEscCommand = 7;  ///< what ArduPilot uses for ESC commands

/// The fields of a message-broadcast identifier.
struct MessageId {
  std::uint8_t priority = 0;        ///< 0..31, 0 = highest
  std::uint16_t data_type_id = 0;   ///< 0..65535
  std::uint8_t source_node_id = 0;  ///< 1..127
};

/// Why an identifier could not be composed or parsed. kOk means success.
enum class IdError : std::uint8_t {
  kOk = 0,
  kNotExtended,   ///< bits above bit 28 are set: not a bare 29-bit identifier
  kServiceFrame,  ///< bit 7 set: a service request/response, not a message broadcast
  kAnonymous,     ///< source node id 0: an anonymous message (not supported)
  kBadPriority,   ///< priority > 31
  kBadNodeId,     ///< source node id outside 1..127
};

/// A short, stable name for an IdError (no allocation).
const char* to_string(IdError e);

/// Builds the 29-bit identifier of a message broadcast into `out`. On error `out` is untouched.
IdError compose_message_id(const MessageId& id, std::uint32_t& out);

/// Splits a 29-bit identifier into its fields. Service frames, anonymous messages and
/// identifiers wider than 29 bits are rejected; on error `out` is untouched.
IdError parse_message_id(std::uint32_t can_id, MessageId& out);

// ---- Tail byte (PROTOCOL.md, "Tail byte"): last data byte of every frame. ----

inline constexpr std::uint8_t kTailStartOfTransfer = 0x80U;  ///< bit 7
inline constexpr std::uint8_t kTailEndOfTransfer = 0x40U;    ///< bit 6
inline constexpr std::uint8_t kTailToggle = 0x20U;           ///< bit 5
inline constexpr std::uint8_t kTailTransferIdMask = 0x1FU;   ///< bits 4..0
inline constexpr std::uint8_t kTransferIdModulo = 32U;       ///< transfer ids are 0..31 and wrap

/// The decoded tail byte.
struct Tail {
  bool start_of_transfer;
  bool end_of_transfer;
  bool toggle;
  std::uint8_t transfer_id;  ///< 0..31
};

constexpr Tail parse_tail(std::uint8_t b) {
  return Tail{(b & kTailStartOfTransfer) != 0U, (b & kTailEndOfTransfer) != 0U, (b & kTailToggle) != 0U,
              static_cast<std::uint8_t>(b & kTailTransferIdMask)};
}

constexpr std::uint8_t make_tail(bool start, bool end, bool toggle, std::uint8_t transfer_id) {
  return static_cast<std::uint8_t>((start ? kTailStartOfTransfer : 0U) | (end ? kTailEndOfTransfer : 0U) |
                                   (toggle ? kTailToggle : 0U) | (transfer_id & kTailTransferIdMask));
}

}  // namespace rov::dronecan
