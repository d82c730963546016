// Simulated navigation sensors on the plant's true state: a Blue Robotics Bar30 depth sensor
// (MS5837-30BA) and a Water Linked DVL A50 bottom-tracking velocity log. Deterministic from a
// seed: std::mt19937_64 (fully specified by the C++ standard) with our own Box-Muller
// transform, one independent stream per sensor, so enabling one sensor never changes the other's
// noise. Facts cite hal/ms5837/DATASHEET.md (Bar30), hal/dvl/PROTOCOL.md (A50; quoted headings
// below are its sections) and their source keys; every number that no source gives is marked
// "assumption" and is configurable.
//
// Frames: NED earth frame, body x forward / y starboard / z down (as the plant), zyx Euler
// angles eta = (x, y, z, phi, theta, psi), body velocities nu = (u, v, w, p, q, r). The plant's
// origin is the vehicle's reference point (the CG in this vehicle model); offsets are from it in
// body axes. z is depth below the surface (the scenarios start at 1-2 m).
//
// Depth sensor (hal/ms5837/DATASHEET.md):
//   z_s = z + (R_nb r_s)_z                          sensor depth, r_s its mounting offset
//   p   = p_surface + rho g max(z_s, 0)             hydrostatic absolute pressure [Pa]
//   p_reported = q * round((p + n) / q)             n ~ N(0, noise_pa^2), q = 10 Pa (0.1 mbar LSB
//                                                   the driver reports, [MSPY]/[BARO])
//   depth_m = (p_reported - p_surface) / (rho g)    as a driver configured with the same rho,
//                                                   p_surface does ([MSPY]: depth = (P - P0)/(rho g))
// Sampling follows hal/ms5837's state machine: one conversion per slot at rate_hz (its 50 Hz
// service), one temperature (D2) slot before every pressure_per_temperature pressure (D1) slots
// (10 as hal/ms5837), no pressure sample in a D2 slot. A sample is the state at its slot time;
// it becomes available latency_s later (stamp t_avail_s).
//
// DVL A50 (hal/dvl/PROTOCOL.md): 4 beams in a Janus array, beam angle 22.5 deg from the z axis
// (the A50 spec sheet as a third party copied it, github.com/nschang/mr-dvl/wiki, read at the stored address
// https://github.pcpt.cc/nschang/mr-dvl/wiki: "Transducer beam angle: 22.5 degrees"; the same
// page gives "Velocity resolution: 0.1 mm/s", "Long term accuracy: +-1.01 % (Standard version) or
// +-0.1 % (Performance version)", "Max velocity: 3.75 m/s", "Min altitude: 5 cm", "Max altitude:
// 50 meters"; Water Linked's datasheet itself is a download link only, hal/dvl/PROTOCOL.md,
// "Not confirmed").
//   v_head   = v_body + omega x r_lever             velocity of the DVL origin, body axes
//   v_dvl    = R_bd^T v_head                        DVL axes; R_bd = Rz(yaw) Ry(pitch) Rx(roll) of
//                                                   mounting_rpy (DVL axes -> body axes). The DVL's
//                                                   own mounting_rotation_offset is taken as 0, so
//                                                   it reports in its body axes ([axes.md])
//   beam i   = d_i . v_dvl (1 + scale_error) + n_i  n_i ~ N(0, sigma_b^2), d_i the beam direction
//   reported = least squares over the 4 beams       v = (D^T D)^-1 D^T m
//   covariance = sigma_b^2 (D^T D)^-1               exactly the covariance of the reported v; with
//                                                   the symmetric Janus layout it is diagonal:
//                                                   sigma_x = sigma_y = sigma_b / (sqrt2 sin a),
//                                                   sigma_z = sigma_b / (2 cos a) = 0.293 sigma_x
//   fom = sqrt(largest eigenvalue of covariance)    computed from the [WLJ] example report
//                                                   (waterlinked/docs@2187312b, dvl-json-protocol.md):
//                                                   sqrt(lambda_max) = 1.6016385e-4 against its
//                                                   fom 1.6016385e-4 (the trace would give 2.02e-4)
// noise_m_s sets sigma_x (the horizontal 1-sigma per axis); sigma_b follows from it. Default
// 1 mm/s: assumption. No single-ping noise figure was found; the [WLJ] example report
// (stationary, 0.49 m altitude) has sigma_x 0.16 mm/s, sigma_y 0.12, sigma_z 0.04 mm/s (its
// z/x ratio, 0.26-0.33, fits the beam geometry's 0.293); 1 mm/s is about six times that, for a
// moving vehicle over a real seabed, and the size of "+-0.1 cm/s long term accuracy" on
// https://waterlinked.github.io/docs/dvl/dvl-a50/. The output is not quantised: the JSON
// reports carry full floats ([WLJ-ex] example: vx = -3.713480691658333e-05), so the 0.1 mm/s
// resolution is not a rounding step of the output.
// Bottom lock: a flat seabed at seabed_depth_m (NED z). h = seabed - z_dvl; beam ranges
// h / (R_nd d_i)_z, altitude h / (R_nd e_z)_z (the range along the DVL's z axis, [WLJ]
// "distance to the reflecting surface along the Z axis"). Lock iff h > 0, every beam points
// down to the seabed, and 0.05 m <= altitude <= 50 m ("Device", [overview.md]). No lock (or a forced
// loss): velocity_valid false, vx = vy = vz = fom = covariance = 0, altitude -1, beams invalid
// with distance -1 (assumption: [WLS] reports distance -1 for a beam without decode).
// Report rate ("Velocity-and-transducer report": 2-15 Hz depending on altitude): the A50 range
// modes of https://docs.waterlinked.com/dvl/range-mode/ ("auto" range mode):
//   mode  altitude [m]   rate [Hz]
//   0     0.05 - 0.6     15
//   1     0.3  - 3.0     10
//   2     1.5  - 14      5 - 6
//   3     7.7  - 36      7 - 8
//   4     15   - 50      2 - 4      ("max" = the A50's 50 m)
// Law used: the mode stays while the altitude is inside its band (hysteresis over the
// overlaps), otherwise the lowest mode whose band holds the altitude; within a band given as a
// range the rate falls linearly from the higher figure at the band's lower altitude to the
// lower figure at its upper altitude (assumption: the page gives only the range). The next
// report follows 1 / rate after a ping. Without lock: search_rate_hz (default 2 Hz, the low end
// of the documented 2-15 Hz; assumption). rate_hz > 0 replaces the law with a fixed rate.
// Beam layout (assumption: [axes.md]'s numbering is a picture only): beam i at azimuth
// 45 + 90 i deg from +x toward +y (id 0 forward-starboard, 1 aft-starboard, 2 aft-port, 3
// forward-port), tilted beam_angle from +z. Beam "velocity" is the along-beam component of the
// DVL's velocity (assumption on the sign). rssi = -30 dBm at 0.55 m falling 20 log10(range) and
// nsd = -90 dBm (illustrative, near the [WLJ-ex] example's -27..-31 dBm and -88..-97 dBm).
// Dead reckoning (position_local, "Dead-reckoning report"): the DVL integrates its reported velocity, rotated by the
// true attitude (the A50's AHRS taken as perfect), over the time since the previous report, in a
// level frame whose x is the DVL's heading at the first ping (reset), z down; std grows by
// fom * dt per valid report (assumption); roll/pitch/yaw are the DVL's attitude, yaw relative to
// the reset heading.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace rov::sim::nav {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Constants: hal/ms5837/DATASHEET.md ("Pressure to depth", "Resolution and range") and
// hal/dvl/PROTOCOL.md ("Device").
inline constexpr double kStandardGravity_m_s2 = 9.80665;  ///< [MSPY]
inline constexpr double kStandardAtmosphere_pa =
    101325.0;  ///< ISA sea-level pressure ([MSPY] uses 101300 as its surface reference)
