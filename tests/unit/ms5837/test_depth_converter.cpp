// Pressure -> depth, surface calibration and the plausibility gate (depth_converter.hpp).
// Expected values by hand: rho g = 997 * 9.80665 = 9777.23005 Pa/m (fresh water) and
// 1029 * 9.80665 = 10091.04285 Pa/m (sea water), hal/ms5837/DATASHEET.md "Pressure to depth", [MSPY].
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "rov/ms5837/depth_converter.hpp"

namespace rov::ms5837 {
namespace {

constexpr double kRhoGFresh = 9777.23005;
constexpr double kRhoGSalt = 10091.04285;
constexpr std::int64_t kCycle = 20'000'000;  // 50 Hz [ns]

DepthConfig fixed_surface(double p_surface = 101325.0) {
  DepthConfig c;
  c.surface_pressure_pa = p_surface;
  return c;
}

TEST(DepthConverter, FreshWaterDepth) {
  DepthConverter d(fixed_surface());
  EXPECT_TRUE(d.calibrated());
  const DepthResult r = d.update(101325.0 + 5.0 * kRhoGFresh, 15.0, 0);
  EXPECT_EQ(r.verdict, Verdict::kValid);
  EXPECT_NEAR(r.depth_m, 5.0, 1e-9);
}

TEST(DepthConverter, SeaWaterDepthAndAboveSurface) {
  DepthConfig c = fixed_surface(100000.0);
  c.fluid_density_kg_m3 = kSeaWaterDensity_kg_m3;
  DepthConverter d(c);
  EXPECT_NEAR(d.update(100000.0 + 10.0 * kRhoGSalt, 10.0, 0).depth_m, 10.0, 1e-9);
  // 10 s later the gate allows 3 m/s * 10 s + 0.05 m = 30.05 m: back near the surface is fine.
  const DepthResult up = d.update(100000.0 - 0.02 * kRhoGSalt, 10.0, 10'000'000'000);
  EXPECT_EQ(up.verdict, Verdict::kValid);
  EXPECT_NEAR(up.depth_m, -0.02, 1e-9);  // above the reference: negative, not clipped
}

TEST(DepthConverter, SurfaceCalibrationIsMeanOfFirstGoodSamples) {
  DepthConfig c;  // surface_pressure_pa = 0: calibrate
  c.surface_calibration_samples = 4;
  DepthConverter d(c);
  EXPECT_FALSE(d.calibrated());
  const double p[4] = {100000.0, 100010.0, 100020.0, 100030.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(d.update(p[i], 20.0, i * kCycle).verdict, Verdict::kCalibrating);
  }
  // An out-of-range sample in between is not averaged in.
  EXPECT_EQ(d.update(4.0e6, 20.0, 3 * kCycle).verdict, Verdict::kPressureOutOfRange);
  EXPECT_FALSE(d.calibrated());
  const DepthResult last = d.update(p[3], 20.0, 4 * kCycle);
  EXPECT_EQ(last.verdict, Verdict::kValid);
  EXPECT_TRUE(d.calibrated());
  EXPECT_DOUBLE_EQ(d.surface_pressure_pa(), 100015.0);
  EXPECT_NEAR(last.depth_m, 15.0 / kRhoGFresh, 1e-12);
  EXPECT_EQ(d.counters().calibrations, 1U);
  // 2 m deeper after 1 s (2 m/s): valid, 2 m + 15 Pa.
  const DepthResult deeper = d.update(100015.0 + 2.0 * kRhoGFresh, 20.0, 4 * kCycle + 1'000'000'000);
  EXPECT_EQ(deeper.verdict, Verdict::kValid);
  EXPECT_NEAR(deeper.depth_m, 2.0, 1e-9);

  d.recalibrate();
  EXPECT_FALSE(d.calibrated());
  EXPECT_EQ(d.surface_pressure_pa(), 0.0);
}

TEST(DepthConverter, RangeGate) {
  DepthConverter d(fixed_surface());
  EXPECT_EQ(d.update(-1.0, 20.0, 0).verdict, Verdict::kPressureOutOfRange);
  EXPECT_EQ(d.update(3.0e6 + 1.0, 20.0, 0).verdict, Verdict::kPressureOutOfRange);
  EXPECT_EQ(d.update(std::numeric_limits<double>::quiet_NaN(), 20.0, 0).verdict, Verdict::kPressureOutOfRange);
  EXPECT_EQ(d.update(200000.0, 85.5, 0).verdict, Verdict::kTemperatureOutOfRange);
  EXPECT_EQ(d.update(200000.0, -20.5, 0).verdict, Verdict::kTemperatureOutOfRange);
  EXPECT_EQ(d.update(200000.0, std::numeric_limits<double>::quiet_NaN(), 0).verdict, Verdict::kTemperatureOutOfRange);
  EXPECT_EQ(d.counters().pressure_out_of_range, 3U);
  EXPECT_EQ(d.counters().temperature_out_of_range, 3U);
  EXPECT_EQ(d.counters().accepted, 0U);
  // The edges themselves are in range (first sample: no jump reference yet).
  EXPECT_EQ(d.update(3.0e6, 85.0, 0).verdict, Verdict::kValid);
}

// Bound per 20 ms cycle: rho g (3 m/s * 0.02 s + 0.05 m) = 9777.23005 * 0.11 = 1075.495 Pa.
TEST(DepthConverter, JumpGate) {
  DepthConverter d(fixed_surface());
  const double p0 = 101325.0 + 10.0 * kRhoGFresh;
  EXPECT_EQ(d.update(p0, 20.0, 0).verdict, Verdict::kValid);
  EXPECT_EQ(d.update(p0 + 1075.0, 20.0, kCycle).verdict, Verdict::kValid);  // 0.1099 m: inside
  const DepthResult spike = d.update(p0 + 1075.0 + 1076.0, 20.0, 2 * kCycle);
  EXPECT_EQ(spike.verdict, Verdict::kImplausibleJump);
  EXPECT_NEAR(spike.depth_m, 10.0 + 2151.0 / kRhoGFresh, 1e-9);  // reported for diagnostics
  // The reference stays at the last accepted sample (t = 1 cycle): 2 cycles later the bound is
  // rho g (3 * 0.04 + 0.05) = 1662.13 Pa.
  EXPECT_EQ(d.update(p0 + 1075.0 + 1600.0, 20.0, 3 * kCycle).verdict, Verdict::kValid);
  EXPECT_EQ(d.counters().implausible_jumps, 1U);
  EXPECT_EQ(d.counters().accepted, 3U);
}

TEST(DepthConverter, BoundGrowsWithTimeSinceLastAccepted) {
  DepthConverter d(fixed_surface(100000.0));
  EXPECT_EQ(d.update(100000.0, 20.0, 0).verdict, Verdict::kValid);
  // 1 s later: 3.05 m allowed.
  EXPECT_EQ(d.update(100000.0 + 3.1 * kRhoGFresh, 20.0, 1'000'000'000).verdict, Verdict::kImplausibleJump);
  EXPECT_EQ(d.update(100000.0 + 3.0 * kRhoGFresh, 20.0, 1'000'000'000).verdict, Verdict::kValid);
}

TEST(DepthConverter, ConsistentRejectsReanchor) {
  DepthConfig c = fixed_surface(100000.0);
  c.reanchor_samples = 5;
  DepthConverter d(c);
  EXPECT_EQ(d.update(100000.0, 20.0, 0).verdict, Verdict::kValid);  // say this one was wrong
  const double p_true = 100000.0 + 10.0 * kRhoGFresh;
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(d.update(p_true, 20.0, i * kCycle).verdict, Verdict::kImplausibleJump) << i;
  }
  const DepthResult r = d.update(p_true, 20.0, 5 * kCycle);
  EXPECT_EQ(r.verdict, Verdict::kValid);
  EXPECT_NEAR(r.depth_m, 10.0, 1e-9);
  EXPECT_EQ(d.counters().reanchors, 1U);
  EXPECT_EQ(d.counters().implausible_jumps, 4U);
  EXPECT_EQ(d.update(p_true + 100.0, 20.0, 6 * kCycle).verdict, Verdict::kValid);  // new reference holds
}

TEST(DepthConverter, InconsistentRejectsDoNotReanchor) {
  DepthConverter d(fixed_surface(100000.0));
  EXPECT_EQ(d.update(100000.0, 20.0, 0).verdict, Verdict::kValid);
  for (int i = 1; i <= 20; ++i) {
    const double p = 100000.0 + ((i % 2 == 0) ? 10.0 : 20.0) * kRhoGFresh;  // garbage alternating 10 m / 20 m
    EXPECT_EQ(d.update(p, 20.0, i * kCycle).verdict, Verdict::kImplausibleJump) << i;
  }
  EXPECT_EQ(d.counters().reanchors, 0U);
  // The real level is still accepted (bound grew: 20 cycles -> 1.25 m).
  EXPECT_EQ(d.update(100000.0 + 0.5 * kRhoGFresh, 20.0, 21 * kCycle).verdict, Verdict::kValid);
}

TEST(DepthConverter, ReanchorDuringCalibrationRestartsTheMean) {
  DepthConfig c;
  c.surface_calibration_samples = 3;
  c.reanchor_samples = 2;
  DepthConverter d(c);
  EXPECT_EQ(d.update(50000.0, 20.0, 0).verdict, Verdict::kCalibrating);  // a wrong first sample
  EXPECT_EQ(d.update(101000.0, 20.0, kCycle).verdict, Verdict::kImplausibleJump);
  EXPECT_EQ(d.update(101000.0, 20.0, 2 * kCycle).verdict, Verdict::kCalibrating);  // re-anchored, n = 1
  EXPECT_EQ(d.update(101010.0, 20.0, 3 * kCycle).verdict, Verdict::kCalibrating);
  EXPECT_EQ(d.update(101020.0, 20.0, 4 * kCycle).verdict, Verdict::kValid);
  EXPECT_DOUBLE_EQ(d.surface_pressure_pa(), 101010.0);
}

TEST(DepthConverter, ResetGateForgetsReference) {
  DepthConverter d(fixed_surface(100000.0));
  EXPECT_EQ(d.update(100000.0, 20.0, 0).verdict, Verdict::kValid);
  d.reset_gate();
  EXPECT_EQ(d.update(100000.0 + 50.0 * kRhoGFresh, 20.0, kCycle).verdict, Verdict::kValid);
}

TEST(DepthConverter, ConfigValidation) {
  EXPECT_EQ(validate(DepthConfig{}), DepthConfigError::kOk);
  DepthConfig c;
  c.fluid_density_kg_m3 = 0.0;
  EXPECT_EQ(validate(c), DepthConfigError::kDensityNotPositive);
  c = DepthConfig{};
  c.fluid_density_kg_m3 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validate(c), DepthConfigError::kNonFinite);
  c = DepthConfig{};
  c.surface_pressure_pa = -1.0;
  EXPECT_EQ(validate(c), DepthConfigError::kSurfacePressureNegative);
  c = DepthConfig{};
  c.surface_calibration_samples = 0;
  EXPECT_EQ(validate(c), DepthConfigError::kNoCalibrationSamples);
  c.surface_pressure_pa = 101325.0;  // fixed surface: no samples needed
  EXPECT_EQ(validate(c), DepthConfigError::kOk);
  c = DepthConfig{};
  c.max_vertical_speed_m_s = 0.0;
  EXPECT_EQ(validate(c), DepthConfigError::kSpeedNotPositive);
  c = DepthConfig{};
  c.jump_allowance_m = -0.1;
  EXPECT_EQ(validate(c), DepthConfigError::kAllowanceNegative);
  c = DepthConfig{};
  c.reanchor_samples = 0;
  EXPECT_EQ(validate(c), DepthConfigError::kNoReanchorSamples);
  c = DepthConfig{};
  c.min_pressure_pa = 3.0e6;
  EXPECT_EQ(validate(c), DepthConfigError::kPressureRange);
  c = DepthConfig{};
  c.max_temperature_c = -30.0;
  EXPECT_EQ(validate(c), DepthConfigError::kTemperatureRange);
  // An invalid configuration is replaced by the defaults (fresh water, calibrating).
  DepthConfig bad;
  bad.fluid_density_kg_m3 = -5.0;
  DepthConverter d(bad);
  EXPECT_DOUBLE_EQ(d.config().fluid_density_kg_m3, 997.0);
}

}  // namespace
}  // namespace rov::ms5837
