// Bare-metal image of the controller core for a Cortex-M7 (single-precision float build).
//
// Proves three things at build time (see CMakeLists.txt): the float instantiations of the
// core templates compile clean under -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion
// -Werror for the target; they link freestanding (no libstdc++, newlib-nano, no heap, no
// exceptions, no stdio); and how much flash and RAM they take.
//
// main() configures a 1-DOF yaw controller (the paper's Section 5 constants, RMD, RMA and
// projection on) and a 6-DOF controller for the BlueROV2 Heavy with RMA through the 8-thruster
// allocation, then runs one step of each per loop iteration on a fixed input read through
// volatile sources, writing every output to volatile sinks so the linker keeps all of it.
#include "rov/core/allocation.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"

#include <cstdint>

// No SIMD on a Cortex-M: Eigen must pick its scalar path (it does with the defaults; the
// toolchain defines no __ARM_NEON).
#ifdef EIGEN_VECTORIZE
#error "Eigen vectorization is not expected on Cortex-M"
#endif

namespace rov::core {
// Every member of the shipped float instantiations is compiled (and so warning-checked),
// not only what main() calls; --gc-sections drops what the image does not use.
template class MracController<DecoupledModel<float, 1>>;
template class MracController<FossenRegressorModel<float>, AllocationSaturation<float, 8>>;
template class ThrusterAllocator<float, 8>;
}  // namespace rov::core

namespace {

using Yaw = rov::core::MracController<rov::core::DecoupledModel<float, 1>>;
using Allocator = rov::core::ThrusterAllocator<float, 8>;
using SixDof =
    rov::core::MracController<rov::core::FossenRegressorModel<float>, rov::core::AllocationSaturation<float, 8>>;

// Fixed inputs, read through volatile so that nothing is constant-folded away.
volatile float g_in_yaw[3] = {0.1F, 0.02F, 1.0F};  // psi [rad], r [rad/s], reference [rad]
volatile float g_in_eta[6] = {0.5F, -0.2F, 1.0F, 0.02F, -0.03F, 0.4F};
volatile float g_in_nu[6] = {0.2F, 0.05F, -0.02F, 0.01F, 0.0F, 0.03F};
volatile float g_in_dt = 0.02F;

// Outputs.
volatile float g_sink_yaw;
volatile float g_sink_tau[6];
volatile float g_sink_f[8];
volatile float g_sink_k;
volatile std::uint32_t g_sink_status;

// Static storage: the controller state shows up in .bss (RAM use), not on the stack.
Yaw g_yaw;
Allocator g_alloc;
SixDof g_six(rov::core::FossenRegressorModel<float>{}, rov::core::AllocationSaturation<float, 8>(&g_alloc));

void configure_yaw() {
  Yaw::Config c;
  c.omega0_rad_s.setConstant(0.25F);
  c.zeta.setConstant(1.0F);
  c.lambda_rad_s.setConstant(0.25F);
  c.gamma_inv << 1000.0F, 100.0F;
  c.theta0 << 200.0F, 50.0F;
  c.rmd_enabled = true;
  c.rmd_t_m_s.setConstant(1.0F);
  c.rmd_t_n_s.setConstant(0.05F);
  c.rma_enabled = true;
  c.rma_tau_max.setConstant(150.0F);
  c.projection_enabled = true;
  c.theta_min << 10.0F, 1.0F;
  c.theta_max << 5000.0F, 1000.0F;
  g_sink_status = static_cast<std::uint32_t>(g_yaw.configure(c));
}

// BlueROV2 Heavy geometry (sim_host/vehicles/bluerov2_heavy.toml): T1-T4 horizontal at
// 45 deg, T5-T8 vertical; T200 limits 51.4 N forward, 39.9 N reverse.
void configure_six_dof() {
  constexpr float kPos[8][3] = {{0.156F, 0.111F, 0.085F},   {0.156F, -0.111F, 0.085F}, {-0.156F, 0.111F, 0.085F},
                                {-0.156F, -0.111F, 0.085F}, {0.120F, 0.218F, 0.0F},    {0.120F, -0.218F, 0.0F},
                                {-0.120F, 0.218F, 0.0F},    {-0.120F, -0.218F, 0.0F}};
  constexpr float kS = 0.70710678F;
  constexpr float kDir[8][3] = {{kS, -kS, 0.0F},     {kS, kS, 0.0F},      {-kS, -kS, 0.0F},    {-kS, kS, 0.0F},
                                {0.0F, 0.0F, -1.0F}, {0.0F, 0.0F, -1.0F}, {0.0F, 0.0F, -1.0F}, {0.0F, 0.0F, -1.0F}};
  Allocator::ConfigMatrix b;
  for (int j = 0; j < 8; ++j) {
    const Eigen::Vector3f r(kPos[j][0], kPos[j][1], kPos[j][2]);
    const Eigen::Vector3f e(kDir[j][0], kDir[j][1], kDir[j][2]);
    b.col(j) = rov::core::thruster_column<float>(r, e);
  }
  const auto a = g_alloc.configure(b, 8, Allocator::Thrusts::Constant(-39.9F), Allocator::Thrusts::Constant(51.4F),
                                   Allocator::Thrusts::Ones(), 0x3FU);

  SixDof::Config c;
  c.omega0_rad_s.setConstant(0.5F);
  c.lambda_rad_s.setConstant(0.5F);
  c.gamma_inv.setConstant(10.0F);
  c.theta0.setConstant(10.0F);
  c.rmd_enabled = true;
  c.rmd_t_m_s.setConstant(0.05F);
  c.rmd_t_n_s.setConstant(0.02F);
  c.rma_enabled = true;
  c.rma_tau_max.setConstant(100.0F);
  c.projection_enabled = true;
  c.theta_min.setConstant(-1000.0F);
  c.theta_max.setConstant(1000.0F);
  g_sink_status = static_cast<std::uint32_t>(a) | (static_cast<std::uint32_t>(g_six.configure(c)) << 8U);
}

}  // namespace

int main() {
  configure_yaw();
  configure_six_dof();
  for (;;) {
    const float dt = g_in_dt;

    Yaw::Measurement my;
    my.x(0) = g_in_yaw[0];
    my.qdot(0) = g_in_yaw[1];
    Yaw::Reference ry;
    ry.r(0) = g_in_yaw[2];
    const Yaw::Command cy = g_yaw.step(my, ry, dt);
    g_sink_yaw = cy.tau(0);

    SixDof::Measurement m6;
    SixDof::Reference r6;
    for (int i = 0; i < 6; ++i) {
      m6.x(i) = g_in_eta[i];
      m6.qdot(i) = g_in_nu[i];
      r6.r(i) = 0.0F;
    }
    const SixDof::Command c6 = g_six.step(m6, r6, dt);
    Allocator::Thrusts f;
    g_sink_k = g_alloc.allocate(c6.tau, f);
    for (int i = 0; i < 6; ++i) g_sink_tau[i] = c6.tau(i);
    for (int j = 0; j < 8; ++j) g_sink_f[j] = f(j);
    g_sink_status =
        static_cast<std::uint32_t>(cy.faults.bits()) | (static_cast<std::uint32_t>(c6.faults.bits()) << 16U);
  }
}
