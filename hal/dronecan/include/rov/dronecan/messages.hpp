// The DroneCAN messages the thruster bus uses (hal/dronecan/PROTOCOL.md, "Messages"; DSDL files
// uavcan/equipment/esc/1030.RawCommand.uavcan, 1034.Status.uavcan, uavcan/protocol/341.NodeStatus.uavcan).
// All encoders follow the DSDL "saturated" cast mode (the default of every field here): an
// out-of-range value is clamped to the nearest representable one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/dronecan/can.hpp"
#include "rov/dronecan/transfer.hpp"

namespace rov::dronecan {

/// Static description of a data type: what a receiver needs to reassemble and check its transfers.
struct DataTypeSpec {
  std::uint16_t id;           ///< default data type id
  std::uint64_t signature;    ///< 64-bit DSDL data type signature (seeds the transfer CRC)
  std::uint16_t max_payload;  ///< largest valid payload [bytes]
};

// ---- uavcan.equipment.esc.RawCommand (1030): int14[<=20] cmd, last field, so no length prefix. ----

inline constexpr DataTypeSpec kRawCommandType{1030U, 0x217F5C87D7EC951DULL, 35U};  // 20 x 14 bits = 35 bytes
inline constexpr std::size_t kRawCommandMaxCount = 20;                             ///< DSDL array capacity
inline constexpr std::int32_t kRawCommandMin = -8192;                              ///< int14 range; negative = reverse
inline constexpr std::int32_t kRawCommandMax = 8191;
/// Frames needed for `count` commands: 1 for <= 4 (4 x 14 bits = 7 bytes), 3 for 8, 6 for 20.
constexpr std::size_t raw_command_frame_count(std::size_t count) { return frames_for_payload((count * 14U + 7U) / 8U); }
inline constexpr std::size_t kRawCommandMaxFrames = raw_command_frame_count(kRawCommandMaxCount);

/// A decoded RawCommand: cmd[i] is the setpoint of ESC index i, -8192..8191.
struct RawCommand {
  std::uint8_t count = 0;
  std::int16_t cmd[kRawCommandMaxCount] = {};
};

/// Encodes `count` (1..20) commands, each clamped to -8192..8191, into frames out[0..]. One frame for
/// count <= 4, otherwise a multi-frame transfer with CRC. An empty command (count 0) is rejected
/// (kBadCount) although DSDL allows it: it carries no setpoint.
EncodeResult encode_raw_command(const std::int32_t* cmd, std::size_t count, const TxMeta& meta, CanFrame* out,
                                std::size_t out_capacity);

// ---- uavcan.protocol.NodeStatus (341): 56 bits, always a single frame. ----

inline constexpr DataTypeSpec kNodeStatusType{341U, 0x0F0868D0C1A7C6F1ULL, 7U};

enum class NodeHealth : std::uint8_t { kOk = 0, kWarning = 1, kError = 2, kCritical = 3 };
enum class NodeMode : std::uint8_t {
  kOperational = 0,
  kInitialization = 1,
  kMaintenance = 2,
  kSoftwareUpdate = 3,
  kOffline = 7,
};
inline constexpr std::uint32_t kNodeStatusMaxPeriodMs = 1000;  ///< publish at >= 1 Hz
inline constexpr std::uint32_t kNodeOfflineTimeoutMs = 3000;   ///< offline after 3 s of silence

struct NodeStatus {
  std::uint32_t uptime_sec = 0;  ///< [s]
  std::uint8_t health = 0;       ///< uint2, a NodeHealth; encoder clamps to 3
  std::uint8_t mode = 0;         ///< uint3, a NodeMode (4..6 reserved); clamps to 7
  std::uint8_t sub_mode = 0;     ///< uint3, clamps to 7
  std::uint16_t vendor_specific_status_code = 0;
};

EncodeResult encode_node_status(const NodeStatus& msg, const TxMeta& meta, CanFrame* out, std::size_t out_capacity);

// ---- uavcan.equipment.esc.Status (1034): 110 bits = 14 bytes, always a multi-frame transfer (3 frames). ----

inline constexpr DataTypeSpec kEscStatusType{1034U, 0xA9AF28AEA2FBB254ULL, 14U};
inline constexpr std::size_t kEscStatusFrames = frames_for_payload(14U);

/// Bits of EscStatus::nonfinite: which float fields were NaN or infinite on the wire. DSDL: "unknown
/// fields should be set to NAN", so a NaN is the ESC saying "not measured", not an error.
enum EscStatusFlag : std::uint8_t {
  kEscVoltageNonFinite = 1U << 0,
  kEscCurrentNonFinite = 1U << 1,
  kEscTemperatureNonFinite = 1U << 2,
};

struct EscStatus {
  std::uint32_t error_count = 0;      ///< resets when the motor restarts
  float voltage_v = 0.0F;             ///< [V] (float16 on the wire)
  float current_a = 0.0F;             ///< [A], negative when braking regeneratively (float16)
  float temperature_k = 0.0F;         ///< [K] (float16)
  std::int32_t rpm = 0;               ///< int18, -131072..131071, negative = reverse
  std::uint8_t power_rating_pct = 0;  ///< uint7, 0..127 [%]
  std::uint8_t esc_index = 0;         ///< uint5, 0..31, index into RawCommand::cmd
  std::uint8_t nonfinite = 0;         ///< EscStatusFlag bits; set by the decoder, ignored by the encoder
};

/// Encodes an ESC status (for simulators and tests; the vehicle only receives it). Saturated cast:
/// finite floats beyond +-65504 become +-65504, infinities and NaN are kept; integers are clamped.
EncodeResult encode_esc_status(const EscStatus& msg, const TxMeta& meta, CanFrame* out, std::size_t out_capacity);

// ---- Decoders: from a reassembled transfer payload (see Receiver). ----

enum class DecodeError : std::uint8_t {
  kOk = 0,
  kTooShort,    ///< fewer bytes than the message needs
  kTooLong,     ///< more bytes than the message can have
  kBadPadding,  ///< RawCommand: 8 or more bits left over (not a whole number of int14)
};

const char* to_string(DecodeError e);

DecodeError decode_raw_command(const std::uint8_t* payload, std::size_t len, RawCommand& out);
DecodeError decode_node_status(const std::uint8_t* payload, std::size_t len, NodeStatus& out);
/// Never yields a NaN/inf without the matching EscStatusFlag bit set in out.nonfinite.
DecodeError decode_esc_status(const std::uint8_t* payload, std::size_t len, EscStatus& out);

}  // namespace rov::dronecan
