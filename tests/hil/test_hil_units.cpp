// Unit tests of the host-in-the-loop simulator's pure parts: the MRU output (decoded with
// the firmware's own parser, hal/mru), the ESC side's RawCommand handling and command ->
// thrust mapping, and the [[fault]] loader's errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "esc_bus.hpp"
#include "faults.hpp"
#include "mru_out.hpp"
#include "rov/mru/mru_parser.hpp"

namespace {

using rov::sim::hil::EscNodes;
using rov::sim::hil::EscNodesConfig;
using Vec6 = Eigen::Matrix<double, 6, 1>;
constexpr double kDeg = M_PI / 180.0;

std::vector<rov::mru::MruSample> parse(const char* text, std::size_t n) {
  rov::mru::MruParser p(rov::mru::Protocol::kNmea);
  std::vector<rov::mru::MruSample> out;
  std::size_t done = 0;
  while (done < n) {
    done += p.push(reinterpret_cast<const std::uint8_t*>(text) + done, n - done, 1000);
    rov::mru::MruSample s;
    while (p.pop(&s)) out.push_back(s);
  }
  EXPECT_EQ(p.counters().checksum_errors, 0U);
  EXPECT_EQ(p.counters().malformed, 0U);
  return out;
}

TEST(HilMru, ChecksumOfTheProtocolExample) {
  const char body[] = "PSXN,23,-2.82,1.00,235.18,-1.66";
  EXPECT_EQ(rov::sim::hil::nmea_checksum(body, sizeof body - 1), 0x3D);  // hal/mru/PROTOCOL.md, "Example sentence"
}

TEST(HilMru, SignConventionsThroughTheFirmwareParser) {
  Vec6 eta, nu;
  // Starboard down 10 deg, bow down 5 deg, heading -30 deg (= 330), 0.5 m below z0.
  eta << 1.0, 2.0, 2.5, 10.0 * kDeg, -5.0 * kDeg, -30.0 * kDeg;
  nu << 0.2, 0.0, 0.1, 1.5 * kDeg, -2.0 * kDeg, 3.0 * kDeg;
  const auto v = rov::sim::hil::mru_values(eta, nu, 2.0);
  EXPECT_NEAR(v.heading_deg, 330.0, 1e-9);
  EXPECT_NEAR(v.heave_m, 0.5, 1e-12);
  char buf[256];
  const std::size_t n = rov::sim::hil::format_psxn_pair(v, buf, sizeof buf);
  ASSERT_GT(n, 0U);
  EXPECT_EQ(std::string(buf, 8), "$PSXN,24");  // rates first, then the attitude they belong to
  const auto s = parse(buf, n);
  ASSERT_EQ(s.size(), 2U);
  EXPECT_EQ(s[0].source, rov::mru::Source::kPsxn24);
  EXPECT_EQ(s[1].source, rov::mru::Source::kPsxn23);
  // The parser's output is the firmware's NED / body convention: the same numbers as the plant.
  EXPECT_NEAR(s[1].roll_rad, eta(3), 0.005 * kDeg);
  EXPECT_NEAR(s[1].pitch_rad, eta(4), 0.005 * kDeg);
  EXPECT_NEAR(s[1].yaw_rad, eta(5), 0.005 * kDeg);  // wrapped to [-pi, pi)
  EXPECT_NEAR(s[1].heave_m, 0.5, 0.005);
  EXPECT_NEAR(s[0].roll_rate_rad_s, nu(3), 0.005 * kDeg);
  EXPECT_NEAR(s[0].pitch_rate_rad_s, nu(4), 0.005 * kDeg);
  EXPECT_NEAR(s[0].yaw_rate_rad_s, nu(5), 0.005 * kDeg);
  // Vertical velocity positive down: z_dot of J(eta) nu.
  const double zdot = -std::sin(eta(4)) * nu(0) + std::cos(eta(4)) * std::sin(eta(3)) * nu(1) +
                      std::cos(eta(4)) * std::cos(eta(3)) * nu(2);
  EXPECT_NEAR(s[0].heave_rate_m_s, zdot, 0.005);
  // The text itself: Seatex signs (roll +10 = port side up, pitch -5 = bow down).
  EXPECT_NE(std::string(buf, n).find("$PSXN,23,10.00,-5.00,330.00,0.50*"), std::string::npos) << buf;
}

TEST(HilMru, HeadingNeverPrints360) {
  Vec6 eta = Vec6::Zero(), nu = Vec6::Zero();
  eta(5) = -0.001 * kDeg;  // 359.999 deg would round to 360.00
  char buf[256];
  const std::size_t n = rov::sim::hil::format_psxn_pair(rov::sim::hil::mru_values(eta, nu, 0.0), buf, sizeof buf);
  const auto s = parse(buf, n);
  ASSERT_EQ(s.size(), 2U);
  EXPECT_TRUE(s[1].valid(rov::mru::Field::kYaw));
  EXPECT_EQ(std::string(buf, n).find("360.00"), std::string::npos);
}

EscNodesConfig two_curves() {
  EscNodesConfig c;
  c.esc_count = 8;
  c.timeout_ns = 500'000'000;
  return c;  // default T200 curves
}

std::size_t raw_frames(const std::int32_t* cmd, std::size_t n, std::uint8_t tid, rov::dronecan::CanFrame* f) {
  rov::dronecan::TxMeta m;
  m.priority = 7;
  m.source_node_id = 10;
  m.transfer_id = tid;
  return rov::dronecan::encode_raw_command(cmd, n, m, f, 8).frame_count;
}

TEST(HilEsc, RawCommandToThrustInvertsTheFirmwareMapping) {
  EscNodes nodes(two_curves());
  const rov::core::ThrustCurve<double> curve{};
  const double want[8] = {51.4, 12.85, -9.975, -39.9, 0.0, 5.0, -5.0, 0.3};
  std::int32_t cmd[8];
  for (int i = 0; i < 8; ++i) cmd[i] = static_cast<std::int32_t>(std::lround(curve.command(want[i]) * 8191.0));
  rov::dronecan::CanFrame f[8];
  const std::size_t n = raw_frames(cmd, 8, 3, f);
  ASSERT_EQ(n, 3U);
  for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(nodes.on_frame(f[k], 1000), k + 1 == n);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(nodes.last_raw(i), cmd[i]);
    // int14 quantization: one count is 1/8191 of the command; dF/du <= 2 F_max / (1 - u_db).
    EXPECT_NEAR(nodes.commanded_thrust(i, 2000), want[i], 2.0 * 51.4 / 0.93 / 8191.0 + 1e-9) << i;
  }
  EXPECT_EQ(nodes.last_source_node(), 10);
}

