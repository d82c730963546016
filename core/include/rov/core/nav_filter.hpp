// Navigation estimate: a linear Kalman filter for the earth-frame (NED) position and
// velocity of the vehicle, fed by depth (pressure), DVL bottom-track velocity and
// optionally the MRU heave rate. Attitude and body rates come from the MRU and are inputs.
//
// State and model
//   x = (x, y, z, vx, vy, vz): NED position [m] and velocity [m/s] (x north, y east, z down,
//   origin where reset() put it). Constant-velocity model with white acceleration noise of
//   PSD q_i [m^2/s^3] per NED axis (q_xy for x and y, q_z for z), discretised exactly:
//     F(dt) = [[I, dt I], [0, I]],  Q(dt) = [[dt^3/3 Qc, dt^2/2 Qc], [dt^2/2 Qc, dt Qc]],  Qc = diag(q)
//   predict(dt) runs once per loop; P = F P F^T + Q is evaluated in block form (which keeps P
//   symmetric by construction).
//   No bias states: a depth-sensor offset (atmospheric pressure, density) or a DVL velocity
//   bias is unobservable from these sensors alone (nothing measures absolute horizontal
//   position, and depth is the only z reference); such a state would only carry its prior.
//
// Measurements (all linear; the update is in Joseph form, P = (I-KH) P (I-KH)^T + K R K^T,
// then symmetrised, so P stays symmetric PSD)
//   1. depth z: H = e_z, R = depth_std^2 (Bar30 resolution 0.2 mbar ~ 2 mm, 0.1 mbar LSB ~
//      1 mm of sea water, hal/ms5837/DATASHEET.md, "Resolution and range", [DS]; the default
//      0.01 m leaves room for waves and density error). Plausibility window [depth_min, depth_max].
//   2. DVL: the report is the velocity of the DVL head in body axes, v_dvl = v_b + omega x r
//      (r the lever arm from the vehicle origin to the DVL, body axes [m]). The filter forms
//        v_b = v_dvl - omega x r,   v_n = R(phi, theta, psi) v_b,   C_n = R C R^T + floor^2 I
//      with R = Rz(psi) Ry(theta) Rx(phi) (zyx, Fossen; as kinematics.hpp) and fuses v_n with
//      H = [0 I]. ArduSub/EKF3 fuses the DVL as a body-frame velocity observation
//      (NAVIGATION.md, "ArduSub and BlueOS", [VO]); with attitude an input, h(x) = R^T v_n is
//      linear and fusing (v_b, C) in body axes is the same update as fusing (R v_b, R C R^T) in
//      NED.
//      The omega and lever-arm noise is not propagated (covered by the floor). Reports with
//      valid == false, non-finite values, a covariance that is not PSD or a speed above
//      dvl_max_speed (A50: 3.75 m/s, [overview.md], hal/dvl/PROTOCOL.md "Device") are rejected as
//      bad input.
//   3. heave rate (optional): NED w from the MRU, H = e_vz, R = heave_rate_std^2.
//
// Time stamps and latency
//   The filter's time is the loop time passed to predict() (and reset()). A measurement is
//   applied at that time; its age a = now - stamp is handled under the CV model instead of
//   being ignored: x(t_m) = F(-a) x(now) - (noise), so the update uses H_a = H F(-a) and
//   R_a = R + H Q(a) H^T (depth: H_a = e_z - a e_vz, R_a = R + q_z a^3/3; velocity: H_a = H,
//   R_a = R + q a). The correlation between that noise and the current estimate is
//   neglected (conservative). Ages above max_age (default 0.5 s) or stamps more than
//   max_future ahead of now are rejected (stale). The A50's report is 189 ms after its time
//   of validity in Water Linked's example ([WLJ]) and TCP adds typ. 4 ms (max 13 ms), so
//   the DVL age is not negligible: rotate the DVL with the attitude at its stamp
//   (NavAttitudeHistory, nav_attitude_history.hpp).
//
// Gating
//   Normalised innovation squared NIS = nu^T S^-1 nu against a chi-square threshold (1 DOF
//   for depth and heave rate, 3 DOF for the DVL; default 99.9 %: 10.83 and 16.27; <= 0
//   disables). A rejected measurement is counted and not used. After reinit_after
//   consecutive rejections of one sensor the filter trusts the sensor again: depth resets
//   z (P_zz = R, cross terms 0), the DVL resets the velocity (P_vv = C_n, cross terms 0);
//   counted as reinitialised (0 = never).
//
// Validity flags (validity(); refreshed after every predict/update/reset)
//   z:  initialised from depth and the last accepted depth stamp is at most depth_timeout old.
//   x, y (shared): horizontal position std sqrt(lambda_max(P_xy)) <= xy_std_max. Nothing
//      measures horizontal position, so P_xy grows without bound (nav_drift.hpp section 1); on a
//      DVL dropout it grows like the CV-model P(t) (section 2) and the flag drops when the
//      bound is passed: the firmware then stops offering position control. Hysteresis: it
//      comes back only below xy_std_resume: after reset_horizontal_position(), or when the
//      DVL returns soon enough (the first report after a dropout lowers P_pp by
//      P_pv^2 / (P_vv + R), the CV model's correlation between the unknown velocity during
//      the dropout and the velocity now measured).
//   vx, vy (shared): sqrt(lambda_max(P_vxy)) <= v_std_max; vz: sqrt(P_vzvz) <= v_std_max.
//   Choose v_std_max above sqrt(sigma_v^2 + q/f_min), or the flag drops between reports.
//
// Guards: predict refuses dt <= 0, non-finite dt, dt > dt_max and a loop time going backwards
// (counted, no prediction; the time still follows the loop clock when it moves forward).
// Non-finite inputs are rejected. Variances are capped (var_cap_pos, var_cap_vel) by a
// diagonal congruence (rows/columns scaled), which keeps P PSD and finite; an update whose
// result is not finite is not applied. Before configure() every call is refused.
//
// Error growth of the dead-reckoned position, heading and scale-factor errors, with numbers
// for the A50: nav_drift.hpp.
//
// Fixed-size Eigen types only; no heap, no exceptions, no I/O.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>

