// The simulated Bar30 depth sensor of `rov_sim hil --depth-i2c NODE`: the register contents of
// the kernel's i2c-stub chip at 0x76, which the firmware's unchanged MS5837 driver reads
// through its own i2c-dev node ([depth] device = NODE in rov_firmware.toml). Why a stub can
// stand in for the sensor, and with which calibration, is in ms5837_stub.hpp.
//
// NODE: "/dev/i2c-N", or "auto" for the adapter whose /sys/bus/i2c/devices/i2c-N/name is
// "SMBus stub driver" (i2c-stub loaded with chip_addr=0x76; tests/vcan/prepare_vm.sh does so in
// the test VM). An explicit node must be such a stub adapter too: the simulator writes
// registers with I2C_SLAVE_FORCE and must never do so on a real bus.
//
// open(): O_RDWR, ioctl(I2C_SLAVE_FORCE, 0x76), ioctl(I2C_FUNCS) needs SMBus write-word,
// read-word and write-I2C-block; writes the seven PROM words once (SMBus write-word at
// 0xA0 + 2 i, ms5837_stub::smbus_prom_words()), reads them back, and sets the ADC to 0 (no
// conversion result yet).
// step(): at most every kPeriodNs, the pressure at the sensor's depth on the plant state ->
// ADC counts -> the 3 bytes at register 0x00 in ONE SMBus I2C-block write (one kernel transfer
// under the adapter's lock: the driver's 3-byte block read never sees a torn value).
//   pressure = p_surface + rho g max(z_s, 0) + noise_pa N(0, 1), with the scenario's
//   [sensors.depth] (nav_sensor_models.hpp DepthModel: surface_pressure_pa, density_kg_m3,
//   gravity, offset_m, noise_pa; defaults without the table, its `enabled` key is for rov_sim
//   scenario); the noise stream is DepthModel's (seed [sensors] seed, stream 1). Not applied:
//   quantization_pa (the driver's own 0.1 mbar LSB quantises), rate_hz,
//   pressure_per_temperature and latency_s (the driver's own schedule does that), temperature_c
//   (TEMP is fixed near 20 degC by the stub's calibration).
//   Fault depth_silent: the ADC reads 0 while it is active, which a real MS5837 returns for a
//   read without a finished conversion ([DS] p.11, hal/ms5837/DATASHEET.md): the driver counts adc_zero errors,
//   re-initialises after errors_before_reinit, and the firmware's depth goes stale.
// close(): ADC 0 again (a firmware still running sees no frozen depth), then the node closed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "faults.hpp"
#include "nav_sensor_models.hpp"

namespace rov::sim::hil {

/// "auto": the /dev node of the i2c-stub adapter; otherwise `spec` itself. Empty and a one-line
/// error when there is none.
std::string resolve_depth_node(const std::string& spec, std::string& error);

/// One row of NAME_depth_i2c.csv.
struct DepthI2cRow {
  std::int64_t mono_ns = 0;
  double t_s = -1.0;          ///< scenario time (-1 before 0)
  double true_depth_m = 0.0;  ///< sensor NED z [m]
  double pressure_pa = 0.0;   ///< pressure converted (noise included) [Pa]
  std::uint32_t counts = 0;   ///< ADC value written (0: silent)
  int state = 0;              ///< 0 written, 1 silent (fault), 2 clamped, 3 write failed
};

class DepthI2c {
 public:
  /// ADC register refresh (100 Hz: twice the firmware's one read per 20 ms cycle; each refresh is a
  /// wake-up and an I2C block write of the simulator in the emulated VM)
  static constexpr std::int64_t kPeriodNs = 10'000'000;

  DepthI2c(const rov::sim::nav::DepthModelConfig& config, std::uint64_t seed);
  ~DepthI2c();
  DepthI2c(const DepthI2c&) = delete;
  DepthI2c& operator=(const DepthI2c&) = delete;

  /// node: "/dev/i2c-N" or "auto". "" on success, else one line.
  std::string open(const std::string& node, std::int64_t now_ns);
  void close();
  [[nodiscard]] const std::string& node() const { return node_; }
  [[nodiscard]] std::int64_t next_deadline_ns() const { return next_ns_; }

  /// When now_ns >= next_deadline_ns(): writes the ADC for pose eta (scenario time t_s, -1
  /// before 0; faults apply from 0).
  void step(std::int64_t now_ns, double t_s, const rov::sim::nav::Vec6& eta, const std::vector<Fault>& faults);

  void reserve_log(std::size_t rows) { log_.reserve(rows); }
  [[nodiscard]] const std::vector<DepthI2cRow>& log() const { return log_; }
  [[nodiscard]] std::uint64_t writes() const { return writes_; }
  [[nodiscard]] std::uint64_t write_errors() const { return write_errors_; }
  [[nodiscard]] std::uint64_t silent_writes() const { return silent_; }
  [[nodiscard]] std::uint64_t clamped() const { return clamped_; }
  /// The last failed write, one line ("" when none).
  [[nodiscard]] const std::string& last_error() const { return last_error_; }

 private:
  bool write_adc(std::uint32_t counts);

  rov::sim::nav::DepthModel model_;
  rov::sim::nav::NormalStream noise_;
  std::string node_;
  int fd_ = -1;
  std::int64_t next_ns_ = 0;
  std::uint64_t writes_ = 0, write_errors_ = 0, silent_ = 0, clamped_ = 0;
  std::string last_error_;
  std::vector<DepthI2cRow> log_;
};

}  // namespace rov::sim::hil
