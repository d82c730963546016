// Io policy for the paper's single-DOF yaw controller: heading and yaw rate in, one yaw
// torque out (the case study's single actuator, Fig. 1).
#pragma once

#include "rov/core/angle.hpp"
#include "rov/hal/hal.hpp"

namespace rov::hal {

template <class Controller>
class YawIo {
 public:
  /// Needs a valid heading (eta[5]) and yaw rate (nu[5]). The wrapped heading becomes a
  /// continuous angle so the controller never sees a 2 pi jump.
  bool measurement(const MotionSample& s, typename Controller::Measurement& m) {
    if (!s.eta_valid(5) || !s.nu_valid(5)) {
      return false;
    }
    if (s.stamp_ns != last_stamp_ns_ || !unwrap_.started()) {
      psi_ = unwrap_.update(s.eta[5]);
      last_stamp_ns_ = s.stamp_ns;
    }
    using S = typename Controller::S;
    m.x(0) = static_cast<S>(psi_);
    m.qdot(0) = static_cast<S>(s.nu[5]);
    return true;
  }

  void setpoints(const typename Controller::Command& cmd, ThrusterSetpoints& sp) const {
    sp.count = 1;
    sp.thrust[0] = static_cast<double>(cmd.tau(0));
  }

  /// Continuous heading of the last sample [rad].
  [[nodiscard]] double heading_rad() const { return psi_; }

 private:
  core::AngleUnwrapper<double> unwrap_{};
  double psi_ = 0.0;
  std::int64_t last_stamp_ns_ = -1;
};

}  // namespace rov::hal
