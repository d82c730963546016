#include "vehicle_plant.hpp"

#include <Eigen/LU>
#include <cmath>

#include "rov/core/kinematics.hpp"

namespace rov::sim {

VehiclePlant::VehiclePlant(const rov::core::VehicleParams<double>& params, std::vector<PlantThruster> thrusters)
    : model_(params), m_inv_(model_.mass_matrix().inverse()), thr_(std::move(thrusters)) {
  if (thr_.size() > kMaxThrusters) thr_.resize(kMaxThrusters);
}

void VehiclePlant::command(const std::array<double, kMaxThrusters>& u) {
  for (std::size_t j = 0; j < thr_.size(); ++j) {
    target_[j] = thr_[j].curve.thrust(std::isfinite(u[j]) ? u[j] : 0.0);
    if (!(thr_[j].time_constant_s > 0.0)) force_[j] = target_[j];
  }
}

double VehiclePlant::force_after(std::size_t j, double t) const {
  const double tc = thr_[j].time_constant_s;
  if (!(tc > 0.0)) return target_[j];
  return target_[j] + (force_[j] - target_[j]) * std::exp(-t / tc);
}

VehiclePlant::Vec6 VehiclePlant::wrench() const {
  Vec6 w = Vec6::Zero();
  for (std::size_t j = 0; j < thr_.size(); ++j) w += thr_[j].column * force_[j];
  return w;
}

void VehiclePlant::derivative(const Vec6& eta, const Vec6& nu, double t, Vec6& eta_dot, Vec6& nu_dot) const {
  Vec6 tau = Vec6::Zero();
  for (std::size_t j = 0; j < thr_.size(); ++j) tau += thr_[j].column * force_after(j, t);
  eta_dot = rov::core::EulerKinematics<double>(eta, nu, 1e-6).to_earth(nu);
  nu_dot = m_inv_ * (tau - model_.n(eta, nu));
}

void VehiclePlant::advance(double dt_s, int substeps) {
  if (singular_) return;
  if (substeps < 1) substeps = 1;
  const double h = dt_s / substeps;
  for (int k = 0; k < substeps; ++k) {
    if (std::fabs(std::cos(eta_(4))) < 1e-6) {
      singular_ = true;
      return;
    }
    Vec6 e1, n1, e2, n2, e3, n3, e4, n4;
    derivative(eta_, nu_, 0.0, e1, n1);
    derivative(eta_ + 0.5 * h * e1, nu_ + 0.5 * h * n1, 0.5 * h, e2, n2);
    derivative(eta_ + 0.5 * h * e2, nu_ + 0.5 * h * n2, 0.5 * h, e3, n3);
    derivative(eta_ + h * e3, nu_ + h * n3, h, e4, n4);
    eta_ += h / 6.0 * (e1 + 2.0 * e2 + 2.0 * e3 + e4);
    nu_ += h / 6.0 * (n1 + 2.0 * n2 + 2.0 * n3 + n4);
    for (std::size_t j = 0; j < thr_.size(); ++j) force_[j] = force_after(j, h);
  }
}

}  // namespace rov::sim
