// The simulated Bar30 (TE MS5837-30BA) behind the Linux kernel's i2c-stub, for `rov_sim hil
// --depth-i2c` (depth_i2c.hpp): the pure part, no OS header, no I/O, no heap.
//
// This is a test DEVICE, not a fake of the driver's math. The firmware's unchanged driver
// (hal/ms5837 state machine + hal/linux_i2c i2c-dev backend) sends its reset, reads the seven
// PROM words and checks their CRC-4, starts D1 and D2 conversions, reads the 24-bit ADC and
// runs the full first- and second-order compensation on what it read, exactly as on a real
// sensor. Only the register contents come from here.
//
// Why a special calibration: i2c-stub (drivers/i2c/i2c-stub.c; the kernel's Documentation/
// i2c/i2c-stub.rst) is a plain 256-register file. A "send byte" (the MS5837's reset and
// convert commands) only moves its pointer, and both conversions read their result from the
// same register, ADC read 0x00 ([DS] p.9-11, hal/ms5837/DATASHEET.md). The simulator
// therefore cannot know whether the driver started D1 (pressure) or D2 (temperature): the
// same value serves as both. The PROM below makes the pressure depend on D1 alone
// (compensation of rov/ms5837/ms5837.hpp, DATASHEET.md "Compensation (30BA)", [DS] REV C2 p.11):
//   C3 = TCS = 0, C4 = TCO = 0, C6 = TEMPSENS = 0
//   => TEMP = 2000 + dT C6 / 2^23 = 2000 (20.00 degC) for any D2,
//      OFF = C2 2^16, SENS = C1 2^15 (no dT terms),
//      P = (D1 SENS / 2^21 - OFF) / 2^13.
//   TEMP = 2000 is the ">= 20 degC" second-order branch: OFFi = (TEMP-2000)^2 / 2^4 = 0,
//   SENSi = 0, so P2 = P; only TEMP2 = TEMP - 2 dT^2 / 2^37 still sees D2 (dT = D2 - C5 2^8).
//   C5 = 31250 puts C5 2^8 = 8 000 000 inside the counts used, so that |dT| <= 576 800 over the
//   supported range and Ti <= 4: TEMP2 in [19.96, 20.00] degC.
//   C1 = 25000, C2 = 43621 map kMinPressurePa..kMaxPressurePa (0.5-6 bar: surface at altitude to
//   about 50 m of water) onto D1 = 7 423 247 .. 8 576 701, about 21 counts per 0.1 mbar LSB, so
//   every LSB has counts that give it exactly.
//   C0: the product version field 0x1A (C0 bits 11..5, REV C2 p.9 for the 30BA26) and the
//   CRC-4 nibble computed by the driver's own rov::ms5837::with_crc().
//
// Byte order in the stub (hal/linux_i2c/i2c_bus.cpp, SMBus transport; i2c-stub has no I2C_RDWR):
//  - PROM word i is read with I2C_SMBUS_READ / I2C_SMBUS_WORD_DATA at 0xA0 + 2 i; the stub
//    returns its 16-bit register as data.word, the driver byte-swaps data.word (SMBus words are
//    little-endian, the MS5837 sends MSB first). So the register must hold the swapped value:
//    smbus_prom_words().
//  - The ADC result is read with I2C_SMBUS_I2C_BLOCK_DATA, 3 bytes from 0x00; the stub returns
//    the low bytes of registers 0x00, 0x01, 0x02, taken as MSB first: adc_bytes().
#pragma once

#include <array>
#include <cstdint>

#include "rov/ms5837/ms5837.hpp"

namespace rov::sim::hil::ms5837_stub {

inline constexpr std::uint16_t kC0Version = 0x1AU << 5U;  ///< C0 without the CRC nibble
inline constexpr std::uint16_t kC1 = 25000U;              ///< SENS_T1
inline constexpr std::uint16_t kC2 = 43621U;              ///< OFF_T1
inline constexpr std::uint16_t kC3 = 0U;                  ///< TCS: SENS independent of D2
inline constexpr std::uint16_t kC4 = 0U;                  ///< TCO: OFF independent of D2
inline constexpr std::uint16_t kC5 = 31250U;              ///< T_REF: C5 2^8 = 8 000 000 counts
inline constexpr std::uint16_t kC6 = 0U;                  ///< TEMPSENS: TEMP = 20.00 degC

/// Pressures the stub represents to one LSB with TEMP2 within 0.05 degC of 20 degC [Pa].
inline constexpr double kMinPressurePa = 50'000.0;
inline constexpr double kMaxPressurePa = 600'000.0;
/// The driver's pressure LSB: P2 is in 0.1 mbar (DATASHEET.md, [MSPY], [BARO]) [Pa].
inline constexpr double kLsbPa = 10.0;

/// The seven PROM words as the sensor holds them (C0 with its valid CRC-4, C1..C6).
[[nodiscard]] rov::ms5837::Prom prom();

/// The PROM as i2c-stub register values: element i goes to register 0xA0 + 2 i with an
/// SMBus write-word (data.word), i.e. C_i byte-swapped (see the header).
[[nodiscard]] std::array<std::uint16_t, rov::ms5837::kPromWords> smbus_prom_words();

enum class CountsError : std::uint8_t {
  kOk = 0,
  kClamped,    ///< outside kMinPressurePa..kMaxPressurePa: the counts of the nearer end
  kNotFinite,  ///< NaN or infinite: counts 0 (the sensor's "no conversion result")
  kNegative,   ///< below 0 Pa: counts 0
};

[[nodiscard]] const char* to_string(CountsError e);

struct AdcCounts {
  std::uint32_t counts = 0;  ///< 24-bit ADC value for D1 (and D2); 0 = no result
  CountsError error = CountsError::kOk;
};

/// ADC counts for an absolute pressure [Pa]: the middle of the counts whose compensated P2
/// (with prom() and D1 = D2 = counts) equals round(pressure / 10 Pa), so the driver reads the
/// pressure back to one LSB. Exact integer inverse of rov::ms5837::compensate_30ba with this PROM.
[[nodiscard]] AdcCounts counts_for_pressure(double pressure_pa);

/// The 3 ADC bytes in wire order (MSB first) for registers 0x00..0x02.
[[nodiscard]] std::array<std::uint8_t, 3> adc_bytes(std::uint32_t counts);

}  // namespace rov::sim::hil::ms5837_stub
