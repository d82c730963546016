// Reference model decomposition (RMD) of one degree of freedom, eqs (38)-(45).
//
// With A(s) = T_n s + 1 (38), B_1 = 1 (39), B_2 = (T_n - T_m) s (40) the compensated model
// output is y_d' = A^-1 B_1 y_d + A^-1 B_2 y and the adaptation error (45) is
//
//   s' = y - y_d' = ((T_m s + 1) y - y_d) / (T_n s + 1).
//
// Writing (T_m s + 1)/(T_n s + 1) = T_m/T_n + (1 - T_m/T_n) L(s) with the first-order lag
// L(s) = 1/(T_n s + 1), the filter is
//
//   s' = (T_m/T_n) y + (1 - T_m/T_n) L[y] - L[y_d].
//
// Discretization: L is discretized exactly for inputs that are linear between samples
// (first-order hold, the ramp-invariant transform). With a = exp(-h/T_n) the solution of
// T_n z' + z = u over one step with u ramping from u_k to u_{k+1} is
//
//   z_{k+1} = a z_k + b1 u_k + b0 u_{k+1},  b0 = 1 - (T_n/h)(1 - a),  b1 = (T_n/h)(1 - a) - a,
//
// i.e. L(z) = (b0 z + b1)/(z - a). Unlike the zero-order-hold (step-invariant) transform it
// has no half-sample delay, so its frequency response stays close to the continuous one
// up to a good fraction of the Nyquist frequency. The step size h is fixed at configure
// time (the loop period); a step with another dt re-derives the coefficients.
#pragma once

#include <cmath>

namespace rov::core {

template <typename S>
struct FirstOrderHoldLag {
  S a{0};
  S b0{1};
  S b1{0};

  /// Coefficients for L(s) = 1/(T s + 1) at step h (T > 0, h > 0).
  static FirstOrderHoldLag make(S time_constant_s, S h_s) {
    FirstOrderHoldLag c;
    const S ratio = h_s / time_constant_s;
    c.a = std::exp(-ratio);
    // (T/h)(1 - a) = (1 - e^{-x})/x with x = h/T; use expm1 to keep precision for small x.
    const S one_minus_a_over_x = -std::expm1(-ratio) / ratio;
    c.b0 = S(1) - one_minus_a_over_x;
    c.b1 = one_minus_a_over_x - c.a;
    return c;
  }
};

template <typename S>
class RmdFilter {
 public:
  /// T_m [s] >= 0: estimate of the thruster time constant T_a; T_n [s] > 0; h [s] > 0.
  void configure(S t_m_s, S t_n_s, S h_s) {
    t_m_ = t_m_s;
    t_n_ = t_n_s;
    h_ = h_s;
    lag_ = FirstOrderHoldLag<S>::make(t_n_s, h_s);
    initialized_ = false;
  }

  void reset() { initialized_ = false; }

  /// One sample: y and y_d at this instant, h the time since the previous sample [s].
  /// Returns s' of eq (45). The first sample after reset() starts the lags at rest
  /// (L[y] = y, L[y_d] = y_d), so s' = y - y_d there.
  S update(S y, S y_d, S h_s) {
    if (!initialized_) {
      ly_ = y;
      lyd_ = y_d;
      initialized_ = true;
    } else {
      if (h_s != h_) {
        h_ = h_s;
        lag_ = FirstOrderHoldLag<S>::make(t_n_, h_s);
      }
      ly_ = lag_.a * ly_ + lag_.b1 * y_prev_ + lag_.b0 * y;
      lyd_ = lag_.a * lyd_ + lag_.b1 * yd_prev_ + lag_.b0 * y_d;
    }
    y_prev_ = y;
    yd_prev_ = y_d;
    const S k = t_m_ / t_n_;
    return k * y + (S(1) - k) * ly_ - lyd_;
  }

  [[nodiscard]] const FirstOrderHoldLag<S>& lag() const { return lag_; }
  [[nodiscard]] S t_m() const { return t_m_; }
  [[nodiscard]] S t_n() const { return t_n_; }

 private:
  S t_m_{0};
  S t_n_{1};
  S h_{0};
  FirstOrderHoldLag<S> lag_{};
  S ly_{0};
  S lyd_{0};
  S y_prev_{0};
  S yd_prev_{0};
  bool initialized_{false};
};

}  // namespace rov::core
