// libFuzzer harness: the operator link's receive path. Each input is split into datagrams
// (first byte: number of datagrams, then 2-byte little-endian lengths), fed through
// OperatorLink::service (receiver -> fake OperatorPort) and send_due. Invariants:
//  - no crash, no sanitizer report;
//  - every complete frame is accepted, unhandled or counted as one drop reason;
//  - nothing from a sysid other than the GCS's (255) reaches the port: when the datagrams hold
//    no good frame from sysid 255 (checked independently with the library's own parser), no
//    message may be accepted and the port may not be called at all;
//  - the port is called at most once per accepted message.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <vector>

#include "fake_port.hpp"
#include "operator_link.hpp"

namespace {

struct CountingPort final : rov::fw::OperatorPort {
  rov::fw::VehicleState st;
  rov::fw::OperatorParams prm;
  std::uint64_t calls = 0;
  void gcs_heartbeat(std::int64_t) override { ++calls; }
  void manual_control(const rov::fw::PilotSticks&, std::int64_t) override { ++calls; }
  rov::fw::OpReply arm(bool a, bool, bool, std::int64_t) override {
    ++calls;
    st.armed = a;
    return {};
  }
  rov::fw::OpReply set_mode(std::uint32_t, bool, std::int64_t) override {
    ++calls;
    return {rov::fw::OpResult::kDenied, "no"};
  }
  rov::fw::OpReply motor_test(int, double, double, std::int64_t) override {
    ++calls;
    return {};
  }
  [[nodiscard]] const rov::fw::VehicleState& state() const override { return st; }
  bool pop_status_text(rov::fw::StatusText&) override { return false; }
  rov::fw::OperatorParams& params() override { return prm; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  rov::fw::MavlinkConfig cfg;  // sysid 1, GCS 255
  CountingPort port;
  port.st = fake::sample_state();
  fake::Transport tr;
  tr.peer = true;
  rov::fw::OperatorLink link(cfg, port, tr);
  const std::size_t n = data[0] % 8 + 1;
  std::size_t at = 1;
  for (std::size_t i = 0; i < n && at < size; ++i) {
    std::size_t len = size - at;
    if (i + 1 < n && at + 2 <= size) {
      len = static_cast<std::size_t>(data[at]) | (static_cast<std::size_t>(data[at + 1]) << 8U);
      at += 2;
      if (len > size - at) len = size - at;
    }
    tr.inbox.emplace_back(data + at, data + at + len);
    at += len;
  }
  const std::deque<std::vector<std::uint8_t>> fed = tr.inbox;
  std::int64_t now = 1'000'000'000;
  link.service(now);
  link.send_due(now);
  now += 20'000'000;
  link.service(now);
  link.send_due(now);
  const auto& c = link.rx_counters();
  if (c.frames != c.accepted + c.unhandled + c.dropped_frames()) std::abort();
  if (c.datagrams != fed.size()) std::abort();
  if (port.calls > c.accepted) std::abort();
  bool gcs_frame = false;
  for (const auto& d : fed) {
    mavlink_message_t rx{}, msg{};
    mavlink_status_t st{};
    for (auto b : d) {
      if (mavlink_frame_char_buffer(&rx, &st, b, &msg, nullptr) == MAVLINK_FRAMING_OK && msg.sysid == 255) {
        gcs_frame = true;
      }
    }
  }
  if (!gcs_frame && (c.accepted != 0 || port.calls != 0)) std::abort();
  return 0;
}