inline constexpr double kFreshWaterDensity_kg_m3 = 997.0;  ///< [MSPY] DENSITY_FRESHWATER (hal/ms5837's default)
inline constexpr double kSeaWaterDensity_kg_m3 = 1029.0;   ///< [MSPY] DENSITY_SALTWATER
inline constexpr double kMs5837Lsb_pa = 10.0;              ///< 0.1 mbar: P in 0.1 mbar units ([MSPY], [BARO])
inline constexpr double kA50MinAltitude_m = 0.05;          ///< [overview.md]
inline constexpr double kA50MaxAltitude_m = 50.0;          ///< [overview.md]
inline constexpr double kA50BeamAngle_deg = 22.5;          ///< A50 spec sheet (header comment)

/// Body-to-NED rotation R = Rz(psi) Ry(theta) Rx(phi) of zyx Euler angles [rad].
Mat3 rotation_zyx(double roll_rad, double pitch_rad, double yaw_rad);
/// zyx Euler angles (roll, pitch, yaw) [rad] of a rotation matrix.
Vec3 euler_zyx(const Mat3& r);

/// Standard normal numbers from std::mt19937_64 by Box-Muller (the same sequence on every
/// standard library: std::normal_distribution's algorithm is implementation-defined).
class NormalStream {
 public:
  /// stream: a small number naming the sensor; the engine is seeded with SplitMix64(seed, stream).
  NormalStream(std::uint64_t seed, std::uint64_t stream);
  double next();