#include "rov/core/nav_types.hpp"

namespace rov::core {

/// Why a navigation configuration was rejected. kOk means it was accepted.
enum class NavConfigError : std::uint8_t {
  kOk = 0,
  kNonFinite,    ///< some field is NaN or infinite
  kNegative,     ///< a noise density, initial std, floor, resume bound or age is negative
  kNotPositive,  ///< a measurement std, timeout, bound, dt_max or cap is <= 0
  kHysteresis,   ///< not p0_std_xy <= xy_std_resume <= xy_std_max
  kDepthWindow,  ///< depth_min >= depth_max
};

constexpr const char* to_string(NavConfigError e) {
  switch (e) {
    case NavConfigError::kOk:
      return "ok";
    case NavConfigError::kNonFinite:
      return "a value is not finite";
    case NavConfigError::kNegative:
      return "noise densities, stds and ages must be >= 0";
    case NavConfigError::kNotPositive:
      return "measurement stds, timeouts, bounds, dt_max and caps must be > 0";
    case NavConfigError::kHysteresis:
      return "need p0_std_xy <= xy_std_resume <= xy_std_max";
    case NavConfigError::kDepthWindow:
      return "depth_min must be < depth_max";
  }
  return "unknown";
}

/// Outcome of predict().
enum class NavPredictResult : std::uint8_t {
  kOk = 0,
  kDtNonPositive,  ///< dt <= 0: no prediction
  kDtNonFinite,    ///< dt NaN/inf: no prediction
  kDtTooLarge,     ///< dt > dt_max: no prediction
  kTimeBackwards,  ///< now_ns before the filter's time: no prediction, time kept
  kNotConfigured,
};

/// Outcome of one measurement update.
enum class NavUpdateResult : std::uint8_t {
  kAccepted = 0,       ///< fused
  kInitialised,        ///< first depth after reset: z set from it
  kReinitialised,      ///< reinit_after consecutive rejections: sub-state reset from it
  kRejectedGate,       ///< NIS above the gate: counted, not used
  kRejectedInput,      ///< invalid flag, non-finite, implausible or non-PSD covariance
  kRejectedStale,      ///< older than max_age or too far in the future
  kRejectedNumerical,  ///< innovation covariance not positive definite, or non-finite result
  kNotConfigured,
};

template <typename S>
class NavFilter {
 public:
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Vec6 = Eigen::Matrix<S, 6, 1>;
  using Mat6 = Eigen::Matrix<S, 6, 6>;
  using Attitude = NavAttitude<S>;
  using Depth = NavDepthMeasurement<S>;
  using Dvl = NavDvlMeasurement<S>;
  using HeaveRate = NavHeaveRateMeasurement<S>;

  static constexpr int kX = 0, kY = 1, kZ = 2, kVx = 3, kVy = 4, kVz = 5;

