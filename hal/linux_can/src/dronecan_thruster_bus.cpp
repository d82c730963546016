// DroneCAN thruster bus over SocketCAN: see dronecan_thruster_bus.hpp.
#include "rov/hal/linux_can/dronecan_thruster_bus.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace rov::hal::linux_can {

namespace dc = rov::dronecan;

namespace {

/// The data types we consume; the receiver keeps a pointer, so this lives for the program.
constexpr dc::DataTypeSpec kConsumedTypes[] = {dc::kEscStatusType, dc::kNodeStatusType};

/// Bounds the time one poll() can take when a flood arrives; the rest waits for the next poll.
constexpr int kMaxFramesPerPoll = 1024;

constexpr std::int64_t kNsPerSec = 1'000'000'000;

// CAN_ERR_CRTL data[1] bits (linux/can/error.h).
constexpr std::uint8_t kCrtlRxWarning = 0x04U;
constexpr std::uint8_t kCrtlTxWarning = 0x08U;
constexpr std::uint8_t kCrtlRxPassive = 0x10U;
constexpr std::uint8_t kCrtlTxPassive = 0x20U;
constexpr std::uint8_t kCrtlActive = 0x40U;
constexpr std::uint8_t kErrDlc = 8U;  // CAN_ERR_DLC

/// CAN_RAW_FILTER for message broadcasts of one data type from any node at any priority: data type id
/// (bits 23..8) and service-not-message bit 7 = 0 must match; extended, not RTR (hal/dronecan/PROTOCOL.md,
/// "CAN identifier"; SOCKETCAN.md, "Receive filters").
RxFilter message_filter(std::uint16_t data_type_id) {
  RxFilter f;
  f.id = kWireEffFlag | (static_cast<std::uint32_t>(data_type_id) << 8U);
  f.mask = kWireEffFlag | kWireRtrFlag | (0xFFFFU << 8U) | 0x80U;
  return f;
}

}  // namespace

const char* to_string(ControllerState s) {
  switch (s) {
    case ControllerState::kErrorActive:
      return "error_active";
    case ControllerState::kErrorWarning:
      return "error_warning";
    case ControllerState::kErrorPassive:
      return "error_passive";
    case ControllerState::kBusOff:
      return "bus_off";
  }
  return "?";
}

DroneCanThrusterBus::DroneCanThrusterBus(const DroneCanBusConfig& config)
    : config_(config), io_(&socket_), external_io_(false), receiver_(kConsumedTypes, 2) {
  const char* name = config.interface_name != nullptr ? config.interface_name : "";
  const std::size_t n = std::strlen(name);
  ifname_too_long_ = n >= sizeof ifname_;
  std::memcpy(ifname_, name, ifname_too_long_ ? sizeof ifname_ - 1 : n);
  esc_to_thruster_.fill(-1);
}

DroneCanThrusterBus::DroneCanThrusterBus(const DroneCanBusConfig& config, CanIo& io) : DroneCanThrusterBus(config) {
  io_ = &io;
  external_io_ = true;
}

Status DroneCanThrusterBus::fail(Status s, const char* text) {
  std::snprintf(error_text_, sizeof error_text_, "%s", text);
  return s;
}

bool DroneCanThrusterBus::check_config() {
  const DroneCanBusConfig& c = config_;
  if (c.node_id < dc::kMinNodeId || c.node_id > dc::kMaxNodeId)
    return fail(Status::kBadArgument, "node id not in 1..127"), false;
  if (c.raw_command_priority > dc::kMaxPriority || c.node_status_priority > dc::kMaxPriority) {
    return fail(Status::kBadArgument, "priority not in 0..31"), false;
  }
  if (c.thruster_count == 0 || c.thruster_count > kMaxThrusters) {
    return fail(Status::kBadArgument, "thruster count not in 1..8"), false;
  }
  if (c.esc_timeout_ns <= 0) return fail(Status::kBadArgument, "ESC timeout must be > 0"), false;
  esc_to_thruster_.fill(-1);
  raw_len_ = 0;
  for (std::size_t i = 0; i < c.thruster_count; ++i) {
    const ThrusterChannel& ch = c.thrusters[i];
    if (ch.esc_index >= dc::kRawCommandMaxCount) return fail(Status::kBadArgument, "esc_index not in 0..19"), false;
    if (esc_to_thruster_[ch.esc_index] >= 0) return fail(Status::kBadArgument, "esc_index used twice"), false;
    if (!ch.curve.valid()) return fail(Status::kBadArgument, "invalid thrust curve"), false;
    esc_to_thruster_[ch.esc_index] = static_cast<std::int8_t>(i);
    if (ch.esc_index + 1U > raw_len_) raw_len_ = ch.esc_index + 1U;
  }
  return true;
}

