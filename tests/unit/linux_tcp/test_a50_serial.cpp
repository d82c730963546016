// A50SerialDvl over a real pseudo-terminal (hal/linux_serial's PtyPair plays the DVL):
// the sentences of hal/dvl/PROTOCOL.md ("Golden sentences"), a bad checksum, a hang-up and reopen on
// the same symlink after the back-off, the receive timeout. Synthetic loop clock.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <string>

#include "dvl_examples.hpp"
#include "rov/hal/linux_serial/pty_pair.hpp"
#include "rov/hal/linux_tcp/a50_serial_dvl.hpp"
#include "tcp_test_util.hpp"

namespace rov::hal::linux_tcp {
namespace {

using rov::hal::DvlPositionSample;
using rov::hal::DvlVelocitySample;
using rov::hal::Status;
using rov::hal::linux_serial::PtyOptions;
using rov::hal::linux_serial::PtyPair;
using test::kMs;
using test::kS;
namespace ex = rov::dvl::test;

/// A temporary directory for the pty symlink, removed with its entries.
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/rov-dvl-test-XXXXXX";
    const char* d = mkdtemp(tmpl);
    path = d != nullptr ? d : "";
  }
  ~TempDir() {
    if (!path.empty()) {
      (void)unlink((path + "/dvl").c_str());
      (void)rmdir(path.c_str());
    }
  }
};

bool write(PtyPair& pty, const std::string& s) { return pty.write_all(s.data(), s.size(), 5000); }

TEST(A50Serial, SentencesOfB2ArriveAndAreCounted) {
  PtyPair pty;
  ASSERT_TRUE(pty.open()) << pty.last_error();
  A50SerialConfig c;
  c.device = pty.device_path();
  c.decoder.mounting.yaw_deg = 180.0;  // DVL mounted backwards
  A50SerialDvl dvl(c);
  ASSERT_EQ(dvl.open(), Status::kOk) << dvl.last_error();
  const std::int64_t t0 = 20 * kS;
  dvl.service(t0);
  ASSERT_TRUE(dvl.is_connected()) << dvl.last_error();
  EXPECT_EQ(dvl.counters().connects, 1U);

  const std::string data = ex::kWrz + "\r\n" + ex::kWru + "\r\n" + ex::kWrp + "\r\n" + ex::kWrx + "\r\n" +
                           ex::replace(ex::kWrz, "*50", "*05") + "\r\n" + "wrz,junk\r\n";
  ASSERT_TRUE(write(pty, data));
  ASSERT_TRUE(test::pump(dvl, t0, [&] { return dvl.counters().bytes == data.size(); }));
  const auto k = dvl.decoder_counters();
  EXPECT_EQ(k.velocity_reports, 1U);
  EXPECT_EQ(k.position_reports, 1U);
  EXPECT_EQ(k.transducer_reports, 1U);
  EXPECT_EQ(k.deprecated_reports, 1U);
  EXPECT_EQ(k.rejected[rov::dvl::RejectReason::kBadChecksum], 1U);
  EXPECT_EQ(k.rejected[rov::dvl::RejectReason::kNoChecksum], 1U);
  DvlVelocitySample v;
  ASSERT_EQ(dvl.read_velocity(v), Status::kOk);
  EXPECT_NEAR(v.v_m_s[0], -0.12, 1e-12);  // yaw 180: (-vx, -vy, vz)
  EXPECT_NEAR(v.v_m_s[1], 0.4, 1e-12);
  EXPECT_NEAR(v.v_m_s[2], 2.0, 1e-12);
  EXPECT_NEAR(v.cov_m2_s2[2], -1.4, 1e-9);  // R C R^T with R = diag(-1, -1, 1)
  EXPECT_NEAR(v.cov_m2_s2[6], -0.2, 1e-9);
  EXPECT_NEAR(v.cov_m2_s2[8], 1e9, 1e-3);
  EXPECT_EQ(v.status, 1U);
  EXPECT_EQ(v.stamp_ns, t0 - 7'000);
  DvlPositionSample p;
  ASSERT_EQ(dvl.read_position(p), Status::kOk);
  EXPECT_EQ(p.position_m, (std::array<double, 3>{0.41, 0.15, 1.23}));
  EXPECT_TRUE(p.ok);
}

TEST(A50Serial, HangUpReopensOnTheSameSymlinkAfterBackoff) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  PtyOptions opt;
  opt.symlink_path = dir.path + "/dvl";
  PtyPair pty;
  ASSERT_TRUE(pty.open(opt)) << pty.last_error();
  A50SerialConfig c;
  c.device = opt.symlink_path;
  A50SerialDvl dvl(c);
  ASSERT_EQ(dvl.open(), Status::kOk);
  std::int64_t now = 30 * kS;
  dvl.service(now);
  ASSERT_TRUE(dvl.is_connected()) << dvl.last_error();
  ASSERT_TRUE(write(pty, ex::kWrz + "\r\n" + ex::kWrz.substr(0, 20)));  // and a partial one
  ASSERT_TRUE(test::pump(dvl, now, [&] { return dvl.decoder_counters().velocity_reports == 1U; }));

  pty.close();  // the DVL goes away: hang-up (EOF or EIO)
  now += 1 * kS;
  ASSERT_TRUE(test::pump(dvl, now, [&] { return !dvl.is_connected(); }));
  EXPECT_EQ(dvl.counters().disconnects + dvl.counters().read_errors, 1U);
  EXPECT_EQ(dvl.next_attempt_ns(), now + 500 * kMs);
  DvlVelocitySample v;
  ASSERT_EQ(dvl.read_velocity(v), Status::kOk);  // decoded before the hang-up: still handed over
  EXPECT_EQ(dvl.read_velocity(v), Status::kNotOpen);

  now += 500 * kMs;
  dvl.service(now);  // the symlink is gone: open fails
  EXPECT_EQ(dvl.counters().connect_failures, 1U);
  EXPECT_EQ(dvl.next_attempt_ns(), now + 1 * kS);
  EXPECT_NE(std::string(dvl.last_error()).find("open"), std::string::npos) << dvl.last_error();

  ASSERT_TRUE(pty.open(opt)) << pty.last_error();  // back on the same name
  now += 1 * kS;
  dvl.service(now);
  ASSERT_TRUE(dvl.is_connected()) << dvl.last_error();
  EXPECT_EQ(dvl.counters().connects, 2U);
  ASSERT_TRUE(write(pty, ex::kWrp + "\r\n"));
  ASSERT_TRUE(test::pump(dvl, now, [&] { return dvl.decoder_counters().position_reports == 1U; }));
  // The partial sentence from before the hang-up was dropped, not merged.
  EXPECT_EQ(dvl.decoder_counters().rejected.total, 0U);
}

