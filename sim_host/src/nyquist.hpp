// Fig. 7: Nyquist curves of the output-error transfer function of the yaw case with
// thruster dynamics and RMD.
//
// With the true parameters in the control law (16)/(48) and a parameter-error input
// w = phi theta~, the yaw plant (46) behind the thruster lag 1/(T_a s + 1) gives, for the
// heading error e = psi - psi_d,
//   D(s) e = w,   D(s) = T_a m s^3 + (m + T_a d) s^2 + 2 m lambda s + m lambda^2,
// and the adaptation error (45) is s' = (s + lambda) R(s) e with the RMD filter
// R(s) = (T_m s + 1)/(T_n s + 1). The output-error transfer function is therefore
//   H_oe(s) = (s + lambda) R / D(s),
// where R is taken as the implemented discrete filter R_d(e^{j w h}) (core/rmd_filter.hpp),
// so the curves show what the firmware actually does. T_n = T_m gives R = 1 (no RMD).
#pragma once

#include <complex>
#include <vector>

namespace rov::sim {

struct NyquistPoint {
  double t_n_s;
  double omega_rad_s;
  std::complex<double> h;  ///< m * H_oe(j omega), dimensionless scale of Fig. 7
};

struct NyquistSettings {
  double m = 400.0, d = 100.0, lambda = 0.25, t_a = 1.0, t_m = 1.0, h = 0.02;
  int points = 400;
  double omega_min = 1e-3;  ///< up to the Nyquist frequency pi/h
};

/// The discrete RMD filter's frequency response R_d(e^{j omega h}) from its coefficients.
std::complex<double> rmd_discrete_response(double t_m, double t_n, double h, double omega);

std::vector<NyquistPoint> nyquist_curves(const NyquistSettings& s, const std::vector<double>& t_n_values);

}  // namespace rov::sim
