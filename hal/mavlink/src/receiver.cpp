#include "rov/mavlink/receiver.hpp"

#include <cstring>

namespace rov::mavlink {
namespace {

// The wire's char[16] param_id: NUL-terminated only when shorter than 16.
void copy_param_id(char (&dst)[17], const char* src) {
  std::memcpy(dst, src, 16);
  dst[16] = '\0';
}

bool component_ok(std::uint8_t target, std::uint8_t ours) { return target == ours || target == 0; }

}  // namespace

Receiver::Receiver(const ReceiverConfig& cfg) : cfg_(cfg) {}

std::size_t Receiver::feed(const std::uint8_t* data, std::size_t n, MessageSink& sink) {
  ++counters_.datagrams;
  if (n > kMaxDatagramBytes) {
    ++counters_.oversize_datagrams;
    return 0;
  }
  counters_.bytes += n;
  // Each datagram holds whole packets: start from a clean parser.
  std::memset(&status_, 0, sizeof status_);
  status_.parse_state = MAVLINK_PARSE_STATE_IDLE;
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t c = data[i];
    const auto before = static_cast<mavlink_parse_state_t>(status_.parse_state);
    if (before == MAVLINK_PARSE_STATE_IDLE && c != MAVLINK_STX && c != MAVLINK_STX_MAVLINK1) {
      ++counters_.garbage_bytes;
    }
    if (before == MAVLINK_PARSE_STATE_GOT_LENGTH && (c & ~MAVLINK_IFLAG_MASK) != 0) {
      ++counters_.bad_incompat;  // the library returns to IDLE and rescans from the next byte
    }
    const std::uint8_t framing = mavlink_frame_char_buffer(&rx_, &status_, c, &msg_, nullptr);
    if (framing != MAVLINK_FRAMING_INCOMPLETE) on_frame(framing, sink, accepted);
  }
  if (status_.parse_state != MAVLINK_PARSE_STATE_IDLE) ++counters_.truncated_frames;
  return accepted;
}

void Receiver::on_frame(std::uint8_t framing, MessageSink& sink, std::size_t& accepted) {
  ++counters_.frames;
  const mavlink_msg_entry_t* entry = mavlink_get_msg_entry(msg_.msgid);
  if (entry == nullptr) {
    ++counters_.unknown_msgid;  // no CRC_EXTRA: the library reports it as a bad CRC
    return;
  }
  if (framing != MAVLINK_FRAMING_OK) {
    ++counters_.crc_errors;  // BAD_CRC (BAD_SIGNATURE cannot happen: no signing state)
    return;
  }
  if (msg_.magic != MAVLINK_STX) {
    ++counters_.v1_dropped;
    return;
  }
  if ((msg_.incompat_flags & MAVLINK_IFLAG_SIGNED) != 0) {
    ++counters_.signed_dropped;
    return;
  }
  if (msg_.len > entry->max_msg_len) {
    ++counters_.bad_length;
    return;
  }
  if (msg_.sysid != cfg_.gcs_sysid) {
    ++counters_.wrong_sysid;
    return;
  }
  track_seq(msg_.compid, msg_.seq);
  Message m;
  m.sysid = msg_.sysid;
  m.compid = msg_.compid;
  switch (msg_.msgid) {
    case MAVLINK_MSG_ID_HEARTBEAT:
      m.kind = MsgKind::kHeartbeat;
      break;
    case MAVLINK_MSG_ID_MANUAL_CONTROL:
      m.kind = MsgKind::kManualControl;
      break;
    case MAVLINK_MSG_ID_COMMAND_LONG:
      m.kind = MsgKind::kCommandLong;
      break;
    case MAVLINK_MSG_ID_SET_MODE:
      m.kind = MsgKind::kSetMode;
      break;
    case MAVLINK_MSG_ID_PARAM_REQUEST_LIST:
      m.kind = MsgKind::kParamRequestList;
      break;
    case MAVLINK_MSG_ID_PARAM_REQUEST_READ:
      m.kind = MsgKind::kParamRequestRead;
      break;
    case MAVLINK_MSG_ID_PARAM_SET:
      m.kind = MsgKind::kParamSet;
      break;
    default:
      ++counters_.unhandled;
      return;
  }
  if (!decode(m)) {
    ++counters_.wrong_target;
    return;
  }
  ++counters_.accepted;
  ++accepted;
  sink.on_message(m);
}