TEST(HilEsc, SaturatesAndTimesOut) {
  EscNodes nodes(two_curves());
  EXPECT_EQ(nodes.commanded_thrust(0, 0), 0.0);  // nothing received yet
  std::int32_t cmd[4] = {8191, -8192, 0, 100};
  rov::dronecan::CanFrame f[8];
  ASSERT_EQ(raw_frames(cmd, 4, 0, f), 1U);
  ASSERT_TRUE(nodes.on_frame(f[0], 0));
  EXPECT_DOUBLE_EQ(nodes.commanded_thrust(0, 1), 51.4);
  EXPECT_DOUBLE_EQ(nodes.commanded_thrust(1, 1), -39.9);  // -8192 / 8191 clamped to -1
  EXPECT_EQ(nodes.commanded_thrust(3, 1), 0.0);           // inside the deadband
  EXPECT_EQ(nodes.commanded_thrust(5, 1), 0.0);           // index beyond this transfer
  EXPECT_DOUBLE_EQ(nodes.commanded_thrust(0, 500'000'000), 51.4);
  EXPECT_EQ(nodes.commanded_thrust(0, 500'000'001), 0.0);  // ESC command timeout
}

TEST(HilEsc, ReversedThrusterPushesTheOtherWayAndTheFirmwareSignCancelsIt) {
  EscNodesConfig c = two_curves();
  c.reversed[1] = true;
  c.reversed[2] = true;
  EscNodes nodes(c);
  // ESC 0 normal, ESC 1 and 2 reversed: the same positive command pushes ESC 1 against its
  // direction (reverse branch of the curve).
  std::int32_t cmd[3] = {8191, 8191, 0};
  const rov::core::ThrustCurve<double> curve{};
  // ESC 2: the firmware's bus with the same flag sends -command(12.85 N) (DroneCanThrusterBus::write).
  cmd[2] = -static_cast<std::int32_t>(std::lround(curve.command(12.85) * 8191.0));
  rov::dronecan::CanFrame f[8];
  ASSERT_EQ(raw_frames(cmd, 3, 0, f), 1U);
  ASSERT_TRUE(nodes.on_frame(f[0], 0));
  EXPECT_DOUBLE_EQ(nodes.commanded_thrust(0, 1), 51.4);
  EXPECT_DOUBLE_EQ(nodes.commanded_thrust(1, 1), -39.9);
  EXPECT_DOUBLE_EQ(nodes.thruster_command(1), -1.0);
  EXPECT_NEAR(nodes.commanded_thrust(2, 1), 12.85, 2.0 * 51.4 / 0.93 / 8191.0);  // cancelled
  EXPECT_GT(nodes.thruster_command(2), 0.0);
  // rpm follows the motor: a reversed one spinning for thrust along its direction reports the
  // opposite sign of a normal one.
  auto rpm_of = [&nodes](std::size_t esc, double thrust_n) {
    rov::dronecan::CanFrame sf[4];
    const std::size_t n = nodes.esc_status_frames(esc, thrust_n, sf, 4);
    rov::dronecan::Receiver rx;
    rov::dronecan::RxTransfer t;
    rov::dronecan::RxStatus st = rov::dronecan::RxStatus::kDropped;
    for (std::size_t k = 0; k < n; ++k) st = rx.accept(sf[k], 5, t);
    EXPECT_EQ(st, rov::dronecan::RxStatus::kComplete);
    rov::dronecan::EscStatus es;
    EXPECT_EQ(rov::dronecan::decode_esc_status(t.payload, t.payload_len, es), rov::dronecan::DecodeError::kOk);
    return es.rpm;
  };
  EXPECT_EQ(rpm_of(0, 51.4), 3800);
  EXPECT_EQ(rpm_of(2, 51.4), -3800);
}

