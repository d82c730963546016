// The thruster bus of the vehicle over Linux SocketCAN: DroneCAN (UAVCAN v0) ESCs on CAN 2.0B.
//
// Out: uavcan.equipment.esc.RawCommand (1030, int14[<=20], index = ESC index) from thrust setpoints
// through each thruster's ThrustCurve (negated for a reversed thruster: ThrusterChannel::reversed),
// and our own uavcan.protocol.NodeStatus (341) at 1 Hz.
// In:  uavcan.equipment.esc.Status (1034) per ESC, NodeStatus of the other nodes, and the SocketCAN
// error frames of the controller (linux/can/error.h).
// Wire format: hal/dronecan/PROTOCOL.md and the DSDL files named there; socket practice:
// SOCKETCAN.md (hal/linux_can).
//
// Rules the thruster path follows (SOCKETCAN.md, "Full transmit queue (ENOBUFS)" and "Bus-off and
// restart"; ArduPilot AP_DroneCAN does the same):
// - never queue or retry stale setpoints: when the socket or device queue is full (EAGAIN/ENOBUFS)
//   the rest of the transfer is dropped and write() returns kBusy; the next write() sends fresh
//   setpoints. A partially sent multi-frame transfer is abandoned (the ESC's receiver discards it on
//   the next start frame or its timeout) and the transfer id still advances.
// - after a bus-off or a controller restart the next RawCommand sent is an all-zero one, whatever the
//   setpoints, before normal commands resume.
// - non-finite setpoints give a zero command for that thruster.
//
// write(), write_zero() and poll() use fixed storage only (no heap) and never throw; a malformed
// frame is counted and dropped. Not thread-safe: call everything from the control thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rov/core/thrust_curve.hpp"
#include "rov/dronecan/dronecan.hpp"
#include "rov/hal/esc.hpp"
#include "rov/hal/hal.hpp"
#include "rov/hal/linux_can/can_io.hpp"
#include "rov/hal/linux_can/socket_can.hpp"

