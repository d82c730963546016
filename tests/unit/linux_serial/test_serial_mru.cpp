// SerialMru over a real pseudo-terminal: line setup, PSXN and EM3000 streams (garbage,
// truncation, checksums, ranges, random splits, bursts), status/quality handling, stale
// samples, hang-up and reopen, time stamps, and no allocation in service()/read().
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "rov/hal/linux_serial/serial_mru.hpp"
#include "serial_test_util.hpp"

namespace rov::hal::linux_serial {
namespace {

using rov::mru::Protocol;
using test::deg;
using test::em3000;
using test::expected_yaw;
using test::kAttitudeBits;
using test::kRateBits;
using test::Link;
using test::nmea;

constexpr double kTol = 1e-12;

MotionSample sentinel() {
  MotionSample s;
  s.stamp_ns = -7;
  s.eta.fill(42.0);
  s.nu.fill(-42.0);
  s.valid_mask = 0xFFFF;
  return s;
}

bool untouched(const MotionSample& s) {
  const MotionSample r = sentinel();
  return s.stamp_ns == r.stamp_ns && s.eta == r.eta && s.nu == r.nu && s.valid_mask == r.valid_mask;
}

// ---------------------------------------------------------------------------- config

TEST(SerialMruConfig, RejectsBaudRatesOutsideTheTermiosTable) {
  for (const std::uint32_t baud : {0U, 300U, 1200U, 2400U, 12345U, 100000U, 1000000U, 1152000U, 4000000U}) {
    SerialMruConfig c = test::default_config(Protocol::kNmea);
    c.device_path = "/dev/null";
    c.baud = baud;
    SerialMru m(c);
    EXPECT_EQ(m.open(), Status::kBadArgument) << baud;
    EXPECT_NE(std::strstr(m.last_error(), "baud"), nullptr) << m.last_error();
    EXPECT_EQ(std::strchr(m.last_error(), '\n'), nullptr);
    m.service(test::mono_ns());
    EXPECT_FALSE(m.is_open());
    MotionSample s = sentinel();
    EXPECT_EQ(m.read(s), Status::kNotOpen);
    EXPECT_TRUE(untouched(s));
  }
  EXPECT_FALSE(SerialMru::speed_for_baud(2400U, nullptr));
  unsigned int sp = 0;
  ASSERT_TRUE(SerialMru::speed_for_baud(921600U, &sp));
  EXPECT_EQ(sp, static_cast<unsigned>(B921600));
}

TEST(SerialMruConfig, RejectsOtherBadFields) {
  char err[192];
  SerialMruConfig c = test::default_config(Protocol::kEm3000);
  EXPECT_FALSE(SerialMru::validate(c, err, sizeof err));  // no path
  EXPECT_NE(std::strstr(err, "device path"), nullptr) << err;
  c.device_path = "/dev/ttyUSB0";
  EXPECT_TRUE(SerialMru::validate(c, err, sizeof err)) << err;
  c.yaw_rate.time_constant_s = -1.0;
  EXPECT_FALSE(SerialMru::validate(c, err, sizeof err));
  c.yaw_rate.time_constant_s = 0.1;
  c.reopen_backoff_ns = 0;
  EXPECT_FALSE(SerialMru::validate(c, err, sizeof err));
}

TEST(SerialMruConfig, OpenErrorsAreOneLineOfText) {
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.device_path = "/nonexistent/rov-mru";
  SerialMru missing(c);
  EXPECT_EQ(missing.open(), Status::kIoError);
  EXPECT_NE(std::strstr(missing.last_error(), "/nonexistent/rov-mru"), nullptr) << missing.last_error();
  EXPECT_NE(std::strstr(missing.last_error(), "No such file"), nullptr) << missing.last_error();
  EXPECT_EQ(std::strchr(missing.last_error(), '\n'), nullptr);
  EXPECT_EQ(missing.counters().open_failures, 1U);

  c.device_path = "/dev/null";  // opens, but is not a terminal
  SerialMru not_tty(c);
  EXPECT_EQ(not_tty.open(), Status::kIoError);
  EXPECT_NE(std::strstr(not_tty.last_error(), "tcgetattr"), nullptr) << not_tty.last_error();
  EXPECT_FALSE(not_tty.is_open());
}

TEST(SerialMruConfig, EveryTableBaudIsSetAndReadBackRaw) {
  const std::pair<std::uint32_t, speed_t> table[] = {
      {4800U, B4800},     {9600U, B9600},     {19200U, B19200},   {38400U, B38400},
      {57600U, B57600},   {115200U, B115200}, {230400U, B230400}, {460800U, B460800},
      {500000U, B500000}, {576000U, B576000}, {921600U, B921600},
  };
  for (const auto& [baud, speed] : table) {
    Link l;
    SerialMruConfig c = test::default_config(Protocol::kNmea);
    c.baud = baud;
    ASSERT_TRUE(l.start(c)) << baud;
    // Read the line settings back through the pair's own slave fd (same tty).
    termios t{};
    ASSERT_EQ(tcgetattr(l.pty.slave_fd(), &t), 0);
    EXPECT_EQ(cfgetispeed(&t), speed) << baud;
    EXPECT_EQ(cfgetospeed(&t), speed) << baud;
    EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
    EXPECT_EQ(t.c_cflag & (CLOCAL | CREAD), static_cast<tcflag_t>(CLOCAL | CREAD));
    EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB), 0U);
    EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0U);
    EXPECT_EQ(t.c_iflag & (IXON | ICRNL | INLCR | IGNCR | ISTRIP), 0U);
    EXPECT_EQ(t.c_oflag & OPOST, 0U);
    EXPECT_EQ(t.c_cc[VMIN], 1U);
    EXPECT_EQ(t.c_cc[VTIME], 0U);
    EXPECT_TRUE(l.mru->is_open());
  }
}