  struct Config {
    S q_xy_m2_s3 = S(0.02);  ///< white-acceleration PSD, north and east [m^2/s^3]
    S q_z_m2_s3 = S(0.02);   ///< white-acceleration PSD, down [m^2/s^3]

    /// horizontal position std after reset [m] (0: the origin by definition); <= xy_std_resume
    S p0_std_xy_m = S(0);
    S p0_std_z_m = S(10);      ///< depth std after reset, before the first depth sample [m]
    S v0_std_xy_m_s = S(0.5);  ///< horizontal velocity std after reset [m/s]
    S v0_std_z_m_s = S(0.5);   ///< vertical velocity std after reset [m/s]

    S depth_std_m = S(0.01);         ///< depth measurement std [m] (hal/ms5837/DATASHEET.md: resolution ~2 mm)
    S depth_min_m = S(-10);          ///< a depth outside [min, max] is implausible [m]
    S depth_max_m = S(1000);         ///< [m]
    bool z_from_first_depth = true;  ///< the first depth after reset sets z instead of updating it

    Vec3 dvl_lever_arm_m = Vec3::Zero();  ///< DVL head relative to the vehicle origin, body axes [m]
    S dvl_std_floor_m_s = S(0.005);       ///< added in quadrature to each DVL axis [m/s]
    S dvl_max_speed_m_s = S(4);           ///< |v_dvl| above this is implausible (A50 max 3.75 m/s) [m/s]

    S heave_rate_std_m_s = S(0.05);  ///< MRU heave-rate std [m/s]

    S gate_chi2_1dof = S(10.83);      ///< NIS gate, depth and heave rate (99.9 %); <= 0 disables
    S gate_chi2_3dof = S(16.27);      ///< NIS gate, DVL (99.9 %); <= 0 disables
    std::uint32_t reinit_after = 10;  ///< consecutive gate rejections before a sensor re-initialises (0: never)

    S depth_timeout_s = S(0.5);  ///< z valid while the last accepted depth is at most this old [s]
    S xy_std_max_m = S(1);       ///< x/y valid while the horizontal position std <= this [m]
    S xy_std_resume_m = S(0.8);  ///< ... and valid again only once it is <= this [m]
    S v_std_max_m_s = S(0.2);    ///< velocity valid while its std <= this [m/s]

    S max_age_s = S(0.5);      ///< older measurements are stale [s]
    S max_future_s = S(0.02);  ///< stamps later than now by more are rejected [s]
    S dt_max_s = S(0.5);       ///< predict refuses a larger dt [s]

    S var_cap_pos_m2 = S(1e6);     ///< cap of the position variances [m^2]
    S var_cap_vel_m2_s2 = S(1e2);  ///< cap of the velocity variances [(m/s)^2]
  };

  /// Per axis, read by the firmware: position control needs x && y (and z for depth).
  struct Validity {
    bool x = false, y = false, z = false;
    bool vx = false, vy = false, vz = false;
    [[nodiscard]] bool horizontal_position() const { return x && y; }
  };

  struct SensorCounters {
    std::uint32_t accepted = 0;  ///< fused (including kInitialised and kReinitialised)
    std::uint32_t rejected_gate = 0;
    std::uint32_t rejected_input = 0;
    std::uint32_t rejected_stale = 0;
    std::uint32_t rejected_numerical = 0;
    std::uint32_t reinitialised = 0;
  };

  struct Counters {
    std::uint32_t predicts = 0;  ///< accepted predictions
    std::uint32_t dt_non_positive = 0;
    std::uint32_t dt_non_finite = 0;
    std::uint32_t dt_too_large = 0;
    std::uint32_t time_backwards = 0;
    std::uint32_t not_configured = 0;
    std::uint32_t covariance_capped = 0;  ///< times a variance hit its cap
    SensorCounters depth{};
    SensorCounters dvl{};
    SensorCounters heave{};
  };

  /// The DVL report as a NED velocity observation.
  struct NedVelocity {
    Vec3 v_m_s = Vec3::Zero();      ///< R (v_dvl - omega x r) [m/s]
    Mat3 cov_m2_s2 = Mat3::Zero();  ///< R C R^T + floor^2 I [(m/s)^2]
  };

  /// R(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi): body to NED (Fossen, zyx).
  [[nodiscard]] static Mat3 body_to_ned(const Vec3& rpy_rad) {
    const S cphi = std::cos(rpy_rad(0)), sphi = std::sin(rpy_rad(0));
    const S cth = std::cos(rpy_rad(1)), sth = std::sin(rpy_rad(1));
    const S cpsi = std::cos(rpy_rad(2)), spsi = std::sin(rpy_rad(2));
    Mat3 r;
    r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
        spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
        -sth, cth * sphi, cth * cphi;
    return r;
  }

