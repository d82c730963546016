// A scripted OperatorPort and DatagramTransport for the link tests, the pymavlink cross tool,
// the fuzzer and the benchmark.
#pragma once

#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "operator_port.hpp"
#include "rov/mavlink/transport.hpp"

namespace fake {

struct Port final : rov::fw::OperatorPort {
  rov::fw::VehicleState st;
  rov::fw::OperatorParams prm;
  std::deque<rov::fw::StatusText> texts;
  rov::fw::OpReply arm_reply{};
  rov::fw::OpReply mode_reply{};
  rov::fw::OpReply motor_reply{};
  // What reached the port.
  int heartbeats = 0;
  int sticks = 0;
  rov::fw::PilotSticks last_sticks;
  int arms = 0;
  bool last_arm = false, last_force = false, last_from_link = false;
  int modes = 0;
  std::uint32_t last_mode = 0;
  int motor_tests = 0;
  int last_motor = 0;
  double last_pct = 0.0, last_seconds = 0.0;

  void gcs_heartbeat(std::int64_t) override { ++heartbeats; }
  void manual_control(const rov::fw::PilotSticks& s, std::int64_t) override {
    ++sticks;
    last_sticks = s;
  }
  rov::fw::OpReply arm(bool a, bool force, bool from_link, std::int64_t) override {
    ++arms;
    last_arm = a;
    last_force = force;
    last_from_link = from_link;
    if (arm_reply.ok())
      st.armed = a;
    else
      queue(rov::fw::Severity::kWarning, arm_reply.why);
    return arm_reply;
  }
  rov::fw::OpReply set_mode(std::uint32_t m, bool, std::int64_t) override {
    ++modes;
    last_mode = m;
    if (mode_reply.ok())
      st.mode = static_cast<rov::fw::FlightMode>(m);
    else
      queue(rov::fw::Severity::kWarning, mode_reply.why);
    return mode_reply;
  }
  rov::fw::OpReply motor_test(int motor, double pct, double s, std::int64_t) override {
    ++motor_tests;
    last_motor = motor;
    last_pct = pct;
    last_seconds = s;
    return motor_reply;
  }
  [[nodiscard]] const rov::fw::VehicleState& state() const override { return st; }
  bool pop_status_text(rov::fw::StatusText& out) override {
    if (texts.empty()) return false;
    out = texts.front();
    texts.pop_front();
    return true;
  }
  rov::fw::OperatorParams& params() override { return prm; }

  void queue(rov::fw::Severity s, const char* text) {
    rov::fw::StatusText t;
    t.severity = s;
    for (std::size_t i = 0; i < 50 && text[i] != '\0'; ++i) t.text[i] = text[i];
    texts.push_back(t);
  }
};

struct Transport final : rov::mavlink::DatagramTransport {
  std::deque<std::vector<std::uint8_t>> inbox;
  std::vector<std::vector<std::uint8_t>> sent;
  std::vector<std::vector<std::uint8_t>> batch;
  std::vector<rov::mavlink::Datagram> views;
  std::size_t budget = 32;
  bool peer = false;
  bool fail_sends = false;
  int peer_sets = 0;
  rov::mavlink::PeerAddress from;  // the address every inbound datagram "comes from"

  std::size_t receive_batch() override {
    batch.clear();
    views.clear();
    while (!inbox.empty() && batch.size() < budget) {
      batch.push_back(std::move(inbox.front()));
      inbox.pop_front();
    }
    for (auto& b : batch) {
      rov::mavlink::Datagram d;
      d.data = b.data();
      d.len = b.size();
      d.from = from;
      views.push_back(d);
    }
    return views.size();
  }
  [[nodiscard]] const rov::mavlink::Datagram& datagram(std::size_t i) const override { return views[i]; }
  bool send(const std::uint8_t* d, std::size_t n) override {
    if (!peer || fail_sends) return false;
    sent.emplace_back(d, d + n);
    return true;
  }
  [[nodiscard]] bool has_peer() const override { return peer; }
  void set_gcs_peer(const rov::mavlink::PeerAddress&) override {
    peer = true;
    ++peer_sets;
  }
};

/// A plausible vehicle: 8 thrusters, roll/pitch/yaw controlled, ESCs reporting.
inline rov::fw::VehicleState sample_state() {
  rov::fw::VehicleState s;
  s.time_boot_ms = 123456;
  s.armed = false;
  s.mode = rov::fw::FlightMode::kStabilize;
  s.system_status = 3;
  s.motion_valid = true;
  s.roll_rad = 0.1;
  s.pitch_rad = -0.2;
  s.yaw_rad = 1.5;
  s.roll_rate_rad_s = 0.01;
  s.pitch_rate_rad_s = -0.02;
  s.yaw_rate_rad_s = 0.03;
  s.heading_deg = 85.9;
  s.depth_present = false;
  s.thrusters = 8;
  for (std::size_t j = 0; j < 8; ++j) {
    s.pwm_us[j] = static_cast<std::uint16_t>(1500 + 10 * j);
    s.esc_alive[j] = true;
    s.esc[j].voltage_v = 16.0F;
    s.esc[j].current_a = 0.5F + static_cast<float>(j);
    s.esc[j].temperature_k = 300.15F;
    s.esc[j].rpm = static_cast<std::int32_t>(100 * j) - 300;
  }
  s.escs_present = true;
  s.battery_voltage_v = 16.0;
  s.battery_current_a = 32.0;
  s.vertical_throttle_pct = 12.4;
  s.dof_mask = 0b111000U;
  s.mass_hat = {0, 0, 0, 1.5, 2.5, 3.5};
  s.damping_hat = {0, 0, 0, 4.5, 5.5, 6.5};
  s.mru_bad_frames = 7;
  s.loop_overruns = 2;
  s.loop_load_pct = 12.5;
  return s;
}

}  // namespace fake