TEST(SerialMruConfig, OpenFlushesBytesWrittenBeforeIt) {
  Link l;
  ASSERT_TRUE(l.pty.open()) << l.pty.last_error();
  const std::string old = nmea("PSXN,23,1.00,1.00,1.00,0.00");
  ASSERT_TRUE(l.pty.write_all(old.data(), old.size(), 5000));
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.device_path = l.pty.slave_path();
  l.mru = std::make_unique<SerialMru>(c);
  ASSERT_EQ(l.mru->open(), Status::kOk) << l.mru->last_error();
  ASSERT_TRUE(l.send(nmea("PSXN,23,2.00,2.00,2.00,0.00")));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(2.0), kTol);
  EXPECT_EQ(l.mru->counters().samples, 1U);  // the telegram from before open() is gone
  EXPECT_EQ(l.mru->counters().bytes, l.written);
}

// ---------------------------------------------------------------------------- PSXN

TEST(SerialMruPsxn, ProtocolsExampleMapsToMotionSample) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  const std::string s23 = nmea("PSXN,23,-2.82,1.00,235.18,-1.66");
  EXPECT_EQ(s23, "$PSXN,23,-2.82,1.00,235.18,-1.66*3D\r\n");  // hal/mru/PROTOCOL.md's example
  MotionSample s = sentinel();
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_TRUE(untouched(s));
  ASSERT_TRUE(l.send(s23));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(-2.82), kTol);
  EXPECT_NEAR(s.eta[4], deg(1.00), kTol);
  EXPECT_NEAR(s.eta[5], deg(235.18 - 360.0), kTol);
  EXPECT_GE(s.eta[5], -test::kPi);
  EXPECT_LT(s.eta[5], test::kPi);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);  // no position, no velocity, no rates (no 24)
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(s.eta[i], 0.0);
    EXPECT_EQ(s.nu[i], 0.0);
  }
  EXPECT_TRUE(l.mru->heave().heave_valid);
  EXPECT_NEAR(l.mru->heave().heave_m, -1.66, kTol);  // positive down, as on the wire
  EXPECT_EQ(l.mru->heave().stamp_ns, s.stamp_ns);
  s = sentinel();
  EXPECT_EQ(l.mru->read(s), Status::kNoData);  // once per telegram
  EXPECT_TRUE(untouched(s));
}