  /// Lever-arm correction and rotation of a DVL report (no checks; see update_dvl).
  [[nodiscard]] static NedVelocity dvl_to_ned(const Dvl& dvl, const Attitude& att, const Vec3& lever_arm_m,
                                              S floor_std_m_s) {
    NedVelocity out;
    const Mat3 r = body_to_ned(att.rpy_rad);
    const Vec3 v_body = dvl.v_m_s - att.omega_rad_s.cross(lever_arm_m);
    out.v_m_s = r * v_body;
    const Mat3 c = (dvl.cov_m2_s2 + dvl.cov_m2_s2.transpose()) * S(0.5);
    out.cov_m2_s2 = r * c * r.transpose() + Mat3::Identity() * (floor_std_m_s * floor_std_m_s);
    out.cov_m2_s2 = (out.cov_m2_s2 + out.cov_m2_s2.transpose()).eval() * S(0.5);
    return out;
  }

  [[nodiscard]] static NavConfigError validate(const Config& c) {
    const S all[] = {c.q_xy_m2_s3,      c.q_z_m2_s3,         c.p0_std_xy_m,       c.p0_std_z_m,
                     c.v0_std_xy_m_s,   c.v0_std_z_m_s,      c.depth_std_m,       c.depth_min_m,
                     c.depth_max_m,     c.dvl_std_floor_m_s, c.dvl_max_speed_m_s, c.heave_rate_std_m_s,
                     c.gate_chi2_1dof,  c.gate_chi2_3dof,    c.depth_timeout_s,   c.xy_std_max_m,
                     c.xy_std_resume_m, c.v_std_max_m_s,     c.max_age_s,         c.max_future_s,
                     c.dt_max_s,        c.var_cap_pos_m2,    c.var_cap_vel_m2_s2};
    for (const S v : all) {
      if (!std::isfinite(v)) {
        return NavConfigError::kNonFinite;
      }
    }
    if (!c.dvl_lever_arm_m.allFinite()) {
      return NavConfigError::kNonFinite;
    }
    const S non_negative[] = {c.q_xy_m2_s3,   c.q_z_m2_s3,         c.p0_std_xy_m,     c.p0_std_z_m, c.v0_std_xy_m_s,
                              c.v0_std_z_m_s, c.dvl_std_floor_m_s, c.xy_std_resume_m, c.max_age_s,  c.max_future_s};
    for (const S v : non_negative) {
      if (v < S(0)) {
        return NavConfigError::kNegative;
      }
    }
    const S positive[] = {c.depth_std_m,     c.heave_rate_std_m_s, c.dvl_max_speed_m_s,
                          c.depth_timeout_s, c.xy_std_max_m,       c.v_std_max_m_s,
                          c.dt_max_s,        c.var_cap_pos_m2,     c.var_cap_vel_m2_s2};
    for (const S v : positive) {
      if (!(v > S(0))) {
        return NavConfigError::kNotPositive;
      }
    }
    if (c.xy_std_resume_m > c.xy_std_max_m || c.p0_std_xy_m > c.xy_std_resume_m) {
      return NavConfigError::kHysteresis;
    }
    if (!(c.depth_min_m < c.depth_max_m)) {
      return NavConfigError::kDepthWindow;
    }
    return NavConfigError::kOk;
  }

  /// Validates and takes a configuration; on success the filter is reset to the origin at
  /// time 0 (call reset() with the real start time and position afterwards).
  NavConfigError configure(const Config& cfg) {
    const NavConfigError err = validate(cfg);
    if (err != NavConfigError::kOk) {
      return err;
    }
    cfg_ = cfg;
    max_age_ns_ = seconds_to_ns(cfg.max_age_s);
    max_future_ns_ = seconds_to_ns(cfg.max_future_s);
    depth_timeout_ns_ = seconds_to_ns(cfg.depth_timeout_s);
    configured_ = true;
    reset(Vec3::Zero(), 0);
    return NavConfigError::kOk;
  }

