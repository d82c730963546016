#include "nyquist.hpp"

#include <cmath>

#include "rov/core/rmd_filter.hpp"

namespace rov::sim {

std::complex<double> rmd_discrete_response(double t_m, double t_n, double h, double omega) {
  const auto lag = core::FirstOrderHoldLag<double>::make(t_n, h);
  const std::complex<double> z = std::polar(1.0, omega * h);
  const std::complex<double> l = (lag.b0 * z + lag.b1) / (z - lag.a);
  const double k = t_m / t_n;
  return k + (1.0 - k) * l;
}

std::vector<NyquistPoint> nyquist_curves(const NyquistSettings& s, const std::vector<double>& t_n_values) {
  std::vector<NyquistPoint> out;
  const double w_max = M_PI / s.h;
  for (double t_n : t_n_values) {
    for (int i = 0; i < s.points; ++i) {
      const double f = static_cast<double>(i) / static_cast<double>(s.points - 1);
      const double w = s.omega_min * std::pow(w_max / s.omega_min, f);
      const std::complex<double> jw(0.0, w);
      const std::complex<double> d = s.t_a * s.m * jw * jw * jw + (s.m + s.t_a * s.d) * jw * jw +
                                     2.0 * s.m * s.lambda * jw + s.m * s.lambda * s.lambda;
      const std::complex<double> h = (jw + s.lambda) * rmd_discrete_response(s.t_m, t_n, s.h, w) / d;
      out.push_back({t_n, w, s.m * h});
    }
  }
  return out;
}

}  // namespace rov::sim