Status DroneCanThrusterBus::open() {
  close();
  error_text_[0] = '\0';
  if (!check_config()) return Status::kBadArgument;
  if (!external_io_) {
    if (ifname_too_long_ || ifname_[0] == '\0') return fail(Status::kBadArgument, "interface name empty or too long");
    const RxFilter filters[] = {message_filter(dc::kEscStatusType.id), message_filter(dc::kNodeStatusType.id)};
    const Status s = socket_.open(ifname_, filters, 2, kErrSubscribed);
    if (s != Status::kOk) return fail(s, socket_.error_text());
  }
  receiver_.reset_sessions();
  open_ = true;
  started_ = false;
  return Status::kOk;
}

void DroneCanThrusterBus::close() {
  if (!external_io_) socket_.close();
  open_ = false;
}

std::int32_t DroneCanThrusterBus::to_int14(double u) {
  if (!std::isfinite(u)) return 0;
  if (u > 1.0) u = 1.0;
  if (u < -1.0) u = -1.0;
  auto v = static_cast<std::int32_t>(std::lround(u * static_cast<double>(dc::kRawCommandMax)));
  if (v > dc::kRawCommandMax) v = dc::kRawCommandMax;
  if (v < dc::kRawCommandMin) v = dc::kRawCommandMin;
  return v;
}

Status DroneCanThrusterBus::write(const ThrusterSetpoints& sp) {
  if (!open_) return Status::kNotOpen;
  if (sp.count != config_.thruster_count) return Status::kBadArgument;
  if (zero_pending_) {
    ++counters_.tx.forced_zero;
    return write_zero();
  }
  std::int32_t cmd[dc::kRawCommandMaxCount] = {};
  for (std::size_t i = 0; i < config_.thruster_count; ++i) {
    const double f = sp.thrust[i];
    const ThrusterChannel& ch = config_.thrusters[i];
    if (!std::isfinite(f)) {
      ++counters_.tx.nonfinite_setpoints;
      cmd[ch.esc_index] = 0;
      continue;
    }
    const double u = ch.curve.command(f);
    cmd[ch.esc_index] = to_int14(ch.reversed ? -u : u);
  }
  return send_raw_command(cmd);
}

Status DroneCanThrusterBus::write_zero() {
  if (!open_) return Status::kNotOpen;
  const std::int32_t cmd[dc::kRawCommandMaxCount] = {};
  return send_raw_command(cmd);
}

Status DroneCanThrusterBus::send_raw_command(const std::int32_t* cmd) {
  // The transfer id advances with every attempted transfer, sent or not (libcanard does the same when a
  // transfer is enqueued): a receiver treats any new id as a new transfer.
  const dc::TxMeta meta{config_.raw_command_priority, config_.node_id, raw_tid_.take()};
  dc::CanFrame frames[dc::kRawCommandMaxFrames];
  const dc::EncodeResult r = dc::encode_raw_command(cmd, raw_len_, meta, frames, dc::kRawCommandMaxFrames);
  if (!r.ok()) {
    ++counters_.tx.errors;  // unreachable with a checked configuration
    return Status::kIoError;
  }
  switch (send_frames(frames, r.frame_count)) {
    case SendResult::kSent: {
      ++counters_.tx.raw_commands;
      bool all_zero = true;
      for (std::size_t i = 0; i < raw_len_; ++i) all_zero = all_zero && cmd[i] == 0;
      if (all_zero) zero_pending_ = false;
      return Status::kOk;
    }
    case SendResult::kBusy:
      return Status::kBusy;
    case SendResult::kError:
      break;
  }
  return Status::kIoError;
}