  /// Position p0 [m], velocity v0 [m/s] at loop time now_ns; covariance from the
  /// configuration. With z_from_first_depth, z is taken from the next depth sample.
  /// Counters are kept. False (nothing changed) before configure() or for non-finite input.
  bool reset(const Vec3& p0_m, std::int64_t now_ns, const Vec3& v0_m_s = Vec3::Zero()) {
    if (!configured_ || !p0_m.allFinite() || !v0_m_s.allFinite()) {
      return false;
    }
    x_.template head<3>() = p0_m;
    x_.template tail<3>() = v0_m_s;
    Vec6 sd;
    sd << cfg_.p0_std_xy_m, cfg_.p0_std_xy_m, cfg_.p0_std_z_m, cfg_.v0_std_xy_m_s, cfg_.v0_std_xy_m_s,
        cfg_.v0_std_z_m_s;
    p_ = sd.cwiseProduct(sd).asDiagonal();
    now_ns_ = now_ns;
    z_initialised_ = !cfg_.z_from_first_depth;
    have_depth_ = false;
    last_depth_ns_ = now_ns;
    depth_rejects_ = 0;
    dvl_rejects_ = 0;
    heave_rejects_ = 0;
    xy_ok_ = true;
    cap_covariance();
    refresh_validity();
    return true;
  }

  /// Sets the horizontal position (e.g. an operator "origin here"): P_xy = p0_std_xy^2 I with
  /// its cross terms cleared; velocity and depth untouched. False (nothing changed) before
  /// configure() or for non-finite input.
  bool reset_horizontal_position(S x_m, S y_m) {
    if (!configured_ || !std::isfinite(x_m) || !std::isfinite(y_m)) {
      return false;
    }
    set_component(kX, x_m, cfg_.p0_std_xy_m * cfg_.p0_std_xy_m);
    set_component(kY, y_m, cfg_.p0_std_xy_m * cfg_.p0_std_xy_m);
    refresh_validity();
    return true;
  }

  /// Time update over dt_s [s] to loop time now_ns.
  NavPredictResult predict(S dt_s, std::int64_t now_ns) {
    if (!configured_) {
      ++counters_.not_configured;
      return NavPredictResult::kNotConfigured;
    }
    if (now_ns < now_ns_) {
      ++counters_.time_backwards;
      return NavPredictResult::kTimeBackwards;
    }
    now_ns_ = now_ns;
    NavPredictResult res = NavPredictResult::kOk;
    if (!std::isfinite(dt_s)) {
      ++counters_.dt_non_finite;
      res = NavPredictResult::kDtNonFinite;
    } else if (!(dt_s > S(0))) {
      ++counters_.dt_non_positive;
      res = NavPredictResult::kDtNonPositive;
    } else if (dt_s > cfg_.dt_max_s) {
      ++counters_.dt_too_large;
      res = NavPredictResult::kDtTooLarge;
    }
    if (res == NavPredictResult::kOk) {
      propagate(dt_s);
      ++counters_.predicts;
    }
    refresh_validity();
    return res;
  }

  NavUpdateResult update_depth(const Depth& m) {
    if (!configured_) {
      ++counters_.not_configured;
      return NavUpdateResult::kNotConfigured;
    }
    SensorCounters& c = counters_.depth;
    if (!std::isfinite(m.depth_m) || m.depth_m < cfg_.depth_min_m || m.depth_m > cfg_.depth_max_m) {
      ++c.rejected_input;
      return NavUpdateResult::kRejectedInput;
    }
    S age = S(0);
    if (!age_of(m.stamp_ns, age)) {
      ++c.rejected_stale;
      return NavUpdateResult::kRejectedStale;
    }
    const S r = cfg_.depth_std_m * cfg_.depth_std_m;
    if (!z_initialised_) {
      // Retrodict to now with the current vz estimate: z(now) = z(t_m) + a vz.
      set_component(kZ, m.depth_m + age * x_(kVz),
                    r + age * age * p_(kVz, kVz) + cfg_.q_z_m2_s3 * age * age * age / S(3));
      z_initialised_ = true;
      note_depth(m.stamp_ns);
      ++c.accepted;
      refresh_validity();
      return NavUpdateResult::kInitialised;
    }
    Eigen::Matrix<S, 1, 6> h = Eigen::Matrix<S, 1, 6>::Zero();
    h(0, kZ) = S(1);
    h(0, kVz) = -age;
    Eigen::Matrix<S, 1, 1> y;
    y(0) = m.depth_m;
    Eigen::Matrix<S, 1, 1> rr;
    rr(0, 0) = r + cfg_.q_z_m2_s3 * age * age * age / S(3);
    NavUpdateResult res = correct<1>(h, y, rr, cfg_.gate_chi2_1dof, last_nis_depth_);
    if (res == NavUpdateResult::kRejectedGate && reinit_due(depth_rejects_)) {
      set_component(kZ, m.depth_m + age * x_(kVz), rr(0, 0) + age * age * p_(kVz, kVz));
      res = NavUpdateResult::kReinitialised;
    }
    finish(res, c, depth_rejects_);
    if (res == NavUpdateResult::kAccepted || res == NavUpdateResult::kReinitialised) {
      note_depth(m.stamp_ns);
    }
    refresh_validity();
    return res;
  }

