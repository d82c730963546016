// Telemetry log rotation (size limit -> FILE.1) and reopening (request_reopen(), SIGHUP after
// logrotate renamed the file): every record in exactly one file, each file headed, whole
// lines, records kept while the file cannot be opened, push() never failing because of
// either. No wall-clock assertion: the tests wait for the writer's counters (with a hang
// guard only).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "telemetry.hpp"

namespace fs = std::filesystem;
using rov::fw::TelemetryLog;
using rov::fw::TelemetryRecord;

namespace {

std::atomic<TelemetryLog*> g_hup_log{nullptr};

}  // namespace

// What a firmware's SIGHUP handler does: nothing but the async-signal-safe request.
extern "C" void rov_telemetry_test_on_sighup(int) {
  if (TelemetryLog* log = g_hup_log.load()) log->request_reopen();
}

namespace {

constexpr std::int64_t kPeriodNs = 20'000'000;  // 50 Hz

// Unique per process: ctest runs the cases of one binary in parallel processes.
std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "rov_telemetry_rotation-" + std::to_string(::getpid()) + "-" + name;
}

void remove_all(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

// Record k: alarms carries k exactly (printed with %u), t_s = k periods.
TelemetryRecord record(std::uint32_t k) {
  TelemetryRecord r;
  r.t_ns = static_cast<std::int64_t>(k) * kPeriodNs;
  r.alarms = k;
  r.eta[5] = static_cast<float>(k) * 0.001F;
  r.thrust[3] = -12.5F;
  r.wake_latency_us = 42.0F;
  return r;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string header_line() { return std::string(TelemetryLog::kHeader, TelemetryLog::kHeaderBytes - 1); }

// The file's data rows, after checking that it starts with the header, ends with a newline
// and that every row has the header's number of columns.
struct Rows {
  std::vector<std::uint32_t> ids;  // the alarms column
  std::vector<double> t_s;
};
::testing::AssertionResult parse(const std::string& path, Rows& out) {
  const std::string text = read_file(path);
  if (text.empty()) return ::testing::AssertionFailure() << path << " is missing or empty";
  if (text.back() != '\n') return ::testing::AssertionFailure() << path << " does not end in a whole line";
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (line != header_line()) return ::testing::AssertionFailure() << path << " starts with '" << line << "'";
  const auto columns = std::count(line.begin(), line.end(), ',');
  while (std::getline(in, line)) {
    if (std::count(line.begin(), line.end(), ',') != columns) {
      return ::testing::AssertionFailure() << path << ": row '" << line << "' is not whole";
    }
    char* end = nullptr;
    const double t = std::strtod(line.c_str(), &end);
    const std::size_t c1 = line.find(',', 0);
    const std::size_t c2 = line.find(',', c1 + 1);
    const std::size_t c3 = line.find(',', c2 + 1);
    out.t_s.push_back(t);
    out.ids.push_back(static_cast<std::uint32_t>(std::stoul(line.substr(c2 + 1, c3 - c2 - 1))));
  }
  return ::testing::AssertionSuccess();
}

std::vector<std::uint32_t> iota(std::uint32_t from, std::uint32_t to) {
  std::vector<std::uint32_t> v;
  for (std::uint32_t k = from; k < to; ++k) v.push_back(k);
  return v;
}

// Waits for the writer thread. The limit is a hang guard, far beyond any writer wake-up,
// not a timing requirement.
::testing::AssertionResult wait_until(const std::function<bool()>& done, const char* what) {
  const auto guard = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (!done()) {
    if (std::chrono::steady_clock::now() > guard) return ::testing::AssertionFailure() << "never happened: " << what;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return ::testing::AssertionSuccess();
}

void push_range(TelemetryLog& log, std::uint32_t from, std::uint32_t to) {
  for (std::uint32_t k = from; k < to; ++k) ASSERT_TRUE(log.push(record(k))) << k;
}

TEST(TelemetryRotation, SizeLimitRotatesToDot1WithEveryRecordOnceInOrder) {
  const std::string path = temp_path("size.csv");
  const std::string old = path + ".1";
  remove_all(path);
  std::ofstream(old) << "an older FILE.1, replaced\n";
  constexpr std::uint64_t kMax = 64 * 1024;
  constexpr std::uint32_t kN = 1000;  // about 100 bytes a row: one rotation, FILE.1 ~2/3 full
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0, kMax), "");
  push_range(*log, 0, kN);
  log->stop();
  EXPECT_EQ(log->rotations(), 1U);
  EXPECT_EQ(log->written(), kN);
  EXPECT_EQ(log->dropped(), 0U);
  EXPECT_EQ(log->write_errors(), 0U);
  EXPECT_EQ(log->reopen_failures(), 0U);

  Rows first, second;
  ASSERT_TRUE(parse(old, first));
  ASSERT_TRUE(parse(path, second));
  EXPECT_LE(fs::file_size(old), kMax);
  EXPECT_LE(fs::file_size(path), kMax);
  // The rotation came when the next row would not fit.
  EXPECT_GT(fs::file_size(old) + 200, kMax);
  EXPECT_FALSE(first.ids.empty());
  EXPECT_FALSE(second.ids.empty());
  std::vector<std::uint32_t> all = first.ids;
  all.insert(all.end(), second.ids.begin(), second.ids.end());
  EXPECT_EQ(all, iota(0, kN));  // FILE.1 then FILE: each record once, in order
  std::vector<double> t = first.t_s;
  t.insert(t.end(), second.t_s.begin(), second.t_s.end());
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_LT(t[i - 1], t[i]) << i;
  remove_all(path);
  remove_all(old);
}

TEST(TelemetryRotation, NoLimitNeverRotates) {
  const std::string path = temp_path("nolimit.csv");
  remove_all(path);
  remove_all(path + ".1");
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0, 0), "");
  push_range(*log, 0, 5000);
  log->stop();
  EXPECT_EQ(log->rotations(), 0U);
  EXPECT_FALSE(fs::exists(path + ".1"));
  Rows rows;
  ASSERT_TRUE(parse(path, rows));
  EXPECT_EQ(rows.ids, iota(0, 5000));
  remove_all(path);
}

