// The MS5837-30BA conversion state machine: driven by service(now_ns, bus) once per loop
// cycle (50 Hz in the firmware), it never waits and does at most a bounded number of bus
// operations per call.
//
// Sequence (DATASHEET.md, "I2C interface and commands", [DS]):
//   reset (0x1E) --reset_wait_ns--> PROM words 0..6 (0xA0 + 2i; CRC-4 and blank check)
//   --> start D2 (0x50 + 2 osr) --wait--> read ADC (0x00), start D1 (0x40 + 2 osr)
//   --wait--> read ADC -> a sample, start the next D1 ... with one D2 after every
//   pressure_per_temperature D1 conversions; pressure is compensated with the newest D2.
// "wait" is conversion_time_ns(osr) + conversion_margin_ns measured on the now_ns clock: an
// ADC read is only ever issued once that much time has passed since the convert command,
// because a read during a conversion returns 0 and corrupts the conversion [DS] p.11 (REV C2
// p.9), and a conversion is never started while one may still be running. With the loop at
// 50 Hz (20 ms) and OSR 1024 (2.56 ms + margin) every call finds the last conversion done, so
// each call reads one result and starts the next: a pressure sample per cycle except in the
// cycles that read a temperature (with the default 10: 10 pressure samples in 11 cycles).
// Called more often, the machine simply converts back to back.
//
// Errors (all counted, by operation and by BusError kind):
//  - a failed ADC read, an ADC result of 0 ([DS]: no conversion or read too early) or a
//    failed convert command produce no sample; the conversion is started again on the next
//    call (after a failed convert command only once a conversion time has passed, since the
//    device may have started it). errors_before_reinit consecutive failures re-initialise
//    the device (reset + PROM, counted as a re-init).
//  - a failed reset, a failed PROM read, a CRC mismatch or a blank PROM fail the
//    initialisation: init_error() says which; the next attempt comes after a back-off that
//    doubles from reinit_backoff_min_ns up to reinit_backoff_max_ns and returns to the
//    minimum after a successful initialisation.
//
// Samples: a compensated pressure goes through DepthConverter (depth, surface reference,
// plausibility gate) and is published as a Reading; take() hands the newest one over once.
//
// Memory: no heap, no exceptions, no OS. Not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "rov/ms5837/depth_converter.hpp"
#include "rov/ms5837/i2c_ops.hpp"
#include "rov/ms5837/ms5837.hpp"

namespace rov::ms5837 {

struct Ms5837Config {
  Osr osr = Osr::k1024;                                ///< both conversions; 1024 as ArduPilot [BARO]
  std::uint32_t pressure_per_temperature = 10;         ///< D1 conversions per D2 (>= 1)
  std::int64_t conversion_margin_ns = 500'000;         ///< added to conversion_time_ns(osr) [ns]
  std::int64_t reset_wait_ns = 10'000'000;             ///< after reset [ns]: [MSPY] 10 ms, [BARO] 4 ms (DATASHEET.md)
  std::uint32_t prom_words_per_service = 7;            ///< PROM words read per call (1..7): spreads start-up I/O
  std::uint32_t errors_before_reinit = 5;              ///< consecutive failures that re-initialise (>= 1)
  std::int64_t reinit_backoff_min_ns = 100'000'000;    ///< first wait after a failed init [ns]
  std::int64_t reinit_backoff_max_ns = 2'000'000'000;  ///< longest wait after failed inits [ns]
  DepthConfig depth{};
};

enum class ConfigError : std::uint8_t {
  kOk = 0,
  kBadOsr,
  kPressurePerTemperatureZero,
  kMarginNegative,
  kResetWaitNegative,
  kPromWordsPerService,  ///< not 1..7
  kErrorsBeforeReinitZero,
  kBackoff,  ///< min <= 0 or max < min
  kDepth,    ///< DepthConfig invalid: see validate(DepthConfig)
};

[[nodiscard]] ConfigError validate(const Ms5837Config& config);

/// Why the last initialisation failed (kNone once one succeeded).
enum class InitError : std::uint8_t {
  kNone = 0,
  kNotYet,          ///< no initialisation finished yet
  kResetFailed,     ///< the reset command was not acknowledged
  kPromReadFailed,  ///< a PROM word could not be read
  kPromCrc,         ///< the PROM's CRC-4 does not match: wrong device or corrupted PROM
  kPromBlank,       ///< C1..C6 all zero or all ones: nothing answered properly
};

[[nodiscard]] constexpr const char* init_error_name(InitError e) {
  switch (e) {
    case InitError::kNone:
      return "none";
    case InitError::kNotYet:
      return "not initialised yet";
    case InitError::kResetFailed:
      return "reset not acknowledged";
    case InitError::kPromReadFailed:
      return "PROM read failed";
    case InitError::kPromCrc:
      return "PROM CRC-4 mismatch";
    case InitError::kPromBlank:
      return "PROM blank (all 0 or all 1)";
  }
  return "unknown";
}

enum class MachineState : std::uint8_t {
  kReset = 0,        ///< reset to be sent (at or after the back-off time)
  kResetWait,        ///< reset sent, waiting reset_wait_ns
  kPromRead,         ///< reading PROM words
  kStartConversion,  ///< initialised; a conversion is to be started
  kConverting,       ///< a conversion is running
};

/// One published sample.
struct Reading {
  std::int64_t stamp_ns = 0;   ///< convert command time + conversion_time_ns(osr) [ns]
  double pressure_pa = 0.0;    ///< P2 * 10 [Pa] (the sensor reports 0.1 mbar)
  double temperature_c = 0.0;  ///< TEMP2 / 100 of the D2 used [degC]
  double depth_m = 0.0;        ///< see DepthResult
  Verdict verdict = Verdict::kCalibrating;
  std::uint32_t d1 = 0;  ///< raw pressure ADC value
  std::uint32_t d2 = 0;  ///< raw temperature ADC value used
  [[nodiscard]] bool valid() const { return verdict == Verdict::kValid; }
};

struct Ms5837Counters {
  std::uint64_t resets_sent = 0;          ///< reset commands acknowledged
  std::uint64_t reset_errors = 0;         ///< reset commands that failed
  std::uint64_t prom_read_errors = 0;     ///< PROM word reads that failed
  std::uint64_t prom_crc_errors = 0;      ///< complete PROMs with a CRC mismatch
  std::uint64_t prom_blank = 0;           ///< complete PROMs all 0 / all 1
  std::uint64_t inits = 0;                ///< successful initialisations
  std::uint64_t init_failures = 0;        ///< failed initialisations (any of the four above)
  std::uint64_t reinits = 0;              ///< re-initialisations after errors_before_reinit failures
  std::uint64_t conversions_started = 0;  ///< convert commands acknowledged
  std::uint64_t conversion_start_errors = 0;
  std::uint64_t adc_read_errors = 0;                       ///< ADC reads that failed on the bus
  std::uint64_t adc_zero = 0;                              ///< ADC reads that returned 0
  std::uint64_t d1_reads = 0;                              ///< good pressure results
  std::uint64_t d2_reads = 0;                              ///< good temperature results
  std::uint64_t samples = 0;                               ///< readings published (any verdict)
  std::uint64_t samples_valid = 0;                         ///< published with Verdict::kValid
  std::uint64_t samples_overwritten = 0;                   ///< published and replaced before take()
  std::array<std::uint64_t, kBusErrorKinds> bus_errors{};  ///< failed bus operations by BusError
};

class Ms5837Machine {
 public:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();