 private:
  std::mt19937_64 eng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// ---------------------------------------------------------------------------------------------
// Depth sensor

struct DepthModelConfig {
  double rate_hz = 50.0;                   ///< conversion slots [Hz]: hal/ms5837 serviced from the 50 Hz loop
  int pressure_per_temperature = 10;       ///< D1 slots per D2 slot (hal/ms5837 default); 0: every slot is D1
  double noise_pa = 20.0;                  ///< 1 sigma [Pa]: assumption, DATASHEET.md's headline "0.2 mbar" resolution
                                           ///< taken as 1 sigma (RMS noise per OSR not found, DATASHEET.md
                                           ///< "Not confirmed"); OSR 1024 may be noisier
  double quantization_pa = kMs5837Lsb_pa;  ///< reported LSB [Pa]; 0: none
  double latency_s = 0.0;                  ///< sample instant -> available [s]. With hal/ms5837 at 50 Hz the D1 read at
                                           ///< slot k returns the conversion started at slot k-1 (2.56 ms at OSR 1024,
                                           ///< [MSPY]), ~18.7 ms before the read: set 0.0187 to model it
  Vec3 offset_m = Vec3::Zero();            ///< sensor position from the vehicle origin, body axes [m]
  double surface_pressure_pa = kStandardAtmosphere_pa;  ///< atmosphere at the surface [Pa]
  double density_kg_m3 = kFreshWaterDensity_kg_m3;      ///< rho [kg/m^3]
  double gravity_m_s2 = kStandardGravity_m_s2;
  double temperature_c = 15.0;  ///< water temperature [deg C] (assumption), reported to 0.01 deg C (TEMP, DATASHEET.md)
  double start_s = 0.0;         ///< time of the first slot [s]
};

/// One depth sample.
struct DepthMeasurement {
  double t_s = 0.0;               ///< instant the pressure represents [s]
  double t_avail_s = 0.0;         ///< t_s + latency: when a reader has it [s]
  double pressure_pa = 0.0;       ///< reported absolute pressure (noise, quantisation) [Pa]
  double depth_m = 0.0;           ///< (pressure - p_surface) / (rho g) [m]
  double temperature_c = 0.0;     ///< [deg C]
  double true_pressure_pa = 0.0;  ///< noiseless pressure at the sensor [Pa]
  double true_depth_m = 0.0;      ///< NED z of the sensor [m]
};

class DepthModel {
 public:
  DepthModel(const DepthModelConfig& config, std::uint64_t seed);

  /// NED z of the sensor [m] at pose eta.
  static double sensor_depth_m(const Vec6& eta, const Vec3& offset_m);
  /// Noiseless absolute pressure at depth z [Pa] (p_surface above the surface).
  [[nodiscard]] double pressure_at(double depth_m) const;
  /// Rounds to the configured LSB.
  [[nodiscard]] double quantize(double pressure_pa) const;