DroneCanThrusterBus::SendResult DroneCanThrusterBus::send_frames(const dc::CanFrame* frames, std::size_t n) {
  WireFrame w[dc::kRawCommandMaxFrames];
  if (n > dc::kRawCommandMaxFrames) {
    ++counters_.tx.errors;  // unreachable: no transfer we encode is longer
    return SendResult::kError;
  }
  for (std::size_t i = 0; i < n; ++i) {
    w[i].can_id = kWireEffFlag | (frames[i].id & kWireEffMask);
    w[i].len = frames[i].len;
    std::memcpy(w[i].data, frames[i].data, sizeof w[i].data);
  }
  std::size_t sent = 0;
  const IoResult r = io_->send_batch(w, n, sent);
  counters_.tx.frames += static_cast<std::uint32_t>(sent);
  if (r == IoResult::kOk) {
    ++counters_.tx.transfers;
    return SendResult::kSent;
  }
  if (r == IoResult::kNoBufs || r == IoResult::kWouldBlock) {
    // SOCKETCAN.md, "Full transmit queue (ENOBUFS)": count it, skip the cycle, never queue stale setpoints.
    if (r == IoResult::kNoBufs) {
      ++counters_.tx.enobufs;
    } else {
      ++counters_.tx.eagain;
    }
    ++counters_.tx.dropped_transfers;
    if (sent > 0) ++counters_.tx.partial_transfers;
    return SendResult::kBusy;
  }
  ++counters_.tx.errors;
  return SendResult::kError;
}

Status DroneCanThrusterBus::poll(std::int64_t now_ns) {
  if (!open_) return Status::kNotOpen;
  if (!started_) {
    started_ = true;
    start_ns_ = now_ns;
    next_node_status_ns_ = now_ns;
  }
  bool any = false;
  bool read_error = false;
  std::uint32_t kernel_drops = counters_.rx.kernel_overflow;
  for (int k = 0; k < kMaxFramesPerPoll; ++k) {
    WireFrame f;
    std::int64_t stamp_ns = now_ns;
    const IoResult r = io_->receive(f, stamp_ns, kernel_drops);
    if (r == IoResult::kEmpty) break;
    if (r != IoResult::kOk) {
      ++counters_.rx.read_errors;
      read_error = true;
      break;
    }
    any = true;
    ++counters_.rx.frames;
    handle_frame(f, stamp_ns);
  }
  counters_.rx.kernel_overflow = kernel_drops;
  if (now_ns >= next_node_status_ns_) publish_node_status(now_ns);
  if (read_error) return Status::kIoError;
  return any ? Status::kOk : Status::kNoData;
}

void DroneCanThrusterBus::handle_frame(const WireFrame& f, std::int64_t stamp_ns) {
  if ((f.can_id & kWireErrFlag) != 0U) {
    handle_error_frame(f);
    return;
  }
  if ((f.can_id & kWireEffFlag) == 0U) {
    ++counters_.rx.not_extended;
    return;
  }
  if ((f.can_id & kWireRtrFlag) != 0U) {
    ++counters_.rx.remote;
    return;
  }
  dc::CanFrame cf{};
  cf.id = f.can_id & kWireEffMask;
  cf.len = f.len;  // the receiver drops len 0 and len > 8 (kBadLength)
  std::memcpy(cf.data, f.data, sizeof cf.data);
  const std::uint64_t stamp_us = stamp_ns > 0 ? static_cast<std::uint64_t>(stamp_ns / 1000) : 0U;
  dc::RxTransfer t;
  const dc::RxStatus s = receiver_.accept(cf, stamp_us, t);
  if (s == dc::RxStatus::kDropped) {
    ++counters_.rx.codec;
  } else if (s == dc::RxStatus::kComplete) {
    handle_transfer(t, stamp_ns);
  }
}

void DroneCanThrusterBus::handle_error_frame(const WireFrame& f) {
  // linux/can/error.h: the error class is in the identifier bits, details in data[0..7] (CAN_ERR_DLC).
  ErrorFrameCounters& e = counters_.err;
  ++e.frames;
  const std::uint32_t cls = f.can_id & kWireEffMask;
  const bool data_ok = f.len == kErrDlc;
  if (!data_ok) ++e.malformed;
  if ((cls & kErrTxTimeout) != 0U) ++e.tx_timeout;
  if ((cls & kErrAck) != 0U) ++e.ack;
  if ((cls & kErrCrtl) != 0U) {
    ++e.controller;
    if (data_ok) {
      const std::uint8_t d1 = f.data[1];
      if ((d1 & (kCrtlRxPassive | kCrtlTxPassive)) != 0U) {
        controller_state_ = ControllerState::kErrorPassive;
      } else if ((d1 & (kCrtlRxWarning | kCrtlTxWarning)) != 0U) {
        controller_state_ = ControllerState::kErrorWarning;
      } else if ((d1 & kCrtlActive) != 0U) {
        controller_state_ = ControllerState::kErrorActive;
      }
    }
  }
  if ((cls & kErrBusOff) != 0U) {
    ++e.bus_off;
    controller_state_ = ControllerState::kBusOff;
    zero_pending_ = true;
  }
  if ((cls & kErrRestarted) != 0U) {
    ++e.restarted;
    controller_state_ = ControllerState::kErrorActive;
    zero_pending_ = true;
  }
  if ((cls & ~kErrSubscribed) != 0U) ++e.other;
}

