#include "telemetry.hpp"

#include <sys/stat.h>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace rov::fw {

namespace {

// One CSV row, built whole before it goes to the file (a row is written in one piece).
class Row {
 public:
  // Longest row: 16 (t_s) + 2 * 11 (state, alarms) + 42 * 13 (",%.6g") + 43 (",%.1f" of a
  // float near FLT_MAX) + 1 < 700.
  static constexpr std::size_t kMax = 1024;

  Row(const TelemetryRecord& r, std::int64_t t0_ns) {
    add(std::snprintf(end(), room(), "%.3f,%u,%u", static_cast<double>(r.t_ns - t0_ns) * 1e-9,
                      static_cast<unsigned>(r.state), static_cast<unsigned>(r.alarms)));
    put(r.eta.data(), r.eta.size());
    put(r.eta_d.data(), r.eta_d.size());
    put(r.nu.data(), r.nu.size());
    put(r.tau.data(), r.tau.size());
    put(r.thrust.data(), r.thrust.size());
    put(r.f_a.data(), r.f_a.size());
    add(std::snprintf(end(), room(), ",%.6g,%.6g,%.6g,%.1f\n", static_cast<double>(r.m66), static_cast<double>(r.dl66),
                      static_cast<double>(r.wmb), static_cast<double>(r.wake_latency_us)));
  }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const char* data() const { return buf_; }
  [[nodiscard]] std::size_t size() const { return n_; }

 private:
  char* end() { return buf_ + n_; }
  [[nodiscard]] std::size_t room() const { return kMax - n_; }
  void add(int k) {
    if (k < 0 || static_cast<std::size_t>(k) >= room()) {
      ok_ = false;
      return;
    }
    n_ += static_cast<std::size_t>(k);
  }
  void put(const float* v, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i) add(std::snprintf(end(), room(), ",%.6g", static_cast<double>(v[i])));
  }

  char buf_[kMax];
  std::size_t n_ = 0;
  bool ok_ = true;
};

}  // namespace

std::string TelemetryLog::start(const std::string& path, std::int64_t t0_ns, std::uint64_t max_bytes) {
  if (running_.load()) return "telemetry log " + path + ": already started";
  path_ = path;
  rotated_path_ = path + ".1";
  max_bytes_ = max_bytes;
  t0_ns_ = t0_ns;
  reopen_requested_.store(false);
  reopen_pending_ = false;
  if (!open_file()) return "telemetry log " + path + ": " + std::strerror(errno);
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

bool TelemetryLog::open_file() {
  std::FILE* f = std::fopen(path_.c_str(), "a");
  if (f == nullptr) return false;
  struct stat st {};
  const bool have_size = ::fstat(::fileno(f), &st) == 0;
  f_ = f;
  bytes_ = have_size && st.st_size > 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
  if (have_size && st.st_size == 0) {  // new or empty (logrotate's `create`): header first
    if (std::fwrite(kHeader, 1, kHeaderBytes, f_) == kHeaderBytes) {
      bytes_ = kHeaderBytes;
    } else {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  return true;
}

void TelemetryLog::close_file() {
  if (f_ == nullptr) return;
  if (std::fclose(f_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
  f_ = nullptr;
}

bool TelemetryLog::rotate() {
  // Renamed while still open: what stdio still holds goes to FILE.1 when it is closed.
  if (std::rename(path_.c_str(), rotated_path_.c_str()) != 0) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  close_file();  // the next loop turn of pass() opens a new FILE
  rotations_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void TelemetryLog::pass() {
  bool wrote = false;
  bool rotation_failed = false;  // a failed rename is tried again at the next pass, not per row
  for (;;) {
    if (reopen_requested_.exchange(false, std::memory_order_acq_rel)) {
      close_file();
      reopen_pending_ = true;
    }
    if (f_ == nullptr) {
      if (!open_file()) {  // the records stay in the ring for the next pass
        reopen_failures_.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      wrote = true;  // the header of a new file is flushed with the rows
      if (reopen_pending_) {
        reopen_pending_ = false;
        reopens_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) break;
    // Read after the record was seen: a reopen requested before this record was pushed
    // is carried out before the record is written.
    if (reopen_requested_.load(std::memory_order_acquire)) continue;
    const Row row(ring_[t], t0_ns_);
    if (row.ok() && max_bytes_ > 0 && !rotation_failed && bytes_ > kHeaderBytes && bytes_ + row.size() > max_bytes_) {
      rotation_failed = !rotate();
      continue;
    }
    if (row.ok() && std::fwrite(row.data(), 1, row.size(), f_) == row.size()) {
      bytes_ += row.size();
      written_.fetch_add(1, std::memory_order_relaxed);
    } else {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    }
    wrote = true;
    tail_.store((t + 1) % kCapacity, std::memory_order_release);
  }
  if (wrote && f_ != nullptr && std::fflush(f_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
}

void TelemetryLog::run() {
  while (running_.load(std::memory_order_acquire)) {
    pass();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void TelemetryLog::stop() {
  if (!running_.exchange(false)) return;
  if (writer_.joinable()) writer_.join();
  pass();  // whatever the loop pushed after the writer's last pass
  // Left in the ring only when the file could not be opened again: lost, and counted.
  const std::size_t h = head_.load(std::memory_order_acquire);
  const std::size_t t = tail_.load(std::memory_order_relaxed);
  if (t != h) {
    dropped_.fetch_add((h + kCapacity - t) % kCapacity, std::memory_order_relaxed);
    tail_.store(h, std::memory_order_release);
  }
  close_file();
}

}  // namespace rov::fw