  /// Time of the next slot [s]; the slot is a pressure slot iff next_is_pressure().
  [[nodiscard]] double next_time_s() const;
  [[nodiscard]] bool next_is_pressure() const;
  /// Consumes the next slot with the state at next_time_s(): a pressure slot fills `out` and
  /// returns true; a temperature slot returns false.
  bool sample(const Vec6& eta, DepthMeasurement& out);

  [[nodiscard]] const DepthModelConfig& config() const { return cfg_; }

 private:
  DepthModelConfig cfg_;
  NormalStream noise_;
  std::int64_t slot_ = 0;
};

// ---------------------------------------------------------------------------------------------
// DVL A50

struct DvlModelConfig {
  double seabed_depth_m = 10.0;          ///< flat seabed, NED z [m] (assumption: a default for scenarios without one)
  double noise_m_s = 1.0e-3;             ///< horizontal 1 sigma per axis [m/s] (assumption, see the header)
  double rate_hz = 0.0;                  ///< > 0: fixed report rate [Hz]; 0: the range-mode law
  double search_rate_hz = 2.0;           ///< report rate without bottom lock [Hz] (assumption)
  Vec3 mounting_rpy_rad = Vec3::Zero();  ///< DVL axes relative to body axes, zyx Euler [rad]
  Vec3 lever_arm_m = Vec3::Zero();       ///< DVL origin from the vehicle origin, body axes [m]
  double latency_s = 0.0;                ///< time of validity -> time of transmission [s]; the [WLJ-ex] example
                                         ///< report shows 189 ms, TCP latency typ. 4 ms [WLJ] (hal/dvl/PROTOCOL.md)
  double scale_error = 0.0;              ///< velocity scale error (long-term accuracy +-1.01 % Standard,
                                         ///< +-0.1 % Performance, A50 spec sheet); 0: none
  double beam_angle_rad = kA50BeamAngle_deg * 3.14159265358979323846 / 180.0;
  double min_altitude_m = kA50MinAltitude_m;
  double max_altitude_m = kA50MaxAltitude_m;
  double start_s = 0.0;  ///< time of the first ping [s]
};

struct DvlBeam {
  double velocity_m_s = 0.0;  ///< along-beam velocity [m/s]
  double distance_m = -1.0;   ///< slant range to the seabed, -1 none [m]
  double rssi_dbm = -110.0;
  double nsd_dbm = -90.0;
  bool valid = false;
};

/// One velocity-and-transducer report (hal/dvl/PROTOCOL.md, [WLJ]).
struct DvlMeasurement {
  double t_s = 0.0;                   ///< time of validity (centre of the ping) [s]
  double t_tx_s = 0.0;                ///< time of transmission, t_s + latency [s]
  double time_ms = 0.0;               ///< since the previous report [ms] (0 for the first)
  Vec3 v_m_s = Vec3::Zero();          ///< reported velocity, DVL axes [m/s] (0 without lock)
  std::array<double, 9> cov_m2_s2{};  ///< row-major [(m/s)^2] (0 without lock)
  double fom_m_s = 0.0;               ///< [m/s]
  double altitude_m = -1.0;           ///< along the DVL's z [m]; -1 without lock
  std::array<DvlBeam, 4> beams{};
  bool valid = false;                 ///< velocity_valid: bottom lock
  int status = 0;                     ///< bit 0 high temperature (never set here)
  int range_mode = -1;                ///< range mode of the rate law, -1 searching / fixed rate
  Vec3 true_v_m_s = Vec3::Zero();     ///< noiseless velocity of the DVL origin, DVL axes [m/s]
  double true_altitude_m = -1.0;      ///< geometric altitude along the DVL's z, -1 none [m]
  Vec3 dr_position_m = Vec3::Zero();  ///< dead-reckoned position after this report [m]
  double dr_std_m = 0.0;
};

/// The DVL's dead-reckoning report (position_local, hal/dvl/PROTOCOL.md, [WLJ]).
struct DvlPositionReport {
  double t_s = 0.0;
  Vec3 position_m = Vec3::Zero();  ///< x, y, z (down) in the reset frame [m]
  double std_m = 0.0;
  Vec3 rpy_deg = Vec3::Zero();  ///< roll, pitch, yaw of the DVL [deg]; yaw from the reset heading
  int status = 0;               ///< 0 ok
};

class DvlModel {
 public:
  DvlModel(const DvlModelConfig& config, std::uint64_t seed);

