// Helper of pymavlink_cross.py (not a test by itself):
//   mavlink_cross_tool rx   stdin: one datagram per line (hex); stdout, per datagram:
//                           "n=<accepted> <token>... | <counter>=+<delta>..." (our receiver's view)
//   mavlink_cross_tool tx   stdout: the datagrams our link sends (hex, one per line) for a
//                           scripted ground station and the fake vehicle of fake_port.hpp.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "fake_port.hpp"
#include "mav_test_util.hpp"
#include "operator_link.hpp"
#include "rov/mavlink/receiver.hpp"

namespace {

struct Printer : rov::mavlink::MessageSink {
  std::string out;
  void on_message(const rov::mavlink::Message& m) override {
    char b[256];
    using K = rov::mavlink::MsgKind;
    switch (m.kind) {
      case K::kHeartbeat:
        std::snprintf(b, sizeof b, " HB:%u,%u,%u,%u,%u", m.heartbeat.type, m.heartbeat.autopilot, m.heartbeat.base_mode,
                      m.heartbeat.custom_mode, m.heartbeat.system_status);
        break;
      case K::kManualControl:
        std::snprintf(b, sizeof b, " MC:%d,%d,%d,%d,%u", m.manual.x, m.manual.y, m.manual.z, m.manual.r,
                      m.manual.buttons);
        break;
      case K::kCommandLong: {
        const float* p = m.command.param;
        std::snprintf(b, sizeof b, " CMD:%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%u,%u", m.command.command,
                      static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2]),
                      static_cast<double>(p[3]), static_cast<double>(p[4]), static_cast<double>(p[5]),
                      static_cast<double>(p[6]), m.command.target_component, m.command.confirmation);
        break;
      }
      case K::kSetMode:
        std::snprintf(b, sizeof b, " MODE:%u,%u", m.set_mode.base_mode, m.set_mode.custom_mode);
        break;
      case K::kParamRequestList:
        std::snprintf(b, sizeof b, " PLIST");
        break;
      case K::kParamRequestRead:
        std::snprintf(b, sizeof b, " PREAD:%s,%d", m.param_read.id, m.param_read.index);
        break;
      case K::kParamSet:
        std::snprintf(b, sizeof b, " PSET:%s,%.9g,%u", m.param_set.id, static_cast<double>(m.param_set.value),
                      m.param_set.type);
        break;
    }
    out += b;
  }
};

int rx() {
  rov::mavlink::Receiver r;
  std::string line;
  while (std::getline(std::cin, line)) {
    const auto before = r.counters();
    const mavtest::Bytes d = mavtest::hex(line);
    Printer p;
    const std::size_t n = r.feed(d.data(), d.size(), p);
    const auto& a = r.counters();
    std::printf("n=%zu%s |", n, p.out.c_str());
#define ROV_DELTA(f) \
  if (a.f != before.f) std::printf(" " #f "=+%llu", static_cast<unsigned long long>(a.f - before.f));
    ROV_DELTA(crc_errors)
    ROV_DELTA(unknown_msgid)
    ROV_DELTA(v1_dropped)
    ROV_DELTA(signed_dropped)
    ROV_DELTA(bad_incompat)
    ROV_DELTA(bad_length)
    ROV_DELTA(wrong_sysid)
    ROV_DELTA(wrong_target)
    ROV_DELTA(unhandled)
    ROV_DELTA(truncated_frames)
    ROV_DELTA(oversize_datagrams)
    ROV_DELTA(garbage_bytes)
#undef ROV_DELTA
    std::printf("\n");
  }
  return 0;
}

int tx() {
  rov::fw::MavlinkConfig cfg;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  rov::fw::OperatorLink link(cfg, port, tr, "0.1.0", "0123abcd");
  mavtest::Packer gcs;
  tr.inbox.push_back(gcs.heartbeat());
  tr.inbox.push_back(gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 1.0F));
  tr.inbox.push_back(gcs.command(MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1.0F));
  tr.inbox.push_back(gcs.param_list());
  port.queue(rov::fw::Severity::kWarning, "Lost manual control");
  std::int64_t now = 5'000'000'000;
  for (int c = 0; c < 50; ++c) {
    link.service(now);
    link.send_due(now);
    now += 20'000'000;
  }
  for (const auto& d : tr.sent) {
    for (auto b : d) std::printf("%02x", b);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "rx") == 0) return rx();
  if (argc == 2 && std::strcmp(argv[1], "tx") == 0) return tx();
  std::fprintf(stderr, "usage: mavlink_cross_tool rx|tx\n");
  return 2;
}
