// Reference model adjustment (RMA), eq (33):
//
//   f_a,i = min( tau_max,i / |tau_c,i| , 1 )
//
// The factor scales the reference-model acceleration (Fig. 5), so that tracking the
// desired state asks for less control action while the actuator would saturate.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace rov::core {

/// eq (33) for one channel. tau_max [N or N m] > 0; tau_c the commanded value. A zero or
/// non-finite command gives 1 (no adjustment: the caller's non-finite guard handles it).
template <typename S>
[[nodiscard]] S rma_factor(S tau_max, S tau_c) {
  const S mag = std::fabs(tau_c);
  if (!(mag > tau_max) || !std::isfinite(mag)) {
    return S(1);
  }
  return tau_max / mag;
}

/// Per-DOF limits: eq (33) applied to each generalized force with its own tau_max. This is
/// the paper's case (one actuator per DOF, B = I).
template <typename S, int N>
struct BoxSaturation {
  using Vec = Eigen::Matrix<S, N, 1>;
  void factors(const Vec& tau, const Vec& tau_max, Vec& f_a) const {
    for (int i = 0; i < N; ++i) {
      f_a(i) = rma_factor(tau_max(i), tau(i));
    }
  }
};

}  // namespace rov::core