TEST(SerialMruPsxn, RatesComeFromTheLatestUnused24) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  MotionSample s;
  // 24 then 23: same set.
  ASSERT_TRUE(l.send(nmea("PSXN,24,1.50,-2.50,3.00,0.25") + nmea("PSXN,23,5.00,-4.00,10.00,0.50")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits | kRateBits);
  EXPECT_NEAR(s.nu[3], deg(1.5), kTol);
  EXPECT_NEAR(s.nu[4], deg(-2.5), kTol);
  EXPECT_NEAR(s.nu[5], deg(3.0), kTol);
  EXPECT_NEAR(l.mru->heave().heave_rate_m_s, 0.25, kTol);
  EXPECT_TRUE(l.mru->heave().heave_rate_valid);
  // A 23 with no new 24: the old one is not reused.
  ASSERT_TRUE(l.send(nmea("PSXN,23,5.00,-4.00,10.00,0.50")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);
  // 23 then 24 then 23: the second 23 gets the 24.
  ASSERT_TRUE(l.send(nmea("PSXN,23,1.00,1.00,1.00,0.00") + nmea("PSXN,24,-7.00,8.00,-9.00,0.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);
  ASSERT_TRUE(l.send(nmea("PSXN,23,2.00,2.00,2.00,0.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits | kRateBits);
  EXPECT_NEAR(s.nu[5], deg(-9.0), kTol);
  // A 24 with an empty yaw rate: only p and q.
  ASSERT_TRUE(l.send(nmea("PSXN,24,1.00,2.00,,0.00") + nmea("PSXN,23,2.00,2.00,2.00,0.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits | (1U << 9) | (1U << 10));
  EXPECT_EQ(l.mru->counters().rates_attached, 3U);
}

TEST(SerialMruPsxn, A24OlderThanTheWindowIsNotAttached) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.rate_max_age_ns = 30'000'000;
  ASSERT_TRUE(l.start(c));
  ASSERT_TRUE(l.send(nmea("PSXN,24,1.00,2.00,3.00,0.00")));
  test::wait_at_least_ms(60);  // the 23 is then stamped at least 60 ms after the 24
  ASSERT_TRUE(l.send(nmea("PSXN,23,2.00,2.00,2.00,0.00")));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);
  EXPECT_EQ(l.mru->counters().rates_attached, 0U);
}

TEST(SerialMruPsxn, EulerRatesAreConvertedToBodyRates) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.rate_frame = RateFrame::kEuler;
  ASSERT_TRUE(l.start(c));
  const double phi = deg(30.0);
  const double theta = deg(20.0);
  const double rates[3] = {deg(10.0), deg(-5.0), deg(20.0)};
  ASSERT_TRUE(l.send(nmea("PSXN,24,10.00,-5.00,20.00,0.00") + nmea("PSXN,23,30.00,20.00,90.00,0.00")));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  ASSERT_EQ(s.valid_mask, kAttitudeBits | kRateBits);
  // Check against the forward map Theta_dot = T(Theta) omega (Fossen 2.29).
  const double p = s.nu[3], q = s.nu[4], r = s.nu[5];
  const double sphi = std::sin(phi), cphi = std::cos(phi), tth = std::tan(theta), cth = std::cos(theta);
  EXPECT_NEAR(p + sphi * tth * q + cphi * tth * r, rates[0], 1e-12);
  EXPECT_NEAR(cphi * q - sphi * r, rates[1], 1e-12);
  EXPECT_NEAR(sphi / cth * q + cphi / cth * r, rates[2], 1e-12);
  // Incomplete Euler rates give no body rate at all.
  ASSERT_TRUE(l.send(nmea("PSXN,24,10.00,,20.00,0.00") + nmea("PSXN,23,30.00,20.00,90.00,0.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);
}

TEST(SerialMruPsxn, GarbageTruncatedAndBadChecksumsAreDropped) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  MotionSample s;
  std::mt19937 rng(7);
  std::vector<std::uint8_t> junk(700);
  for (auto& b : junk) {
    b = static_cast<std::uint8_t>(rng());
  }
  junk.push_back('\r');
  junk.push_back('\n');
  ASSERT_TRUE(l.send(junk));
  while (l.mru->read(s) == Status::kOk) {  // garbage may (rarely) hold a lucky sentence
  }
  const auto before = l.mru->parser_counters();

  // Truncated by the next '$', then a good one.
  ASSERT_TRUE(l.send("$PSXN,23,9.00,9." + nmea("PSXN,23,1.00,2.00,3.00,4.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(1.0), kTol);
  EXPECT_EQ(l.mru->parser_counters().truncated, before.truncated + 1U);
  // Bad checksum, missing checksum.
  ASSERT_TRUE(l.send(std::string("$PSXN,23,5.00,5.00,5.00,0.00*00\r\n") + "$PSXN,23,5.00,5.00,5.00,0.00\r\n"));
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_EQ(l.mru->parser_counters().checksum_errors, before.checksum_errors + 1U);
  // Too long, a control character inside, another talker: none is a sample.
  ASSERT_TRUE(l.send(nmea("PSXN,23," + std::string(90, '1')) + "$PSXN,23,1.0\x01" + ",2.0*00\r\n" +
                     nmea("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,")));
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_EQ(l.mru->parser_counters().too_long, before.too_long + 1U);
  EXPECT_GE(l.mru->parser_counters().ignored, before.ignored + 1U);
  // The stream is still in step.
  ASSERT_TRUE(l.send(nmea("PSXN,23,-1.50,0.50,359.99,0.10", "\n")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(-1.5), kTol);
  EXPECT_NEAR(s.eta[5], deg(-0.01), 1e-12);
  EXPECT_GT(l.mru->parser_counters().garbage_bytes, 0U);
}

TEST(SerialMruPsxn, RandomBytesNeverCrashAndNeverYieldOutOfRangeValues) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  std::mt19937 rng(12345);
  const std::string pieces[] = {"$PSXN,23,", "$PSXN,24,", "$PSXN,20,", ",", "*", "\r\n", "-", ".", "1", "99", "$"};
  std::string data;
  while (data.size() < 40000) {
    const unsigned k = rng() % 4;
    if (k == 0) {
      data += pieces[rng() % (sizeof pieces / sizeof pieces[0])];
    } else if (k == 1) {
      data += nmea("PSXN,23," + std::to_string(static_cast<int>(rng() % 400) - 200) + ".5,1,2,3");
    } else {
      data.push_back(static_cast<char>(rng()));
    }
  }
  std::size_t done = 0;
  MotionSample s;
  std::uint64_t ok = 0;
  while (done < data.size()) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 900, data.size() - done);
    ASSERT_TRUE(l.send(test::bytes(data.substr(done, n))));
    done += n;
    while (true) {
      const Status st = l.mru->read(s);
      if (st != Status::kOk) {
        break;
      }
      ++ok;
      EXPECT_EQ(s.valid_mask & ~(kAttitudeBits | kRateBits), 0U);
      EXPECT_TRUE(std::isfinite(s.eta[3]) && std::fabs(s.eta[3]) <= test::kPi);
      EXPECT_TRUE(std::isfinite(s.eta[4]) && std::fabs(s.eta[4]) <= test::kPi / 2);
      EXPECT_TRUE(std::isfinite(s.eta[5]) && s.eta[5] >= -test::kPi && s.eta[5] < test::kPi);
    }
  }
  EXPECT_GT(ok, 50U);  // only the newest of each chunk is read
  EXPECT_EQ(l.mru->counters().bytes, data.size());
  EXPECT_TRUE(l.mru->is_open());
}

TEST(SerialMruPsxn, OutOfRangeFieldsAreNotValid) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  MotionSample s;
  ASSERT_TRUE(l.send(nmea("PSXN,23,180.01,10.00,360.00,100.01")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, 1U << 4);  // pitch only
  EXPECT_NEAR(s.eta[4], deg(10.0), kTol);
  EXPECT_EQ(s.eta[3], 0.0);
  EXPECT_FALSE(l.mru->heave().heave_valid);
  EXPECT_GE(l.mru->parser_counters().out_of_range, 3U);
  // Nothing valid in the attitude: not a sample at all.
  ASSERT_TRUE(l.send(nmea("PSXN,23,999.00,-99.00,400.00,1.00")));
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_EQ(l.mru->counters().samples_unusable, 1U);
  // Rates out of range.
  ASSERT_TRUE(l.send(nmea("PSXN,24,1000.01,-5.00,-1000.00,100.50") + nmea("PSXN,23,1.00,1.00,1.00,1.00")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits | (1U << 10) | (1U << 11));
  EXPECT_NEAR(s.nu[5], deg(-1000.0), kTol);
  EXPECT_FALSE(l.mru->heave().heave_rate_valid);
}

TEST(SerialMruPsxn, BadRollFieldGivesASampleWithoutRoll) {
  // What the control cycle then drops and counts (ControlCycle: unusable_samples) rather
  // than letting it replace the last usable sample.
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  MotionSample s;
  std::uint64_t bad_fields = l.mru->parser_counters().bad_fields;
  for (const char* roll : {"nan", "1e309", ""}) {
    ASSERT_TRUE(l.send(nmea(std::string("PSXN,23,") + roll + ",10.00,45.00,1.00")));
    ASSERT_EQ(l.mru->read(s), Status::kOk) << roll;
    EXPECT_EQ(s.valid_mask, (1U << 4) | (1U << 5)) << "roll '" << roll << "' not valid";
    EXPECT_NEAR(s.eta[4], deg(10.0), kTol);
    if (*roll != '\0') {
      EXPECT_EQ(l.mru->parser_counters().bad_fields, bad_fields + 1U) << roll;
    } else {
      EXPECT_EQ(l.mru->parser_counters().bad_fields, bad_fields) << "an empty field is not reported, not bad";
    }
    bad_fields = l.mru->parser_counters().bad_fields;
  }
}

TEST(SerialMruPsxn, RandomSplitWritesGiveEveryTelegram) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> ang(-30.0, 30.0);
  std::uniform_real_distribution<double> head(0.0, 359.0);
  const char* eols[] = {"\r\n", "\n", "\r"};
  MotionSample s;
  for (int i = 0; i < 250; ++i) {
    char b24[96];
    char b23[96];
    const double rr = ang(rng), pr = ang(rng), yr = ang(rng);
    const double roll = ang(rng), pitch = ang(rng), hd = head(rng);
    std::snprintf(b24, sizeof b24, "PSXN,24,%.2f,%.2f,%.2f,0.10", rr, pr, yr);
    std::snprintf(b23, sizeof b23, "PSXN,23,%.2f,%.2f,%.2f,-0.20", roll, pitch, hd);
    const std::string text = nmea(b24, eols[rng() % 3]) + nmea(b23, eols[rng() % 3]);
    // Cut at 0..4 random boundaries, each piece written and read on its own.
    std::vector<std::size_t> cuts{0, text.size()};
    for (auto k = rng() % 5; k > 0; --k) {
      cuts.push_back(1 + rng() % (text.size() - 1));
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      if (cuts[k + 1] > cuts[k]) {
        ASSERT_TRUE(l.send(text.substr(cuts[k], cuts[k + 1] - cuts[k])));
      }
    }
    ASSERT_EQ(l.mru->read(s), Status::kOk) << i << " " << text;
    // Expected values from the printed text (what is on the wire), parsed by strtod.
    double w[3];
    ASSERT_EQ(std::sscanf(b23 + 8, "%lf,%lf,%lf", &w[0], &w[1], &w[2]), 3);
    double rw[3];
    ASSERT_EQ(std::sscanf(b24 + 8, "%lf,%lf,%lf", &rw[0], &rw[1], &rw[2]), 3);
    EXPECT_EQ(s.valid_mask, kAttitudeBits | kRateBits);
    EXPECT_NEAR(s.eta[3], deg(w[0]), kTol);
    EXPECT_NEAR(s.eta[4], deg(w[1]), kTol);
    EXPECT_NEAR(s.eta[5], expected_yaw(w[2]), kTol);
    EXPECT_NEAR(s.nu[3], deg(rw[0]), kTol);
    EXPECT_NEAR(s.nu[4], deg(rw[1]), kTol);
    EXPECT_NEAR(s.nu[5], deg(rw[2]), kTol);
  }
  EXPECT_EQ(l.mru->counters().samples, 250U);
  EXPECT_EQ(l.mru->counters().samples_overwritten, 0U);
  EXPECT_EQ(l.mru->parser_counters().checksum_errors, 0U);
}

TEST(SerialMruPsxn, BurstKeepsOnlyTheNewest) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  std::string burst;
  for (int i = 0; i < 100; ++i) {
    char b[64];
    std::snprintf(b, sizeof b, "PSXN,23,%d.00,0.50,%d.00,0.00", i % 50 - 25, i + 100);
    burst += nmea(b);
  }
  ASSERT_LT(burst.size(), 4000U);  // fits the pty buffer: one write, read in few reads
  const auto reads_before = l.mru->counters().read_calls;
  ASSERT_TRUE(l.send(burst, burst.size()));
  EXPECT_LE(l.mru->counters().read_calls - reads_before, 50U);  // many telegrams per read
  EXPECT_EQ(l.mru->counters().samples, 100U);
  EXPECT_EQ(l.mru->counters().samples_overwritten, 99U);
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(99 % 50 - 25), kTol);
  EXPECT_NEAR(s.eta[5], expected_yaw(199.0), kTol);
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
}

TEST(SerialMruPsxn, ByteBudgetPerServiceBoundsOneCall) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.max_bytes_per_service = 64;
  ASSERT_TRUE(l.start(c));
  std::string burst;
  for (int i = 0; i < 20; ++i) {
    burst += nmea("PSXN,23," + std::to_string(i) + ".00,0.00,10.00,0.00");
  }
  ASSERT_TRUE(l.pty.write_all(burst.data(), burst.size(), 5000));
  ASSERT_TRUE(l.pump_until([&] { return l.mru->counters().bytes > 0; }));
  EXPECT_LE(l.mru->counters().bytes, 64U);  // one call read at most the budget
  l.written = burst.size();
  ASSERT_TRUE(l.pump_until([&] { return l.mru->counters().bytes == burst.size(); }));
  EXPECT_GE(l.mru->counters().drain_limit_hits, 1U);
  EXPECT_EQ(l.mru->counters().samples, 20U);
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(19.0), kTol);
}

TEST(SerialMruPsxn, QualityInvalidIsReportedAndNotUsed) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  MotionSample s = sentinel();
  // Roll/pitch quality 2.
  ASSERT_TRUE(
      l.send(nmea("PSXN,20,0,0,0,2") + nmea("PSXN,24,1.00,1.00,1.00,0.00") + nmea("PSXN,23,1.00,1.00,1.00,0.00")));
  EXPECT_EQ(l.mru->read(s), Status::kInvalid);
  EXPECT_TRUE(untouched(s));
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  // Heading quality 2.
  ASSERT_TRUE(l.send(nmea("PSXN,20,0,0,2,0") + nmea("PSXN,23,1.00,1.00,1.00,0.00")));
  EXPECT_EQ(l.mru->read(s), Status::kInvalid);
  EXPECT_TRUE(untouched(s));
  EXPECT_EQ(l.mru->counters().samples_invalid, 2U);
  // Height quality 2 only removes heave.
  ASSERT_TRUE(l.send(nmea("PSXN,20,0,2,0,0") + nmea("PSXN,23,1.00,1.00,1.00,0.50")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask & 0x3FU, kAttitudeBits);
  EXPECT_FALSE(l.mru->heave().heave_valid);
  // Reduced (1) is still used, and visible in the telegram's quality.
  ASSERT_TRUE(l.send(nmea("PSXN,20,1,1,1,1") + nmea("PSXN,23,2.00,1.00,1.00,0.50")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(2.0), kTol);
  EXPECT_EQ(l.mru->last_telegram().quality_of(rov::mru::Field::kRoll), rov::mru::Quality::kReduced);
  EXPECT_TRUE(l.mru->heave().heave_valid);
  // The newest telegram decides: a good sample followed by an invalid one is invalid.
  ASSERT_TRUE(l.send(nmea("PSXN,20,0,0,0,0") + nmea("PSXN,23,3.00,1.00,1.00,0.50") + nmea("PSXN,20,0,0,0,2") +
                     nmea("PSXN,23,4.00,1.00,1.00,0.50")));
  s = sentinel();
  EXPECT_EQ(l.mru->read(s), Status::kInvalid);
  EXPECT_TRUE(untouched(s));
  // ...and back to normal.
  ASSERT_TRUE(l.send(nmea("PSXN,20,0,0,0,0") + nmea("PSXN,23,5.00,1.00,1.00,0.50")));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(5.0), kTol);
}

// ---------------------------------------------------------------------------- EM3000

std::vector<std::uint8_t> cat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> out;
  for (const auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

TEST(SerialMruEm3000, ProtocolsExampleMapsToMotionSample) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kEm3000)));
  const std::vector<std::uint8_t> example{0x90, 0x90, 0x7B, 0x00, 0xD3, 0xFF, 0x0C, 0x00, 0x39, 0x30};
  EXPECT_EQ(example, em3000(0x90, 123, -45, 12, 12345));
  // Out of lock the telegram is confirmed by the next header: send it and "90 90".
  ASSERT_TRUE(l.send(cat({example, {0x90, 0x90}})));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);  // first sample: no yaw rate yet, never p, q
  EXPECT_NEAR(s.eta[3], deg(1.23), kTol);
  EXPECT_NEAR(s.eta[4], deg(-0.45), kTol);
  EXPECT_NEAR(s.eta[5], deg(123.45), kTol);
  EXPECT_NEAR(l.mru->heave().heave_m, -0.12, kTol);  // wire: +0.12 m up
  EXPECT_EQ(l.mru->last_telegram().raw_status, 0x90);
}

TEST(SerialMruEm3000, YawRateFromTheEstimatorOnly) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kEm3000);
  c.yaw_rate.time_constant_s = 0.0;  // unfiltered: r = d(yaw) / d(stamp) exactly
  c.yaw_rate.max_gap_s = 30.0;
  c.yaw_rate.max_rate_rad_s = 1e9;  // stamps may be microseconds apart
  ASSERT_TRUE(l.start(c));
  int heading = 35800;  // 358.00 deg, crosses north
  ASSERT_TRUE(l.send(cat({em3000(0x90, 0, 0, 0, heading), {0x90, 0x90}})));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  double prev_yaw = s.eta[5];
  std::int64_t prev_stamp = s.stamp_ns;
  std::vector<std::uint8_t> pending{0x90, 0x90};  // header of the next telegram already sent
  for (int i = 0; i < 60; ++i) {
    heading = (heading + 7) % 36000;  // +0.07 deg per telegram
    const auto t = em3000(0x90, 10, -10, 0, heading);
    ASSERT_TRUE(l.send(std::vector<std::uint8_t>(t.begin() + 2, t.end())));
    ASSERT_EQ(l.mru->read(s), Status::kOk) << i;
    ASSERT_EQ(s.valid_mask, kAttitudeBits | (1U << 11)) << i;  // r only, never p or q
    double dyaw = s.eta[5] - prev_yaw;
    if (dyaw < -test::kPi) {
      dyaw += 2 * test::kPi;
    }
    const double dt = static_cast<double>(s.stamp_ns - prev_stamp) * 1e-9;
    ASSERT_GT(dt, 0.0);
    EXPECT_GT(s.nu[5], 0.0);  // heading increasing: bow to starboard
    EXPECT_NEAR(s.nu[5], dyaw / dt, 1e-6 * std::fabs(dyaw / dt)) << i;
    EXPECT_EQ(s.nu[3], 0.0);
    EXPECT_EQ(s.nu[4], 0.0);
    prev_yaw = s.eta[5];
    prev_stamp = s.stamp_ns;
    ASSERT_TRUE(l.send(std::vector<std::uint8_t>{0x90, 0x90}));  // next header
    EXPECT_EQ(l.mru->read(s), Status::kNoData);
  }
}

