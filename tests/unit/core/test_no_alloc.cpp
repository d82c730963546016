// Zero heap allocations in the controller step: 100 000 steps with RMD, RMA and projection
// on, counted by a global operator new / malloc hook (tests/support/alloc_counter.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "rov/core/decoupled_model.hpp"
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

}  // namespace
