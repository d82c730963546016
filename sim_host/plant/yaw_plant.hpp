// Simplified ROV yaw dynamics of the case study, eq (46):  m psi'' + d psi' = tau,
// driven through the thruster model of Fig. 1 and integrated with classical RK4 on
// substeps of the control period. Within a substep the thruster force is the exact lag
// solution, evaluated at the RK4 stage times.
#pragma once

#include "thruster.hpp"

namespace rov::sim {

struct YawPlantParams {
  double inertia_kg_m2 = 400.0;    ///< m, moment of inertia incl. added inertia
  double damping_kg_m2_s = 100.0;  ///< d, linear yaw damping
  ThrusterParams thruster{};
};

struct YawState {
  double psi_rad = 0.0;  ///< heading, continuous (not wrapped)
  double r_rad_s = 0.0;  ///< yaw rate
};

class YawPlant {
 public:
  explicit YawPlant(const YawPlantParams& p) : p_(p), thruster_(p.thruster) {}

  /// Holds tau_c over dt_s and integrates with `substeps` RK4 steps.
  void advance(double tau_c, double dt_s, int substeps);

  [[nodiscard]] const YawState& state() const { return x_; }
  [[nodiscard]] double actual_torque() const { return thruster_.force(); }
  [[nodiscard]] const FirstOrderThruster& thruster() const { return thruster_; }
  [[nodiscard]] const YawPlantParams& params() const { return p_; }
  void set_state(const YawState& s) { x_ = s; }

 private:
  YawPlantParams p_;
  FirstOrderThruster thruster_;
  YawState x_{};
};

}  // namespace rov::sim
