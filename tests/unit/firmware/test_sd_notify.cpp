// The systemd notification path: WatchdogFeeder (WATCHDOG=1 only while the loop completes
// cycles, rate-limited to a quarter of WatchdogSec) on the loop's scheduler with a fake
// clock, and SdNotify's datagrams and environment parsing against a real AF_UNIX socket.
#include <gtest/gtest.h>

#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "rt_loop.hpp"
#include "sd_notify.hpp"

namespace {

constexpr std::int64_t kPeriod = 20'000'000;       // 50 Hz
constexpr std::int64_t kWatchdog = 2'000'000'000;  // WatchdogSec=2s of rov-firmware.service

class StepClock final : public rov::fw::LoopClock {
 public:
  std::int64_t t = 5'000'000'000;
  [[nodiscard]] std::int64_t now_ns() const override { return t; }
  void sleep_until_ns(std::int64_t d) override { t = std::max(t, d) + 30'000; }
};

// The firmware loop's order (main.cpp): wait, work, end_cycle, then ask the feeder.
struct Loop {
  StepClock clock;
  rov::fw::PeriodicScheduler sched{clock, kPeriod};
  rov::fw::WatchdogFeeder feeder{kWatchdog};
  std::vector<std::int64_t> feeds;
  Loop() { sched.start(); }
  void cycles(int n, std::int64_t work_ns = 2'000'000) {
    for (int k = 0; k < n; ++k) {
      const auto wake = sched.wait();
      clock.t += work_ns;
      sched.end_cycle(wake);
      if (feeder.due(wake, sched.stats().cycles)) feeds.push_back(wake);
    }
  }
};

TEST(WatchdogFeeder, DisabledWithoutAWatchdogInterval) {
  rov::fw::WatchdogFeeder f(0);
  EXPECT_FALSE(f.enabled());
  for (std::uint64_t c = 1; c < 1000; ++c) EXPECT_FALSE(f.due(static_cast<std::int64_t>(c) * kPeriod, c));
  rov::fw::WatchdogFeeder neg(-5);
  EXPECT_FALSE(neg.enabled());
  EXPECT_FALSE(neg.due(kWatchdog, 1));
}

TEST(WatchdogFeeder, FeedsAQuarterIntervalApartWhileTheLoopCycles) {
  Loop l;
  EXPECT_EQ(l.feeder.interval_ns(), kWatchdog / 4);
  l.cycles(500);  // 10 s
  ASSERT_FALSE(l.feeds.empty());
  // The first completed cycle feeds at once (systemd starts counting at the service start).
  EXPECT_LE(l.feeds.front() - (l.sched.next_deadline_ns() - 500 * kPeriod), kPeriod);
  // Rate-limited, not every cycle: 10 s / 0.5 s.
  EXPECT_GE(l.feeds.size(), 19U);
  EXPECT_LE(l.feeds.size(), 21U);
  for (std::size_t i = 1; i < l.feeds.size(); ++i) {
    const auto gap = l.feeds[i] - l.feeds[i - 1];
    EXPECT_GE(gap, kWatchdog / 4);
    EXPECT_LE(gap, kWatchdog / 4 + kPeriod);  // far inside WatchdogSec
  }
}

TEST(WatchdogFeeder, AStalledLoopStopsFeedingAndResumesWithItsNextCycle) {
  Loop l;
  l.cycles(100);
  const auto fed = l.feeds.size();
  const auto cycles = l.sched.stats().cycles;
  // Stalled: time goes on but no cycle completes. Whoever asks (as a timer thread would)
  // gets at most one feed, for the cycles completed before the stall, then none for three
  // watchdog intervals.
  std::int64_t last_feed = l.feeds.back();
  int stall_feeds = 0;
  for (int k = 0; k < 300; ++k) {
    l.clock.t += kPeriod;
    if (l.feeder.due(l.clock.t, cycles)) {
      ++stall_feeds;
      last_feed = l.clock.t;
      EXPECT_EQ(k, 0) << "fed during a stall at step " << k;
    }
  }
  EXPECT_LE(stall_feeds, 1);
  // systemd would have fired: the silence exceeds WatchdogSec.
  EXPECT_GT(l.clock.t - last_feed, kWatchdog);
  l.feeds.resize(fed);
  // One long cycle (stuck inside the work for 3 s) feeds again only when it completes.
  l.cycles(1, 3'000'000'000);
  ASSERT_EQ(l.feeds.size(), fed + 1);
  l.cycles(50);
  EXPECT_GE(l.feeds.size(), fed + 2);
}

TEST(WatchdogFeeder, ACycleCountThatDoesNotAdvanceNeverFeeds) {
  rov::fw::WatchdogFeeder f(kWatchdog);
  EXPECT_FALSE(f.due(kWatchdog, 0));  // no cycle completed yet
  EXPECT_TRUE(f.due(kWatchdog, 1));
  EXPECT_FALSE(f.due(3 * kWatchdog, 1));
  EXPECT_FALSE(f.due(4 * kWatchdog, 0));  // a count going backwards is no progress
  EXPECT_TRUE(f.due(4 * kWatchdog, 2));
}

// A datagram socket standing in for systemd's $NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(bool abstract_ns) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    char name[80];
    std::snprintf(name, sizeof name, "rov-test-notify-%d-%d", static_cast<int>(::getpid()), abstract_ns ? 1 : 0);
    socklen_t len = 0;
    if (abstract_ns) {
      env_ = std::string("@") + name;
      std::memcpy(a.sun_path + 1, name, std::strlen(name));
      len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + std::strlen(name));
    } else {
      env_ = std::string(::testing::TempDir()) + name;
      ::unlink(env_.c_str());
      std::memcpy(a.sun_path, env_.c_str(), env_.size() + 1);
      len = sizeof a;
      path_ = env_;
    }
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), len) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& env() const { return env_; }
  // The next datagram, or "" after 1 s.
  std::string receive() const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 1000) != 1) return {};
    char buf[256];
    const auto n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
  std::string env_;
  std::string path_;
};

