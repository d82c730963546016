// Kinematics of a marine craft in zyx Euler angles, eq (2):  x' = J(x) q',
//
//   x = eta = (x, y, z, phi, theta, psi)   earth-fixed NED position [m] and attitude [rad]
//   q' = nu = (u, v, w, p, q, r)           body-fixed linear [m/s] and angular [rad/s] velocity
//   J(eta) = diag(R(Theta), T(Theta)),
//
// R = Rz(psi) Ry(theta) Rx(phi) the body-to-NED rotation and T the Euler-rate transform
//   T = [[1, s(phi) t(theta), c(phi) t(theta)], [0, c(phi), -s(phi)], [0, s(phi)/c(theta), c(phi)/c(theta)]],
// singular at theta = +-90 deg. Time derivative (used by eqs 4 and 19):
//   R' = R S(omega)       (omega = (p, q, r), S the cross-product matrix)
//   T' = dT/dphi phi' + dT/dtheta theta',  (phi', theta', psi') = T omega.
// Everything is computed in closed form; no matrix is inverted numerically.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rov/core/skew.hpp"

namespace rov::core {

template <typename S>
class EulerKinematics {
 public:
  using Vec6 = Eigen::Matrix<S, 6, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Mat6 = Eigen::Matrix<S, 6, 6>;

  /// Evaluates J at eta. min_cos_theta: |cos(theta)| below it is treated as singular.
  EulerKinematics(const Vec6& eta, const Vec6& nu, S min_cos_theta) {
    const S cphi = std::cos(eta(3)), sphi = std::sin(eta(3));
    const S cth = std::cos(eta(4)), sth = std::sin(eta(4));
    const S cpsi = std::cos(eta(5)), spsi = std::sin(eta(5));
    regular_ = std::fabs(cth) >= min_cos_theta;
    r_ << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
        spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,    //
        -sth, cth * sphi, cth * cphi;
    t_inv_ << S(1), S(0), -sth,  //
        S(0), cphi, cth * sphi,  //
        S(0), -sphi, cth * cphi;
    if (regular_) {
      const S tth = sth / cth;
      const S sec = S(1) / cth;
      t_ << S(1), sphi * tth, cphi * tth,  //
          S(0), cphi, -sphi,               //
          S(0), sphi * sec, cphi * sec;
      const Vec3 omega = nu.template tail<3>();
      const Vec3 rates = t_ * omega;  // (phi', theta', psi')
      Mat3 dt_dphi;
      dt_dphi << S(0), cphi * tth, -sphi * tth,  //
          S(0), -sphi, -cphi,                    //
          S(0), cphi * sec, -sphi * sec;
      Mat3 dt_dtheta;
      const S sec2 = sec * sec;
      dt_dtheta << S(0), sphi * sec2, cphi * sec2,  //
          S(0), S(0), S(0),                         //
          S(0), sphi * sth * sec2, cphi * sth * sec2;
      t_dot_ = dt_dphi * rates(0) + dt_dtheta * rates(1);
      r_dot_ = r_ * skew(omega);
    } else {
      t_.setZero();
      t_dot_.setZero();
      r_dot_.setZero();
    }
  }

  [[nodiscard]] bool regular() const { return regular_; }

  /// eta' = J(eta) nu, eq (2).
  [[nodiscard]] Vec6 to_earth(const Vec6& nu) const {
    Vec6 out;
    out.template head<3>() = r_ * nu.template head<3>();
    out.template tail<3>() = t_ * nu.template tail<3>();
    return out;
  }

  /// a_q = J^-1 (a_x - J' nu), eq (19) solved for the body-frame acceleration.
  [[nodiscard]] Vec6 accel_to_vehicle(const Vec6& a_x, const Vec6& nu) const {
    const Vec6 jdot_nu = jdot_times(nu);
    Vec6 out;
    out.template head<3>() = r_.transpose() * (a_x.template head<3>() - jdot_nu.template head<3>());
    out.template tail<3>() = t_inv_ * (a_x.template tail<3>() - jdot_nu.template tail<3>());
    return out;
  }

  /// J^-1 s: an earth-frame error expressed in the body frame, as used by eq (28).
  [[nodiscard]] Vec6 error_to_vehicle(const Vec6& s) const {
    Vec6 out;
    out.template head<3>() = r_.transpose() * s.template head<3>();
    out.template tail<3>() = t_inv_ * s.template tail<3>();
    return out;
  }

  /// J' nu.
  [[nodiscard]] Vec6 jdot_times(const Vec6& nu) const {
    Vec6 out;
    out.template head<3>() = r_dot_ * nu.template head<3>();
    out.template tail<3>() = t_dot_ * nu.template tail<3>();
    return out;
  }

  [[nodiscard]] Mat6 j() const {
    Mat6 m = Mat6::Zero();
    m.template topLeftCorner<3, 3>() = r_;
    m.template bottomRightCorner<3, 3>() = t_;
    return m;
  }
  [[nodiscard]] Mat6 j_inv() const {
    Mat6 m = Mat6::Zero();
    m.template topLeftCorner<3, 3>() = r_.transpose();
    m.template bottomRightCorner<3, 3>() = t_inv_;
    return m;
  }
  [[nodiscard]] Mat6 j_dot() const {
    Mat6 m = Mat6::Zero();
    m.template topLeftCorner<3, 3>() = r_dot_;
    m.template bottomRightCorner<3, 3>() = t_dot_;
    return m;
  }
  [[nodiscard]] const Mat3& rotation() const { return r_; }

  static Mat3 skew(const Vec3& a) { return rov::core::skew<S>(a); }

 private:
  bool regular_ = false;
  Mat3 r_;
  Mat3 t_;
  Mat3 t_inv_;
  Mat3 r_dot_;
  Mat3 t_dot_;
};

}  // namespace rov::core