TEST(SerialMruEm3000, InvalidStatusIsReportedAndNotUsed) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kEm3000);
  c.yaw_rate.max_gap_s = 30.0;
  c.yaw_rate.max_rate_rad_s = 1e9;
  ASSERT_TRUE(l.start(c));
  MotionSample s;
  ASSERT_TRUE(l.send(cat({em3000(0x90, 100, 0, 0, 1000), em3000(0x90, 100, 0, 0, 1001)})));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  for (const int status : {0x9A, 0x9F, 0xA0, 0xAF}) {
    s = sentinel();
    ASSERT_TRUE(l.send(em3000(static_cast<std::uint8_t>(status), 200, 0, 0, 2000)));
    EXPECT_EQ(l.mru->read(s), Status::kInvalid) << status;
    EXPECT_TRUE(untouched(s));
  }
  EXPECT_EQ(l.mru->counters().samples_invalid, 4U);
  // Reduced accuracy is used; the estimator restarted after the invalid ones.
  ASSERT_TRUE(l.send(em3000(0x95, 300, 0, 0, 3000)));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits);
  EXPECT_NEAR(s.eta[3], deg(3.0), kTol);
  EXPECT_EQ(l.mru->last_telegram().quality_of(rov::mru::Field::kYaw), rov::mru::Quality::kReduced);
  ASSERT_TRUE(l.send(em3000(0x00, 300, 0, 0, 3010)));
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_EQ(s.valid_mask, kAttitudeBits | (1U << 11));
}

