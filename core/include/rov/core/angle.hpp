// Angle helpers: wrapping and a continuous (unwrapped) heading from wrapped samples.
#pragma once

#include <cmath>

namespace rov::core {

template <typename S>
constexpr S kPi = S(3.14159265358979323846);

/// Wraps an angle to [-pi, pi) [rad].
template <typename S>
[[nodiscard]] S wrap_pi(S angle_rad) {
  const S two_pi = S(2) * kPi<S>;
  S a = std::fmod(angle_rad + kPi<S>, two_pi);
  if (a < S(0)) {
    a += two_pi;
  }
  return a - kPi<S>;
}

/// Turns a wrapped angle stream into a continuous one: each new sample is placed within
/// pi of the previous output. The controller works on the continuous heading so that a
/// reference of 350 deg after 10 deg means a 340 deg turn only if asked for.
template <typename S>
class AngleUnwrapper {
 public:
  /// Next continuous angle [rad] for a wrapped sample [rad].
  S update(S wrapped_rad) {
    if (!started_) {
      started_ = true;
      out_ = wrapped_rad;
      return out_;
    }
    out_ += wrap_pi(wrapped_rad - wrap_pi(out_));
    return out_;
  }
  void reset() { started_ = false; }
  [[nodiscard]] bool started() const { return started_; }
  [[nodiscard]] S value() const { return out_; }

 private:
  S out_{0};
  bool started_{false};
};

}  // namespace rov::core
