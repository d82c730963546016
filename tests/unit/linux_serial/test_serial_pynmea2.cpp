// SerialMru against the independent pynmea2 library: a Python script renders $PSXN,20/23/24
// with pynmea2 (checksums included), computes the expected samples from pynmea2's parsed
// values and writes the bytes straight into the pty master (the backend's line), in random
// pieces, with junk and pynmea2-rejected checksum errors in between. Lock step: the script
// announces each set, the test waits until the backend has read those bytes, compares,
// and acks.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <sstream>
#include <string>

#include "serial_test_util.hpp"

extern char** environ;

namespace rov::hal::linux_serial {
namespace {

/// Reads one line from fd (blocking with poll, up to timeout_ms). False on EOF/timeout.
bool read_line(int fd, std::string* buffer, std::string* line, int timeout_ms) {
  const std::int64_t deadline = test::mono_ns() + static_cast<std::int64_t>(timeout_ms) * 1'000'000;
  for (;;) {
    const auto nl = buffer->find('\n');
    if (nl != std::string::npos) {
      *line = buffer->substr(0, nl);
      buffer->erase(0, nl + 1);
      return true;
    }
    const std::int64_t left_ms = (deadline - test::mono_ns()) / 1'000'000;
    if (left_ms <= 0) {
      return false;
    }
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left_ms)) <= 0) {
      continue;
    }
    char buf[512];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) {
      return false;
    }
    buffer->append(buf, static_cast<std::size_t>(n));
  }
}

struct Expected {
  int k = 0;
  std::size_t nbytes = 0;
  std::string status;
  unsigned mask = 0;
  double eta[3] = {};
  double heave = 0;
  int heave_ok = 0;
  double nu[3] = {};
  double vv = 0;
  int vv_ok = 0;
  int have24 = 0;
};

TEST(SerialMruPynmea2, StreamFromPynmea2MatchesPynmea2sValues) {
  test::Link l;
  ASSERT_TRUE(l.start(test::default_config(rov::mru::Protocol::kNmea)));

  int to_child[2];
  int from_child[2];
  ASSERT_EQ(pipe2(to_child, O_CLOEXEC), 0);
  ASSERT_EQ(pipe2(from_child, O_CLOEXEC), 0);
  const int master_for_child = fcntl(l.pty.master_fd(), F_DUPFD, 10);  // no FD_CLOEXEC: inherited
  ASSERT_GE(master_for_child, 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, to_child[0], 0);
  posix_spawn_file_actions_adddup2(&fa, from_child[1], 1);
  const std::string py = ROV_TEST_PYTHON;
  const std::string script = std::string(ROV_SERIAL_TEST_DIR) + "/pynmea2_mru_writer.py";
  const std::string fd_arg = std::to_string(master_for_child);
  const char* argv[] = {py.c_str(), script.c_str(), "--fd",     fd_arg.c_str(), "--sets",
                        "400",      "--seed",       "20240613", nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, py.c_str(), &fa, nullptr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(master_for_child);
  close(to_child[0]);
  close(from_child[1]);
  ASSERT_EQ(rc, 0) << "cannot start " << py << ": " << std::strerror(rc);

  std::string buffer;
  std::string line;
  int sets = 0;
  int ok = 0, invalid = 0, nodata = 0, with_rates = 0;
  bool skipped = false;
  std::int64_t prev_stamp = 0;
  while (true) {
    ASSERT_TRUE(read_line(from_child[0], &buffer, &line, 30000)) << "script stopped after " << sets << " sets";
    if (line == "END") {
      break;
    }
    if (line.rfind("SKIP", 0) == 0) {
      skipped = true;
      break;
    }
    std::istringstream in(line);
    std::string tag;
    Expected e;
    in >> tag >> e.k >> e.nbytes >> e.status >> e.mask >> e.eta[0] >> e.eta[1] >> e.eta[2] >> e.heave >> e.heave_ok >>
        e.nu[0] >> e.nu[1] >> e.nu[2] >> e.vv >> e.vv_ok >> e.have24;
    ASSERT_TRUE(in && tag == "SET") << line;
    const std::int64_t t_announced = test::mono_ns();  // the script writes after this line
    l.written += e.nbytes;
    const std::uint64_t target = l.written;
    ASSERT_TRUE(l.pump_until([&] { return l.mru->counters().bytes >= target; }, 30000))
        << "set " << e.k << ": read " << l.mru->counters().bytes << " of " << target;
    const std::int64_t t_read = test::mono_ns();
    MotionSample s = {};
    s.stamp_ns = -1;
    const Status st = l.mru->read(s);
    if (e.status == "ok") {
      ++ok;
      ASSERT_EQ(st, Status::kOk) << line;
      EXPECT_EQ(s.valid_mask, e.mask) << line;
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(s.eta[3 + i], e.eta[i], 1e-12) << line;
        EXPECT_NEAR(s.nu[3 + i], e.nu[i], 1e-12) << line;
      }
      EXPECT_GE(s.stamp_ns, t_announced);
      EXPECT_LE(s.stamp_ns, t_read);
      EXPECT_GT(s.stamp_ns, prev_stamp);
      prev_stamp = s.stamp_ns;
      with_rates += (s.valid_mask & test::kRateBits) != 0 ? 1 : 0;
    } else if (e.status == "invalid") {
      ++invalid;
      EXPECT_EQ(st, Status::kInvalid) << line;
      EXPECT_EQ(s.stamp_ns, -1);
    } else {
      ++nodata;
      EXPECT_EQ(st, Status::kNoData) << line;
    }
    EXPECT_EQ(l.mru->heave().heave_valid, e.heave_ok != 0) << line;
    if (e.heave_ok != 0) {
      EXPECT_NEAR(l.mru->heave().heave_m, e.heave, 1e-12) << line;
    }
    if (e.have24 != 0) {
      EXPECT_EQ(l.mru->heave().heave_rate_valid, e.vv_ok != 0) << line;
      if (e.vv_ok != 0) {
        EXPECT_NEAR(l.mru->heave().heave_rate_m_s, e.vv, 1e-12) << line;
      }
    }
    ++sets;
    ASSERT_EQ(write(to_child[1], "A", 1), 1);
    if (HasFatalFailure()) {
      break;
    }
  }
  close(to_child[1]);
  close(from_child[0]);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  if (skipped || WEXITSTATUS(wstatus) == 77) {
    GTEST_SKIP() << "pynmea2 not importable by " << py;
  }
  EXPECT_EQ(WEXITSTATUS(wstatus), 0);
  EXPECT_EQ(sets, 400);
  std::printf("pynmea2 sets: %d ok (%d with rates), %d invalid, %d no data; checksum errors %llu\n", ok, with_rates,
              invalid, nodata, static_cast<unsigned long long>(l.mru->parser_counters().checksum_errors));
  EXPECT_GT(ok, 200);
  EXPECT_GT(invalid, 5);
  EXPECT_GT(with_rates, 150);
  EXPECT_GT(l.mru->parser_counters().checksum_errors, 10U);
  EXPECT_EQ(l.mru->counters().samples_overwritten, 0U);  // one sample per set, no more
}

}  // namespace
}  // namespace rov::hal::linux_serial