TEST(SerialMruEm3000, GarbageSplitsAndBursts) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kEm3000)));
  std::mt19937 rng(2024);
  std::vector<std::uint8_t> data(500);
  for (auto& b : data) {
    b = static_cast<std::uint8_t>(rng());
  }
  // A stream with garbage inserted between telegrams, written at random boundaries.
  int last_roll = 0;
  for (int i = 0; i < 200; ++i) {
    last_roll = static_cast<int>(rng() % 2000) - 1000;
    const auto t = em3000(0x90, last_roll, -250, 30, 300 + i * 100);
    data.insert(data.end(), t.begin(), t.end());
    if (i % 23 == 5) {
      data.push_back(0x55);  // one stray byte: sync lost, then regained
    }
  }
  data.insert(data.end(), {0x90, 0x90});  // confirms the last telegram if out of lock
  std::size_t done = 0;
  while (done < data.size()) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 37, data.size() - done);
    ASSERT_TRUE(l.send(
        std::vector<std::uint8_t>(data.begin() + static_cast<long>(done), data.begin() + static_cast<long>(done + n))));
    done += n;
  }
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(last_roll / 100.0), kTol);
  EXPECT_NEAR(s.eta[4], deg(-2.5), kTol);
  EXPECT_NEAR(s.eta[5], expected_yaw((300 + 199 * 100) / 100.0), kTol);
  EXPECT_GT(l.mru->parser_counters().garbage_bytes, 0U);
  EXPECT_GT(l.mru->parser_counters().sync_losses, 0U);
  EXPECT_GE(l.mru->counters().samples, 150U);

  // A burst of 300 telegrams (3000 bytes) in one write.
  std::vector<std::uint8_t> burst;
  for (int i = 0; i < 300; ++i) {
    const auto t = em3000(0x91, i * 10, 0, -5, 1000 + i);
    burst.insert(burst.end(), t.begin(), t.end());
  }
  const auto before = l.mru->counters();
  ASSERT_TRUE(l.send(burst, burst.size()));
  EXPECT_LE(l.mru->counters().read_calls - before.read_calls, 50U);
  EXPECT_GE(l.mru->counters().samples - before.samples, 299U);
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[3], deg(29.9), kTol);
  EXPECT_NEAR(l.mru->heave().heave_m, 0.05, kTol);
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
}