namespace rov::hal::linux_can {

/// One thruster of the vehicle (in the vehicle file's thruster order).
struct ThrusterChannel {
  std::uint8_t esc_index = 0;  ///< index into RawCommand::cmd and esc.Status::esc_index, 0..19
  /// The thruster's thrust curve along its positive thrust direction (the vehicle file's `direction`).
  rov::core::ThrustCurve<double> curve{};
  /// The vehicle file's `reversed`: a positive ESC command pushes against `direction`, so the
  /// command sent is -curve.command(thrust).
  bool reversed = false;
};

struct DroneCanBusConfig {
  /// SocketCAN interface name (copied at construction; at most 15 characters, IFNAMSIZ - 1).
  const char* interface_name = "can0";
  std::uint8_t node_id = 1;                                                ///< our node id, 1..127
  std::uint8_t raw_command_priority = rov::dronecan::kPriorityEscCommand;  ///< 0..31; 7 like ArduPilot
  /// 0..31; 24 is libcanard's CANARD_TRANSFER_PRIORITY_LOW, what its demo node uses for NodeStatus.
  std::uint8_t node_status_priority = 24;
  std::size_t thruster_count = 0;  ///< 1..kMaxThrusters
  std::array<ThrusterChannel, kMaxThrusters> thrusters{};
  /// An ESC is alive while its last esc.Status is at most this old [ns].
  std::int64_t esc_timeout_ns = 300'000'000;
};

/// CAN controller state as the error frames report it (linux/can/error.h, CAN_ERR_CRTL data[1]).
enum class ControllerState : std::uint8_t {
  kErrorActive = 0,  ///< normal (also after CAN_ERR_RESTARTED or CAN_ERR_CRTL_ACTIVE)
  kErrorWarning,     ///< CAN_ERR_CRTL_{RX,TX}_WARNING
  kErrorPassive,     ///< CAN_ERR_CRTL_{RX,TX}_PASSIVE
  kBusOff,           ///< CAN_ERR_BUSOFF
};
const char* to_string(ControllerState s);

struct TxCounters {
  std::uint32_t frames = 0;               ///< frames the socket accepted
  std::uint32_t transfers = 0;            ///< transfers sent completely (RawCommand + NodeStatus)
  std::uint32_t raw_commands = 0;         ///< RawCommand transfers sent completely
  std::uint32_t node_status = 0;          ///< NodeStatus transfers sent
  std::uint32_t enobufs = 0;              ///< sends refused with ENOBUFS (device queue full)
  std::uint32_t eagain = 0;               ///< sends refused with EAGAIN (socket send buffer full)
  std::uint32_t dropped_transfers = 0;    ///< transfers given up because of ENOBUFS/EAGAIN
  std::uint32_t partial_transfers = 0;    ///< of those, multi-frame ones that had some frames out
  std::uint32_t errors = 0;               ///< other send errors (e.g. ENETDOWN)
  std::uint32_t forced_zero = 0;          ///< write() calls that sent zero because of a bus-off/restart
  std::uint32_t nonfinite_setpoints = 0;  ///< setpoints replaced by zero because they were NaN/inf
};

struct RxCounters {
  std::uint32_t frames = 0;             ///< frames read from the socket (data and error frames)
  std::uint32_t esc_status = 0;         ///< esc.Status transfers decoded and mapped to a thruster
  std::uint32_t node_status = 0;        ///< NodeStatus transfers of other nodes
  std::uint32_t not_extended = 0;       ///< dropped: 11-bit frame
  std::uint32_t remote = 0;             ///< dropped: RTR frame
  std::uint32_t codec = 0;              ///< dropped by the transfer receiver (reasons: codec_stats())
  std::uint32_t bad_payload = 0;        ///< dropped: a complete transfer whose payload did not decode
  std::uint32_t unknown_esc_index = 0;  ///< dropped: esc.Status for an index no thruster uses
  std::uint32_t unexpected_type = 0;    ///< dropped: a complete transfer of a type we do not consume
  std::uint32_t node_id_conflict = 0;   ///< dropped: a NodeStatus from our own node id (another node!)
  std::uint32_t kernel_overflow = 0;    ///< frames the kernel dropped on our socket (SO_RXQ_OVFL)
  std::uint32_t read_errors = 0;        ///< recvmsg errors other than EAGAIN
};

struct ErrorFrameCounters {
  std::uint32_t frames = 0;      ///< error frames received
  std::uint32_t bus_off = 0;     ///< CAN_ERR_BUSOFF
  std::uint32_t controller = 0;  ///< CAN_ERR_CRTL (controller state / overflow, data[1])
  std::uint32_t tx_timeout = 0;  ///< CAN_ERR_TX_TIMEOUT
  std::uint32_t ack = 0;         ///< CAN_ERR_ACK (no ACK: nobody else on the bus)
  std::uint32_t restarted = 0;   ///< CAN_ERR_RESTARTED
  std::uint32_t other = 0;       ///< any other class bit (should not pass our CAN_RAW_ERR_FILTER)
  std::uint32_t malformed = 0;   ///< error frame with len != CAN_ERR_DLC (8): classes counted, data ignored
};

struct BusCounters {
  TxCounters tx;
  RxCounters rx;
  ErrorFrameCounters err;
};

/// What we last heard from another node's NodeStatus.
struct RemoteNode {
  bool ever_seen = false;
  std::int64_t last_seen_ns = 0;
  std::uint32_t uptime_sec = 0;
  std::uint8_t health = 0;  ///< rov::dronecan::NodeHealth
  std::uint8_t mode = 0;    ///< rov::dronecan::NodeMode
  std::uint16_t vendor_specific_status_code = 0;
};

/// The CAN_ERR_* classes the bus subscribes to (SOCKETCAN.md, "Error frames": no CAN_ERR_BUSERROR, it floods).
inline constexpr std::uint32_t kErrTxTimeout = 0x001U;  // CAN_ERR_TX_TIMEOUT
inline constexpr std::uint32_t kErrCrtl = 0x004U;       // CAN_ERR_CRTL
inline constexpr std::uint32_t kErrAck = 0x020U;        // CAN_ERR_ACK
inline constexpr std::uint32_t kErrBusOff = 0x040U;     // CAN_ERR_BUSOFF
inline constexpr std::uint32_t kErrRestarted = 0x100U;  // CAN_ERR_RESTARTED
inline constexpr std::uint32_t kErrSubscribed = kErrTxTimeout | kErrCrtl | kErrAck | kErrBusOff | kErrRestarted;

class DroneCanThrusterBus final : public rov::hal::ThrusterOutput, public rov::hal::EscMonitor {
 public:
  /// Talks through its own SocketCanIo, opened by open().
  explicit DroneCanThrusterBus(const DroneCanBusConfig& config);
  /// Talks through `io` (which must outlive the bus); open() then only checks the configuration. For
  /// tests and for callers that own the socket.
  DroneCanThrusterBus(const DroneCanBusConfig& config, CanIo& io);

  /// Checks the configuration and opens the socket: CAN_RAW_FILTER for esc.Status (1034) and NodeStatus
  /// (341) message frames from any node at any priority, CAN_RAW_ERR_FILTER kErrSubscribed. kOk, or
  /// kBadArgument / kNotOpen with error_text() set (e.g. "... (kernel has no CAN)").
  Status open();
  void close();
  [[nodiscard]] bool is_open() const { return open_; }
  [[nodiscard]] const char* error_text() const { return error_text_; }

