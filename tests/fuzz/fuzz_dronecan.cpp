// libFuzzer harness of the DroneCAN codec: arbitrary bytes become a sequence of CAN frames fed to
// the Receiver; every completed transfer goes through every decoder, and what decodes is checked
// (ranges, finite-or-flagged floats) and re-encoded, re-received and re-decoded to the same value.
// Raw input slices also go straight to the decoders. Any violated invariant traps.
//
// A synthesized transfer (control byte length 15) reaches the CRC-checked end of multi-frame
// transfers, which random bytes almost never do: bytes t, k, k payload bytes, m. It is framed by
// encode_transfer with the right CRC seed for data type kTypes[t % 3] from node (t >> 1) & 0x7F
// (0 -> 1), transfer id = k & 31, then mutated by m: m % 8 = 1 drop, 2 duplicate, 3 flip the toggle
// of, 4 truncate frame (m >> 3) % n; 5 swap it with the next; other values leave it intact.
//
// Input layout, repeated: one control byte c, then the identifier, then min(len, 8) data bytes.
//   c & 0x0F         frame length 0..14 (9..14 must be rejected as kBadLength); 15 = a synthesized
//                    transfer instead (below)
//   (c >> 4) & 0x03  identifier: 0 = 4 raw bytes (little-endian); 1..3 = one byte b, a valid id of
//                    RawCommand / esc.Status / NodeStatus from node (b & 0x7F), priority (b >> 7)
//   c >> 6           time step: 0, 10 us, 100 ms, 5 s (sessions time out after 1 s)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "rov/dronecan/dronecan.hpp"

