// Telemetry log written off the real-time thread: the loop pushes fixed-size records into a
// single-producer single-consumer ring (no lock, no allocation, never blocks); a writer
// thread drains it to CSV every 50 ms. stop() drains everything before it closes the file,
// so a clean shutdown loses nothing. If the writer falls behind and the ring fills, records
// are counted as dropped (reported in `status` and at exit), never waited for.
//
// Rotation and reopening happen on the writer thread only; the loop never waits for them
// (push() stays wait-free) and every record ends up in exactly one file, as whole lines
// (short of the write errors below):
// - Size limit (start()'s max_bytes > 0): before a row would take the file past max_bytes,
//   the file is renamed to FILE.1 (replacing an older FILE.1) and closed, and a new FILE is
//   started with the header. A file is never larger than max_bytes, unless the header and
//   a single row alone are. Counted in rotations().
// - request_reopen(), async-signal-safe (it only sets a lock-free atomic flag): for SIGHUP
//   from logrotate's postrotate after it renamed FILE. On its next wake-up the writer
//   flushes and closes the file and opens FILE again (append; the header when the file is
//   new or empty). A record pushed after request_reopen() returned goes into the reopened
//   file. Counted in reopens() once the file is open again.
// - When FILE cannot be opened again (after a reopen or a rotation; e.g. its directory is
//   gone), the attempt is counted in reopen_failures(), the records stay in the ring and the
//   writer tries again at each wake-up; only a ring that fills meanwhile drops (dropped()).
//   Records still in the ring when stop() cannot open the file are counted as dropped.
// - write_errors(): failed writes, flushes, closes and renames. A row that cannot be written
//   (e.g. a full disk) is lost and counted here, not in written(); a failed rename leaves the
//   file as it is (it grows past the limit) and is tried again at the next wake-up.
// The writer thread throws nothing; its errors are counters.
//
// CSV columns: t_s,state,alarms,x,y,z,phi,theta,psi,x_d,y_d,z_d,phi_d,theta_d,psi_d,
//              u,v,w,p,q,r,tau_X,tau_Y,tau_Z,tau_K,tau_M,tau_N,f_1..f_8,f_a_X..f_a_N,
//              M66_hat,DL66_hat,WmB_hat,wake_latency_us
// (wake_latency_us: with [firmware] trigger = "timer" the cycle's wake-up - deadline; with
// "mru" the latest sample -> command latency, i.e. of the previous cycle on a sample)
// (SI units, angles rad; state 0 disarmed, 1 armed; alarms the supervisor's bit set).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

namespace rov::fw {

struct TelemetryRecord {
  std::int64_t t_ns = 0;
  std::uint8_t state = 0;
  std::uint32_t alarms = 0;
  std::array<float, 6> eta{}, eta_d{}, nu{}, tau{}, f_a{};
  std::array<float, 8> thrust{};
  float m66 = 0, dl66 = 0, wmb = 0;
  float wake_latency_us = 0;
};

class TelemetryLog {
 public:
  static constexpr std::size_t kCapacity = 8192;  // 160 s at 50 Hz
  /// The CSV header line, newline included: the first line of every file.
  static constexpr char kHeader[] =
      "t_s,state,alarms,x,y,z,phi,theta,psi,x_d,y_d,z_d,phi_d,theta_d,psi_d,u,v,w,p,q,r,"
      "tau_X,tau_Y,tau_Z,tau_K,tau_M,tau_N,f_1,f_2,f_3,f_4,f_5,f_6,f_7,f_8,"
      "f_a_X,f_a_Y,f_a_Z,f_a_K,f_a_M,f_a_N,M66_hat,DL66_hat,WmB_hat,wake_latency_us\n";
  static constexpr std::size_t kHeaderBytes = sizeof(kHeader) - 1;

  TelemetryLog() = default;
  ~TelemetryLog() { stop(); }
  TelemetryLog(const TelemetryLog&) = delete;
  TelemetryLog& operator=(const TelemetryLog&) = delete;

  /// Opens `path` (append; header when new or empty) and starts the writer. max_bytes > 0:
  /// rotate to path + ".1" before the file would exceed it; 0: no limit. Empty string or
  /// error.
  std::string start(const std::string& path, std::int64_t t0_ns, std::uint64_t max_bytes = 0);
  /// From the loop thread: never blocks. False when the ring is full (record dropped).
  bool push(const TelemetryRecord& r);
  /// Async-signal-safe, from any thread or a signal handler: the writer closes the file and
  /// opens the path again at its next wake-up (after logrotate renamed the file).
  void request_reopen() { reopen_requested_.store(true, std::memory_order_release); }
  /// Drains the ring, closes the file, joins the writer.
  void stop();

  [[nodiscard]] std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t rotations() const { return rotations_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t reopens() const { return reopens_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t reopen_failures() const { return reopen_failures_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t write_errors() const { return write_errors_.load(std::memory_order_relaxed); }

 private:
  void run();
  /// One writer pass: a pending reopen, opening the file if it is closed, the rows in the
  /// ring with rotations between them, one flush.
  void pass();
  bool open_file();
  void close_file();
  bool rotate();

  static_assert(std::atomic<bool>::is_always_lock_free, "request_reopen() must be async-signal-safe");

  std::array<TelemetryRecord, kCapacity> ring_{};
  std::atomic<std::size_t> head_{0};  // next slot the producer writes
  std::atomic<std::size_t> tail_{0};  // next slot the consumer reads
  std::atomic<bool> running_{false};
  std::atomic<bool> reopen_requested_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> rotations_{0};
  std::atomic<std::uint64_t> reopens_{0};
  std::atomic<std::uint64_t> reopen_failures_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  // Writer thread only (and start()/stop() while it does not run).
  std::FILE* f_ = nullptr;
  std::string path_;
  std::string rotated_path_;
  std::uint64_t max_bytes_ = 0;
  std::uint64_t bytes_ = 0;      // size of the open file, what stdio holds included
  bool reopen_pending_ = false;  // the file was closed for a reopen and is not open again yet
  std::int64_t t0_ns_ = 0;
  std::thread writer_;
};

}  // namespace rov::fw