// ---------------------------------------------------------------------------- link

TEST(SerialMruLink, StaleSamplesAreDropped) {
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.max_sample_age_ns = 50'000'000;
  ASSERT_TRUE(l.start(c));
  ASSERT_TRUE(l.send(nmea("PSXN,23,1.00,1.00,1.00,0.00")));
  const std::int64_t stamp = l.mru->last_telegram().stamp_ns;
  l.mru->service(stamp + 50'000'001);  // the loop comes back 50 ms + 1 ns later
  MotionSample s = sentinel();
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_TRUE(untouched(s));
  EXPECT_EQ(l.mru->counters().samples_stale, 1U);
  // Exactly at the limit: still used.
  ASSERT_TRUE(l.send(nmea("PSXN,23,2.00,1.00,1.00,0.00")));
  l.mru->service(l.mru->last_telegram().stamp_ns + 50'000'000);
  EXPECT_EQ(l.mru->read(s), Status::kOk);
  // Real time: read 60 ms after the sample came in.
  ASSERT_TRUE(l.send(nmea("PSXN,23,3.00,1.00,1.00,0.00")));
  test::wait_at_least_ms(60);
  l.mru->service(test::mono_ns());
  EXPECT_EQ(l.mru->read(s), Status::kNoData);
  EXPECT_EQ(l.mru->counters().samples_stale, 2U);
}

