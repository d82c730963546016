#include "rov/dronecan/can.hpp"

namespace rov::dronecan {

namespace {
constexpr std::uint32_t kServiceBit = 1U << 7;
constexpr unsigned kPriorityShift = 24U;
constexpr unsigned kDataTypeShift = 8U;
constexpr std::uint32_t kNodeIdMask = 0x7FU;
}  // namespace

const char* to_string(IdError e) {
  switch (e) {
    case IdError::kOk:
      return "ok";
    case IdError::kNotExtended:
      return "identifier wider than 29 bits";
    case IdError::kServiceFrame:
      return "service frame";
    case IdError::kAnonymous:
      return "anonymous message";
    case IdError::kBadPriority:
      return "priority outside 0..31";
    case IdError::kBadNodeId:
      return "node id outside 1..127";
  }
  return "unknown";
}

IdError compose_message_id(const MessageId& id, std::uint32_t& out) {
  if (id.priority > kMaxPriority) return IdError::kBadPriority;
  if (id.source_node_id < kMinNodeId || id.source_node_id > kMaxNodeId) return IdError::kBadNodeId;
  out = (static_cast<std::uint32_t>(id.priority) << kPriorityShift) |
        (static_cast<std::uint32_t>(id.data_type_id) << kDataTypeShift) | id.source_node_id;
  return IdError::kOk;
}

IdError parse_message_id(std::uint32_t can_id, MessageId& out) {
  if ((can_id & ~kExtendedIdMask) != 0U) return IdError::kNotExtended;
  if ((can_id & kServiceBit) != 0U) return IdError::kServiceFrame;
  const auto node = static_cast<std::uint8_t>(can_id & kNodeIdMask);
  if (node == 0U) return IdError::kAnonymous;
  out.priority = static_cast<std::uint8_t>((can_id >> kPriorityShift) & 0x1FU);
  out.data_type_id = static_cast<std::uint16_t>((can_id >> kDataTypeShift) & 0xFFFFU);
  out.source_node_id = node;
  return IdError::kOk;
}

}  // namespace rov::dronecan
