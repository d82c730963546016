// The 6-DOF model the adaptive controller assumes, written linear in its parameters so
// that tau = M^ a_q + n^(eta, nu) = Phi(eta, nu, a_q) theta^ (eqs 16, 18).
//
// Structure: the vehicle of vehicle_model.hpp with the body origin at the centre of gravity
// (r_g = 0, as in the default BlueROV2 Heavy model) and diagonal inertia, added mass and
// damping. Then, with M_1 = diag(M_11, M_22, M_33) and M_2 = diag(M_44, M_55, M_66) the total
// (rigid-body plus added) diagonal masses, v = (u, v, w) and omega = (p, q, r):
//   C(nu) nu = [ omega x (M_1 v) ;  v x (M_1 v) + omega x (M_2 omega) ]
// (C_RB and C_A combined; v x (A_1 v) = v x (M_1 v) because v x m v = 0), so the Coriolis
// terms are linear in the same M_ii as the inertia terms.
//
// Parameter vector theta (22 entries), units in brackets:
//   theta[0..5]    M_11..M_66   total diagonal inertia incl. added mass [kg, kg m^2]
//   theta[6..11]   D_L,11..66   linear damping [N s/m, N m s/rad]
//   theta[12..17]  D_Q,11..66   quadratic damping [N s^2/m^2, N m s^2/rad^2]
//   theta[18]      W - B        net weight [N] (positive = heavy)
//   theta[19..21]  r_g W - r_b B  restoring-moment arm times force, x, y, z [N m]
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rov/core/kinematics.hpp"
#include "rov/core/vehicle_model.hpp"

namespace rov::core {

template <typename S>
class FossenRegressorModel {
 public:
  using Scalar = S;
  static constexpr int kDof = 6;
  static constexpr int kParams = 22;
  using Vec = Eigen::Matrix<S, 6, 1>;
  using ParamVec = Eigen::Matrix<S, kParams, 1>;
  using Regressor = Eigen::Matrix<S, 6, kParams>;
  using Kinematics = EulerKinematics<S>;

  static constexpr int kMass = 0;
  static constexpr int kLinearDamping = 6;
  static constexpr int kQuadraticDamping = 12;
  static constexpr int kNetWeight = 18;
  static constexpr int kRestoringMoment = 19;

  /// |cos(theta)| below min_cos_theta counts as the Euler singularity. The default,
  /// cos(85 deg), leaves 5 deg of margin around pitch +-90 deg.
  explicit FossenRegressorModel(S min_cos_theta = S(0.08715574274765817)) : min_cos_theta_(min_cos_theta) {}

  /// J(eta) needs nu too because the controller also uses J'(eta, nu) (eq 19).
  [[nodiscard]] Kinematics kinematics(const Vec& eta, const Vec& nu) const {
    return Kinematics(eta, nu, min_cos_theta_);
  }

  static void regressor(const Vec& eta, const Vec& nu, const Vec& a, Regressor& phi) {
    phi.setZero();
    const S u = nu(0), v = nu(1), w = nu(2), p = nu(3), q = nu(4), r = nu(5);
    // Inertia and Coriolis-centripetal terms, columns M_11..M_66.
    phi(0, 0) = a(0);
    phi(0, 2) = q * w;  // omega x (M_1 v), x row: q M_33 w - r M_22 v
    phi(0, 1) = -r * v;
    phi(1, 1) = a(1);
    phi(1, 0) = r * u;  // y row: r M_11 u - p M_33 w
    phi(1, 2) = -p * w;
    phi(2, 2) = a(2);
    phi(2, 1) = p * v;  // z row: p M_22 v - q M_11 u
    phi(2, 0) = -q * u;
    phi(3, 3) = a(3);
    phi(3, 2) = v * w;  // v x (M_1 v): (M_33 - M_22) v w
    phi(3, 1) = -v * w;
    phi(3, 5) = q * r;  // omega x (M_2 omega): (M_66 - M_55) q r
    phi(3, 4) = -q * r;
    phi(4, 4) = a(4);
    phi(4, 0) = u * w;  // (M_11 - M_33) u w
    phi(4, 2) = -u * w;
    phi(4, 3) = p * r;  // (M_44 - M_66) p r
    phi(4, 5) = -p * r;
    phi(5, 5) = a(5);
    phi(5, 1) = u * v;  // (M_22 - M_11) u v
    phi(5, 0) = -u * v;
    phi(5, 4) = p * q;  // (M_55 - M_44) p q
    phi(5, 3) = -p * q;
    // Damping.
    for (int i = 0; i < 6; ++i) {
      phi(i, kLinearDamping + i) = nu(i);
      phi(i, kQuadraticDamping + i) = std::fabs(nu(i)) * nu(i);
    }
    // Restoring forces, g(eta) of vehicle_model.hpp.
    const S cphi = std::cos(eta(3)), sphi = std::sin(eta(3));
    const S cth = std::cos(eta(4)), sth = std::sin(eta(4));
    phi(0, kNetWeight) = sth;
    phi(1, kNetWeight) = -cth * sphi;
    phi(2, kNetWeight) = -cth * cphi;
    const int bx = kRestoringMoment, by = kRestoringMoment + 1, bz = kRestoringMoment + 2;
    phi(3, by) = -cth * cphi;
    phi(3, bz) = cth * sphi;
    phi(4, bz) = sth;
    phi(4, bx) = cth * cphi;
    phi(5, bx) = -cth * sphi;
    phi(5, by) = -sth;
  }

  /// Bias regressor B of the disturbance bias (core/mrac.hpp): b^ = (f_n, f_e, f_d, m_x, m_y, m_z),
  /// an earth-fixed force [N] (NED) and a body moment [N m]; tau_bias = B b^ with
  /// B = diag(R(Theta)^T, I_3): the force rotated into the body force rows (R body-to-NED, eq 2),
  /// the moment as it is. A current's drag on a vehicle holding station is constant in the earth
  /// frame whatever the heading; the moment rows take what the restoring columns do not explain.
  static void bias_regressor(const Kinematics& kin, Eigen::Matrix<S, 6, 6>& b) {
    b.setZero();
    b.template topLeftCorner<3, 3>() = kin.rotation().transpose();
    b.template bottomRightCorner<3, 3>().setIdentity();
  }

  /// The parameter vector of a vehicle (its r_g enters only the restoring moments).
  static ParamVec theta_of(const VehicleParams<S>& v) {
    ParamVec th = ParamVec::Zero();
    for (int i = 0; i < 3; ++i) {
      th(kMass + i) = v.mass_kg + v.added_mass(i);
      th(kMass + 3 + i) = v.inertia_kg_m2(i) + v.added_mass(3 + i);
    }
    th.template segment<6>(kLinearDamping) = v.linear_damping;
    th.template segment<6>(kQuadraticDamping) = v.quadratic_damping;
    th(kNetWeight) = v.weight_n - v.buoyancy_n;
    th.template segment<3>(kRestoringMoment) = v.weight_n * v.r_g_m - v.buoyancy_n * v.r_b_m;
    return th;
  }

 private:
  S min_cos_theta_;
};

}  // namespace rov::core