TEST(A50Serial, SilentLineHitsTheReceiveTimeout) {
  PtyPair pty;
  ASSERT_TRUE(pty.open());
  A50SerialConfig c;
  c.device = pty.device_path();
  c.link.receive_timeout_ns = 3 * kS;
  A50SerialDvl dvl(c);
  ASSERT_EQ(dvl.open(), Status::kOk);
  const std::int64_t t0 = 5 * kS;
  dvl.service(t0);
  ASSERT_TRUE(dvl.is_connected());
  ASSERT_TRUE(write(pty, ex::kWru + "\r\n"));  // a sentence, but not a report
  ASSERT_TRUE(test::pump(dvl, t0 + 1 * kS, [&] { return dvl.decoder_counters().transducer_reports == 1U; }));
  dvl.service(t0 + 3 * kS);
  EXPECT_FALSE(dvl.is_connected());
  EXPECT_EQ(dvl.counters().receive_timeouts, 1U);
  dvl.service(t0 + 3 * kS + 500 * kMs);  // the pty is still there: reopened
  EXPECT_TRUE(dvl.is_connected());
}

TEST(A50Serial, BadConfigurationIsRefused) {
  A50SerialConfig c;
  A50SerialDvl a(c);
  EXPECT_EQ(a.open(), Status::kBadArgument);  // no device
  c.device = "/dev/null";
  c.baud = 12345;
  A50SerialDvl b(c);
  EXPECT_EQ(b.open(), Status::kBadArgument);
  EXPECT_NE(std::string(b.last_error()).find("baud"), std::string::npos);
  c.baud = 115200;
  A50SerialDvl d(c);  // not a tty: open() arms, the attempt fails and is counted
  ASSERT_EQ(d.open(), Status::kOk);
  d.service(1 * kS);
  EXPECT_FALSE(d.is_connected());
  EXPECT_EQ(d.counters().connect_failures, 1U);
  EXPECT_NE(std::string(d.last_error()).find("tcgetattr"), std::string::npos) << d.last_error();
  unsigned speed = 0;
  EXPECT_TRUE(A50SerialDvl::speed_for_baud(115200, &speed));
  EXPECT_FALSE(A50SerialDvl::speed_for_baud(4800, &speed));
}

}  // namespace
}  // namespace rov::hal::linux_tcp