  /// DVL axes -> body axes rotation of the mounting.
  [[nodiscard]] const Mat3& mounting() const { return r_bd_; }
  /// Beam unit vectors in DVL axes (columns).
  [[nodiscard]] const Eigen::Matrix<double, 3, 4>& beam_directions() const { return d_; }
  /// Noiseless velocity of the DVL origin in DVL axes [m/s].
  [[nodiscard]] Vec3 head_velocity(const Vec6& nu) const;
  /// Geometric altitude along the DVL's z over the seabed [m]; -1 when the DVL is below the
  /// seabed or its z axis does not point down.
  [[nodiscard]] double altitude(const Vec6& eta) const;
  /// Covariance of a locked report (row-major) and its fom.
  [[nodiscard]] const std::array<double, 9>& covariance() const { return cov_; }
  [[nodiscard]] double fom() const { return fom_; }

  /// Range mode for an altitude: `current` stays while the altitude is in its band; -1 when no
  /// band holds it (outside 0.05-50 m).
  static int select_range_mode(double altitude_m, int current);
  /// Report rate [Hz] of range mode `mode` at an altitude (the law in the header).
  static double range_mode_rate_hz(int mode, double altitude_m);

  /// Time of the next ping [s].
  [[nodiscard]] double next_time_s() const { return next_s_; }
  /// The ping at t_s (normally next_time_s()) with the state at t_s. lost_lock forces no lock
  /// (a fault). Schedules the next ping.
  DvlMeasurement ping(double t_s, const Vec6& eta, const Vec6& nu, bool lost_lock = false);
  /// The dead-reckoning report at t_s: the position integrated up to the last ping, the attitude
  /// at eta.
  [[nodiscard]] DvlPositionReport position(double t_s, const Vec6& eta) const;

  [[nodiscard]] const DvlModelConfig& config() const { return cfg_; }

 private:
  DvlModelConfig cfg_;
  NormalStream noise_;
  Mat3 r_bd_;
  Eigen::Matrix<double, 3, 4> d_;     ///< beam directions, DVL axes
  Eigen::Matrix<double, 3, 4> pinv_;  ///< (D^T D)^-1 D^T with D = d_^T
  double sigma_beam_ = 0.0;
  std::array<double, 9> cov_{};
  double fom_ = 0.0;
  double next_s_ = 0.0;
  double last_s_ = 0.0;
  bool any_ping_ = false;
  int mode_ = -1;
  double dr_yaw_ = 0.0;  ///< heading of the reset frame [rad]
  Vec3 dr_pos_ = Vec3::Zero();
  double dr_std_ = 0.0;
};

// ---------------------------------------------------------------------------------------------
// Both sensors over a run

struct NavSensorSpec {
  std::uint64_t seed = 1;
  bool depth_enabled = false;
  DepthModelConfig depth;
  bool dvl_enabled = false;
  DvlModelConfig dvl;
  [[nodiscard]] bool any() const { return depth_enabled || dvl_enabled; }
};

/// The enabled sensors sampled along a run: advance() is called for consecutive intervals of
/// the integration (rov_sim scenario: every RK4 substep) and takes every sample due in [t0, t1)
/// with the state interpolated linearly between the interval's ends (at 2 ms substeps the
/// interpolation error is far below the sensors' noise). Samples are kept in time order.
class NavSensorSuite {
 public:
  explicit NavSensorSuite(const NavSensorSpec& spec);
  void advance(double t0, const Vec6& eta0, const Vec6& nu0, double t1, const Vec6& eta1, const Vec6& nu1);
  [[nodiscard]] const std::vector<DepthMeasurement>& depth() const { return depth_out_; }
  [[nodiscard]] const std::vector<DvlMeasurement>& dvl() const { return dvl_out_; }
  [[nodiscard]] const NavSensorSpec& spec() const { return spec_; }

 private:
  NavSensorSpec spec_;
  DepthModel depth_;
  DvlModel dvl_;
  std::vector<DepthMeasurement> depth_out_;
  std::vector<DvlMeasurement> dvl_out_;
};

}  // namespace rov::sim::nav
