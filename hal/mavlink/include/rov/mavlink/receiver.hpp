// MAVLink 2 receive path of the operator link: one UDP datagram in, the accepted messages
// out. Pure protocol code (no OS header, no heap). Framing and CRC are the generated C
// library's (mavlink_frame_char_buffer with this receiver's own parse buffers, never the
// global channels); what is accepted follows ArduSub's rules (hal/mavlink/README.md, "Acceptance
// rules" and "MAVLink 2 framing"):
//
//  - MAVLink 2 only: a v1 frame (0xFE) with a good CRC is counted in v1_dropped.
//  - Signed frames (incompat flag 0x01) are dropped (signed_dropped): we do not verify
//    signatures, so a signed frame is not better than an unsigned one and is not accepted as
//    if it were. Unknown incompat bits make the library discard the frame (bad_incompat).
//  - A payload longer than the message's definition is dropped (bad_length); a shorter one is
//    MAVLink 2 trailing-zero truncation and is zero-filled by the library.
//  - CRC failures count in crc_errors; a message id the dialect does not know cannot be
//    checked and counts in unknown_msgid.
//  - Only the configured GCS system id (SYSID_MYGCS, default 255) is listened to: anything
//    from another sysid is counted (wrong_sysid) and dropped, whatever the message.
//  - Messages with a target must be for us: MANUAL_CONTROL.target == our sysid;
//    COMMAND_LONG, PARAM_REQUEST_LIST/READ and PARAM_SET: target_system == our sysid and
//    target_component == our compid or 0 (broadcast); SET_MODE.target_system == our sysid.
//    Others: wrong_target.
//  - Datagrams over kMaxDatagramBytes are dropped whole (oversize_datagrams). Bytes outside
//    frames count in garbage_bytes; a datagram that ends inside a frame counts in
//    truncated_frames (UDP does not split packets across datagrams, so the parser restarts
//    at each datagram).
//  - Sequence gaps of the GCS's components (seq is per sender) add to seq_lost.
//
// Valid messages of the dialect that the link does not act on (e.g. RC_CHANNELS_OVERRIDE,
// SYSTEM_TIME) count in `unhandled`, which is not an error.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/mavlink/mavlink_c.hpp"

namespace rov::mavlink {

/// Largest datagram decoded; a larger one is dropped whole. 2 KiB holds seven maximal
/// MAVLink 2 packets; ground stations send one or a few per datagram.
inline constexpr std::size_t kMaxDatagramBytes = 2048;

struct ReceiverConfig {
  std::uint8_t our_sysid = 1;
  std::uint8_t our_compid = 1;
  std::uint8_t gcs_sysid = 255;  ///< SYSID_MYGCS
};

enum class MsgKind : std::uint8_t {
  kHeartbeat,
  kManualControl,
  kCommandLong,
  kSetMode,
  kParamRequestList,
  kParamRequestRead,
  kParamSet,
};

struct Heartbeat {
  std::uint8_t type = 0;  ///< MAV_TYPE (6 = GCS)
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint32_t custom_mode = 0;
};

/// MANUAL_CONTROL: x, y, r in [-1000, 1000], z 0..1000 (500 neutral); buttons | buttons2 << 16.
struct ManualControl {
  std::int16_t x = 0, y = 0, z = 0, r = 0;
  std::uint32_t buttons = 0;
};

struct CommandLong {
  std::uint16_t command = 0;  ///< MAV_CMD
  float param[7] = {};        ///< param1..param7
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;
};

struct SetMode {
  std::uint8_t base_mode = 0;
  std::uint32_t custom_mode = 0;
};

/// PARAM_REQUEST_READ: by name when index == -1, else by index.
struct ParamRequestRead {
  char id[17] = {};  ///< NUL-terminated (the wire field has 16 characters, NUL only when shorter)
  std::int16_t index = -1;
};

struct ParamSet {
  char id[17] = {};
  float value = 0.0F;
  std::uint8_t type = 0;  ///< MAV_PARAM_TYPE
};

/// One accepted message: `kind` says which member is filled.
struct Message {
  MsgKind kind = MsgKind::kHeartbeat;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  Heartbeat heartbeat;
  ManualControl manual;
  CommandLong command;
  SetMode set_mode;
  ParamRequestRead param_read;
  ParamSet param_set;
};

class MessageSink {
 public:
  virtual void on_message(const Message& m) = 0;

 protected:
  ~MessageSink() = default;
};

struct RxCounters {
  std::uint64_t datagrams = 0;           ///< datagrams fed (incl. oversize)
  std::uint64_t bytes = 0;               ///< bytes of the decoded datagrams
  std::uint64_t oversize_datagrams = 0;  ///< > kMaxDatagramBytes, dropped whole
  std::uint64_t frames = 0;              ///< complete frames seen (good or bad CRC)
  std::uint64_t accepted = 0;            ///< passed to the sink
  std::uint64_t unhandled = 0;           ///< valid, from the GCS, for us, but not a message we act on
  std::uint64_t crc_errors = 0;
  std::uint64_t unknown_msgid = 0;
  std::uint64_t v1_dropped = 0;
  std::uint64_t signed_dropped = 0;
  std::uint64_t bad_incompat = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t wrong_sysid = 0;
  std::uint64_t wrong_target = 0;
  std::uint64_t garbage_bytes = 0;
  std::uint64_t truncated_frames = 0;
  std::uint64_t seq_lost = 0;  ///< packets missing in the GCS's sequence numbers

  /// Frames dropped for any reason (everything but accepted and unhandled). Every complete
  /// frame is exactly one of accepted, unhandled or a drop reason:
  ///   frames == accepted + unhandled + crc_errors + unknown_msgid + v1_dropped +
  ///             signed_dropped + bad_length + wrong_sysid + wrong_target.
  [[nodiscard]] std::uint64_t dropped_frames() const {
    return crc_errors + unknown_msgid + v1_dropped + signed_dropped + bad_length + wrong_sysid + wrong_target;
  }
  /// Everything dropped: frames, plus frames the library discarded early (bad_incompat),
  /// cut-off frames and oversize datagrams.
  [[nodiscard]] std::uint64_t dropped() const {
    return dropped_frames() + bad_incompat + truncated_frames + oversize_datagrams;
  }
};

class Receiver {
 public:
  explicit Receiver(const ReceiverConfig& cfg = {});

  /// Decodes one datagram; every accepted message goes to `sink`, in order. Returns how many
  /// were accepted. Never fails: whatever is wrong is counted.
  std::size_t feed(const std::uint8_t* data, std::size_t n, MessageSink& sink);

  [[nodiscard]] const RxCounters& counters() const { return counters_; }
  [[nodiscard]] const ReceiverConfig& config() const { return cfg_; }

 private:
  void on_frame(std::uint8_t framing, MessageSink& sink, std::size_t& accepted);
  bool decode(Message& m);  // false: target not ours
  void track_seq(std::uint8_t compid, std::uint8_t seq);

  struct SeqTrack {
    bool used = false;
    std::uint8_t compid = 0;
    std::uint8_t last = 0;
  };
  static constexpr std::size_t kSeqTracks = 4;

  ReceiverConfig cfg_;
  RxCounters counters_;
  mavlink_message_t rx_{};   // the library's parse buffer
  mavlink_message_t msg_{};  // the frame just completed
  mavlink_status_t status_{};
  SeqTrack seq_[kSeqTracks];
  std::size_t seq_next_ = 0;
};

}  // namespace rov::mavlink
