// Zero heap allocations in the controller step: 100 000 steps with RMD, RMA and projection
// on, counted by a global operator new / malloc hook (tests/support/alloc_counter.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "rov/core/allocation.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"

namespace {

TEST(AllocationCounter, SeesAllocations) {
  const auto before = rov::test::allocation_count();
  auto v = std::make_unique<std::vector<int>>(100, 1);
  EXPECT_GE(rov::test::allocation_count() - before, 2U) << "the hook must count, or the zero below proves nothing";
  if (rov::test::malloc_hooked()) {
    const auto b2 = rov::test::allocation_count();
    void* p = std::malloc(64);
    asm volatile("" : : "g"(p) : "memory");  // keep the compiler from eliding malloc/free
    EXPECT_EQ(rov::test::allocation_count() - b2, 1U);
    std::free(p);
  }
}

template <int N>
void run_steps_without_allocating() {
  using C = rov::core::MracController<rov::core::DecoupledModel<double, N>>;
  typename C::Config cfg;
  cfg.gamma_inv.setConstant(100.0);
  cfg.theta0.setConstant(50.0);
  cfg.rmd_enabled = true;
  cfg.rma_enabled = true;
  cfg.rma_tau_max.setConstant(20.0);
  cfg.projection_enabled = true;
  cfg.theta_min.setConstant(1.0);
  cfg.theta_max.setConstant(1000.0);
  C c;
  ASSERT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  typename C::Measurement m;
  typename C::Reference r;
  const auto before = rov::test::allocation_count();
  int valid = 0;
  double rma_active = 0;
  for (int k = 0; k < 100000; ++k) {
    const double t = 0.02 * k;
    for (int i = 0; i < N; ++i) {
      m.x(i) = std::sin(0.1 * t + i);
      m.qdot(i) = 0.1 * std::cos(0.1 * t + i);
      r.r(i) = (k / 1500) % 2 == 0 ? 4.0 : -4.0;
    }
    const auto cmd = c.step(m, r, 0.02);
    valid += cmd.valid ? 1 : 0;
    rma_active += c.f_a()(0) < 1.0 ? 1.0 : 0.0;
  }
  const auto after = rov::test::allocation_count();
  EXPECT_EQ(after - before, 0U);
  EXPECT_EQ(valid, 100000);
  EXPECT_GT(rma_active, 0.0) << "RMA never engaged: the run did not exercise it";
}

TEST(NoAllocation, YawStepWithEveryOptionOn) { run_steps_without_allocating<1>(); }
TEST(NoAllocation, SixDofStepWithEveryOptionOn) { run_steps_without_allocating<6>(); }

// The 6-DOF step: Fossen regressor, Euler kinematics, RMA through the thruster allocation,
// RMD, projection, then the allocation with desaturation: nothing allocates.
TEST(NoAllocation, SixDofFossenStepWithAllocationAndEveryOptionOn) {
  using Model = rov::core::FossenRegressorModel<double>;
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  Alloc alloc;
  Alloc::ConfigMatrix b;
  const double s = std::sqrt(0.5);
  b << s, s, -s, -s, 0, 0, 0, 0,                               //
      -s, s, -s, s, 0, 0, 0, 0,                                //
      0, 0, 0, 0, -1, -1, -1, -1,                              //
      0.06, -0.06, 0.06, -0.06, -0.218, 0.218, -0.218, 0.218,  //
      0.06, 0.06, -0.06, -0.06, 0.12, 0.12, -0.12, -0.12,      //
      -0.1888, 0.1888, 0.1888, -0.1888, 0, 0, 0, 0;
  ASSERT_EQ(alloc.configure(b, 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                            Alloc::Thrusts::Ones(), 0x3F),
            rov::core::AllocationError::kOk);
  C::Config cfg;
  cfg.gamma_inv.setConstant(10.0);
  cfg.theta0.setConstant(5.0);
  cfg.rmd_enabled = true;
  cfg.rma_enabled = true;
  cfg.projection_enabled = true;
  cfg.theta_min.setConstant(-100.0);
  cfg.theta_max.setConstant(100.0);
  C c(Model{}, rov::core::AllocationSaturation<double, 8>(&alloc));
  ASSERT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  C::Measurement m;
  C::Reference r;
  Alloc::Thrusts f;
  const auto before = rov::test::allocation_count();
  int valid = 0, desaturated = 0;
  for (int k = 0; k < 100000; ++k) {
    const double t = 0.02 * k;
    for (int i = 0; i < 6; ++i) {
      m.x(i) = 0.3 * std::sin(0.05 * t + i);
      m.qdot(i) = 0.1 * std::cos(0.05 * t + i);
      r.r(i) = (k / 1500) % 2 == 0 ? 1.0 : -1.0;
    }
    const auto cmd = c.step(m, r, 0.02);
    valid += cmd.valid ? 1 : 0;
    desaturated += alloc.allocate(cmd.tau, f) < 1.0 ? 1 : 0;
  }
  EXPECT_EQ(rov::test::allocation_count() - before, 0U);
  EXPECT_EQ(valid, 100000);
  EXPECT_GT(desaturated, 0) << "desaturation never engaged: the run did not exercise it";
}

}  // namespace
