// A simulated MS5837-30BA for the tests: answers the PROM, runs conversions on the test's
// clock, and behaves as the datasheet says on misuse ([DS] REV C2 p.9, hal/ms5837/DATASHEET.md):
//  - an ADC read before the conversion time has passed returns 0 and corrupts that
//    conversion (counted: early_reads);
//  - an ADC read with no finished conversion (never started, or read already) returns 0;
//  - a convert command while a conversion runs corrupts the result (counted: busy_starts).
// Faults on demand: NACK everything (nack_all), NACK the next k operations (nack_next),
// return 0 for the next k ADC reads (zero_next).
//
// Operations are logged with their time (when log_enabled) so that tests can check the
// schedule. The conversion time is conversion_time_ns(osr) of the command's OSR: the wait
// the driver must honour, so an early read is caught even by a single nanosecond.
#pragma once

#include <cstdint>
#include <vector>

#include "rov/ms5837/i2c_ops.hpp"
#include "rov/ms5837/ms5837.hpp"

namespace rov::ms5837::test {

/// The datasheet PROM (REV C2 p.11) with C0 = version 0x1A << 5 and its CRC nibble
/// (gen_vectors.py "datasheet": 0x9340).
inline Prom datasheet_prom() {
  Prom p;
  p.words = {0x9340, 34982, 36352, 20328, 22354, 26646, 26146};
  return p;
}
inline constexpr std::uint32_t kDatasheetD1 = 4958179;
inline constexpr std::uint32_t kDatasheetD2 = 6815414;

enum class Op : std::uint8_t { kReset, kPromRead, kConvertD1, kConvertD2, kAdcRead, kOther };

struct LogEntry {
  std::int64_t t_ns;
  Op op;
  std::uint8_t cmd;
  bool ok;  ///< acknowledged (not NACKed)
};

class FakeMs5837 {
 public:
  Prom prom = datasheet_prom();
  std::uint32_t d1 = kDatasheetD1;
  std::uint32_t d2 = kDatasheetD2;

  // Faults.
  bool nack_all = false;
  int nack_next = 0;
  int zero_next = 0;

  // What happened.
  std::int64_t now_ns = 0;
  int early_reads = 0;
  int busy_starts = 0;
  int empty_reads = 0;  ///< ADC reads with no finished conversion
  int resets = 0;
  bool log_enabled = true;
  std::vector<LogEntry> log;

  /// Returns false for a NACK.
  bool command(std::uint8_t cmd) {
    const Op op = classify(cmd);
    const bool ok = !take_nack();
    if (log_enabled) log.push_back(LogEntry{now_ns, op, cmd, ok});
    if (!ok) return false;
    switch (op) {
      case Op::kReset:
        ++resets;
        converting_ = false;
        have_result_ = false;
        break;
      case Op::kConvertD1:
      case Op::kConvertD2: {
        if (converting_ && now_ns < done_ns_) {
          ++busy_starts;
          corrupted_ = true;
        } else {
          corrupted_ = false;
        }
        converting_ = true;
        have_result_ = false;
        is_d1_ = op == Op::kConvertD1;
        const auto osr = static_cast<Osr>(((cmd & 0x0FU) >> 1U));
        done_ns_ = now_ns + conversion_time_ns(osr);
        break;
      }
      default:
        break;
    }
    return true;
  }

  std::uint16_t prom_word(std::uint8_t cmd) const {
    const int i = (cmd - kCmdPromRead) / 2;
    return (i >= 0 && i < kPromWords) ? prom.words[static_cast<std::size_t>(i)] : 0U;
  }

  /// The 24-bit result of an ADC read (after command(0x00) was acknowledged).
  std::uint32_t adc_result() {
    if (converting_ && now_ns < done_ns_) {
      ++early_reads;
      corrupted_ = true;
      return 0U;
    }
    if (converting_) {  // finished
      converting_ = false;
      have_result_ = !corrupted_;
      result_ = is_d1_ ? d1 : d2;
    }
    if (!have_result_) {
      ++empty_reads;
      return 0U;
    }
    have_result_ = false;
    if (zero_next > 0) {
      --zero_next;
      return 0U;
    }
    return result_ & 0xFFFFFFU;
  }

  int count(Op op, bool only_ok = true) const {
    int n = 0;
    for (const LogEntry& e : log) n += (e.op == op && (e.ok || !only_ok)) ? 1 : 0;
    return n;
  }

 private:
  static Op classify(std::uint8_t cmd) {
    if (cmd == kCmdReset) return Op::kReset;
    if (cmd == kCmdAdcRead) return Op::kAdcRead;
    if (cmd >= 0xA0 && cmd <= 0xAE && (cmd & 1U) == 0U) return Op::kPromRead;
    if (cmd >= 0x40 && cmd <= 0x4A && (cmd & 1U) == 0U) return Op::kConvertD1;
    if (cmd >= 0x50 && cmd <= 0x5A && (cmd & 1U) == 0U) return Op::kConvertD2;
    return Op::kOther;
  }
  bool take_nack() {
    if (nack_all) return true;
    if (nack_next > 0) {
      --nack_next;
      return true;
    }
    return false;
  }

  bool converting_ = false;
  bool corrupted_ = false;
  bool is_d1_ = false;
  std::int64_t done_ns_ = 0;
  bool have_result_ = false;
  std::uint32_t result_ = 0;
};

/// The pure I2cOps over the simulated device (what a working Linux bus does, minus ioctl).
class FakeBus final : public I2cOps {
 public:
  explicit FakeBus(FakeMs5837& dev) : dev_(dev) {}
  BusError write_byte(std::uint8_t cmd) override { return dev_.command(cmd) ? BusError::kOk : BusError::kNack; }
  BusError read_word(std::uint8_t cmd, std::uint16_t& value) override {
    if (!dev_.command(cmd)) return BusError::kNack;
    value = dev_.prom_word(cmd);
    return BusError::kOk;
  }
  BusError read_block(std::uint8_t cmd, std::uint8_t* out, std::size_t n) override {
    if (!dev_.command(cmd)) return BusError::kNack;
    const std::uint32_t v = dev_.adc_result();
    for (std::size_t i = 0; i < n; ++i) {
      out[i] = (i < 3U) ? static_cast<std::uint8_t>(v >> (8U * (2U - i))) : std::uint8_t{0};
    }
    return BusError::kOk;
  }

 private:
  FakeMs5837& dev_;
};

}  // namespace rov::ms5837::test