  // ThrusterOutput
  /// Thrust [N] per thruster -> curve.command() -> round(u * 8191) at its esc_index. sp.count must equal
  /// thruster_count() (else kBadArgument, nothing sent). kOk, kBusy (dropped: EAGAIN/ENOBUFS), kIoError,
  /// kNotOpen. After a bus-off/restart this sends one all-zero RawCommand instead (counted in
  /// tx.forced_zero) and returns its status.
  Status write(const ThrusterSetpoints& sp) override;
  [[nodiscard]] std::size_t thruster_count() const override { return config_.thruster_count; }

  /// Sends an all-zero RawCommand (same array length as write()). Clears a pending forced zero.
  Status write_zero();

  /// Reads every pending frame, updates ESC telemetry, node table, error state and counters, and
  /// publishes our NodeStatus when it is due (first call, then every second). `now_ns` is
  /// CLOCK_MONOTONIC [ns]. kOk if a frame was read, kNoData if none, kNotOpen, kIoError on a read error.
  Status poll(std::int64_t now_ns);

  // EscMonitor
  [[nodiscard]] std::size_t esc_count() const override { return config_.thruster_count; }
  [[nodiscard]] EscTelemetry esc(std::size_t thruster) const override;
  /// esc.Status from thruster i's ESC within the last esc_timeout_ns.
  [[nodiscard]] bool esc_alive(std::size_t thruster, std::int64_t now_ns) const;

  /// Health reported in our NodeStatus (kOk, kWarning, kError; kCritical is accepted too).
  void set_health(rov::dronecan::NodeHealth h) { health_ = h; }
  [[nodiscard]] rov::dronecan::NodeHealth health() const { return health_; }

  [[nodiscard]] ControllerState controller_state() const { return controller_state_; }
  /// True from a bus-off/restart error frame until an all-zero RawCommand went out completely.
  [[nodiscard]] bool zero_pending() const { return zero_pending_; }
  [[nodiscard]] const BusCounters& counters() const { return counters_; }
  [[nodiscard]] const rov::dronecan::RxStats& codec_stats() const { return receiver_.stats(); }
  /// Node table entry of `node_id` (1..127); a default entry for others.
  [[nodiscard]] RemoteNode remote_node(std::uint8_t node_id) const;
  /// A node is online while its NodeStatus is at most 3 s old (kNodeOfflineTimeoutMs).
  [[nodiscard]] bool node_online(std::uint8_t node_id, std::int64_t now_ns) const;
  /// Length of the RawCommand array we send: max esc_index + 1.
  [[nodiscard]] std::size_t raw_command_length() const { return raw_len_; }
  /// The int14 command of a normalized command u in [-1, 1]: round(u * 8191), clamped to -8192..8191;
  /// non-finite u gives 0.
  static std::int32_t to_int14(double u);
  /// Transfer id the next RawCommand will carry.
  [[nodiscard]] std::uint8_t next_raw_command_transfer_id() const { return raw_tid_.peek(); }

 private:
  static constexpr std::size_t kMaxEscIndex = 32;  // esc.Status::esc_index is uint5
  enum class SendResult : std::uint8_t { kSent, kBusy, kError };

  bool check_config();
  Status send_raw_command(const std::int32_t* cmd);
  SendResult send_frames(const rov::dronecan::CanFrame* frames, std::size_t n);
  void handle_frame(const WireFrame& f, std::int64_t stamp_ns);
  void handle_error_frame(const WireFrame& f);
  void handle_transfer(const rov::dronecan::RxTransfer& t, std::int64_t stamp_ns);
  void publish_node_status(std::int64_t now_ns);
  Status fail(Status s, const char* text);

  DroneCanBusConfig config_;
  char ifname_[16] = {};
  bool ifname_too_long_ = false;
  SocketCanIo socket_;
  CanIo* io_;
  bool external_io_;
  bool open_ = false;
  char error_text_[kErrorTextSize] = {};

  std::size_t raw_len_ = 0;
  std::array<std::int8_t, kMaxEscIndex> esc_to_thruster_{};
  std::array<EscTelemetry, kMaxThrusters> telemetry_{};
  std::array<RemoteNode, 128> nodes_{};

  rov::dronecan::Receiver receiver_;
  rov::dronecan::TransferIdCounter raw_tid_;
  rov::dronecan::TransferIdCounter node_status_tid_;
  rov::dronecan::NodeHealth health_ = rov::dronecan::NodeHealth::kOk;
  bool started_ = false;
  std::int64_t start_ns_ = 0;
  std::int64_t next_node_status_ns_ = 0;

  ControllerState controller_state_ = ControllerState::kErrorActive;
  bool zero_pending_ = false;
  BusCounters counters_;
};

}  // namespace rov::hal::linux_can