TEST(TelemetryRotation, AnExistingFileOverTheLimitRotatesBeforeTheFirstNewRow) {
  const std::string path = temp_path("existing.csv");
  remove_all(path + ".1");
  {
    std::ofstream f(path, std::ios::trunc);
    f << header_line() << '\n';
    for (int k = 0; k < 100; ++k) f << "0.000,0,7" << std::string(100, ',') << '\n';
  }
  const std::string before = read_file(path);
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0, 4096), "");
  push_range(*log, 0, 10);
  log->stop();
  EXPECT_EQ(log->rotations(), 1U);
  EXPECT_EQ(read_file(path + ".1"), before);  // untouched, renamed
  Rows rows;
  ASSERT_TRUE(parse(path, rows));
  EXPECT_EQ(rows.ids, iota(0, 10));
  remove_all(path);
  remove_all(path + ".1");
}

// logrotate: rename FILE to an archive name, (with `create`) an empty FILE, then postrotate
// sends SIGHUP. Rows written before the request are in the archive, later ones in FILE.
void logrotate_way(bool create_empty, bool through_sighup, const std::string& name) {
  const std::string path = temp_path(name);
  const std::string archive = path + ".rotated";
  remove_all(path);
  remove_all(archive);
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0), "");
  push_range(*log, 0, 300);
  ASSERT_TRUE(wait_until([&] { return log->written() == 300; }, "first 300 rows written"));
  ASSERT_EQ(std::rename(path.c_str(), archive.c_str()), 0);
  if (create_empty) std::ofstream(path, std::ios::trunc).flush();
  if (through_sighup) {
    struct sigaction sa {};
    struct sigaction old {};
    sa.sa_handler = rov_telemetry_test_on_sighup;
    sigemptyset(&sa.sa_mask);
    ASSERT_EQ(::sigaction(SIGHUP, &sa, &old), 0);
    g_hup_log.store(log.get());
    ASSERT_EQ(::raise(SIGHUP), 0);  // the handler has run when raise() returns
    g_hup_log.store(nullptr);
    ::sigaction(SIGHUP, &old, nullptr);
  } else {
    log->request_reopen();
  }
  push_range(*log, 300, 600);
  log->stop();
  EXPECT_EQ(log->reopens(), 1U);
  EXPECT_EQ(log->reopen_failures(), 0U);
  EXPECT_EQ(log->written(), 600U);
  EXPECT_EQ(log->dropped(), 0U);
  EXPECT_EQ(log->rotations(), 0U);
  Rows before, after;
  ASSERT_TRUE(parse(archive, before));
  ASSERT_TRUE(parse(path, after));
  EXPECT_EQ(before.ids, iota(0, 300));
  EXPECT_EQ(after.ids, iota(300, 600));
  remove_all(path);
  remove_all(archive);
}

TEST(TelemetryRotation, ReopenAfterALogrotateRenameSplitsTheRecordsBetweenTheFiles) {
  logrotate_way(false, false, "reopen.csv");
}

TEST(TelemetryRotation, SighupHandlerReopensIntoTheEmptyFileLogrotateCreated) {
  logrotate_way(true, true, "sighup.csv");
}

