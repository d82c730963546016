// PtyPair: raw on both sides, transparent to every byte value, nonblocking master,
// symlink life cycle, move, hang-up seen by the other side.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <vector>

#include "rov/hal/linux_serial/pty_pair.hpp"
#include "serial_test_util.hpp"

namespace rov::hal::linux_serial {
namespace {

/// Reads exactly n bytes from a (nonblocking) fd, waiting with poll up to 5 s.
std::vector<std::uint8_t> read_exactly(int fd, std::size_t n) {
  std::vector<std::uint8_t> out;
  const std::int64_t deadline = test::mono_ns() + 5'000'000'000LL;
  std::uint8_t buf[512];
  while (out.size() < n && test::mono_ns() < deadline) {
    pollfd p{fd, POLLIN, 0};
    (void)poll(&p, 1, 50);
    const ssize_t r = read(fd, buf, sizeof buf);
    if (r > 0) {
      out.insert(out.end(), buf, buf + r);
    }
  }
  return out;
}

void expect_raw(int fd) {
  termios t{};
  ASSERT_EQ(tcgetattr(fd, &t), 0);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0U);
  EXPECT_EQ(t.c_iflag & (IXON | ICRNL | INLCR | IGNCR | ISTRIP | BRKINT), 0U);
  EXPECT_EQ(t.c_oflag & OPOST, 0U);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
}

TEST(SerialPtyPair, RawNonblockingAndTransparent) {
  PtyPair pty;
  ASSERT_TRUE(pty.open()) << pty.last_error();
  ASSERT_GE(pty.master_fd(), 0);
  ASSERT_GE(pty.slave_fd(), 0);
  EXPECT_EQ(pty.slave_path().rfind("/dev/pts/", 0), 0U) << pty.slave_path();
  EXPECT_EQ(pty.device_path(), pty.slave_path());
  expect_raw(pty.slave_fd());
  expect_raw(pty.master_fd());
  EXPECT_NE(fcntl(pty.master_fd(), F_GETFL) & O_NONBLOCK, 0);
  EXPECT_NE(fcntl(pty.master_fd(), F_GETFD) & FD_CLOEXEC, 0);

  std::vector<std::uint8_t> all;
  for (int rep = 0; rep < 4; ++rep) {
    for (int b = 0; b < 256; ++b) {
      all.push_back(static_cast<std::uint8_t>(b));  // CR, LF, ^C, ^S/^Q, ^D, 0x00, 0xFF...
    }
  }
  // Device -> backend.
  ASSERT_TRUE(pty.write_all(all.data(), all.size(), 5000)) << pty.last_error();
  EXPECT_EQ(read_exactly(pty.slave_fd(), all.size()), all);
  // Backend -> device (no echo came back above, none of this is translated either).
  ASSERT_EQ(write(pty.slave_fd(), all.data(), all.size()), static_cast<ssize_t>(all.size()));
  std::vector<std::uint8_t> back;
  const std::int64_t deadline = test::mono_ns() + 5'000'000'000LL;
  while (back.size() < all.size() && test::mono_ns() < deadline) {
    std::uint8_t buf[300];
    const long n = pty.read_some(buf, sizeof buf);
    ASSERT_GE(n, 0) << pty.last_error();
    back.insert(back.end(), buf, buf + n);
    if (n == 0) {
      pollfd p{pty.master_fd(), POLLIN, 0};
      (void)poll(&p, 1, 50);
    }
  }
  EXPECT_EQ(back, all);
}

TEST(SerialPtyPair, SymlinkLifeCycle) {
  test::TempDir dir;
  const std::string link = dir.path() + "/dev-mru";
  PtyOptions opt;
  opt.symlink_path = link;
  {
    PtyPair a;
    ASSERT_TRUE(a.open(opt)) << a.last_error();
    char target[256] = {};
    ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0);
    EXPECT_EQ(a.slave_path(), target);
    EXPECT_EQ(a.device_path(), link);
    // A second pair on the same path replaces the link atomically; closing the first
    // then leaves the newer link alone.
    PtyPair b;
    ASSERT_TRUE(b.open(opt)) << b.last_error();
    a.close();
    std::fill(std::begin(target), std::end(target), '\0');
    ASSERT_GT(readlink(link.c_str(), target, sizeof target - 1), 0);
    EXPECT_EQ(b.slave_path(), target);
  }
  struct stat st {};
  EXPECT_NE(lstat(link.c_str(), &st), 0);  // removed by the last owner
  // A dangling link from a crashed simulator is replaced.
  ASSERT_EQ(symlink("/dev/pts/does-not-exist", link.c_str()), 0);
  PtyPair c;
  ASSERT_TRUE(c.open(opt)) << c.last_error();
  c.close();
  // A regular file is never replaced.
  FILE* f = std::fopen(link.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  PtyPair d;
  EXPECT_FALSE(d.open(opt));
  EXPECT_NE(std::string(d.last_error()).find("not a symlink"), std::string::npos) << d.last_error();
  EXPECT_FALSE(d.is_open());
  ASSERT_EQ(lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
}

TEST(SerialPtyPair, MoveAndOptions) {
  PtyOptions opt;
  opt.keep_slave_open = false;
  opt.master_nonblocking = false;
  PtyPair a;
  ASSERT_TRUE(a.open(opt)) << a.last_error();
  EXPECT_EQ(a.slave_fd(), -1);
  EXPECT_EQ(fcntl(a.master_fd(), F_GETFL) & O_NONBLOCK, 0);
  const int m = a.master_fd();
  PtyPair b(std::move(a));
  EXPECT_FALSE(a.is_open());  // NOLINT(bugprone-use-after-move): moved-from state is specified
  EXPECT_EQ(b.master_fd(), m);
  PtyPair c;
  c = std::move(b);
  EXPECT_EQ(c.master_fd(), m);
  // The slave can still be opened by path, and the raw mode set at open() held.
  const int s = open(c.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(s, 0);
  const char msg[] = "a\r\nb";
  ASSERT_TRUE(c.write_all(msg, 4, 5000));
  const auto got = read_exactly(s, 4);
  EXPECT_EQ(std::string(got.begin(), got.end()), std::string("a\r\nb"));
  close(s);
}

TEST(SerialPtyPair, ClosingIsAHangUpForTheSlaveSide) {
  PtyPair pty;
  ASSERT_TRUE(pty.open()) << pty.last_error();
  const int s = open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(s, 0);
  pty.close();
  EXPECT_TRUE(pty.slave_path().empty());
  pollfd p{s, POLLIN, 0};
  ASSERT_EQ(poll(&p, 1, 5000), 1);
  EXPECT_NE(p.revents & POLLHUP, 0);
  char c;
  const ssize_t r = read(s, &c, 1);
  EXPECT_TRUE(r == 0 || (r < 0 && errno == EIO)) << r << " " << errno;
  close(s);
  EXPECT_FALSE(pty.write_all("x", 1, 10));
}

}  // namespace
}  // namespace rov::hal::linux_serial