void DroneCanThrusterBus::handle_transfer(const dc::RxTransfer& t, std::int64_t stamp_ns) {
  if (t.data_type_id == dc::kEscStatusType.id) {
    dc::EscStatus s;
    if (dc::decode_esc_status(t.payload, t.payload_len, s) != dc::DecodeError::kOk) {
      ++counters_.rx.bad_payload;
      return;
    }
    const std::int8_t thruster = s.esc_index < kMaxEscIndex ? esc_to_thruster_[s.esc_index] : std::int8_t{-1};
    if (thruster < 0) {
      ++counters_.rx.unknown_esc_index;
      return;
    }
    EscTelemetry& e = telemetry_[static_cast<std::size_t>(thruster)];
    e.ever_seen = true;
    e.last_seen_ns = stamp_ns;
    e.error_count = s.error_count;
    e.voltage_v = s.voltage_v;
    e.current_a = s.current_a;
    e.temperature_k = s.temperature_k;
    e.rpm = s.rpm;
    e.power_rating_pct = s.power_rating_pct;
    e.node_id = t.source_node_id;
    ++counters_.rx.esc_status;
    return;
  }
  if (t.data_type_id == dc::kNodeStatusType.id) {
    dc::NodeStatus s;
    if (dc::decode_node_status(t.payload, t.payload_len, s) != dc::DecodeError::kOk) {
      ++counters_.rx.bad_payload;
      return;
    }
    if (t.source_node_id == config_.node_id) {
      ++counters_.rx.node_id_conflict;
      return;
    }
    RemoteNode& n = nodes_[t.source_node_id & 0x7FU];
    n.ever_seen = true;
    n.last_seen_ns = stamp_ns;
    n.uptime_sec = s.uptime_sec;
    n.health = s.health;
    n.mode = s.mode;
    n.vendor_specific_status_code = s.vendor_specific_status_code;
    ++counters_.rx.node_status;
    return;
  }
  ++counters_.rx.unexpected_type;
}

void DroneCanThrusterBus::publish_node_status(std::int64_t now_ns) {
  // uavcan.protocol.NodeStatus: every node publishes it at >= 1 Hz (kNodeStatusMaxPeriodMs).
  dc::NodeStatus msg;
  msg.uptime_sec = static_cast<std::uint32_t>((now_ns - start_ns_) / kNsPerSec);
  msg.health = static_cast<std::uint8_t>(health_);
  msg.mode = static_cast<std::uint8_t>(dc::NodeMode::kOperational);
  const dc::TxMeta meta{config_.node_status_priority, config_.node_id, node_status_tid_.take()};
  dc::CanFrame frame[1];
  if (dc::encode_node_status(msg, meta, frame, 1).ok() && send_frames(frame, 1) == SendResult::kSent) {
    ++counters_.tx.node_status;
  }
  // Keep the 1 s grid; after a stall, restart it from now instead of sending a burst.
  next_node_status_ns_ += static_cast<std::int64_t>(dc::kNodeStatusMaxPeriodMs) * 1'000'000;
  if (next_node_status_ns_ <= now_ns) next_node_status_ns_ = now_ns + kNsPerSec;
}

EscTelemetry DroneCanThrusterBus::esc(std::size_t thruster) const {
  if (thruster >= config_.thruster_count) return EscTelemetry{};
  return telemetry_[thruster];
}

bool DroneCanThrusterBus::esc_alive(std::size_t thruster, std::int64_t now_ns) const {
  if (thruster >= config_.thruster_count) return false;
  const EscTelemetry& e = telemetry_[thruster];
  return e.ever_seen && now_ns - e.last_seen_ns <= config_.esc_timeout_ns;
}

RemoteNode DroneCanThrusterBus::remote_node(std::uint8_t node_id) const {
  if (node_id < dc::kMinNodeId || node_id > dc::kMaxNodeId) return RemoteNode{};
  return nodes_[node_id];
}

bool DroneCanThrusterBus::node_online(std::uint8_t node_id, std::int64_t now_ns) const {
  const RemoteNode n = remote_node(node_id);
  return n.ever_seen && now_ns - n.last_seen_ns <= static_cast<std::int64_t>(dc::kNodeOfflineTimeoutMs) * 1'000'000;
}

}  // namespace rov::hal::linux_can