  /// att: attitude and body rates at the DVL's time of validity (NavAttitudeHistory).
  NavUpdateResult update_dvl(const Dvl& m, const Attitude& att) {
    if (!configured_) {
      ++counters_.not_configured;
      return NavUpdateResult::kNotConfigured;
    }
    SensorCounters& c = counters_.dvl;
    if (!m.valid || !m.v_m_s.allFinite() || !m.cov_m2_s2.allFinite() || !att.rpy_rad.allFinite() ||
        !att.omega_rad_s.allFinite() || m.v_m_s.norm() > cfg_.dvl_max_speed_m_s || !covariance_psd(m.cov_m2_s2)) {
      ++c.rejected_input;
      return NavUpdateResult::kRejectedInput;
    }
    S age = S(0);
    if (!age_of(m.stamp_ns, age)) {
      ++c.rejected_stale;
      return NavUpdateResult::kRejectedStale;
    }
    NedVelocity obs = dvl_to_ned(m, att, cfg_.dvl_lever_arm_m, cfg_.dvl_std_floor_m_s);
    obs.cov_m2_s2.diagonal() += q_diag() * age;
    Eigen::Matrix<S, 3, 6> h = Eigen::Matrix<S, 3, 6>::Zero();
    h.template rightCols<3>().setIdentity();
    NavUpdateResult res = correct<3>(h, obs.v_m_s, obs.cov_m2_s2, cfg_.gate_chi2_3dof, last_nis_dvl_);
    if (res == NavUpdateResult::kRejectedGate && reinit_due(dvl_rejects_)) {
      x_.template tail<3>() = obs.v_m_s;
      p_.template block<3, 6>(3, 0).setZero();
      p_.template block<6, 3>(0, 3).setZero();
      p_.template bottomRightCorner<3, 3>() = obs.cov_m2_s2;
      res = NavUpdateResult::kReinitialised;
    }
    finish(res, c, dvl_rejects_);
    refresh_validity();
    return res;
  }

  NavUpdateResult update_heave_rate(const HeaveRate& m) {
    if (!configured_) {
      ++counters_.not_configured;
      return NavUpdateResult::kNotConfigured;
    }
    SensorCounters& c = counters_.heave;
    if (!std::isfinite(m.w_m_s)) {
      ++c.rejected_input;
      return NavUpdateResult::kRejectedInput;
    }
    S age = S(0);
    if (!age_of(m.stamp_ns, age)) {
      ++c.rejected_stale;
      return NavUpdateResult::kRejectedStale;
    }
    Eigen::Matrix<S, 1, 6> h = Eigen::Matrix<S, 1, 6>::Zero();
    h(0, kVz) = S(1);
    Eigen::Matrix<S, 1, 1> y;
    y(0) = m.w_m_s;
    Eigen::Matrix<S, 1, 1> rr;
    rr(0, 0) = cfg_.heave_rate_std_m_s * cfg_.heave_rate_std_m_s + cfg_.q_z_m2_s3 * age;
    NavUpdateResult res = correct<1>(h, y, rr, cfg_.gate_chi2_1dof, last_nis_heave_);
    if (res == NavUpdateResult::kRejectedGate && reinit_due(heave_rejects_)) {
      set_component(kVz, m.w_m_s, rr(0, 0));
      res = NavUpdateResult::kReinitialised;
    }
    finish(res, c, heave_rejects_);
    refresh_validity();
    return res;
  }

  [[nodiscard]] const Validity& validity() const { return validity_; }
  [[nodiscard]] Vec3 position_m() const { return x_.template head<3>(); }
  [[nodiscard]] Vec3 velocity_m_s() const { return x_.template tail<3>(); }
  [[nodiscard]] const Vec6& state() const { return x_; }
  [[nodiscard]] const Mat6& covariance() const { return p_; }
  [[nodiscard]] std::int64_t now_ns() const { return now_ns_; }
  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] bool z_initialised() const { return z_initialised_; }
  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const Counters& counters() const { return counters_; }
  /// NIS of the last depth / DVL / heave-rate update that reached the gate.
  [[nodiscard]] S last_nis_depth() const { return last_nis_depth_; }
  [[nodiscard]] S last_nis_dvl() const { return last_nis_dvl_; }
  [[nodiscard]] S last_nis_heave() const { return last_nis_heave_; }

