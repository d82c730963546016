// Closed-form error growth of DVL dead reckoning with NavFilter (nav_filter.hpp), and of the
// two systematic errors the filter cannot see. The functions below are the formulas; the
// tests check NavFilter's covariance against them.
//
// ---------------------------------------------------------------------------------------
// 1. Random walk of the dead-reckoned position (this filter, per horizontal axis)
// ---------------------------------------------------------------------------------------
// Model per axis: state (p, v), constant velocity with white acceleration of PSD q
// [m^2/s^3]; over an interval T the exact discretisation is
//   F = [[1, T], [0, 1]],   Q(T) = q [[T^3/3, T^2/2], [T^2/2, T]].
// Predicting in n loop steps of dt = T/n gives exactly F(T) and Q(T) (F(a)F(b) = F(a+b) and
// the Q's compose), so only the DVL interval T = 1/f matters, not the loop rate.
// The DVL observes v with variance r = sigma_v^2 [(m/s)^2] once per T (H = [0 1]). Nothing
// observes p, so P_pp grows without bound while P_pv and P_vv converge. Write the values
// just after an update as a = P_pp, b = P_pv, c = P_vv, and c' = c + qT before the next one.
// The velocity Riccati equation c = c' r / (c' + r) gives
//   c'^2 - qT c' - qT r = 0   =>   c' = (qT + sqrt(q^2 T^2 + 4 qT r)) / 2,   c = c' - qT,
// and the cross term b = b' r/(c'+r), b' = b + T c + qT^2/2, gives b = (T c + qT^2/2) r / c'.
// The position variance then grows each interval by
//   da = 2 T b + T^2 c + qT^3/3 - b'^2 / (c' + r),
// which simplifies exactly (checked symbolically) to
//   da = r T^2 + q T^3 / 12,      i.e. a rate   D = dP_pp/dt = sigma_v^2 / f + q / (12 f^2).
// Position error std after T_dr seconds of DVL-only dead reckoning (steady state reached,
// initial variance P0):
//   sigma_p(T_dr) = sqrt(P0 + (sigma_v^2 / f + q / (12 f^2)) T_dr).
// The first term is the DVL noise integrated: each report's error e_k lasts 1/f, so the
// position error sum_k e_k / f has variance (T_dr f) sigma_v^2 / f^2 = sigma_v^2 T_dr / f,
// sigma_v sqrt(T_dr / f) as a random walk. The second is what the CV model assumes happens
// between reports: the velocity wanders by white acceleration and only its ends are
// measured (a Brownian bridge of variance q T^3 / 12 per interval). In continuous time
// (f -> infinity with sigma_v^2 / f fixed) the Kalman-Bucy filter gives the same slope
// sigma_v^2 / f: its position gain is 1 and the position error is the integrated noise.
// This is the filter's own statement of its error; with a real vehicle that accelerates
// less than q assumes, the true random walk is closer to sigma_v sqrt(T_dr / f).
//
// Numbers for the Water Linked A50 (hal/dvl/PROTOCOL.md, "Velocity-and-transducer report",
// [WLJ]): rate 2-15 Hz with altitude. The covariance in Water Linked's example report (tank,
// 0.49 m altitude, almost at rest; hal/dvl/PROTOCOL.md, "Example report") has diagonal 2.4e-8,
// 1.5e-8, 1.6e-9 (m/s)^2 and fom 1.6e-4 m/s; the docs give no accuracy figure for a moving
// vehicle (hal/dvl/PROTOCOL.md, "Not confirmed"; NAVIGATION.md, "Sensor figures the filter
// uses"). Assumed here (not from a datasheet): sigma_v = 0.01 m/s per axis in operation,
// plus the filter's floor 0.005 m/s in quadrature (sigma_v = 0.0112 m/s), q = 0.02 m^2/s^3 (the default):
//   f = 2 Hz:  D = 6.25e-5 + 4.17e-4 = 4.79e-4 m^2/s: sigma_p = 0.17 m after 60 s, 0.54 m after 600 s
//   f = 5 Hz:  D = 2.50e-5 + 6.67e-5 = 9.17e-5 m^2/s: sigma_p = 0.074 m after 60 s, 0.23 m after 600 s
//   f = 15 Hz: D = 8.33e-6 + 7.41e-6 = 1.57e-5 m^2/s: sigma_p = 0.031 m after 60 s, 0.097 m after 600 s
// DVL noise alone (sigma_v sqrt(T/f), 600 s): 0.19 m at 2 Hz, 0.12 m at 5 Hz, 0.071 m at 15 Hz;
// with the example report's 1.6e-4 m/s it would be 1.8 mm at 5 Hz, i.e. then q dominates.
// With the default bound xy_std_max = 1 m the horizontal position stays valid for
// 1/D = 2.1e3 s (35 min) at 2 Hz and 1.1e4 s (3 h) at 5 Hz from a zero-variance start.
//
// ---------------------------------------------------------------------------------------
// 2. DVL dropout (no velocity measurement): the CV-model covariance from the dropout on
// ---------------------------------------------------------------------------------------
//   P_pp(t) = P_pp + 2 t P_pv + t^2 P_vv + q t^3 / 3
//   P_pv(t) = P_pv + t P_vv + q t^2 / 2
//   P_vv(t) = P_vv + q t
// (P at the start of the dropout, per axis). From the 5 Hz steady state above
// (c = 1.21e-4 (m/s)^2, b = 1.29e-5 m^2/s) the 1 m bound is crossed 5.3 s after the last
// report from a zero position variance, 4.8 s from 0.5 m; the 0.2 m/s velocity bound after
// (0.04 - c)/q = 2.0 s. A velocity bound below sqrt(sigma_v^2 + q/f_min) would drop the
// velocity flag between regular reports at the lowest DVL rate (0.10 m/s at 2 Hz).
//
// ---------------------------------------------------------------------------------------
// 3. Systematic errors the covariance does not contain
// ---------------------------------------------------------------------------------------
// Heading error: attitude is an input, taken as exact. A constant heading error dpsi
// rotates the whole track: after a distance d the cross-track error is
//   e_ct = d sin(dpsi)       (1 deg: 1.75 m per 100 m; 0.1 deg: 0.17 m per 100 m),
// and the along-track error d (1 - cos dpsi) is second order (0.015 m per 100 m at 1 deg).
// A heading that drifts at a rate w_d (a gyro heading; the A50's own gyro drifts
// 0.1-0.3 deg/min after calibration [WLJ]/dead-reckoning.md) gives, at speed U,
//   e_ct(t) = U w_d t^2 / 2   (U = 0.5 m/s, 0.2 deg/min, 10 min: 5.2 m).
// The DVL mounting rotation offset ([WLJ] `mounting_rotation_offset`) acts the same way.
// Scale-factor error: a DVL velocity scaled by (1 + eps) gives an along-track error
//   e_at = eps d.
// To first order the Doppler velocity is proportional to the speed of sound configured in
// the DVL ([WLJ] `speed_of_sound`), so eps = dc/c: configured 1500 m/s in water of
// 1480 m/s is eps = 1.35 %, 1.35 m per 100 m. Neither error grows with sqrt(t): both grow
// with the distance travelled and dominate the random walk of section 1 after a few tens
// of metres (5 Hz: 0.23 m in 600 s vs 1.75 m per 100 m at 1 deg).
#pragma once

