#include "telemetry.hpp"

#include <sys/stat.h>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace rov::fw {

std::string TelemetryLog::start(const std::string& path, std::int64_t t0_ns) {
  struct stat st {};
  const bool fresh = ::stat(path.c_str(), &st) != 0 || st.st_size == 0;
  f_ = std::fopen(path.c_str(), "a");
  if (f_ == nullptr) return "telemetry log " + path + ": " + std::strerror(errno);
  if (fresh) {
    std::fputs(
        "t_s,state,alarms,x,y,z,phi,theta,psi,x_d,y_d,z_d,phi_d,theta_d,psi_d,u,v,w,p,q,r,"
        "tau_X,tau_Y,tau_Z,tau_K,tau_M,tau_N,f_1,f_2,f_3,f_4,f_5,f_6,f_7,f_8,"
        "f_a_X,f_a_Y,f_a_Z,f_a_K,f_a_M,f_a_N,M66_hat,DL66_hat,WmB_hat,wake_latency_us\n",
        f_);
  }
  t0_ns_ = t0_ns;
  running_ = true;
  writer_ = std::thread([this] { run(); });
  return {};
}

bool TelemetryLog::push(const TelemetryRecord& r) {
  const std::size_t h = head_.load(std::memory_order_relaxed);
  const std::size_t next = (h + 1) % kCapacity;
  if (next == tail_.load(std::memory_order_acquire)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[h] = r;
  head_.store(next, std::memory_order_release);
  return true;
}

std::size_t TelemetryLog::drain() {
  std::size_t n = 0;
  std::size_t t = tail_.load(std::memory_order_relaxed);
  while (t != head_.load(std::memory_order_acquire)) {
    const TelemetryRecord& r = ring_[t];
    std::fprintf(f_, "%.3f,%u,%u", static_cast<double>(r.t_ns - t0_ns_) * 1e-9, r.state, r.alarms);
    auto put = [this](const float* v, std::size_t k) {
      for (std::size_t i = 0; i < k; ++i) std::fprintf(f_, ",%.6g", static_cast<double>(v[i]));
    };
    put(r.eta.data(), 6);
    put(r.eta_d.data(), 6);
    put(r.nu.data(), 6);
    put(r.tau.data(), 6);
    put(r.thrust.data(), 8);
    put(r.f_a.data(), 6);
    std::fprintf(f_, ",%.6g,%.6g,%.6g,%.1f\n", static_cast<double>(r.m66), static_cast<double>(r.dl66),
                 static_cast<double>(r.wmb), static_cast<double>(r.wake_latency_us));
    t = (t + 1) % kCapacity;
    tail_.store(t, std::memory_order_release);
    ++n;
  }
  if (n > 0) std::fflush(f_);
  written_.fetch_add(n, std::memory_order_relaxed);
  return n;
}

void TelemetryLog::run() {
  while (running_.load(std::memory_order_acquire)) {
    drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void TelemetryLog::stop() {
  if (!running_.exchange(false)) return;
  if (writer_.joinable()) writer_.join();
  drain();  // whatever the loop pushed after the writer's last pass
  std::fclose(f_);
  f_ = nullptr;
}

}  // namespace rov::fw
