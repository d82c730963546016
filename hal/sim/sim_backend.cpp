#include "sim_backend.hpp"

#include "rov/core/angle.hpp"

namespace rov::hal::sim {

Status SimYawSensor::read(MotionSample& out) {
  if (silent_) {
    return Status::kNoData;
  }
  out = MotionSample{};
  out.stamp_ns = clock_.now_ns();
  out.eta[5] = core::wrap_pi(plant_.state().psi_rad);
  out.nu[5] = plant_.state().r_rad_s;
  out.valid_mask = static_cast<std::uint16_t>((1U << 5) | (1U << (6 + 5)));
  return Status::kOk;
}

Status SimYawActuator::write(const ThrusterSetpoints& sp) {
  if (sp.count != 1) {
    return Status::kBadArgument;
  }
  tau_c_ = sp.thrust[0];
  return Status::kOk;
}

Status SimVehicleSensor::read(MotionSample& out) {
  if (silent_) {
    return Status::kNoData;
  }
  out = MotionSample{};
  out.stamp_ns = clock_.now_ns();
  for (std::size_t i = 0; i < 6; ++i) {
    out.eta[i] = plant_.eta()(static_cast<int>(i));
    out.nu[i] = plant_.nu()(static_cast<int>(i));
  }
  out.eta[5] = core::wrap_pi(out.eta[5]);
  out.valid_mask = 0x0FFFU;
  return Status::kOk;
}

Status SimThrusterBank::write(const ThrusterSetpoints& sp) {
  if (sp.count != curves_.size()) {
    return Status::kBadArgument;
  }
  last_ = sp;
  for (std::size_t j = 0; j < kMaxThrusters; ++j) {
    u_[j] = j < curves_.size() ? curves_[j].command(sp.thrust[j]) : 0.0;
  }
  plant_.command(u_);
  return Status::kOk;
}

}  // namespace rov::hal::sim
