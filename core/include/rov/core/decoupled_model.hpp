// A model of N decoupled degrees of freedom, each  m_i x_i'' + d_i x_i' = tau_i.
//
// For N = 1 this is the paper's yaw model, eq (46): m psi'' + d psi' = tau, with the
// regressor of eq (48): tau = m^ a + d^ psi' = [a  psi'] [m^; d^] = phi theta^.
// The position is earth-fixed and the velocity vehicle-fixed as in the 6-DOF case, but the
// kinematics are the identity (J = I, J' = 0), which is exact for the yaw-only case.
//
// Parameter vector: theta = (m_1, d_1, m_2, d_2, ..., m_N, d_N)
//   m_i [kg or kg m^2] inertia including added mass, d_i [kg/s or kg m^2/s] linear damping.
#pragma once

#include <Eigen/Core>

namespace rov::core {

template <typename S, int N>
class DecoupledModel {
 public:
  using Scalar = S;
  static constexpr int kDof = N;
  static constexpr int kParams = 2 * N;
  using Vec = Eigen::Matrix<S, N, 1>;
  using ParamVec = Eigen::Matrix<S, kParams, 1>;
  using Regressor = Eigen::Matrix<S, N, kParams>;

  /// Identity kinematics: x' = J(x) q' with J = I. Always regular.
  struct Kinematics {
    [[nodiscard]] static bool regular() { return true; }
    /// Earth-frame rate x' = J q', eq (2).
    [[nodiscard]] static const Vec& to_earth(const Vec& qdot) { return qdot; }
    /// Vehicle-frame acceleration a_q = J^-1 (a_x - J' q'), eq (19).
    [[nodiscard]] static const Vec& accel_to_vehicle(const Vec& a_x, const Vec& /*qdot*/) { return a_x; }
    /// J^-1 s, the projection of an earth-frame error used by the update law, eq (28).
    [[nodiscard]] static const Vec& error_to_vehicle(const Vec& s) { return s; }
  };

  [[nodiscard]] static Kinematics kinematics(const Vec& /*x*/, const Vec& /*qdot*/) { return Kinematics{}; }

  /// Bias regressor of the disturbance bias (core/mrac.hpp): one generalized force per DOF, B = I.
  static void bias_regressor(const Kinematics& /*kin*/, Eigen::Matrix<S, N, N>& b) { b.setIdentity(); }

  /// Phi(x, q', a_q) such that Phi theta = M a_q + n(x, q'), eqs (16), (18), (48).
  static void regressor(const Vec& /*x*/, const Vec& qdot, const Vec& a_q, Regressor& phi) {
    phi.setZero();
    for (int i = 0; i < N; ++i) {
      phi(i, 2 * i) = a_q(i);
      phi(i, 2 * i + 1) = qdot(i);
    }
  }

  /// The model's own generalized force M a + n for a parameter vector (for tests and the
  /// simulator): tau_i = m_i a_i + d_i q'_i.
  [[nodiscard]] static Vec force(const ParamVec& theta, const Vec& qdot, const Vec& a) {
    Vec tau;
    for (int i = 0; i < N; ++i) {
      tau(i) = theta(2 * i) * a(i) + theta(2 * i + 1) * qdot(i);
    }
    return tau;
  }
};

}  // namespace rov::core