TEST(HilEsc, CorruptTransferIsIgnored) {
  EscNodes nodes(two_curves());
  std::int32_t cmd[8] = {1000, 2000, 3000, 4000, 5000, 6000, 7000, 8000};
  rov::dronecan::CanFrame f[8];
  ASSERT_EQ(raw_frames(cmd, 8, 1, f), 3U);
  f[1].data[0] ^= 0x01;  // the transfer CRC no longer matches
  bool any = false;
  for (int k = 0; k < 3; ++k) any = nodes.on_frame(f[k], 10) || any;
  EXPECT_FALSE(any);
  EXPECT_FALSE(nodes.have_command());
}

TEST(HilEsc, StatusFramesDecode) {
  EscNodes nodes(two_curves());
  rov::dronecan::CanFrame f[4];
  const std::size_t n = nodes.esc_status_frames(2, 51.4, f, 4);
  ASSERT_EQ(n, 3U);
  rov::dronecan::Receiver rx;
  rov::dronecan::RxTransfer t;
  rov::dronecan::RxStatus st = rov::dronecan::RxStatus::kDropped;
  for (std::size_t k = 0; k < n; ++k) st = rx.accept(f[k], 5, t);
  ASSERT_EQ(st, rov::dronecan::RxStatus::kComplete);
  EXPECT_EQ(t.source_node_id, 32);  // base 30 + index 2
  rov::dronecan::EscStatus s;
  ASSERT_EQ(rov::dronecan::decode_esc_status(t.payload, t.payload_len, s), rov::dronecan::DecodeError::kOk);
  EXPECT_EQ(s.esc_index, 2);
  EXPECT_EQ(s.rpm, 3800);
  EXPECT_FLOAT_EQ(s.voltage_v, 16.0F);
}