  /// The configuration must have passed validate(); an invalid one is replaced by defaults
  /// (config_ok() tells).
  explicit Ms5837Machine(const Ms5837Config& config = Ms5837Config{});

  /// One step; never waits. now_ns: monotonic clock [ns].
  void service(std::int64_t now_ns, I2cOps& bus);

  /// Starts over from the reset (e.g. after the bus device was reopened). Counters stay.
  void restart(std::int64_t now_ns);

  /// The newest reading not taken before: true and copied into out.
  bool take(Reading& out);

  [[nodiscard]] MachineState state() const { return state_; }
  /// Initialised and converting (kStartConversion or kConverting).
  [[nodiscard]] bool running() const {
    return state_ == MachineState::kStartConversion || state_ == MachineState::kConverting;
  }
  [[nodiscard]] InitError init_error() const { return init_error_; }
  [[nodiscard]] const Prom& prom() const { return prom_; }
  [[nodiscard]] bool config_ok() const { return config_ok_; }
  [[nodiscard]] const Ms5837Config& config() const { return config_; }
  [[nodiscard]] const Ms5837Counters& counters() const { return counters_; }
  [[nodiscard]] std::uint32_t consecutive_errors() const { return consecutive_errors_; }
  /// Earliest time of the next reset attempt while in kReset [ns].
  [[nodiscard]] std::int64_t next_attempt_ns() const { return not_before_ns_; }
  [[nodiscard]] DepthConverter& depth() { return depth_; }
  [[nodiscard]] const DepthConverter& depth() const { return depth_; }
  /// Wait between a convert command and its ADC read [ns].
  [[nodiscard]] std::int64_t conversion_wait_ns() const { return conversion_wait_ns_; }

 private:
  enum class Kind : std::uint8_t { kD1, kD2 };

  void count_bus(BusError e);
  void init_failed(std::int64_t now_ns, InitError why);
  /// A failed transfer while running; true when it started a re-initialisation.
  bool transfer_failed(std::int64_t now_ns);
  void start_conversion(std::int64_t now_ns, I2cOps& bus);
  void read_result(std::int64_t now_ns, I2cOps& bus);
  void publish(std::int64_t stamp_ns, std::uint32_t d1);

  Ms5837Config config_;
  bool config_ok_ = false;
  std::int64_t conversion_wait_ns_ = 0;
  MachineState state_ = MachineState::kReset;
  InitError init_error_ = InitError::kNotYet;
  std::int64_t not_before_ns_ = kNever;  ///< no command before this (reset back-off, guard)
  std::int64_t backoff_ns_ = 0;
  std::int64_t reset_sent_ns_ = 0;
  int prom_index_ = 0;
  Prom prom_{};
  Kind kind_ = Kind::kD2;  ///< the conversion running or to be started
  std::int64_t conversion_start_ns_ = 0;
  std::uint32_t d1_since_d2_ = 0;
  bool have_d2_ = false;
  std::uint32_t d2_ = 0;
  std::uint32_t consecutive_errors_ = 0;
  DepthConverter depth_;
  Reading latest_{};
  bool fresh_ = false;
  Ms5837Counters counters_{};
};

}  // namespace rov::ms5837
