// Input types of the navigation filter (nav_filter.hpp). core/ does not see the HAL: the
// firmware copies hal::DepthSample / hal::DvlVelocitySample / its MRU sample into these.
//
// Frames (as in hal.hpp and kinematics.hpp): body x forward, y starboard, z down; earth
// frame NED (x north, y east, z down, origin where the filter was reset). Time stamps are
// on the loop clock (CLOCK_MONOTONIC on the target) in nanoseconds.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace rov::core {

/// Attitude and body rates from the MRU: inputs of the filter, not estimated by it.
template <typename S>
struct NavAttitude {
  /// roll phi, pitch theta, yaw psi, zyx Euler angles (Fossen) [rad]
  Eigen::Matrix<S, 3, 1> rpy_rad = Eigen::Matrix<S, 3, 1>::Zero();
  /// body angular velocity omega = (p, q, r) [rad/s]
  Eigen::Matrix<S, 3, 1> omega_rad_s = Eigen::Matrix<S, 3, 1>::Zero();
};

/// Depth from pressure (Bar30, hal/ms5837/DATASHEET.md, "Pressure to depth"): z positive down [m].
template <typename S>
struct NavDepthMeasurement {
  std::int64_t stamp_ns = 0;  ///< when the pressure conversion completed [ns]
  S depth_m = S(0);           ///< depth below the surface reference, NED z [m]
};

/// One DVL bottom-track report in body axes (mounting rotation applied, lever arm not
/// removed), e.g. the Water Linked A50 `velocity` report (hal/dvl/PROTOCOL.md, "Velocity-and-transducer
/// report", [WLJ]).
template <typename S>
struct NavDvlMeasurement {
  std::int64_t stamp_ns = 0;  ///< time of validity (centre of the ping) [ns]
  /// velocity of the DVL head over the bottom, body axes [m/s]
  Eigen::Matrix<S, 3, 1> v_m_s = Eigen::Matrix<S, 3, 1>::Zero();
  /// its covariance, body axes [(m/s)^2] (A50 `covariance`; a caller without one can use fom^2 I)
  Eigen::Matrix<S, 3, 3> cov_m2_s2 = Eigen::Matrix<S, 3, 3>::Zero();
  bool valid = false;  ///< bottom lock (A50 `velocity_valid`); false is never fused
};

/// Vertical velocity from the MRU (heave rate, $PSXN,24 vertical velocity), NED w, positive down.
template <typename S>
struct NavHeaveRateMeasurement {
  std::int64_t stamp_ns = 0;  ///< [ns]
  S w_m_s = S(0);             ///< NED vertical velocity, positive down [m/s]
};

}  // namespace rov::core
