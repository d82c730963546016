#include "rov/dronecan/receiver.hpp"

#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

namespace {
constexpr std::size_t kFirstFramePayload = 5;  // 8 bytes - 2 CRC - 1 tail
}  // namespace

const char* to_string(RxDrop r) {
  switch (r) {
    case RxDrop::kNone:
      return "none";
    case RxDrop::kBadId:
      return "identifier wider than 29 bits";
    case RxDrop::kServiceFrame:
      return "service frame";
    case RxDrop::kAnonymous:
      return "anonymous frame";
    case RxDrop::kBadLength:
      return "frame length 0 or > 8";
    case RxDrop::kUnknownDataType:
      return "unknown data type";
    case RxDrop::kMissingStart:
      return "no transfer in progress";
    case RxDrop::kWrongToggle:
      return "toggle out of sequence";
    case RxDrop::kWrongTransferId:
      return "transfer id differs from the one in progress";
    case RxDrop::kShortFrame:
      return "non-final frame shorter than 8 bytes";
    case RxDrop::kTooLong:
      return "payload too long for the data type";
    case RxDrop::kBadCrc:
      return "transfer CRC mismatch";
    case RxDrop::kNoSession:
      return "no free session slot";
    case RxDrop::kCount:
      break;
  }
  return "unknown";
}

Receiver::Receiver(std::uint64_t timeout_us)
    : Receiver(kDefaultRxTypes, sizeof kDefaultRxTypes / sizeof kDefaultRxTypes[0], timeout_us) {}

Receiver::Receiver(const DataTypeSpec* types, std::size_t n_types, std::uint64_t timeout_us)
    : types_(types), n_types_(types == nullptr ? 0U : n_types), timeout_us_(timeout_us) {}

void Receiver::reset_sessions() {
  for (Session& s : sessions_) s.active = false;
}

RxStatus Receiver::drop(RxDrop r) {
  ++stats_.dropped;
  ++stats_.by_reason[static_cast<std::size_t>(r)];
  last_drop_ = r;
  return RxStatus::kDropped;
}

const DataTypeSpec* Receiver::find_type(std::uint16_t id) const {
  for (std::size_t i = 0; i < n_types_; ++i) {
    if (types_[i].id == id) return &types_[i];
  }
  return nullptr;
}

bool Receiver::expired(const Session& s, std::uint64_t now_us) const {
  return s.active && now_us >= s.last_us && now_us - s.last_us > timeout_us_;
}

Receiver::Session* Receiver::find_session(std::uint16_t dtid, std::uint8_t node) {
  for (Session& s : sessions_) {
    if (s.active && s.data_type_id == dtid && s.source_node_id == node) return &s;
  }
  return nullptr;
}

Receiver::Session* Receiver::claim_session(std::uint64_t now_us) {
  for (Session& s : sessions_) {
    if (!s.active) return &s;
  }
  for (Session& s : sessions_) {
    if (expired(s, now_us)) {
      ++stats_.abandoned;
      s.active = false;
      return &s;
    }
  }
  return nullptr;
}