namespace {

using namespace rov::dronecan;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

bool same_float(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  std::uint32_t ua = 0;
  std::uint32_t ub = 0;
  std::memcpy(&ua, &a, sizeof ua);
  std::memcpy(&ub, &b, sizeof ub);
  return ua == ub;
}

// Sends frames through a fresh receiver; returns true with the transfer when it completes on the last.
bool reassemble(const CanFrame* f, std::size_t n, RxTransfer& t) {
  Receiver rx;
  for (std::size_t i = 0; i < n; ++i) {
    const RxStatus s = rx.accept(f[i], i, t);
    if (s != (i + 1U == n ? RxStatus::kComplete : RxStatus::kIncomplete)) return false;
  }
  return true;
}

void check_status(const std::uint8_t* p, std::size_t len) {
  EscStatus m;
  if (decode_esc_status(p, len, m) != DecodeError::kOk) return;
  const float f[3] = {m.voltage_v, m.current_a, m.temperature_k};
  const std::uint8_t flag[3] = {kEscVoltageNonFinite, kEscCurrentNonFinite, kEscTemperatureNonFinite};
  for (int i = 0; i < 3; ++i) {
    check(std::isfinite(f[i]) == ((m.nonfinite & flag[i]) == 0U));  // finite, or flagged
    check(!std::isfinite(f[i]) || std::fabs(f[i]) <= 65504.0F);
  }
  check((m.nonfinite & ~0x07U) == 0U);
  check(m.rpm >= -131072 && m.rpm <= 131071);
  check(m.power_rating_pct <= 127U && m.esc_index <= 31U);
  CanFrame frames[kEscStatusFrames];
  const EncodeResult r = encode_esc_status(m, TxMeta{16, 1, 0}, frames, kEscStatusFrames);
  check(r.ok() && r.frame_count == kEscStatusFrames);
  RxTransfer t;
  check(reassemble(frames, r.frame_count, t));
  EscStatus again;
  check(decode_esc_status(t.payload, t.payload_len, again) == DecodeError::kOk);
  check(again.error_count == m.error_count && again.rpm == m.rpm && again.esc_index == m.esc_index &&
        again.power_rating_pct == m.power_rating_pct && again.nonfinite == m.nonfinite);
  check(same_float(again.voltage_v, m.voltage_v) && same_float(again.current_a, m.current_a) &&
        same_float(again.temperature_k, m.temperature_k));
}

void check_raw_command(const std::uint8_t* p, std::size_t len) {
  RawCommand m;
  if (decode_raw_command(p, len, m) != DecodeError::kOk) return;
  check(m.count <= kRawCommandMaxCount);
  std::int32_t cmd[kRawCommandMaxCount];
  for (std::size_t i = 0; i < m.count; ++i) {
    check(m.cmd[i] >= kRawCommandMin && m.cmd[i] <= kRawCommandMax);
    cmd[i] = m.cmd[i];
  }
  if (m.count == 0U) return;
  CanFrame frames[kRawCommandMaxFrames];
  const EncodeResult r = encode_raw_command(cmd, m.count, TxMeta{7, 1, 31}, frames, kRawCommandMaxFrames);
  check(r.ok() && r.frame_count == raw_command_frame_count(m.count));
  RxTransfer t;
  check(reassemble(frames, r.frame_count, t));
  RawCommand again;
  check(decode_raw_command(t.payload, t.payload_len, again) == DecodeError::kOk && again.count == m.count);
  for (std::size_t i = 0; i < m.count; ++i) check(again.cmd[i] == m.cmd[i]);
}

void check_node_status(const std::uint8_t* p, std::size_t len) {
  NodeStatus m;
  if (decode_node_status(p, len, m) != DecodeError::kOk) return;
  check(m.health <= 3U && m.mode <= 7U && m.sub_mode <= 7U);
  CanFrame f[1];
  check(encode_node_status(m, TxMeta{31, 127, 5}, f, 1).ok());
  RxTransfer t;
  check(reassemble(f, 1, t));
  NodeStatus again;
  check(decode_node_status(t.payload, t.payload_len, again) == DecodeError::kOk);
  check(again.uptime_sec == m.uptime_sec && again.health == m.health && again.mode == m.mode &&
        again.sub_mode == m.sub_mode && again.vendor_specific_status_code == m.vendor_specific_status_code);
}

void check_all_decoders(const std::uint8_t* p, std::size_t len) {
  check_status(p, len);
  check_raw_command(p, len);
  check_node_status(p, len);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Straight to the decoders, at every length up to 40 bytes.
  check_all_decoders(data, size < kRxMaxPayload ? size : kRxMaxPayload);

  static constexpr std::uint16_t kTypes[3] = {kRawCommandType.id, kEscStatusType.id, kNodeStatusType.id};
  static constexpr std::uint64_t kSteps[4] = {0U, 10U, 100000U, 5000000U};
  Receiver rx(1000000U);
  RxTransfer t;
  std::uint64_t now = 0;
  std::uint32_t offered = 0;
  std::size_t pos = 0;
  auto offer = [&](const CanFrame& f) {
    const RxStatus s = rx.accept(f, now, t);
    ++offered;
    check((s == RxStatus::kDropped) == (rx.last_drop() != RxDrop::kNone));
    if (f.len == 0U || f.len > 8U) check(s == RxStatus::kDropped);
    if (s == RxStatus::kComplete) {
      check(t.payload_len <= kRxMaxPayload);
      for (const DataTypeSpec& spec : kDefaultRxTypes) {
        if (spec.id == t.data_type_id) check(t.payload_len <= spec.max_payload);
      }
      check(t.source_node_id >= 1U && t.source_node_id <= 127U && t.transfer_id <= 31U && t.priority <= 31U);
      check_all_decoders(t.payload, t.payload_len);
    }
  };
  auto next = [&]() -> std::uint8_t { return pos < size ? data[pos++] : 0U; };

  while (pos < size) {
    const std::uint8_t c = data[pos++];
    now += kSteps[c >> 6U];
    if ((c & 0x0FU) == 0x0FU) {
      const std::uint8_t sel = next();
      const std::uint8_t k = next();
      std::uint8_t payload[kRxMaxPayload + 1U] = {};
      const std::size_t len = k % (kRxMaxPayload + 2U);
      for (std::size_t i = 0; i < len; ++i) payload[i] = next();
      const std::uint8_t m = next();
      const DataTypeSpec& spec = kDefaultRxTypes[sel % 3U];
      const auto node = static_cast<std::uint8_t>(((sel >> 1U) & 0x7FU) == 0U ? 1U : (sel >> 1U) & 0x7FU);
      CanFrame frames[frames_for_payload(kRxMaxPayload + 1U) + 1U];
      const EncodeResult r = encode_transfer(TxMeta{16, node, static_cast<std::uint8_t>(k & 31U)}, spec.id,
                                             crc16_signature_seed(spec.signature), payload, len, frames, 8);
      check(r.ok() && r.frame_count == frames_for_payload(len));
      std::size_t n = r.frame_count;
      const std::size_t victim = (m >> 3U) % n;
      switch (m % 8U) {
        case 1:  // drop
          for (std::size_t i = victim; i + 1U < n; ++i) frames[i] = frames[i + 1U];
          --n;
          break;
        case 2:  // duplicate
          for (std::size_t i = n; i > victim; --i) frames[i] = frames[i - 1U];
          ++n;
          break;
        case 3:
          frames[victim].data[frames[victim].len - 1U] ^= kTailToggle;
          break;
        case 4:
          if (frames[victim].len > 1U) {
            --frames[victim].len;
            frames[victim].data[frames[victim].len - 1U] = frames[victim].data[frames[victim].len];
          }
          break;
        case 5:
          if (victim + 1U < n) {
            const CanFrame tmp = frames[victim];
            frames[victim] = frames[victim + 1U];
            frames[victim + 1U] = tmp;
          }
          break;
        default:
          break;
      }
      for (std::size_t i = 0; i < n; ++i) offer(frames[i]);
      continue;
    }
    CanFrame f{};
    f.len = static_cast<std::uint8_t>(c & 0x0FU);
    const unsigned id_mode = (c >> 4U) & 0x03U;
    if (id_mode == 0U) {
      for (unsigned i = 0; i < 4U; ++i) f.id |= static_cast<std::uint32_t>(next()) << (8U * i);
    } else {
      const std::uint8_t b = next();
      const MessageId mid{static_cast<std::uint8_t>((b >> 7U) * 31U), kTypes[id_mode - 1U],
                          static_cast<std::uint8_t>(b & 0x7FU)};
      if (compose_message_id(mid, f.id) != IdError::kOk) f.id = 0x80U;  // node 0: a service frame then
    }
    const std::size_t n = f.len < 8U ? f.len : 8U;
    for (std::size_t i = 0; i < n && pos < size; ++i) f.data[i] = data[pos++];
    offer(f);
  }
  const RxStats& st = rx.stats();
  std::uint32_t sum = 0;
  for (std::uint32_t v : st.by_reason) sum += v;
  check(st.frames == offered && st.dropped == sum && st.by_reason[0] == 0U);
  check(st.transfers + st.dropped <= st.frames);
  return 0;
}