TEST(TelemetryRotation, ReopenOfAnUnmovedFileAppendsWithoutASecondHeader) {
  const std::string path = temp_path("same.csv");
  remove_all(path);
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0), "");
  push_range(*log, 0, 100);
  ASSERT_TRUE(wait_until([&] { return log->written() == 100; }, "first 100 rows written"));
  log->request_reopen();
  ASSERT_TRUE(wait_until([&] { return log->reopens() == 1; }, "reopen"));
  push_range(*log, 100, 200);
  log->stop();
  Rows rows;
  ASSERT_TRUE(parse(path, rows));  // a second header would fail the column check
  EXPECT_EQ(rows.ids, iota(0, 200));
  EXPECT_EQ(log->reopens(), 1U);
  remove_all(path);
}

TEST(TelemetryRotation, ReopenFailureKeepsTheRecordsUntilTheDirectoryIsBack) {
  const std::string dir = temp_path("gone");
  const std::string path = dir + "/telemetry.csv";
  remove_all(dir);
  ASSERT_TRUE(fs::create_directory(dir));
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0), "");
  push_range(*log, 0, 100);
  ASSERT_TRUE(wait_until([&] { return log->written() == 100; }, "first 100 rows written"));
  remove_all(dir);
  log->request_reopen();
  push_range(*log, 100, 200);
  // Two failed attempts: the writer retries at each wake-up, and writes nothing meanwhile.
  ASSERT_TRUE(wait_until([&] { return log->reopen_failures() >= 2; }, "two failed reopens"));
  EXPECT_EQ(log->written(), 100U);
  EXPECT_EQ(log->reopens(), 0U);
  EXPECT_EQ(log->dropped(), 0U);
  ASSERT_TRUE(fs::create_directory(dir));
  ASSERT_TRUE(wait_until([&] { return log->written() == 200; }, "kept rows written"));
  log->stop();
  EXPECT_EQ(log->reopens(), 1U);
  EXPECT_EQ(log->dropped(), 0U);
  Rows rows;
  ASSERT_TRUE(parse(path, rows));
  EXPECT_EQ(rows.ids, iota(100, 200));
  remove_all(dir);
}

TEST(TelemetryRotation, RecordsThatCannotBeWrittenAtStopAreCountedAsDropped) {
  const std::string dir = temp_path("gone-at-stop");
  const std::string path = dir + "/telemetry.csv";
  remove_all(dir);
  ASSERT_TRUE(fs::create_directory(dir));
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0), "");
  push_range(*log, 0, 10);
  ASSERT_TRUE(wait_until([&] { return log->written() == 10; }, "first 10 rows written"));
  remove_all(dir);
  log->request_reopen();
  push_range(*log, 10, 60);
  ASSERT_TRUE(wait_until([&] { return log->reopen_failures() >= 1; }, "a failed reopen"));
  log->stop();
  EXPECT_EQ(log->written(), 10U);
  EXPECT_EQ(log->dropped(), 50U);
  EXPECT_FALSE(fs::exists(dir));
}

// The test thread is the loop: it pushes while the writer rotates every ~40 rows. It never
// lets more than half the ring be outstanding, so the ring cannot fill and every push() must
// succeed however the writer is busy renaming and opening files.
TEST(TelemetryRotation, PushNeverFailsWhileTheWriterRotates) {
  const std::string path = temp_path("busy.csv");
  remove_all(path);
  remove_all(path + ".1");
  constexpr std::uint32_t kN = 4 * TelemetryLog::kCapacity;
  auto log = std::make_unique<TelemetryLog>();
  ASSERT_EQ(log->start(path, 0, 4096), "");
  for (std::uint32_t k = 0; k < kN; ++k) {
    while (k - log->written() >= TelemetryLog::kCapacity / 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_TRUE(log->push(record(k))) << k;
  }
  log->stop();
  EXPECT_EQ(log->dropped(), 0U);
  EXPECT_EQ(log->written(), kN);
  EXPECT_EQ(log->write_errors(), 0U);
  EXPECT_GT(log->rotations(), 100U);
  // The last two files: each headed, within the limit, together the last rows in order.
  Rows first, second;
  ASSERT_TRUE(parse(path + ".1", first));
  ASSERT_TRUE(parse(path, second));
  EXPECT_LE(fs::file_size(path + ".1"), 4096U);
  EXPECT_LE(fs::file_size(path), 4096U);
  std::vector<std::uint32_t> all = first.ids;
  all.insert(all.end(), second.ids.begin(), second.ids.end());
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all, iota(kN - static_cast<std::uint32_t>(all.size()), kN));
  remove_all(path);
  remove_all(path + ".1");
}

}  // namespace