RxStatus Receiver::accept(const CanFrame& frame, std::uint64_t now_us, RxTransfer& out) {
  ++stats_.frames;
  last_drop_ = RxDrop::kNone;

  MessageId mid;
  switch (parse_message_id(frame.id, mid)) {
    case IdError::kOk:
      break;
    case IdError::kServiceFrame:
      return drop(RxDrop::kServiceFrame);
    case IdError::kAnonymous:
      return drop(RxDrop::kAnonymous);
    default:
      return drop(RxDrop::kBadId);
  }
  if (frame.len == 0U || frame.len > kMaxFrameBytes) return drop(RxDrop::kBadLength);
  const DataTypeSpec* type = find_type(mid.data_type_id);
  if (type == nullptr) return drop(RxDrop::kUnknownDataType);
  const std::size_t max_payload = type->max_payload < kRxMaxPayload ? type->max_payload : kRxMaxPayload;

  const Tail tail = parse_tail(frame.data[frame.len - 1U]);
  const std::size_t n = frame.len - 1U;  // payload bytes in this frame
  Session* s = find_session(mid.data_type_id, mid.source_node_id);
  if (s != nullptr && expired(*s, now_us)) {
    ++stats_.abandoned;
    s->active = false;
    s = nullptr;
  }

  if (tail.start_of_transfer) {
    if (tail.toggle) return drop(RxDrop::kWrongToggle);
    if (tail.end_of_transfer) {  // single-frame transfer, no CRC
      if (n > max_payload) return drop(RxDrop::kTooLong);
      if (s != nullptr) {  // the publisher moved on: the unfinished transfer is lost
        ++stats_.abandoned;
        s->active = false;
      }
      out.timestamp_us = now_us;
      out.data_type_id = mid.data_type_id;
      out.priority = mid.priority;
      out.source_node_id = mid.source_node_id;
      out.transfer_id = tail.transfer_id;
      out.payload_len = static_cast<std::uint16_t>(n);
      for (std::size_t i = 0; i < n; ++i) out.payload[i] = frame.data[i];
      ++stats_.transfers;
      return RxStatus::kComplete;
    }
    // First frame of a multi-frame transfer: 2 CRC bytes, 5 payload bytes, tail.
    if (frame.len != kMaxFrameBytes) return drop(RxDrop::kShortFrame);
    if (kFirstFramePayload > max_payload) return drop(RxDrop::kTooLong);
    if (s != nullptr) {
      ++stats_.abandoned;
    } else {
      s = claim_session(now_us);
      if (s == nullptr) return drop(RxDrop::kNoSession);
    }
    s->active = true;
    s->data_type_id = mid.data_type_id;
    s->source_node_id = mid.source_node_id;
    s->priority = mid.priority;
    s->transfer_id = tail.transfer_id;
    s->next_toggle = true;
    s->crc_expected = static_cast<std::uint16_t>(frame.data[0] | (frame.data[1] << 8U));
    s->crc_seed = crc16_signature_seed(type->signature);
    s->max_payload = static_cast<std::uint16_t>(max_payload);
    s->len = static_cast<std::uint16_t>(kFirstFramePayload);
    for (std::size_t i = 0; i < kFirstFramePayload; ++i) s->payload[i] = frame.data[2U + i];
    s->started_us = now_us;
    s->last_us = now_us;
    return RxStatus::kIncomplete;
  }

  // Continuation frame.
  if (s == nullptr) return drop(RxDrop::kMissingStart);
  if (tail.transfer_id != s->transfer_id) return drop(RxDrop::kWrongTransferId);
  if (tail.toggle != s->next_toggle) return drop(RxDrop::kWrongToggle);
  if (!tail.end_of_transfer && frame.len != kMaxFrameBytes) {
    s->active = false;
    return drop(RxDrop::kShortFrame);
  }
  if (s->len + n > s->max_payload) {
    s->active = false;
    return drop(RxDrop::kTooLong);
  }
  for (std::size_t i = 0; i < n; ++i) s->payload[s->len + i] = frame.data[i];
  s->len = static_cast<std::uint16_t>(s->len + n);
  s->last_us = now_us;
  s->next_toggle = !s->next_toggle;
  if (!tail.end_of_transfer) return RxStatus::kIncomplete;

  s->active = false;
  if (crc16_add(s->crc_seed, s->payload, s->len) != s->crc_expected) return drop(RxDrop::kBadCrc);
  out.timestamp_us = s->started_us;
  out.data_type_id = s->data_type_id;
  out.priority = s->priority;
  out.source_node_id = s->source_node_id;
  out.transfer_id = s->transfer_id;
  out.payload_len = s->len;
  for (std::size_t i = 0; i < s->len; ++i) out.payload[i] = s->payload[i];
  ++stats_.transfers;
  return RxStatus::kComplete;
}

}  // namespace rov::dronecan