TEST(SerialMruLink, HangUpReopensAfterBackoffAndResumes) {
  test::TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const std::string link = dir.path() + "/mru";
  PtyOptions opt;
  opt.symlink_path = link;
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.reopen_backoff_ns = 150'000'000;
  ASSERT_TRUE(l.start(c, opt));
  EXPECT_EQ(l.mru->config().device_path, link);
  MotionSample s;
  for (int round = 1; round <= 3; ++round) {
    ASSERT_TRUE(l.send(nmea("PSXN,23," + std::to_string(round) + ".00,1.00,1.00,0.00")));
    ASSERT_EQ(l.mru->read(s), Status::kOk);
    EXPECT_NEAR(s.eta[3], deg(round), kTol);
    ASSERT_TRUE(l.send("$PSXN,23,77.00,1.0"));  // a partial telegram left behind
    const auto parser_before = l.mru->parser_counters();

    const std::int64_t t_close = test::mono_ns();
    l.pty.close();  // the MRU (writer) goes away
    ASSERT_TRUE(l.pump_until([&] { return !l.mru->is_open(); })) << "hang-up not seen";
    EXPECT_EQ(l.mru->counters().hangups, static_cast<std::uint64_t>(round));
    EXPECT_EQ(l.mru->read(s), Status::kNotOpen);
    // Keep servicing with nothing there: open attempts fail (counted) at the backoff rate.
    test::wait_at_least_ms(200);
    for (int k = 0; k < 5; ++k) {
      l.pump_once();
    }
    // The writer comes back on the same symlink.
    ASSERT_TRUE(l.pty.open(opt)) << l.pty.last_error();
    ASSERT_TRUE(l.pump_until([&] { return l.mru->is_open(); })) << l.mru->last_error();
    EXPECT_GE(test::mono_ns() - t_close, c.reopen_backoff_ns);
    EXPECT_EQ(l.mru->counters().reopens, static_cast<std::uint64_t>(round));
    EXPECT_GE(l.mru->counters().open_failures, static_cast<std::uint64_t>(round));
    l.rebase();
    ASSERT_TRUE(l.send(nmea("PSXN,23,-" + std::to_string(round) + ".00,2.00,3.00,0.00")));
    ASSERT_EQ(l.mru->read(s), Status::kOk);
    EXPECT_NEAR(s.eta[3], deg(-round), kTol);  // not merged with the partial telegram
    EXPECT_EQ(l.mru->parser_counters().truncated, parser_before.truncated);
  }
}

