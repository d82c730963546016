// Reassembly of incoming DroneCAN message transfers (hal/dronecan/PROTOCOL.md, "Tail byte",
// "Single-frame transfers", "Multi-frame transfers", "Transfer CRC").
//
// Frames are grouped into sessions keyed by (data type id, source node id). A single-frame transfer
// (start and end set) completes at once. A multi-frame transfer opens a session on its start frame
// and is checked frame by frame: same transfer id, toggle alternating from 0, every frame but the
// last 8 bytes long, payload within the data type's bound; on the end frame the transfer CRC (seeded
// with the data type signature) must match. A frame that fails a check is dropped and counted with
// its RxDrop reason. Fixed storage, no allocation; the caller supplies a monotonic time stamp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/dronecan/can.hpp"
#include "rov/dronecan/messages.hpp"

namespace rov::dronecan {

/// Why a frame was dropped.
enum class RxDrop : std::uint8_t {
  kNone = 0,
  kBadId,            ///< not a 29-bit identifier
  kServiceFrame,     ///< service request/response (bit 7): not handled here
  kAnonymous,        ///< source node id 0
  kBadLength,        ///< len 0 (no tail byte) or > 8
  kUnknownDataType,  ///< data type id not in the receiver's table
  kMissingStart,     ///< continuation frame with no transfer in progress (or it timed out)
  kWrongToggle,      ///< toggle bit out of sequence (also: start frame with toggle 1); a duplicate
                     ///< frame lands here and the session goes on
  kWrongTransferId,  ///< continuation frame of another transfer id than the one in progress
  kShortFrame,       ///< a start or middle frame of a multi-frame transfer with fewer than 8 bytes
  kTooLong,          ///< payload beyond the data type's max_payload (session abandoned)
  kBadCrc,           ///< transfer CRC mismatch on the end frame (session abandoned)
  kNoSession,        ///< all session slots are busy with live transfers
  kCount,            ///< number of reasons (array size), not a reason
};

const char* to_string(RxDrop r);

/// What accept() did with a frame.
enum class RxStatus : std::uint8_t {
  kIncomplete,  ///< the frame was taken; its transfer is not complete yet
  kComplete,    ///< the frame completed a transfer: the RxTransfer out-parameter is filled
  kDropped,     ///< the frame was dropped: see last_drop()
};

inline constexpr std::size_t kRxMaxPayload = 40;               ///< >= every supported type's max_payload [bytes]
inline constexpr std::size_t kRxSessions = 16;                 ///< concurrent multi-frame transfers
inline constexpr std::uint64_t kRxDefaultTimeoutUs = 1000000;  ///< session gap that abandons a transfer [us]

/// A completed transfer. The payload is a copy: it stays valid after the next accept().
struct RxTransfer {
  std::uint64_t timestamp_us = 0;  ///< time stamp of its first frame [us]
  std::uint16_t data_type_id = 0;
  std::uint8_t priority = 0;
  std::uint8_t source_node_id = 0;
  std::uint8_t transfer_id = 0;
  std::uint16_t payload_len = 0;  ///< [bytes], without the transfer CRC
  std::uint8_t payload[kRxMaxPayload] = {};
};

struct RxStats {
  std::uint32_t frames = 0;     ///< frames offered to accept()
  std::uint32_t transfers = 0;  ///< transfers completed
  std::uint32_t abandoned = 0;  ///< transfers replaced by a new start or timed out unfinished
  std::uint32_t dropped = 0;    ///< frames dropped (sum of by_reason)
  std::uint32_t by_reason[static_cast<std::size_t>(RxDrop::kCount)] = {};
  [[nodiscard]] std::uint32_t count(RxDrop r) const { return by_reason[static_cast<std::size_t>(r)]; }
};

/// The data types a default-constructed Receiver accepts: RawCommand, esc.Status, NodeStatus.
inline constexpr DataTypeSpec kDefaultRxTypes[] = {kRawCommandType, kEscStatusType, kNodeStatusType};

class Receiver {
 public:
  /// Accepts the default types. `timeout_us`: a multi-frame transfer whose next frame comes later
  /// than this after the previous one is abandoned.
  explicit Receiver(std::uint64_t timeout_us = kRxDefaultTimeoutUs);
  /// Accepts the `n_types` types of `types` (the array must outlive the receiver); types whose
  /// max_payload exceeds kRxMaxPayload are accepted up to kRxMaxPayload bytes.
  Receiver(const DataTypeSpec* types, std::size_t n_types, std::uint64_t timeout_us = kRxDefaultTimeoutUs);

  /// Offers one frame received at `now_us` (monotonic). On kComplete, `out` holds the transfer; it is
  /// not touched otherwise.
  RxStatus accept(const CanFrame& frame, std::uint64_t now_us, RxTransfer& out);

  [[nodiscard]] RxDrop last_drop() const { return last_drop_; }
  [[nodiscard]] const RxStats& stats() const { return stats_; }
  void reset_stats() { stats_ = RxStats{}; }
  /// Forgets every transfer in progress.
  void reset_sessions();

 private:
  struct Session {
    bool active = false;
    std::uint16_t data_type_id = 0;
    std::uint8_t source_node_id = 0;
    std::uint8_t priority = 0;
    std::uint8_t transfer_id = 0;
    bool next_toggle = false;
    std::uint16_t crc_expected = 0;
    std::uint16_t crc_seed = 0;
    std::uint16_t max_payload = 0;
    std::uint16_t len = 0;
    std::uint64_t started_us = 0;
    std::uint64_t last_us = 0;
    std::uint8_t payload[kRxMaxPayload] = {};
  };

  RxStatus drop(RxDrop r);
  const DataTypeSpec* find_type(std::uint16_t id) const;
  Session* find_session(std::uint16_t dtid, std::uint8_t node);
  Session* claim_session(std::uint64_t now_us);
  bool expired(const Session& s, std::uint64_t now_us) const;

  const DataTypeSpec* types_;
  std::size_t n_types_;
  std::uint64_t timeout_us_;
  Session sessions_[kRxSessions];
  RxStats stats_;
  RxDrop last_drop_ = RxDrop::kNone;
};

}  // namespace rov::dronecan