#include <cmath>

namespace rov::core {

/// Steady state of one velocity axis under periodic DVL updates (section 1).
template <typename S>
struct NavDvlSteadyState {
  S p_vv_m2_s2 = S(0);            ///< c: P_vv just after an update [(m/s)^2]
  S p_vv_predicted_m2_s2 = S(0);  ///< c' = c + qT: P_vv just before an update [(m/s)^2]
  S p_pv_m2_s = S(0);             ///< b: P_pv just after an update [m^2/s]
  S p_pp_rate_m2_s = S(0);        ///< D = dP_pp/dt averaged over an interval [m^2/s]
};

/// Steady state for white-acceleration PSD q [m^2/s^3] > 0, DVL variance r [(m/s)^2] >= 0
/// per axis and DVL rate f [Hz] > 0. Returns all zeros for q <= 0 or f <= 0.
template <typename S>
[[nodiscard]] NavDvlSteadyState<S> nav_dvl_steady_state(S q_m2_s3, S r_m2_s2, S f_hz) {
  NavDvlSteadyState<S> out;
  if (!(q_m2_s3 > S(0)) || !(f_hz > S(0)) || !(r_m2_s2 >= S(0))) {
    return out;
  }
  const S t = S(1) / f_hz;
  const S qt = q_m2_s3 * t;
  const S cp = (qt + std::sqrt(qt * qt + S(4) * qt * r_m2_s2)) / S(2);
  out.p_vv_predicted_m2_s2 = cp;
  out.p_vv_m2_s2 = cp - qt;
  out.p_pv_m2_s = (t * out.p_vv_m2_s2 + q_m2_s3 * t * t / S(2)) * r_m2_s2 / cp;
  out.p_pp_rate_m2_s = r_m2_s2 * t + q_m2_s3 * t * t / S(12);
  return out;
}

/// D = sigma_v^2 / f + q / (12 f^2): growth rate of the dead-reckoned position variance [m^2/s].
template <typename S>
[[nodiscard]] S nav_dr_position_variance_rate(S q_m2_s3, S sigma_v2_m2_s2, S f_hz) {
  return sigma_v2_m2_s2 / f_hz + q_m2_s3 / (S(12) * f_hz * f_hz);
}

/// sigma_p(T) = sqrt(P0 + D T): position error std after T seconds of DVL-only dead reckoning [m].
template <typename S>
[[nodiscard]] S nav_dr_position_std(S p0_m2, S q_m2_s3, S sigma_v2_m2_s2, S f_hz, S t_s) {
  return std::sqrt(p0_m2 + nav_dr_position_variance_rate(q_m2_s3, sigma_v2_m2_s2, f_hz) * t_s);
}

/// Per-axis CV-model covariance t seconds into a measurement dropout (section 2).
template <typename S>
struct NavAxisCovariance {
  S pp = S(0);  ///< [m^2]
  S pv = S(0);  ///< [m^2/s]
  S vv = S(0);  ///< [(m/s)^2]
};

template <typename S>
[[nodiscard]] NavAxisCovariance<S> nav_dropout_covariance(const NavAxisCovariance<S>& p0, S q_m2_s3, S t_s) {
  NavAxisCovariance<S> out;
  out.pp = p0.pp + S(2) * t_s * p0.pv + t_s * t_s * p0.vv + q_m2_s3 * t_s * t_s * t_s / S(3);
  out.pv = p0.pv + t_s * p0.vv + q_m2_s3 * t_s * t_s / S(2);
  out.vv = p0.vv + q_m2_s3 * t_s;
  return out;
}

/// First time [s] in [0, t_max_s] at which P_pp(t) of a dropout exceeds var_m2 (bisection on
/// the closed form; P_pp(t) is increasing for P_pv >= 0). t_max_s if it is not reached.
template <typename S>
[[nodiscard]] S nav_dropout_time_to_variance(const NavAxisCovariance<S>& p0, S q_m2_s3, S var_m2, S t_max_s) {
  if (p0.pp > var_m2) {
    return S(0);
  }
  if (nav_dropout_covariance(p0, q_m2_s3, t_max_s).pp <= var_m2) {
    return t_max_s;
  }
  S lo = S(0);
  S hi = t_max_s;
  for (int i = 0; i < 200; ++i) {
    const S mid = (lo + hi) / S(2);
    if (nav_dropout_covariance(p0, q_m2_s3, mid).pp > var_m2) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

/// Cross-track error d sin(dpsi) of a constant heading error [m].
template <typename S>
[[nodiscard]] S nav_heading_cross_track_m(S distance_m, S heading_error_rad) {
  return distance_m * std::sin(heading_error_rad);
}

/// Cross-track error U w_d t^2 / 2 of a heading drifting at w_d (small angles) [m].
template <typename S>
[[nodiscard]] S nav_heading_drift_cross_track_m(S speed_m_s, S drift_rad_s, S t_s) {
  return speed_m_s * drift_rad_s * t_s * t_s / S(2);
}

/// Along-track error eps d of a DVL scale-factor error eps (e.g. dc/c of the sound speed) [m].
template <typename S>
[[nodiscard]] S nav_scale_along_track_m(S distance_m, S scale_error) {
  return distance_m * scale_error;
}

}  // namespace rov::core