std::string write_tmp(const std::string& name, const std::string& text) {
  // The process id keeps test cases that ctest runs in parallel off each other's files.
  const std::string path = ::testing::TempDir() + std::to_string(::getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& text) {
  const std::string path = write_tmp("hil_fault.toml", text);
  rov::sim::hil::HilSpec s;
  std::string err;
  EXPECT_FALSE(rov::sim::hil::load_hil_spec(path, 8, s, err));
  const std::string prefix = path + ":";
  EXPECT_EQ(err.rfind(prefix, 0), 0U) << err;
  return err.substr(err.find(':') + 1);
}

TEST(HilFaults, ParsesEveryKind) {
  const std::string path = write_tmp("hil_ok.toml", R"([hil]
arm_at_s = 0.5
[[fault]]
t_s = 1.0
duration_s = 2.0
kind = "mru_silent"
[[fault]]
t_s = 2.0
kind = "esc_stuck"
esc = 3
thrust_n = -4.5
[[fault]]
t_s = 3.0
kind = "bus_flood"
rate_hz = 500.0
)");
  rov::sim::hil::HilSpec s;
  std::string err;
  ASSERT_TRUE(rov::sim::hil::load_hil_spec(path, 8, s, err)) << err;
  EXPECT_DOUBLE_EQ(s.arm_at_s, 0.5);
  ASSERT_EQ(s.faults.size(), 3U);
  EXPECT_EQ(s.faults[1].kind, rov::sim::hil::FaultKind::kEscStuck);
  EXPECT_EQ(s.faults[1].esc, 3);
  EXPECT_DOUBLE_EQ(s.faults[1].thrust_n, -4.5);
  EXPECT_TRUE(s.faults[0].active(2.9));
  EXPECT_FALSE(s.faults[0].active(3.0));
  EXPECT_TRUE(s.faults[1].active(1e4));  // no duration: to the end
  EXPECT_DOUBLE_EQ(s.faults[2].rate_hz, 500.0);
}

TEST(HilFaults, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(load_error("[[fault]]\nt_s = 1.0\nkind = \"mru_sleepy\"\n").rfind("3: fault[0].kind: unknown fault", 0),
            0U);
  EXPECT_EQ(load_error("[[fault]]\nt_s = 1.0\nkind = \"esc_silent\"\nesc = 8\n").rfind("4: fault[0].esc", 0), 0U);
  EXPECT_EQ(load_error("[[fault]]\nt_s = 1.0\nkind = \"esc_stuck\"\nesc = 1\n").rfind("1: fault[0].thrust_n", 0), 0U)
      << load_error("[[fault]]\nt_s = 1.0\nkind = \"esc_stuck\"\nesc = 1\n");
  EXPECT_EQ(load_error("[[fault]]\nt_s = 1.0\nkind = \"mru_silent\"\nesc = 1\n").rfind("4: fault[0].esc: not a key", 0),
            0U);
  EXPECT_EQ(load_error("[[fault]]\nkind = \"mru_silent\"\n").rfind("1: fault[0].t_s", 0), 0U);
  EXPECT_EQ(load_error("[hil]\narm_at_s = 1\nbogus = 2\n").rfind("3: hil.bogus", 0), 0U);
  EXPECT_EQ(load_error("[hil]\noperator_mode = \"ACRO\"\n").rfind("2: hil.operator_mode: must be MANUAL, STABILIZE", 0),
            0U)
      << load_error("[hil]\noperator_mode = \"ACRO\"\n");
}

TEST(HilFaults, OperatorModeIsRead) {
  const std::string path = write_tmp("hil_mode.toml", "[hil]\noperator_mode = \"ALT_HOLD\"\n");
  rov::sim::hil::HilSpec s;
  std::string err;
  ASSERT_TRUE(rov::sim::hil::load_hil_spec(path, 8, s, err)) << err;
  EXPECT_EQ(s.operator_mode, "ALT_HOLD");
  rov::sim::hil::HilSpec d;
  ASSERT_TRUE(rov::sim::hil::load_hil_spec(write_tmp("hil_nomode.toml", "[hil]\narm_at_s = 1.0\n"), 8, d, err)) << err;
  EXPECT_EQ(d.operator_mode, "") << "none by default: the operator only arms and sends headings";
}

}  // namespace