  /// sqrt(lambda_max) of the 2x2 horizontal position covariance [m].
  [[nodiscard]] S horizontal_position_std_m() const { return std::sqrt(max_eig2(kX)); }
  /// sqrt(lambda_max) of the 2x2 horizontal velocity covariance [m/s].
  [[nodiscard]] S horizontal_velocity_std_m_s() const { return std::sqrt(max_eig2(kVx)); }

 private:
  static std::int64_t seconds_to_ns(S s) {
    const S ns = s * S(1e9);
    return ns >= S(9e18) ? INT64_MAX : static_cast<std::int64_t>(std::llround(ns));
  }

  [[nodiscard]] Vec3 q_diag() const { return Vec3(cfg_.q_xy_m2_s3, cfg_.q_xy_m2_s3, cfg_.q_z_m2_s3); }

  void propagate(S dt) {
    const Vec3 q = q_diag();
    const Mat3 pp = p_.template topLeftCorner<3, 3>();
    const Mat3 pv = p_.template topRightCorner<3, 3>();
    const Mat3 vv = p_.template bottomRightCorner<3, 3>();
    const S dt2 = dt * dt;
    Mat3 pp_new = pp + dt * (pv + pv.transpose()) + dt2 * vv;
    pp_new.diagonal() += q * (dt2 * dt / S(3));
    Mat3 pv_new = pv + dt * vv;
    pv_new.diagonal() += q * (dt2 / S(2));
    Mat3 vv_new = vv;
    vv_new.diagonal() += q * dt;
    p_.template topLeftCorner<3, 3>() = pp_new;
    p_.template topRightCorner<3, 3>() = pv_new;
    p_.template bottomLeftCorner<3, 3>() = pv_new.transpose();
    p_.template bottomRightCorner<3, 3>() = vv_new;
    x_.template head<3>() += dt * x_.template tail<3>();
    cap_covariance();
  }

  /// Joseph-form update with measurement y = h x + noise(r); gate <= 0 disables gating.
  template <int M>
  NavUpdateResult correct(const Eigen::Matrix<S, M, 6>& h, const Eigen::Matrix<S, M, 1>& y,
                          const Eigen::Matrix<S, M, M>& r, S gate, S& nis_out) {
    using MatM = Eigen::Matrix<S, M, M>;
    const Eigen::Matrix<S, 6, M> pht = p_ * h.transpose();
    MatM s = h * pht + r;
    s = (s + s.transpose()).eval() * S(0.5);
    const Eigen::LLT<MatM> llt(s);
    if (llt.info() != Eigen::Success) {
      return NavUpdateResult::kRejectedNumerical;
    }
    const Eigen::Matrix<S, M, 1> nu = y - h * x_;
    const S nis = nu.dot(llt.solve(nu));
    if (!std::isfinite(nis)) {
      return NavUpdateResult::kRejectedNumerical;
    }
    nis_out = nis;
    if (gate > S(0) && nis > gate) {
      return NavUpdateResult::kRejectedGate;
    }
    const Eigen::Matrix<S, 6, M> k = llt.solve(pht.transpose()).transpose();
    const Mat6 a = Mat6::Identity() - k * h;
    Mat6 p_new = a * p_ * a.transpose() + k * r * k.transpose();
    p_new = (p_new + p_new.transpose()).eval() * S(0.5);
    const Vec6 x_new = x_ + k * nu;
    if (!x_new.allFinite() || !p_new.allFinite()) {
      return NavUpdateResult::kRejectedNumerical;
    }
    x_ = x_new;
    p_ = p_new;
    cap_covariance();
    return NavUpdateResult::kAccepted;
  }

  /// Sets state component i to value with variance var and no correlation to the rest.
  void set_component(int i, S value, S var) {
    x_(i) = value;
    p_.row(i).setZero();
    p_.col(i).setZero();
    p_(i, i) = var;
  }

  bool reinit_due(std::uint32_t consecutive_before) const {
    return cfg_.reinit_after > 0 && consecutive_before + 1U >= cfg_.reinit_after;
  }

