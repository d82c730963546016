// Io policy for the 6-DOF controller: the full motion sample in (eta with a continuous
// heading, nu), the generalized force out through the thruster allocation (per-thruster
// setpoints in newtons, desaturated by scaling the whole wrench).
#pragma once

#include <cstdint>

#include "rov/core/allocation.hpp"
#include "rov/core/angle.hpp"
#include "rov/hal/hal.hpp"

namespace rov::hal {

template <class Controller, int P = static_cast<int>(kMaxThrusters)>
class SixDofIo {
 public:
  using Allocator = core::ThrusterAllocator<typename Controller::S, P>;
  using Wrench = typename Allocator::Wrench;

  /// required_mask: the MotionSample::valid_mask bits a sample must have to be used (default
  /// all 12; roll and pitch enter J(eta) even when not controlled). Components not required
  /// and not valid are taken as zero (e.g. position when only an attitude sensor exists and
  /// only attitude is controlled).
  explicit SixDofIo(const Allocator& alloc, std::uint16_t required_mask = 0x0FFFU)
      : alloc_(alloc), required_(required_mask) {}

  bool measurement(const MotionSample& s, typename Controller::Measurement& m) {
    if ((s.valid_mask & required_) != required_) {
      return false;
    }
    if (s.stamp_ns != last_stamp_ns_ || !unwrap_.started()) {
      psi_ = unwrap_.update(s.eta[5]);
      last_stamp_ns_ = s.stamp_ns;
    }
    using S = typename Controller::S;
    for (int i = 0; i < 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      m.x(i) = s.eta_valid(k) ? static_cast<S>(s.eta[k]) : S(0);
      m.qdot(i) = s.nu_valid(k) ? static_cast<S>(s.nu[k]) : S(0);
    }
    m.x(5) = static_cast<S>(psi_);
    return true;
  }

  /// The controller's command plus the feed-forward wrench, allocated and desaturated.
  void setpoints(const typename Controller::Command& cmd, ThrusterSetpoints& sp) {
    const Wrench tau = cmd.tau + feedforward_;
    allocate(tau, sp);
  }

  /// The feed-forward wrench alone (open loop: the controller does not step).
  void open_loop(ThrusterSetpoints& sp) { allocate(feedforward_, sp); }

  /// Body-frame wrench added to every command before allocation [N, N m] (zero by default).
  void set_feedforward(const Wrench& w) { feedforward_ = w; }
  [[nodiscard]] const Wrench& feedforward() const { return feedforward_; }

  /// Continuous heading of the last sample [rad].
  [[nodiscard]] double heading_rad() const { return psi_; }
  /// Desaturation scale of the last allocation (1: no thruster at its limit).
  [[nodiscard]] double last_scale() const { return scale_; }

 private:
  void allocate(const Wrench& tau, ThrusterSetpoints& sp) {
    typename Allocator::Thrusts f;
    scale_ = static_cast<double>(alloc_.allocate(tau, f));
    sp.count = static_cast<std::size_t>(alloc_.count());
    for (std::size_t j = 0; j < sp.count; ++j) sp.thrust[j] = static_cast<double>(f(static_cast<int>(j)));
  }

  const Allocator& alloc_;
  std::uint16_t required_;
  Wrench feedforward_ = Wrench::Zero();
  core::AngleUnwrapper<double> unwrap_{};
  double psi_ = 0.0;
  double scale_ = 1.0;
  std::int64_t last_stamp_ns_ = -1;
};

}  // namespace rov::hal
