// Skew-symmetric matrix S(a) with S(a) b = a x b (Fossen's notation), shared by the
// kinematics and the rigid-body model.
#pragma once

#include <Eigen/Core>

namespace rov::core {

template <typename S>
[[nodiscard]] Eigen::Matrix<S, 3, 3> skew(const Eigen::Matrix<S, 3, 1>& a) {
  Eigen::Matrix<S, 3, 3> m;
  m << S(0), -a(2), a(1),  //
      a(2), S(0), -a(0),   //
      -a(1), a(0), S(0);
  return m;
}

}  // namespace rov::core
