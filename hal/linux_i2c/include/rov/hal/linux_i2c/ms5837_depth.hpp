// Linux backend of the depth sensor: a Blue Robotics Bar30 (TE MS5837-30BA) on an i2c-dev
// node, driven by the pure conversion state machine of hal/ms5837 (facts:
// hal/ms5837/DATASHEET.md).
//
//   Ms5837DepthConfig cfg;                 // device_path "/dev/i2c-1", address 0x76, SMBus
//   Ms5837Depth depth(cfg);                // real system calls (or pass an I2cSys for tests)
//   depth.open();                          // kBadArgument: configuration; kIoError: retried
//   every cycle: depth.service(now_ns); if (depth.read(sample) == Status::kOk) ...
//
// service(now_ns) is called once per loop cycle (CLOCK_MONOTONIC ns) and never waits: it does
// the machine's step (reset, PROM, one ADC read and one convert command per cycle in steady
// state; see rov/ms5837/ms5837_machine.hpp for the schedule) on the open bus.
//
// Device node: a failed open (no such adapter, permissions, not an i2c-dev node, missing
// I2C_FUNCS) or a transfer that finds the adapter gone (ENODEV, EBADF, ESHUTDOWN) closes the
// node; service() reopens it every reopen_backoff_ns, counted, and restarts the sensor
// machine (reset + PROM) after each successful reopen. A sensor that does not answer on an
// open node (NACK) is the machine's business: re-initialisation with its own back-off.
//
// read(out):
//  - kOk: a new sample passed the plausibility gate (out filled, valid = true);
//  - kInvalid: a new sample that must not be used (out filled, valid = false): surface
//    calibration still running, out of range, or an implausible jump;
//  - kNoData: nothing new, the sensor is working;
//  - kIoError: nothing new and the sensor is not running (initialisation failed: see
//    init_error(), e.g. a PROM CRC mismatch; or re-initialising after errors);
//  - kNotOpen: nothing new and the device node is closed (reopen pending);
//  - a sample older than max_sample_age_ns at the last service() call is dropped (counted)
//    and reported as kNoData or one of the two above.
//
// Memory: all buffers are members; service() and read() do not allocate. Not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "rov/hal/hal.hpp"
#include "rov/hal/linux_i2c/i2c_bus.hpp"
#include "rov/hal/nav_sensors.hpp"
#include "rov/ms5837/ms5837_machine.hpp"

namespace rov::hal::linux_i2c {

struct Ms5837DepthConfig {
  std::string device_path = "/dev/i2c-1";            ///< i2c-dev node of the bus the Bar30 is on
  std::uint16_t address = rov::ms5837::kI2cAddress;  ///< 0x76 (hal/ms5837/DATASHEET.md)
  Transport transport = Transport::kSmbus;
  std::int64_t reopen_backoff_ns = 1'000'000'000;  ///< wait between open attempts [ns]
  std::int64_t max_sample_age_ns = 100'000'000;    ///< read() drops older samples [ns]; 0 = off
  rov::ms5837::Ms5837Config sensor{};              ///< OSR, schedule, re-init, depth conversion
};

struct Ms5837DepthCounters {
  std::uint64_t open_failures = 0;  ///< failed open attempts (the first included)
  std::uint64_t reopens = 0;        ///< successful opens after a failure or a lost device
  std::uint64_t device_lost = 0;    ///< transfers that found the adapter gone
  std::uint64_t samples_stale = 0;  ///< samples read() dropped for max_sample_age_ns
  std::uint64_t reads_ok = 0;       ///< read() calls that returned kOk
  std::uint64_t reads_invalid = 0;  ///< read() calls that returned kInvalid
};

class Ms5837Depth final : public rov::hal::DepthSensor {
 public:
  static constexpr std::size_t kErrorTextSize = 256;  ///< > I2cBus::kErrorTextSize + a prefix

  /// sys: the system-call layer; nullptr = the real one (LinuxI2cSys::instance()).
  explicit Ms5837Depth(Ms5837DepthConfig config, I2cSys* sys = nullptr);
  ~Ms5837Depth() override;
  Ms5837Depth(const Ms5837Depth&) = delete;
  Ms5837Depth& operator=(const Ms5837Depth&) = delete;

  /// Validates the configuration and opens the node. kBadArgument: bad configuration
  /// (nothing is ever opened; last_error() says which); kIoError: the node could not be
  /// opened (service() retries every reopen_backoff_ns); kOk: open, the sensor starts on the
  /// next service() call.
  rov::hal::Status open();
  /// Closes the node and stops the reopen attempts.
  void close();

  void service(std::int64_t now_ns) override;
  rov::hal::Status read(rov::hal::DepthSample& out) override;

  /// Starts a new surface calibration (vehicle at the surface) when surface_pressure_pa is 0.
  void recalibrate_surface() { machine_.depth().recalibrate(); }

  [[nodiscard]] bool is_open() const { return bus_.is_open(); }
  [[nodiscard]] rov::ms5837::InitError init_error() const { return machine_.init_error(); }
  [[nodiscard]] const rov::ms5837::Ms5837Machine& machine() const { return machine_; }
  [[nodiscard]] const rov::ms5837::Ms5837Counters& sensor_counters() const { return machine_.counters(); }
  [[nodiscard]] const rov::ms5837::DepthConverterCounters& gate_counters() const { return machine_.depth().counters(); }
  [[nodiscard]] const Ms5837DepthCounters& counters() const { return counters_; }
  [[nodiscard]] const I2cBus& bus() const { return bus_; }
  /// One line on the last failure (open, bus, or initialisation); "" when none.
  [[nodiscard]] const char* last_error() const { return error_.data(); }
  [[nodiscard]] const Ms5837DepthConfig& config() const { return config_; }

  /// Checks a configuration; on failure writes one line into err (size n) and returns false.
  [[nodiscard]] static bool validate(const Ms5837DepthConfig& config, char* err, std::size_t n);

 private:
  bool try_open(std::int64_t now_ns);
  void copy_bus_error();

  Ms5837DepthConfig config_;
  bool config_ok_ = false;
  I2cBus bus_;
  rov::ms5837::Ms5837Machine machine_;
  bool started_ = false;
  bool retry_scheduled_ = false;
  std::int64_t next_open_ns_ = 0;
  std::int64_t last_now_ns_ = 0;
  bool have_now_ = false;
  bool restart_pending_ = false;
  rov::ms5837::InitError reported_init_error_ = rov::ms5837::InitError::kNotYet;
  Ms5837DepthCounters counters_{};
  std::array<char, kErrorTextSize> error_{};
};

}  // namespace rov::hal::linux_i2c
