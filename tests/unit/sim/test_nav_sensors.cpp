// The simulated navigation sensors (sim_host/plant/nav_sensor_models.hpp) against hand-computed
// cases and their statistics, and their scenario integration (sim_host/src/scenario.hpp).
// Statistical bounds: for N independent samples of a Gaussian with sigma s, the sample mean
// has standard error s / sqrt(N) and the sample standard deviation s / sqrt(2 N); the tests
// allow 5 of those (a false alarm below 1e-6 per check; the seeds are fixed anyway).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "nav_sensor_models.hpp"
#include "scenario.hpp"

namespace {

using rov::sim::nav::DepthMeasurement;
using rov::sim::nav::DepthModel;
using rov::sim::nav::DepthModelConfig;
using rov::sim::nav::DvlMeasurement;
using rov::sim::nav::DvlModel;
using rov::sim::nav::DvlModelConfig;
using rov::sim::nav::NavSensorSpec;
using rov::sim::nav::NavSensorSuite;
using rov::sim::nav::Vec3;
using rov::sim::nav::Vec6;

constexpr double kDeg = M_PI / 180.0;

Vec6 pose(double z, double roll_deg = 0.0, double pitch_deg = 0.0, double yaw_deg = 0.0) {
  Vec6 e;
  e << 0.0, 0.0, z, roll_deg * kDeg, pitch_deg * kDeg, yaw_deg * kDeg;
  return e;
}
Vec6 vel(double u, double v, double w, double p, double q, double r) {
  Vec6 n;
  n << u, v, w, p, q, r;
  return n;
}

struct Stats {
  double n = 0, sum = 0, sum2 = 0;
  void add(double x) {
    n += 1;
    sum += x;
    sum2 += x * x;
  }
  [[nodiscard]] double mean() const { return sum / n; }
  [[nodiscard]] double stddev() const { return std::sqrt((sum2 - sum * sum / n) / (n - 1)); }
};

// ----------------------------------------------------------------------------- depth

TEST(DepthModel, HydrostaticPressureQuantisedAndDepthBack) {
  DepthModelConfig c;
  c.noise_pa = 0.0;
  c.pressure_per_temperature = 0;
  DepthModel m(c, 1);
  DepthMeasurement s;
  ASSERT_TRUE(m.sample(pose(2.0), s));
  // rho g = 997 * 9.80665 = 9777.23005 Pa/m; p = 101325 + 2 * 9777.23005 = 120879.4601 Pa
  EXPECT_NEAR(s.true_pressure_pa, 120879.4601, 1e-9);
  EXPECT_DOUBLE_EQ(s.pressure_pa, 120880.0);  // 0.1 mbar LSB (hal/ms5837/DATASHEET.md)
  EXPECT_NEAR(s.depth_m, 19555.0 / 9777.23005, 1e-12);
  EXPECT_DOUBLE_EQ(s.true_depth_m, 2.0);
  EXPECT_DOUBLE_EQ(s.temperature_c, 15.0);
  // Above the surface: atmospheric pressure.
  ASSERT_TRUE(m.sample(pose(-0.3), s));
  EXPECT_DOUBLE_EQ(s.true_pressure_pa, 101325.0);
  EXPECT_DOUBLE_EQ(s.pressure_pa, 101330.0);  // 101325 rounds half away from zero to 10133 LSB
  // Without quantisation the pressure is the exact value.
  c.quantization_pa = 0.0;
  DepthModel exact(c, 1);
  ASSERT_TRUE(exact.sample(pose(2.0), s));
  EXPECT_NEAR(s.pressure_pa, 120879.4601, 1e-9);
}

TEST(DepthModel, MountingOffsetRotatesWithTheVehicle) {
  // R_nb's last row is (-sin theta, cos theta sin phi, cos theta cos phi).
  EXPECT_NEAR(DepthModel::sensor_depth_m(pose(2.0, 0.0, 30.0), Vec3(0.5, 0.0, 0.0)), 2.0 - 0.25, 1e-12);
  EXPECT_NEAR(DepthModel::sensor_depth_m(pose(2.0, 90.0, 0.0), Vec3(0.0, 0.2, 0.0)), 2.2, 1e-12);
  EXPECT_NEAR(DepthModel::sensor_depth_m(pose(2.0, 0.0, 0.0, 77.0), Vec3(0.3, -0.4, -0.1)), 1.9, 1e-12);
  EXPECT_NEAR(DepthModel::sensor_depth_m(pose(2.0, 180.0, 0.0), Vec3(0.0, 0.0, 0.1)), 1.9, 1e-12);
}

TEST(DepthModel, NoiseStatisticsAndQuantisation) {
  DepthModelConfig c;  // noise 20 Pa, LSB 10 Pa
  c.pressure_per_temperature = 0;
  DepthModel m(c, 42);
  const int n = 20000;
  Stats err;
  for (int k = 0; k < n; ++k) {
    DepthMeasurement s;
    ASSERT_TRUE(m.sample(pose(3.0), s));
    ASSERT_EQ(std::fmod(s.pressure_pa, 10.0), 0.0) << s.pressure_pa;
    err.add(s.pressure_pa - s.true_pressure_pa);
  }
  // Noise then rounding: variance sigma^2 + q^2 / 12 (rounding error uniform, sigma >> q/2).
  const double sigma = std::sqrt(20.0 * 20.0 + 10.0 * 10.0 / 12.0);
  EXPECT_LT(std::fabs(err.mean()), 5.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(err.stddev(), sigma, 5.0 * sigma / std::sqrt(2.0 * n));
}

TEST(DepthModel, SlotsFollowTheDriverStateMachine) {
  DepthModelConfig c;  // 50 Hz, one temperature slot before every 10 pressure slots
  c.latency_s = 0.0187;
  DepthModel m(c, 1);
  int pressure = 0;
  for (int k = 0; k < 50; ++k) {
    EXPECT_NEAR(m.next_time_s(), k * 0.02, 1e-12);
    EXPECT_EQ(m.next_is_pressure(), k % 11 != 0) << k;
    DepthMeasurement s;
    if (m.sample(pose(1.0), s)) {
      ++pressure;
      EXPECT_NEAR(s.t_s, k * 0.02, 1e-12);
      EXPECT_NEAR(s.t_avail_s, k * 0.02 + 0.0187, 1e-12);
    }
  }
  EXPECT_EQ(pressure, 45);  // slots 0, 11, 22, 33, 44 read temperature
  c.pressure_per_temperature = 0;
  c.rate_hz = 100.0;
  DepthModel every(c, 1);
  pressure = 0;
  for (int k = 0; k < 100; ++k) {
    DepthMeasurement s;
    pressure += every.sample(pose(1.0), s) ? 1 : 0;
  }
  EXPECT_EQ(pressure, 100);
}

TEST(DepthModel, DeterministicFromTheSeed) {
  DepthModelConfig c;
  DepthModel a(c, 7), b(c, 7), other(c, 8);
  int differ = 0;
  for (int k = 0; k < 200; ++k) {
    DepthMeasurement sa, sb, so;
    const bool pa = a.sample(pose(4.0), sa);
    ASSERT_EQ(pa, b.sample(pose(4.0), sb));
    (void)other.sample(pose(4.0), so);
    if (!pa) continue;
    ASSERT_EQ(sa.pressure_pa, sb.pressure_pa);
    differ += sa.pressure_pa != so.pressure_pa ? 1 : 0;
  }
  EXPECT_GT(differ, 100);
}

// ----------------------------------------------------------------------------- DVL

TEST(DvlModel, LeverArmAndMountingHandComputed) {
  DvlModelConfig c;
  c.lever_arm_m = Vec3(0.3, 0.2, 0.1);
  c.mounting_rpy_rad = Vec3(0.0, 0.0, 90.0 * kDeg);  // DVL x along body y
  DvlModel m(c, 1);
  // omega x r = (0, 0, 0.5) x (0.3, 0.2, 0.1) = (-0.1, 0.15, 0); v_head = (0.9, 0.15, 0) in body
  // axes; in DVL axes (x = body y, y = -body x): (0.15, -0.9, 0).
  const Vec3 v = m.head_velocity(vel(1.0, 0.0, 0.0, 0.0, 0.0, 0.5));
  EXPECT_NEAR(v(0), 0.15, 1e-12);
  EXPECT_NEAR(v(1), -0.9, 1e-12);
  EXPECT_NEAR(v(2), 0.0, 1e-12);

  DvlModelConfig c2;
  c2.lever_arm_m = Vec3(0.0, 0.0, 0.3);
  c2.mounting_rpy_rad = Vec3(0.0, 0.0, 180.0 * kDeg);  // mounted back to front
  DvlModel m2(c2, 1);
  // omega x r = (0.2, -0.1, 0) x (0, 0, 0.3) = (-0.03, -0.06, 0); + (0.5, 0.1, 0.05) =
  // (0.47, 0.04, 0.05) body; DVL axes (x = -body x, y = -body y): (-0.47, -0.04, 0.05).
  const Vec3 v2 = m2.head_velocity(vel(0.5, 0.1, 0.05, 0.2, -0.1, 0.0));
  EXPECT_NEAR(v2(0), -0.47, 1e-12);
  EXPECT_NEAR(v2(1), -0.04, 1e-12);
  EXPECT_NEAR(v2(2), 0.05, 1e-12);

  DvlModelConfig c3;
  c3.mounting_rpy_rad = Vec3(0.0, 90.0 * kDeg, 0.0);  // pitched up 90: DVL x = body -z, z = body x
  DvlModel m3(c3, 1);
  const Vec3 v3 = m3.head_velocity(vel(0.2, 0.0, 0.7, 0.0, 0.0, 0.0));
  EXPECT_NEAR(v3(0), -0.7, 1e-12);
  EXPECT_NEAR(v3(1), 0.0, 1e-12);
  EXPECT_NEAR(v3(2), 0.2, 1e-12);
}

TEST(DvlModel, AltitudeOverAFlatSeabed) {
  DvlModelConfig c;
  c.seabed_depth_m = 10.0;
  c.lever_arm_m = Vec3(0.0, 0.0, 0.1);
  DvlModel m(c, 1);
  EXPECT_NEAR(m.altitude(pose(2.0)), 7.9, 1e-12);
  // Pitched 30 deg: head at 2 + 0.1 cos 30, range along z = h / cos 30.
  const double h = 8.0 - 0.1 * std::cos(30.0 * kDeg);
  EXPECT_NEAR(m.altitude(pose(2.0, 0.0, 30.0)), h / std::cos(30.0 * kDeg), 1e-12);
  EXPECT_DOUBLE_EQ(m.altitude(pose(10.5)), -1.0);  // below the seabed
  DvlModelConfig up = c;
  up.mounting_rpy_rad = Vec3(180.0 * kDeg, 0.0, 0.0);  // facing up
  EXPECT_DOUBLE_EQ(DvlModel(up, 1).altitude(pose(2.0)), -1.0);
  const DvlMeasurement r = DvlModel(up, 1).ping(0.0, pose(2.0), vel(0, 0, 0, 0, 0, 0));
  EXPECT_FALSE(r.valid);
}

TEST(DvlModel, BottomLockSwitchesAt5cmAnd50m) {
  DvlModelConfig c;
  c.seabed_depth_m = 10.0;
  c.noise_m_s = 0.0;
  DvlModel m(c, 1);
  const Vec6 nu = vel(0.3, 0.0, 0.0, 0.0, 0.0, 0.0);
  DvlMeasurement r = m.ping(0.0, pose(9.95 - 1e-6), nu);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.altitude_m, 0.05 + 1e-6, 1e-9);
  EXPECT_NEAR(r.v_m_s(0), 0.3, 1e-12);
  r = m.ping(0.1, pose(9.95 + 1e-6), nu);
  EXPECT_FALSE(r.valid);
  EXPECT_DOUBLE_EQ(r.altitude_m, -1.0);
  EXPECT_DOUBLE_EQ(r.v_m_s(0), 0.0);
  EXPECT_DOUBLE_EQ(r.fom_m_s, 0.0);
  EXPECT_NEAR(r.true_altitude_m, 0.05 - 1e-6, 1e-9);
  for (const auto& b : r.beams) {
    EXPECT_FALSE(b.valid);
    EXPECT_DOUBLE_EQ(b.distance_m, -1.0);
  }
  c.seabed_depth_m = 60.0;
  DvlModel far(c, 1);
  EXPECT_TRUE(far.ping(0.0, pose(10.0 + 1e-6), nu).valid);
  EXPECT_FALSE(far.ping(1.0, pose(10.0 - 1e-6), nu).valid);
  // Tilt lengthens the range along z: 45 m vertical is 51.96 m at 30 deg pitch.
  c.seabed_depth_m = 55.0;
  DvlModel tilt(c, 1);
  EXPECT_TRUE(tilt.ping(0.0, pose(10.0), nu).valid);
  EXPECT_FALSE(tilt.ping(1.0, pose(10.0, 0.0, 30.0), nu).valid);
  // A forced loss (the dvl_lost_lock fault).
  EXPECT_FALSE(tilt.ping(2.0, pose(10.0), nu, true).valid);
}

TEST(DvlModel, RangeModeRateLaw) {
  // https://docs.waterlinked.com/dvl/range-mode/ with the interpolation of the header.
  EXPECT_EQ(DvlModel::select_range_mode(0.4, -1), 0);
  EXPECT_DOUBLE_EQ(DvlModel::range_mode_rate_hz(0, 0.4), 15.0);
  EXPECT_EQ(DvlModel::select_range_mode(2.0, -1), 1);
  EXPECT_DOUBLE_EQ(DvlModel::range_mode_rate_hz(1, 2.0), 10.0);
  EXPECT_EQ(DvlModel::select_range_mode(5.0, -1), 2);
  EXPECT_NEAR(DvlModel::range_mode_rate_hz(2, 5.0), 6.0 - 3.5 / 12.5, 1e-12);  // 5.72 Hz
  EXPECT_EQ(DvlModel::select_range_mode(20.0, -1), 3);
  EXPECT_NEAR(DvlModel::range_mode_rate_hz(3, 20.0), 8.0 - 12.3 / 28.3, 1e-12);
  EXPECT_EQ(DvlModel::select_range_mode(40.0, -1), 4);
  EXPECT_NEAR(DvlModel::range_mode_rate_hz(4, 40.0), 4.0 - 2.0 * 25.0 / 35.0, 1e-12);
  EXPECT_DOUBLE_EQ(DvlModel::range_mode_rate_hz(4, 50.0), 2.0);
  EXPECT_EQ(DvlModel::select_range_mode(0.05, -1), 0);
  EXPECT_EQ(DvlModel::select_range_mode(0.049, -1), -1);
  EXPECT_EQ(DvlModel::select_range_mode(50.1, 4), -1);
  // Hysteresis over the overlaps.
  EXPECT_EQ(DvlModel::select_range_mode(2.9, 1), 1);
  EXPECT_EQ(DvlModel::select_range_mode(3.1, 1), 2);
  EXPECT_EQ(DvlModel::select_range_mode(1.6, 2), 2);
  EXPECT_EQ(DvlModel::select_range_mode(1.4, 2), 1);
  EXPECT_EQ(DvlModel::select_range_mode(0.5, 1), 1);
  EXPECT_EQ(DvlModel::select_range_mode(0.25, 1), 0);
  EXPECT_EQ(DvlModel::select_range_mode(14.5, 2), 3);
  EXPECT_EQ(DvlModel::select_range_mode(36.5, 3), 4);

  // Through ping(): the next report follows 1 / rate; without lock the search rate.
  DvlModelConfig c;
  c.seabed_depth_m = 7.0;  // vehicle at 2 m: altitude 5 m
  DvlModel m(c, 1);
  const Vec6 nu = vel(0, 0, 0, 0, 0, 0);
  DvlMeasurement r = m.ping(0.0, pose(2.0), nu);
  EXPECT_EQ(r.range_mode, 2);
  EXPECT_NEAR(m.next_time_s(), 1.0 / 5.72, 1e-12);
  r = m.ping(m.next_time_s(), pose(2.0), nu);
  EXPECT_NEAR(r.time_ms, 1000.0 / 5.72, 1e-9);
  r = m.ping(1.0, pose(8.0), nu);  // below the seabed: searching
  EXPECT_EQ(r.range_mode, -1);
  EXPECT_NEAR(m.next_time_s(), 1.5, 1e-12);  // 2 Hz
  c.rate_hz = 8.0;
  DvlModel fixed(c, 1);
  (void)fixed.ping(0.0, pose(2.0), nu);
  EXPECT_NEAR(fixed.next_time_s(), 0.125, 1e-12);
}

TEST(DvlModel, NoiseStatisticsCovarianceAndFom) {
  DvlModelConfig c;  // 1 mm/s horizontal
  c.seabed_depth_m = 10.0;
  c.lever_arm_m = Vec3(0.2, -0.1, 0.15);
  c.mounting_rpy_rad = Vec3(0.0, 0.0, 30.0 * kDeg);
  DvlModel m(c, 99);
  const double sx = 1e-3;
  const double sz = sx * (1.0 - 1.0 / std::sqrt(2.0));  // tan(22.5 deg) / sqrt 2 = 1 - 1/sqrt 2
  // Reported covariance: diag(sx^2, sx^2, sz^2), fom = sqrt(largest eigenvalue) = sx.
  const auto& cov = m.covariance();
  EXPECT_NEAR(cov[0], sx * sx, 1e-18);
  EXPECT_NEAR(cov[4], sx * sx, 1e-18);
  EXPECT_NEAR(cov[8], sz * sz, 1e-18);
  for (const int i : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(cov[static_cast<std::size_t>(i)], 0.0) << i;
  EXPECT_NEAR(m.fom(), sx, 1e-15);

  const Vec6 nu = vel(0.4, -0.2, 0.05, 0.02, -0.01, 0.1);
  const int n = 20000;
  Stats ex, ey, ez, exy;
  for (int k = 0; k < n; ++k) {
    const DvlMeasurement r = m.ping(0.1 * k, pose(3.0, 2.0, -3.0, 40.0), nu);
    ASSERT_TRUE(r.valid);
    ASSERT_EQ(r.fom_m_s, m.fom());
    const Vec3 e = r.v_m_s - r.true_v_m_s;
    ex.add(e(0));
    ey.add(e(1));
    ez.add(e(2));
    exy.add(e(0) * e(1) / (sx * sx));
    // The reported velocity is the least-squares solution of the reported beams.
    if (k < 20) {
      const auto& d = m.beam_directions();
      Eigen::Vector4d b;
      for (std::size_t i = 0; i < 4; ++i) b(static_cast<int>(i)) = r.beams[i].velocity_m_s;
      const Eigen::Vector4d resid = b - d.transpose() * r.v_m_s;
      EXPECT_NEAR((d * resid).norm(), 0.0, 1e-15);  // normal equations hold
    }
  }
  const double rn = std::sqrt(static_cast<double>(n));
  EXPECT_LT(std::fabs(ex.mean()), 5.0 * sx / rn);
  EXPECT_LT(std::fabs(ey.mean()), 5.0 * sx / rn);
  EXPECT_LT(std::fabs(ez.mean()), 5.0 * sz / rn);
  EXPECT_NEAR(ex.stddev(), sx, 5.0 * sx / std::sqrt(2.0 * n));
  EXPECT_NEAR(ey.stddev(), sx, 5.0 * sx / std::sqrt(2.0 * n));
  EXPECT_NEAR(ez.stddev(), sz, 5.0 * sz / std::sqrt(2.0 * n));
  EXPECT_LT(std::fabs(exy.mean()), 5.0 / rn);  // uncorrelated, as the diagonal covariance says
}

TEST(DvlModel, ScaleErrorAndNoNoiseExact) {
  DvlModelConfig c;
  c.noise_m_s = 0.0;
  c.scale_error = 0.0101;  // the Standard edition's long-term accuracy
  DvlModel m(c, 1);
  const DvlMeasurement r = m.ping(0.0, pose(2.0), vel(0.5, -0.3, 0.1, 0, 0, 0));
  EXPECT_NEAR(r.v_m_s(0), 0.5 * 1.0101, 1e-15);
  EXPECT_NEAR(r.v_m_s(1), -0.3 * 1.0101, 1e-15);
  EXPECT_NEAR(r.v_m_s(2), 0.1 * 1.0101, 1e-15);
  // Beam 0 at azimuth 45 deg, 22.5 deg off z: d0 = (s c45, s s45, c).
  const double s = std::sin(22.5 * kDeg), co = std::cos(22.5 * kDeg), h = std::sqrt(0.5);
  EXPECT_NEAR(r.beams[0].velocity_m_s, 1.0101 * (0.5 * s * h - 0.3 * s * h + 0.1 * co), 1e-15);
  EXPECT_NEAR(r.beams[0].distance_m, 8.0 / co, 1e-12);  // level at 2 m over the 10 m seabed
  EXPECT_NEAR(r.altitude_m, 8.0, 1e-12);
}

TEST(DvlModel, DeadReckoningInTheResetFrame) {
  DvlModelConfig c;
  c.noise_m_s = 0.0;
  c.rate_hz = 10.0;
  DvlModel m(c, 1);
  const Vec6 east = pose(2.0, 0.0, 0.0, 90.0), south = pose(2.0, 0.0, 0.0, 180.0);
  const Vec6 nu = vel(0.5, 0.0, 0.0, 0.0, 0.0, 0.0);
  DvlMeasurement r;
  for (int k = 0; k <= 100; ++k) r = m.ping(0.1 * k, east, nu);
  EXPECT_NEAR(r.dr_position_m(0), 5.0, 1e-9);  // x: the heading at reset (east)
  EXPECT_NEAR(r.dr_position_m(1), 0.0, 1e-12);
  EXPECT_NEAR(r.dr_position_m(2), 0.0, 1e-12);
  EXPECT_NEAR(m.position(10.0, east).rpy_deg(2), 0.0, 1e-9);
  for (int k = 101; k <= 110; ++k) r = m.ping(0.1 * k, south, nu);
  EXPECT_NEAR(r.dr_position_m(0), 5.0, 1e-9);
  EXPECT_NEAR(r.dr_position_m(1), 0.5, 1e-9);  // south is +y of a frame whose x is east
  const auto p = m.position(11.0, south);
  EXPECT_NEAR(p.rpy_deg(2), 90.0, 1e-9);
  EXPECT_NEAR(p.position_m(1), 0.5, 1e-9);
  // A lost lock holds the position.
  r = m.ping(11.1, south, nu, true);
  EXPECT_NEAR(r.dr_position_m(1), 0.5, 1e-9);
}

TEST(DvlModel, DeterministicFromTheSeed) {
  DvlModelConfig c;
  DvlModel a(c, 5), b(c, 5), other(c, 6);
  const Vec6 nu = vel(0.2, 0.1, 0.0, 0.0, 0.0, 0.0);
  for (int k = 0; k < 50; ++k) {
    const auto ra = a.ping(0.2 * k, pose(2.0), nu), rb = b.ping(0.2 * k, pose(2.0), nu);
    const auto ro = other.ping(0.2 * k, pose(2.0), nu);
    ASSERT_EQ(ra.v_m_s, rb.v_m_s);
    ASSERT_NE(ra.v_m_s(0), ro.v_m_s(0));
  }
}

TEST(NavSensorSuite, InterpolatesAndKeepsStreamsIndependent) {
  NavSensorSpec spec;
  spec.seed = 3;
  spec.depth_enabled = true;
  spec.depth.rate_hz = 100.0;
  spec.depth.pressure_per_temperature = 0;
  NavSensorSuite depth_only(spec);
  spec.dvl_enabled = true;
  NavSensorSuite both(spec);
  const Vec6 a = pose(1.0), b = pose(1.2);
  const Vec6 nu = vel(0.1, 0, 0, 0, 0, 0);
  for (auto* s : {&depth_only, &both}) {
    s->advance(0.0, a, nu, 0.02, b, nu);
    s->advance(0.02, b, nu, 0.04, b, nu);
  }
  ASSERT_EQ(depth_only.depth().size(), 4U);  // t = 0, 0.01, 0.02, 0.03
  EXPECT_DOUBLE_EQ(depth_only.depth()[0].true_depth_m, 1.0);
  EXPECT_NEAR(depth_only.depth()[1].true_depth_m, 1.1, 1e-12);  // half way
  EXPECT_DOUBLE_EQ(depth_only.depth()[2].true_depth_m, 1.2);
  ASSERT_EQ(both.depth().size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(both.depth()[i].pressure_pa, depth_only.depth()[i].pressure_pa);
  EXPECT_EQ(depth_only.dvl().size(), 0U);
  ASSERT_EQ(both.dvl().size(), 1U);  // the first ping at 0; the next 1/6.x s later
  EXPECT_DOUBLE_EQ(both.dvl()[0].t_s, 0.0);
}

// ----------------------------------------------------------------------------- scenario

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/rov_nav_XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string read(const std::string& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// lawnmower.toml with an absolute vehicle path and 2 s, plus `extra`.
std::string short_lawnmower(const std::string& extra) {
  std::string s = read(std::string(ROV_SOURCE_DIR) + "/sim_host/scenarios/lawnmower.toml");
  const std::string v = "vehicle = \"../vehicles/";
  s.replace(s.find(v), v.size(), "vehicle = \"" + std::string(ROV_SOURCE_DIR) + "/sim_host/vehicles/");
  const std::string d = "duration_s = 200.0";
  s.replace(s.find(d), d.size(), "duration_s = 2.0");
  return s + "\n" + extra;
}

const char* kSensors =
    "[sensors]\nseed = 11\n[sensors.depth]\noffset_m = [0.1, 0.0, -0.05]\n"
    "[sensors.dvl]\nseabed_depth_m = 6.0\nlever_arm_m = [0.1, 0.0, 0.2]\nmounting_rpy_deg = [0.0, 0.0, 45.0]\n";

TEST(ScenarioSensors, LoggedWithoutChangingTheRun) {
  TempDir dir;
  rov::sim::ScenarioSpec plain, with;
  std::string err;
  ASSERT_TRUE(rov::sim::load_scenario(dir.write("plain.toml", short_lawnmower("")), plain, err)) << err;
  ASSERT_TRUE(rov::sim::load_scenario(dir.write("nav.toml", short_lawnmower(kSensors)), with, err)) << err;
  EXPECT_FALSE(plain.sensors.any());
  EXPECT_TRUE(with.sensors.depth_enabled);
  EXPECT_TRUE(with.sensors.dvl_enabled);
  EXPECT_EQ(with.sensors.seed, 11U);
  EXPECT_NEAR(with.sensors.dvl.mounting_rpy_rad(2), 45.0 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(with.sensors.depth.offset_m(2), -0.05);
  const auto a = rov::sim::run_scenario(plain, {});
  const auto b = rov::sim::run_scenario(with, {});
  ASSERT_TRUE(a.summary.completed);
  ASSERT_TRUE(b.summary.completed);
  ASSERT_EQ(a.rows, b.rows);  // bit for bit: the sensors only watch
  EXPECT_FALSE(a.depth_logged);
  EXPECT_TRUE(a.depth.empty());
  // 100 slots of 20 ms in [0, 2), one in 11 a temperature slot (0, 11, ..., 99): 90 samples.
  ASSERT_EQ(b.depth.size(), 90U);
  // A sample at t_k is the state of row k (the state at t_k), through the offset.
  for (const auto& s : b.depth) {
    const auto k = static_cast<std::size_t>(std::llround(s.t_s / 0.02));
    ASSERT_LT(k, b.rows.size());
    const auto& row = b.rows[k];
    Vec6 eta;
    for (int i = 0; i < 6; ++i) eta(i) = row[static_cast<std::size_t>(1 + i)];
    EXPECT_NEAR(s.true_depth_m, DepthModel::sensor_depth_m(eta, Vec3(0.1, 0.0, -0.05)), 1e-9) << s.t_s;
  }
  // DVL over a 6 m seabed from 1 m: altitude ~4.8 m, range mode 2 (~5.9 Hz): 12 reports in 2 s.
  ASSERT_GE(b.dvl.size(), 11U);
  ASSERT_LE(b.dvl.size(), 13U);
  for (const auto& r : b.dvl) {
    EXPECT_TRUE(r.valid);
    EXPECT_EQ(r.range_mode, 2);
  }
  // The files: NAME.csv unchanged, NAME_depth.csv and NAME_dvl.csv next to it.
  ASSERT_EQ(rov::sim::write_scenario_csv(dir.path() + "/a.csv", a), "");
  ASSERT_EQ(rov::sim::write_scenario_csv(dir.path() + "/b.csv", b), "");
  EXPECT_EQ(read(dir.path() + "/a.csv"), read(dir.path() + "/b.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/a_depth.csv"));
  const std::string depth_csv = read(dir.path() + "/b_depth.csv");
  EXPECT_EQ(depth_csv.rfind("t_s,t_avail_s,pressure_pa,depth_m,temperature_c,true_pressure_pa,true_depth_m\n0.02,", 0),
            0U);
  EXPECT_EQ(std::count(depth_csv.begin(), depth_csv.end(), '\n'), 91);
  const std::string dvl_csv = read(dir.path() + "/b_dvl.csv");
  EXPECT_EQ(dvl_csv.rfind("t_s,t_tx_s,time_ms,valid,range_mode,vx,vy,vz,fom,cov_xx,", 0), 0U);
  EXPECT_EQ(std::count(dvl_csv.begin(), dvl_csv.end(), '\n'), static_cast<long>(b.dvl.size()) + 1);
}

TEST(ScenarioSensors, BadKeysAreRefusedWithFileAndLine) {
  TempDir dir;
  rov::sim::ScenarioSpec s;
  std::string err;
  auto load = [&](const std::string& extra) {
    err.clear();
    const std::string p = dir.write("bad.toml", short_lawnmower(extra));
    EXPECT_FALSE(rov::sim::load_scenario(p, s, err)) << extra;
    return err.substr(err.find(".toml:") + 6);  // LINE: KEY: ...
  };
  const std::string base = short_lawnmower("");
  const auto base_lines = static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  auto at = [&](int line_after_base) { return std::to_string(base_lines + line_after_base) + ": "; };
  EXPECT_EQ(load("[sensors.dvl]\nnoise = 0.01\n").rfind(at(2) + "sensors.dvl.noise: unknown key", 0), 0U) << err;
  EXPECT_EQ(load("[sensors]\nsead = 3\n").rfind(at(2) + "sensors.sead: unknown key", 0), 0U) << err;
  EXPECT_EQ(load("[sensors.depth]\nrate_hz = 0.0\n").rfind(at(2) + "sensors.depth.rate_hz", 0), 0U) << err;
  EXPECT_EQ(load("[sensors.dvl]\nrate_hz = 0.05\n").rfind(at(2) + "sensors.dvl.rate_hz: must be 0", 0), 0U) << err;
  EXPECT_EQ(load("[sensors.dvl]\nlever_arm_m = [0.0, 0.1]\n").rfind(at(2) + "sensors.dvl.lever_arm_m", 0), 0U) << err;
  EXPECT_EQ(load("[sensors.depth]\nenabled = 1\n").rfind(at(2) + "sensors.depth.enabled", 0), 0U) << err;
  // enabled = false: parsed, not run.
  ASSERT_TRUE(
      rov::sim::load_scenario(dir.write("off.toml", short_lawnmower("[sensors.dvl]\nenabled = false\n")), s, err))
      << err;
  EXPECT_FALSE(s.sensors.any());
}

}  // namespace