  static void finish(NavUpdateResult res, SensorCounters& c, std::uint32_t& consecutive) {
    switch (res) {
      case NavUpdateResult::kAccepted:
        ++c.accepted;
        consecutive = 0;
        break;
      case NavUpdateResult::kReinitialised:
        ++c.accepted;
        ++c.reinitialised;
        consecutive = 0;
        break;
      case NavUpdateResult::kRejectedGate:
        ++c.rejected_gate;
        ++consecutive;
        break;
      default:
        ++c.rejected_numerical;
        break;
    }
  }

  void note_depth(std::int64_t stamp_ns) {
    // A stamp slightly in the future counts as now.
    const std::int64_t t = stamp_ns > now_ns_ ? now_ns_ : stamp_ns;
    if (!have_depth_ || t > last_depth_ns_) {
      last_depth_ns_ = t;
    }
    have_depth_ = true;
  }

  /// Age of a stamp [s], false if stale or too far ahead. Overflow-safe.
  bool age_of(std::int64_t stamp_ns, S& age_s) const {
    std::int64_t d = 0;
    if (__builtin_sub_overflow(now_ns_, stamp_ns, &d)) {
      return false;
    }
    if (d > max_age_ns_ || d < -max_future_ns_) {
      return false;
    }
    age_s = d > 0 ? static_cast<S>(d) * S(1e-9) : S(0);
    return true;
  }

  /// The device covariance must be symmetric PSD up to rounding.
  static bool covariance_psd(const Mat3& c) {
    const Mat3 sym = (c + c.transpose()) * S(0.5);
    if ((c - sym).cwiseAbs().maxCoeff() > S(1e-6) * sym.cwiseAbs().maxCoeff()) {
      return false;
    }
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    es.computeDirect(sym, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues();
    const S scale = ev.cwiseAbs().maxCoeff();
    return ev.minCoeff() >= -S(1e-6) * scale;
  }

  /// Largest eigenvalue of the symmetric 2x2 block at (i, i).
  [[nodiscard]] S max_eig2(int i) const {
    const S a = p_(i, i), b = p_(i, i + 1), d = p_(i + 1, i + 1);
    const S m = (a + d) / S(2);
    const S h = (a - d) / S(2);
    return m + std::sqrt(h * h + b * b);
  }

  void cap_covariance() {
    bool capped = false;
    for (int i = 0; i < 6; ++i) {
      const S cap = i < 3 ? cfg_.var_cap_pos_m2 : cfg_.var_cap_vel_m2_s2;
      if (p_(i, i) > cap) {
        const S f = std::sqrt(cap / p_(i, i));
        p_.row(i) *= f;
        p_.col(i) *= f;
        p_(i, i) = cap;
        capped = true;
      }
    }
    if (capped) {
      ++counters_.covariance_capped;
    }
  }

  void refresh_validity() {
    const S pos_std = horizontal_position_std_m();
    if (xy_ok_ && !(pos_std <= cfg_.xy_std_max_m)) {
      xy_ok_ = false;
    } else if (!xy_ok_ && pos_std <= cfg_.xy_std_resume_m) {
      xy_ok_ = true;
    }
    validity_.x = xy_ok_;
    validity_.y = xy_ok_;
    bool fresh = false;
    if (z_initialised_ && have_depth_) {
      std::int64_t since = 0;
      fresh = !__builtin_sub_overflow(now_ns_, last_depth_ns_, &since) && since <= depth_timeout_ns_;
    }
    validity_.z = fresh;
    const bool vxy = horizontal_velocity_std_m_s() <= cfg_.v_std_max_m_s;
    validity_.vx = vxy;
    validity_.vy = vxy;
    validity_.vz = std::sqrt(p_(kVz, kVz)) <= cfg_.v_std_max_m_s;
  }

  Config cfg_{};
  bool configured_ = false;
  Vec6 x_ = Vec6::Zero();
  Mat6 p_ = Mat6::Zero();
  std::int64_t now_ns_ = 0;
  std::int64_t max_age_ns_ = 0;
  std::int64_t max_future_ns_ = 0;
  std::int64_t depth_timeout_ns_ = 0;
  bool z_initialised_ = false;
  bool have_depth_ = false;
  std::int64_t last_depth_ns_ = 0;
  std::uint32_t depth_rejects_ = 0;
  std::uint32_t dvl_rejects_ = 0;
  std::uint32_t heave_rejects_ = 0;
  bool xy_ok_ = true;
  Validity validity_{};
  Counters counters_{};
  S last_nis_depth_ = S(0);
  S last_nis_dvl_ = S(0);
  S last_nis_heave_ = S(0);
};

}  // namespace rov::core
