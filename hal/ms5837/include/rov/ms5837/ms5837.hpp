// TE MS5837-30BA pressure sensor (Blue Robotics Bar30): command bytes, calibration PROM,
// its CRC-4, and the first- and second-order compensation in 64-bit integers.
//
// Facts: hal/ms5837/DATASHEET.md, by section heading (source keys [DS] = TE MS5837-30BA
// datasheet, 2015 edition p. 9 and REV C2 12/2019 pp. 7, 9, 11; [MSPY] = bluerobotics/ms5837-python;
// [BARO] = ArduPilot AP_Baro_MS5611.cpp). The CRC-4 is the datasheet's "CYCLIC REDUNDANCY CHECK"
// algorithm, implemented here from its mathematical definition (see crc4()).
//
// Pure code: no OS header, no I/O, no heap, no exceptions (hal/ms5837/CMakeLists.txt runs the
// core/ check script over this library).
#pragma once

#include <array>
#include <cstdint>

namespace rov::ms5837 {

/// 7-bit I2C address, datasheet "1110110x" [DS] p.9, [MSPY] `_MS5837_ADDR`.
inline constexpr std::uint8_t kI2cAddress = 0x76;

/// Command bytes [DS] p.9 / REV C2 p.7 (DATASHEET.md, "I2C interface and commands").
inline constexpr std::uint8_t kCmdReset = 0x1E;
inline constexpr std::uint8_t kCmdAdcRead = 0x00;    ///< then 24 bits, MSB first
inline constexpr std::uint8_t kCmdPromRead = 0xA0;   ///< + 2 * i, i = 0..6; 16 bits, MSB first
inline constexpr std::uint8_t kCmdConvertD1 = 0x40;  ///< pressure, + 2 * osr index
inline constexpr std::uint8_t kCmdConvertD2 = 0x50;  ///< temperature, + 2 * osr index

/// Number of 16-bit PROM words: C0 (CRC in bits 15..12, product version, factory bits) and the
/// six calibration coefficients C1..C6 (112 bits, [DS] "Memory PROM mapping").
inline constexpr int kPromWords = 7;

/// ADC results are 24-bit; 0 means "read during a conversion / no conversion" [DS] p.11.
inline constexpr std::uint32_t kAdcMax = 0xFFFFFFU;

/// Oversampling ratio. The enum value is the index added (times 2) to the convert commands.
/// OSR 8192 (0x4A / 0x5A) is in the 2015 datasheet only; REV C2 (2019) stops at 4096 (DATASHEET.md, [DS]).
enum class Osr : std::uint8_t {
  k256 = 0,
  k512 = 1,
  k1024 = 2,  ///< ArduPilot's choice, "to reduce the self-heating effect" [BARO]
  k2048 = 3,
  k4096 = 4,
  k8192 = 5,
};

[[nodiscard]] constexpr bool osr_valid(Osr osr) { return static_cast<std::uint8_t>(osr) <= 5U; }

/// Oversampling ratio as a number (256 ... 8192).
[[nodiscard]] constexpr std::uint32_t osr_ratio(Osr osr) { return 256U << static_cast<unsigned>(osr); }

/// Convert-D1 (pressure) command for an OSR: 0x40 + 2 * index.
[[nodiscard]] constexpr std::uint8_t cmd_convert_d1(Osr osr) {
  return static_cast<std::uint8_t>(kCmdConvertD1 + 2U * static_cast<unsigned>(osr));
}
/// Convert-D2 (temperature) command for an OSR: 0x50 + 2 * index.
[[nodiscard]] constexpr std::uint8_t cmd_convert_d2(Osr osr) {
  return static_cast<std::uint8_t>(kCmdConvertD2 + 2U * static_cast<unsigned>(osr));
}
/// PROM read command of word i (0..6): 0xA0 + 2 i.
[[nodiscard]] constexpr std::uint8_t cmd_prom_read(int i) { return static_cast<std::uint8_t>(kCmdPromRead + 2 * i); }

/// Conversion wait [ns]: 2.5 us * OSR, as ms5837-python sleeps (`2.5e-6 * 2^(8+osr)` s,
/// DATASHEET.md, "I2C interface and commands", [MSPY]): 0.64, 1.28, 2.56, 5.12, 10.24, 20.48 ms.
/// The datasheet's maximum-time table could not be confirmed (DATASHEET.md, "Not confirmed");
/// this wait is the one the reference driver relies on.
[[nodiscard]] constexpr std::int64_t conversion_time_ns(Osr osr) {
  return static_cast<std::int64_t>(2500) * static_cast<std::int64_t>(osr_ratio(osr));
}

/// The PROM as read: words[0] = C0 (CRC nibble in bits 15..12), words[1..6] = C1..C6.
struct Prom {
  std::array<std::uint16_t, kPromWords> words{};
};

/// CRC-4 of the 7 PROM words with the CRC nibble C0[15:12] taken as 0 ([DS] "CYCLIC
/// REDUNDANCY CHECK"): the remainder of W(x) * x^12 modulo x^4 + x + 1, where W(x) is the
/// 112-bit string C0 (nibble cleared), C1, ..., C6, most significant bit first. (The
/// datasheet's routine feeds the 7 words plus one zero word, 16 bytes, through a 16-bit
/// register with feedback 0x3000 and keeps the top nibble; that is the same remainder.)
[[nodiscard]] std::uint8_t crc4(const Prom& prom);

/// The CRC nibble stored in the PROM (C0 bits 15..12).
[[nodiscard]] constexpr std::uint8_t stored_crc(const Prom& prom) {
  return static_cast<std::uint8_t>((prom.words[0] >> 12U) & 0xFU);
}

/// Product version field, C0 bits 11..5. REV C2 p.9 programs it to 0b0011010 (0x1A) on the
/// MS5837-30BA26; reported for diagnostics, not checked (DATASHEET.md, "Calibration PROM", [DS]).
[[nodiscard]] constexpr std::uint8_t prom_version(const Prom& prom) {
  return static_cast<std::uint8_t>((prom.words[0] >> 5U) & 0x7FU);
}

/// Why a PROM is not usable.
enum class PromCheck : std::uint8_t {
  kOk = 0,
  kCrcMismatch,  ///< crc4() differs from stored_crc()
  kBlank,        ///< C1..C6 all 0x0000 or all 0xFFFF (a bus that reads all-low / all-high).
                 ///< Needed because an all-zero PROM has a valid CRC of 0.
};

[[nodiscard]] PromCheck check_prom(const Prom& prom);

/// Sets C0[15:12] to crc4() (for tests and simulators that build a PROM).
[[nodiscard]] Prom with_crc(Prom prom);

/// Intermediate and final values of the 30BA compensation, in the datasheet's integer units.
/// Divisions by 2^n round toward minus infinity (an arithmetic shift), which is what the
/// datasheet's worked example uses: with C-style truncation TEMP would be 1982 instead of 1981
/// (DATASHEET.md, "Compensation (30BA)"). Every value fits in 64 bits for any 16-bit PROM and 24-bit ADC input.
struct Compensation {
  std::int64_t dT = 0;     ///< D2 - C5 * 2^8
  std::int64_t temp = 0;   ///< first-order TEMP [0.01 degC]
  std::int64_t off = 0;    ///< first-order OFF
  std::int64_t sens = 0;   ///< first-order SENS
  std::int64_t p1 = 0;     ///< first-order P [0.1 mbar = 10 Pa]
  std::int64_t ti = 0;     ///< second-order temperature correction Ti
  std::int64_t offi = 0;   ///< second-order OFFi
  std::int64_t sensi = 0;  ///< second-order SENSi
  std::int64_t temp2 = 0;  ///< TEMP2 = TEMP - Ti [0.01 degC]
  std::int64_t p2 = 0;     ///< P2 [0.1 mbar = 10 Pa]: the result
};

/// Which second-order branch a temperature falls in (DATASHEET.md, "Compensation (30BA)").
enum class SecondOrderBranch : std::uint8_t {
  kHigh = 0,     ///< TEMP >= 2000 (>= 20 degC)
  kLow = 1,      ///< -1500 <= TEMP < 2000
  kVeryLow = 2,  ///< TEMP < -1500 (< -15 degC): the extra OFFi / SENSi terms
};

[[nodiscard]] constexpr SecondOrderBranch second_order_branch(std::int64_t temp) {
  if (temp >= 2000) return SecondOrderBranch::kHigh;
  if (temp < -1500) return SecondOrderBranch::kVeryLow;
  return SecondOrderBranch::kLow;
}

/// MS5837-30BA first- and second-order compensation (DATASHEET.md, "Compensation (30BA)", [DS]
/// REV C2 p.11, [BARO] `_calculate_5837_30ba`, [MSPY]):
///   dT = D2 - C5 2^8;  TEMP = 2000 + dT C6 / 2^23
///   OFF = C2 2^16 + C4 dT / 2^7;  SENS = C1 2^15 + C3 dT / 2^8;  P = (D1 SENS / 2^21 - OFF) / 2^13
///   TEMP < 2000:  Ti = 3 dT^2 / 2^33, OFFi = 3 (TEMP-2000)^2 / 2, SENSi = 5 (TEMP-2000)^2 / 2^3
///     and TEMP < -1500: OFFi += 7 (TEMP+1500)^2, SENSi += 4 (TEMP+1500)^2
///   TEMP >= 2000: Ti = 2 dT^2 / 2^37, OFFi = (TEMP-2000)^2 / 2^4, SENSi = 0
///   TEMP2 = TEMP - Ti, OFF2 = OFF - OFFi, SENS2 = SENS - SENSi, P2 = (D1 SENS2 / 2^21 - OFF2) / 2^13
/// d1, d2: raw 24-bit ADC values (larger values are masked to 24 bits; 0 is the caller's to reject).
[[nodiscard]] Compensation compensate_30ba(const Prom& prom, std::uint32_t d1, std::uint32_t d2);

/// floor(x / 2^n) for 0 <= n < 63, independent of how the compiler shifts negative numbers.
[[nodiscard]] constexpr std::int64_t floor_div_pow2(std::int64_t x, unsigned n) {
  const std::int64_t d = static_cast<std::int64_t>(1) << n;
  const std::int64_t q = x / d;  // truncates toward zero
  return (x % d != 0 && x < 0) ? q - 1 : q;
}

}  // namespace rov::ms5837
