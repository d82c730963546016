// Second-order reference model of one degree of freedom, eqs (34)-(35), with the RMA
// factor f_a scaling the model acceleration (Fig. 5, eq 33):
//
//   x_d'' = f_a * ( omega_0^2 (r - x_d) - 2 zeta omega_0 x_d' )          (34) with Fig. 5
//   y_d   = x_d' + lambda x_d                                             (35)
//
// Discretization: over one step the reference r and the factor f_a are held constant
// (zero-order hold), so the model is the linear time-invariant system
//   d/dt [e; v] = A [e; v],  e = x_d - r,  v = x_d',
//   A = [[0, 1], [-f_a omega_0^2, -2 f_a zeta omega_0]],
// whose exact solution is [e; v](t+h) = expm(A h) [e; v](t). expm of a 2x2 matrix has the
// closed form (Cayley-Hamilton)
//   expm(A h) = e^{mu h} ( c I + s (A - mu I) ),   mu = tr(A)/2,  delta^2 = mu^2 - det(A),
//   c = cosh(delta h), s = sinh(delta h)/delta    (delta^2 > 0; cos/sin when delta^2 < 0),
// evaluated with its Taylor series when |delta^2 h^2| is small (this covers the critically
// damped case zeta = 1, f_a = 1 where delta = 0). No integration error is made.
//
// Input shaping (optional, off by default): the r the model sees may be rate limited, r_s
// moving toward the commanded r by at most rate * h per step (shape()). This is a command
// pre-filter, not a change of (34): the model stays linear and exact, and the adaptive law's
// error dynamics do not see it (r is exogenous to them). With zeta >= 1 and f_a = 1 it bounds
// the model's rate: x_d' is r_s' filtered by w0^2 / (s^2 + 2 zeta w0 s + w0^2), whose impulse
// response is nonnegative for zeta >= 1 (two real poles) with unit area, so
// |x_d'| <= max |r_s'| = rate; and x_d'' is bounded by the L1 norm of s w0^2 / (s + w0)^2's
// impulse response times rate, 2 w0 rate / e ~ 0.74 w0 rate at zeta = 1. Fossen (2011,
// Handbook of Marine Craft Hydrodynamics and Motion Control, the guidance chapter's reference
// models; section number not checked here) bounds a
// reference model's velocity with saturating elements inside the model; limiting its input
// gives the same bound and keeps the closed-form discretization. RMA's f_a < 1 lowers the
// effective damping (zeta sqrt(f_a)) and may let x_d' overshoot the rate a little while a
// thruster saturates.
#pragma once

#include <cmath>

namespace rov::core {

template <typename S>
struct ReferenceModelState {
  S x_d{0};     ///< desired position/angle [m or rad]
  S xdot_d{0};  ///< desired rate [m/s or rad/s]
  S r_s{0};     ///< shaped (rate-limited) input r of the last step [m or rad]
};

template <typename S>
class ReferenceModel2 {
 public:
  /// omega0 [rad/s] > 0, zeta [-] > 0; checked by the controller's configure().
  void set_parameters(S omega0_rad_s, S zeta) {
    omega0_ = omega0_rad_s;
    zeta_ = zeta;
  }

  /// Rate limit of the input r [m/s or rad/s]; 0 (the default): none, r passes unchanged.
  /// Checked (finite, >= 0) by the controller's configure().
  void set_rate_limit(S rate) { rate_ = rate; }

  /// This step's shaped input: st.r_s moved toward r by at most rate * h (h [s]), stored
  /// in st and returned. Without a limit it is r itself, bit for bit. Set st.r_s where the
  /// model state is (re)started so the shaped input starts where the model does.
  S shape(ReferenceModelState<S>& st, S r, S h) const {
    if (!(rate_ > S(0))) {
      st.r_s = r;
      return r;
    }
    const S max_step = rate_ * h;
    const S d = r - st.r_s;
    st.r_s += d > max_step ? max_step : (d < -max_step ? -max_step : d);
    return st.r_s;
  }

  /// Model acceleration for the current state, eq (34) scaled by f_a (Fig. 5) [m/s^2 or rad/s^2].
  [[nodiscard]] S acceleration(const ReferenceModelState<S>& st, S r, S f_a) const {
    return f_a * (omega0_ * omega0_ * (r - st.x_d) - S(2) * zeta_ * omega0_ * st.xdot_d);
  }

  /// Advances the state by h seconds with r and f_a held (exact, see the header comment).
  void propagate(ReferenceModelState<S>& st, S r, S f_a, S h) const {
    const S k = f_a * omega0_ * omega0_;        // -A(1,0)
    const S c2 = S(2) * f_a * zeta_ * omega0_;  // -A(1,1)
    const S mu = -c2 / S(2);
    const S delta2 = mu * mu - k;
    const S z = delta2 * h * h;
    S c;
    S s;  // s = sinh(delta h) / delta (or its limits)
    if (std::fabs(z) < S(1e-4)) {
      // Series: c = 1 + z/2 + z^2/24 + z^3/720, s = h (1 + z/6 + z^2/120 + z^3/5040).
      c = S(1) + z * (S(1) / S(2) + z * (S(1) / S(24) + z / S(720)));
      s = h * (S(1) + z * (S(1) / S(6) + z * (S(1) / S(120) + z / S(5040))));
    } else if (delta2 > S(0)) {
      const S d = std::sqrt(delta2);
      c = std::cosh(d * h);
      s = std::sinh(d * h) / d;
    } else {
      const S d = std::sqrt(-delta2);
      c = std::cos(d * h);
      s = std::sin(d * h) / d;
    }
    const S g = std::exp(mu * h);
    // expm(A h) = g * (c I + s (A - mu I)), A - mu I = [[-mu, 1], [-k, -c2 - mu]].
    const S e11 = g * (c - s * mu);
    const S e12 = g * s;
    const S e21 = -g * s * k;
    const S e22 = g * (c + s * (-c2 - mu));
    const S e = st.x_d - r;
    const S v = st.xdot_d;
    st.x_d = r + e11 * e + e12 * v;
    st.xdot_d = e21 * e + e22 * v;
  }

  [[nodiscard]] S omega0() const { return omega0_; }
  [[nodiscard]] S zeta() const { return zeta_; }
  [[nodiscard]] S rate_limit() const { return rate_; }

 private:
  S omega0_{1};
  S zeta_{1};
  S rate_{0};
};

}  // namespace rov::core