class SdNotifyEnv : public ::testing::Test {
 protected:
  void SetUp() override { clear(); }
  void TearDown() override { clear(); }
  static void clear() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  static void set(const char* k, const std::string& v) { ::setenv(k, v.c_str(), 1); }
};

TEST_F(SdNotifyEnv, WithoutNotifySocketNothingIsSent) {
  set("WATCHDOG_USEC", "2000000");
  rov::fw::SdNotify n;
  EXPECT_FALSE(n.enabled());
  EXPECT_EQ(n.watchdog_ns(), 0);
  n.send("WATCHDOG=1");  // a no-op, no crash
}

TEST_F(SdNotifyEnv, SendsDatagramsToAPathSocketWithTheWatchdogOfThisProcess) {
  NotifySocket s(false);
  ASSERT_TRUE(s.ok());
  set("NOTIFY_SOCKET", s.env());
  set("WATCHDOG_USEC", "2000000");
  set("WATCHDOG_PID", std::to_string(::getpid()));
  rov::fw::SdNotify n;
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdog_ns(), kWatchdog);
  n.send("READY=1");
  n.send("WATCHDOG=1");
  EXPECT_EQ(s.receive(), "READY=1");
  EXPECT_EQ(s.receive(), "WATCHDOG=1");
}

TEST_F(SdNotifyEnv, SendsToAnAbstractSocket) {
  NotifySocket s(true);
  ASSERT_TRUE(s.ok());
  set("NOTIFY_SOCKET", s.env());
  rov::fw::SdNotify n;
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdog_ns(), 0);  // no WATCHDOG_USEC: notifications without a watchdog
  n.send("STOPPING=1");
  EXPECT_EQ(s.receive(), "STOPPING=1");
}

TEST_F(SdNotifyEnv, AWatchdogMeantForAnotherProcessOrMalformedIsOff) {
  NotifySocket s(false);
  ASSERT_TRUE(s.ok());
  set("NOTIFY_SOCKET", s.env());
  set("WATCHDOG_USEC", "2000000");
  set("WATCHDOG_PID", std::to_string(::getpid() + 1));
  EXPECT_EQ(rov::fw::SdNotify().watchdog_ns(), 0);
  ::unsetenv("WATCHDOG_PID");
  EXPECT_EQ(rov::fw::SdNotify().watchdog_ns(), kWatchdog);  // no WATCHDOG_PID: ours
  for (const char* bad : {"", "2s", "12abc", "-2000000", "0", "99999999999999999999"}) {
    set("WATCHDOG_USEC", bad);
    EXPECT_EQ(rov::fw::SdNotify().watchdog_ns(), 0) << "WATCHDOG_USEC=" << bad;
  }
}

}  // namespace