TEST(SerialMruLink, DeviceAppearingLaterIsOpenedByService) {
  test::TempDir dir;
  const std::string link = dir.path() + "/mru";
  SerialMruConfig c = test::default_config(Protocol::kEm3000);
  c.device_path = link;
  c.reopen_backoff_ns = 50'000'000;
  Link l;
  l.mru = std::make_unique<SerialMru>(c);
  EXPECT_EQ(l.mru->open(), Status::kIoError);
  EXPECT_NE(std::strstr(l.mru->last_error(), link.c_str()), nullptr);
  for (int k = 0; k < 3; ++k) {
    l.pump_once();
  }
  EXPECT_FALSE(l.mru->is_open());
  PtyOptions opt;
  opt.symlink_path = link;
  ASSERT_TRUE(l.pty.open(opt));
  ASSERT_TRUE(l.pump_until([&] { return l.mru->is_open(); })) << l.mru->last_error();
  EXPECT_EQ(l.mru->counters().reopens, 1U);
  l.rebase();
  ASSERT_TRUE(l.send(cat({em3000(0x90, 500, 0, 0, 100 * 90), em3000(0x90, 500, 0, 0, 100 * 90)})));
  MotionSample s;
  ASSERT_EQ(l.mru->read(s), Status::kOk);
  EXPECT_NEAR(s.eta[5], deg(90.0), kTol);
}

TEST(SerialMruLink, StampsAreMonotonicAndCloseToTheWrite) {
  Link l;
  ASSERT_TRUE(l.start(test::default_config(Protocol::kNmea)));
  std::vector<std::int64_t> lat;
  std::int64_t prev = 0;
  MotionSample s;
  for (int i = 0; i < 60; ++i) {
    const std::int64_t t_write = test::mono_ns();
    ASSERT_TRUE(l.send(nmea("PSXN,23,1.00,1.00," + std::to_string(i) + ".00,0.00")));
    const std::int64_t t_done = test::mono_ns();
    ASSERT_EQ(l.mru->read(s), Status::kOk);
    EXPECT_GE(s.stamp_ns, t_write);
    EXPECT_LE(s.stamp_ns, t_done);
    EXPECT_GT(s.stamp_ns, prev);
    prev = s.stamp_ns;
    lat.push_back(s.stamp_ns - t_write);
  }
  std::sort(lat.begin(), lat.end());
  const double median_ms = static_cast<double>(lat[lat.size() / 2]) * 1e-6;
  const double max_ms = static_cast<double>(lat.back()) * 1e-6;
  std::printf("write -> stamp latency: median %.3f ms, max %.3f ms\n", median_ms, max_ms);
  EXPECT_LT(median_ms, 5.0);
  EXPECT_LT(max_ms, 500.0);  // a loaded machine may deschedule us now and then
}

TEST(SerialMruLink, ServiceAndReadDoNotAllocate) {
  test::TempDir dir;
  PtyOptions opt;
  opt.symlink_path = dir.path() + "/mru";
  Link l;
  SerialMruConfig c = test::default_config(Protocol::kNmea);
  c.reopen_backoff_ns = 20'000'000;
  ASSERT_TRUE(l.start(c, opt));
  std::string text;
  for (int i = 0; i < 20; ++i) {
    text += nmea("PSXN,20,0,1,0,0") + nmea("PSXN,24,1.0,2.0,3.0,0.1") + "junk$PSXN,2" +
            nmea("PSXN,23,1.0,2.0," + std::to_string(i) + ",0.1") + "$PSXN,23,1,1,1,1*00\r\n";
  }
  const auto data = test::bytes(text);
  std::uint64_t allocs = 0;
  std::uint64_t ok = 0;
  auto measured_cycle = [&](int wait_ms) {
    if (l.mru->fd() >= 0) {
      pollfd p{l.mru->fd(), POLLIN, 0};
      (void)poll(&p, 1, wait_ms);
    } else {
      (void)poll(nullptr, 0, 2);
    }
    const std::int64_t now = test::mono_ns();
    MotionSample s;
    const std::uint64_t before = rov::test::allocation_count();
    l.mru->service(now);
    const Status st = l.mru->read(s);
    allocs += rov::test::allocation_count() - before;
    ok += st == Status::kOk ? 1U : 0U;
  };
  for (int round = 0; round < 2; ++round) {
    std::size_t done = 0;
    const std::uint64_t base = l.mru->counters().bytes;
    while (done < data.size()) {
      const std::size_t n = std::min<std::size_t>(97, data.size() - done);
      ASSERT_TRUE(l.pty.write_all(data.data() + done, n, 5000));
      done += n;
      const std::int64_t deadline = test::mono_ns() + 10'000'000'000LL;
      while (l.mru->counters().bytes - base < done && test::mono_ns() < deadline) {
        measured_cycle(20);
      }
    }
    // Hang-up and reopen are on the same no-allocation path.
    l.pty.close();
    const std::int64_t deadline = test::mono_ns() + 10'000'000'000LL;
    while (l.mru->is_open() && test::mono_ns() < deadline) {
      measured_cycle(20);
    }
    ASSERT_TRUE(l.pty.open(opt));
    while (!l.mru->is_open() && test::mono_ns() < deadline) {
      measured_cycle(5);
    }
    ASSERT_TRUE(l.mru->is_open());
  }
  EXPECT_EQ(allocs, 0U);
  EXPECT_GT(ok, 5U);
  EXPECT_EQ(l.mru->counters().hangups, 2U);
}

}  // namespace
}  // namespace rov::hal::linux_serial
