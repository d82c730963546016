// Telemetry log written off the real-time thread: the loop pushes fixed-size records into a
// single-producer single-consumer ring (no lock, no allocation, never blocks); a writer
// thread drains it to CSV every 50 ms. stop() drains everything before it closes the file,
// so a clean shutdown loses nothing. If the writer falls behind and the ring fills, records
// are counted as dropped (reported in `status` and at exit), never waited for.
//
// CSV columns: t_s,state,alarms,x,y,z,phi,theta,psi,x_d,y_d,z_d,phi_d,theta_d,psi_d,
//              u,v,w,p,q,r,tau_X,tau_Y,tau_Z,tau_K,tau_M,tau_N,f_1..f_8,f_a_X..f_a_N,
//              M66_hat,DL66_hat,WmB_hat,wake_latency_us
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

  TelemetryLog() = default;
  ~TelemetryLog() { stop(); }
  TelemetryLog(const TelemetryLog&) = delete;
  TelemetryLog& operator=(const TelemetryLog&) = delete;

  /// Opens `path` (append; header when new) and starts the writer. Empty string or error.
  std::string start(const std::string& path, std::int64_t t0_ns);
  /// From the loop thread: never blocks. False when the ring is full (record dropped).
  bool push(const TelemetryRecord& r);
  /// Drains the ring, closes the file, joins the writer.
  void stop();

  [[nodiscard]] std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  void run();
  std::size_t drain();

  std::array<TelemetryRecord, kCapacity> ring_{};
  std::atomic<std::size_t> head_{0};  // next slot the producer writes
  std::atomic<std::size_t> tail_{0};  // next slot the consumer reads
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::FILE* f_ = nullptr;
  std::int64_t t0_ns_ = 0;
  std::thread writer_;
};

}  // namespace rov::fw