bool Receiver::decode(Message& m) {
  switch (m.kind) {
    case MsgKind::kHeartbeat: {
      mavlink_heartbeat_t p;
      mavlink_msg_heartbeat_decode(&msg_, &p);
      m.heartbeat = {p.type, p.autopilot, p.base_mode, p.system_status, p.custom_mode};
      return true;
    }
    case MsgKind::kManualControl: {
      mavlink_manual_control_t p;
      mavlink_msg_manual_control_decode(&msg_, &p);
      m.manual.x = p.x;
      m.manual.y = p.y;
      m.manual.z = p.z;
      m.manual.r = p.r;
      m.manual.buttons = static_cast<std::uint32_t>(p.buttons) | (static_cast<std::uint32_t>(p.buttons2) << 16U);
      return p.target == cfg_.our_sysid;
    }
    case MsgKind::kCommandLong: {
      mavlink_command_long_t p;
      mavlink_msg_command_long_decode(&msg_, &p);
      m.command.command = p.command;
      const float ps[7] = {p.param1, p.param2, p.param3, p.param4, p.param5, p.param6, p.param7};
      for (int i = 0; i < 7; ++i) m.command.param[i] = ps[i];
      m.command.target_component = p.target_component;
      m.command.confirmation = p.confirmation;
      return p.target_system == cfg_.our_sysid && component_ok(p.target_component, cfg_.our_compid);
    }
    case MsgKind::kSetMode: {
      mavlink_set_mode_t p;
      mavlink_msg_set_mode_decode(&msg_, &p);
      m.set_mode = {p.base_mode, p.custom_mode};
      return p.target_system == cfg_.our_sysid;
    }
    case MsgKind::kParamRequestList: {
      mavlink_param_request_list_t p;
      mavlink_msg_param_request_list_decode(&msg_, &p);
      return p.target_system == cfg_.our_sysid && component_ok(p.target_component, cfg_.our_compid);
    }
    case MsgKind::kParamRequestRead: {
      mavlink_param_request_read_t p;
      mavlink_msg_param_request_read_decode(&msg_, &p);
      copy_param_id(m.param_read.id, p.param_id);
      m.param_read.index = p.param_index;
      return p.target_system == cfg_.our_sysid && component_ok(p.target_component, cfg_.our_compid);
    }
    case MsgKind::kParamSet: {
      mavlink_param_set_t p;
      mavlink_msg_param_set_decode(&msg_, &p);
      copy_param_id(m.param_set.id, p.param_id);
      m.param_set.value = p.param_value;
      m.param_set.type = p.param_type;
      return p.target_system == cfg_.our_sysid && component_ok(p.target_component, cfg_.our_compid);
    }
  }
  return false;
}

void Receiver::track_seq(std::uint8_t compid, std::uint8_t seq) {
  for (auto& t : seq_) {
    if (t.used && t.compid == compid) {
      if (seq != t.last) counters_.seq_lost += static_cast<std::uint8_t>(seq - t.last - 1U);  // equal: a duplicate
      t.last = seq;
      return;
    }
  }
  // A new component of the GCS (the first packet of a sender says nothing about losses).
  SeqTrack& t = seq_[seq_next_];
  seq_next_ = (seq_next_ + 1) % kSeqTracks;
  t.used = true;
  t.compid = compid;
  t.last = seq;
}

}  // namespace rov::mavlink
