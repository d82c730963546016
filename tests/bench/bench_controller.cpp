// Google Benchmark: one controller step (N = 1 and N = 6, same template, RMD + RMA +
// projection on) and one whole 600 s paper case without plotting.
#include <benchmark/benchmark.h>

#include <cmath>

#include "paper.hpp"
#include "rov/core/allocation.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/switched_law.hpp"
#include "scenario.hpp"

namespace {

template <int N>
void BM_ControllerStep(benchmark::State& state) {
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
  if (c.configure(cfg) != rov::core::ConfigError::kOk) {
    state.SkipWithError("configure failed");
    return;
  }
  // Inputs are precomputed so the loop times the step alone.
  constexpr int kSamples = 3000;
  static typename C::Measurement m[kSamples];
  static typename C::Reference r[kSamples];
  for (int k = 0; k < kSamples; ++k) {
    const double t = 0.02 * k;
    for (int i = 0; i < N; ++i) {
      m[k].x(i) = 0.5 * std::sin(0.1 * t + i);
      m[k].qdot(i) = 0.05 * std::cos(0.1 * t + i);
      r[k].r(i) = k < kSamples / 2 ? 4.0 : -4.0;
    }
  }
  int k = 0;
  for (auto _ : state) {
    auto cmd = c.step(m[k], r[k], 0.02);
    benchmark::DoNotOptimize(cmd);
    k = k + 1 == kSamples ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_TEMPLATE(BM_ControllerStep, 1);
BENCHMARK_TEMPLATE(BM_ControllerStep, 6);

void BM_PaperCase600s(benchmark::State& state) {
  const auto& c = rov::sim::paper_cases()[static_cast<std::size_t>(state.range(0) - 1)];
  for (auto _ : state) {
    auto res = rov::sim::run_paper_case(c, rov::sim::PaperSettings{});
    benchmark::DoNotOptimize(res.summary);
  }
  state.counters["steps"] = 30000;
}
BENCHMARK(BM_PaperCase600s)->Arg(1)->Arg(6)->Unit(benchmark::kMillisecond);

// The 6-DOF step of the firmware: Fossen regressor, Euler kinematics, RMA through the
// allocation, RMD, projection, then allocation and desaturation of the 8 thrusters.
/// The lawn-mower scenario's vehicle and its 8-thruster allocation (false: skipped with the error).
bool heavy_allocation(benchmark::State& state, rov::sim::ScenarioSpec& spec,
                      rov::core::ThrusterAllocator<double, 8>& alloc) {
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  std::string err;
  if (!rov::sim::load_scenario(std::string(ROV_SCENARIO_DIR) + "/lawnmower.toml", spec, err)) {
    state.SkipWithError(err.c_str());
    return false;
  }
  Alloc::ConfigMatrix b = Alloc::ConfigMatrix::Zero();
  Alloc::Thrusts lo, hi;
  for (int j = 0; j < 8; ++j) {
    const auto& t = spec.vehicle.thrusters[static_cast<std::size_t>(j)];
    b.col(j) = rov::core::thruster_column<double>(Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]),
                                                  Eigen::Vector3d(t.direction[0], t.direction[1], t.direction[2]));
    lo(j) = -t.max_reverse_n;
    hi(j) = t.max_forward_n;
  }
  if (alloc.configure(b, 8, lo, hi, Alloc::Thrusts::Ones(), 0x3F) != rov::core::AllocationError::kOk) {
    state.SkipWithError("allocation");
    return false;
  }
  return true;
}

/// Steps c over 3000 varied samples, each command allocated to the 8 thrusters.
template <class C>
void six_dof_step_loop(benchmark::State& state, C& c, rov::core::ThrusterAllocator<double, 8>& alloc) {
  constexpr int kSamples = 3000;
  static typename C::Measurement m[kSamples];
  static typename C::Reference r[kSamples];
  for (int k = 0; k < kSamples; ++k) {
    for (int i = 0; i < 6; ++i) {
      m[k].x(i) = 0.3 * std::sin(0.001 * k + i);
      m[k].qdot(i) = 0.1 * std::cos(0.001 * k + i);
      r[k].r(i) = k < kSamples / 2 ? 1.0 : -1.0;
    }
  }
  typename rov::core::ThrusterAllocator<double, 8>::Thrusts f;
  int k = 0;
  for (auto _ : state) {
    auto cmd = c.step(m[k], r[k], 0.02);
    benchmark::DoNotOptimize(alloc.allocate(cmd.tau, f));
    benchmark::DoNotOptimize(f);
    k = k + 1 == kSamples ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_SixDofStepWithAllocation(benchmark::State& state) {
  using Model = rov::core::FossenRegressorModel<double>;
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  rov::sim::ScenarioSpec spec;
  Alloc alloc;
  if (!heavy_allocation(state, spec, alloc)) return;
  C::Config cfg;
  cfg.gamma_inv.setConstant(10.0);
  cfg.theta0 = Model::theta_of(spec.vehicle.params);
  cfg.rmd_enabled = true;
  cfg.rma_enabled = true;
  cfg.projection_enabled = true;
  cfg.theta_min = -1e3 * C::ParamVec::Ones();
  cfg.theta_max = 1e3 * C::ParamVec::Ones();
  C c(Model{}, rov::core::AllocationSaturation<double, 8>(&alloc));
  if (c.configure(cfg) != rov::core::ConfigError::kOk) {
    state.SkipWithError("configure");
    return;
  }
  six_dof_step_loop(state, c, alloc);
}
BENCHMARK(BM_SixDofStepWithAllocation);

// The same step through the seam the firmware flies (core/switched_law.hpp, [controller] law):
// Arg 0 the paper's law, 1 the disturbance bias (6 more parameters, B = diag(R^T, I)), 2 the
// cascaded PID baseline, 3 the bias with the reference limits (rov_firmware.toml's options),
// 4 the bias, the limits and the integral action (RMD off, which the integral needs).
// README "In a current": the ratios of 1, 3 and 4 to BM_SixDofStepWithAllocation.
void BM_SixDofLawStep(benchmark::State& state) {
  using Model = rov::core::FossenRegressorModel<double>;
  using Alloc = rov::core::ThrusterAllocator<double, 8>;
  using C = rov::core::SwitchedLaw<Model, rov::core::AllocationSaturation<double, 8>>;
  rov::sim::ScenarioSpec spec;
  Alloc alloc;
  if (!heavy_allocation(state, spec, alloc)) return;
  C::Config cfg;
  cfg.gamma_inv.setConstant(10.0);
  cfg.theta0 = Model::theta_of(spec.vehicle.params);
  cfg.rmd_enabled = true;
  cfg.rma_enabled = true;
  cfg.projection_enabled = true;
  cfg.theta_min = -1e3 * C::ParamVec::Ones();
  cfg.theta_max = 1e3 * C::ParamVec::Ones();
  if (state.range(0) == 1 || state.range(0) >= 3) {
    cfg.bias_gamma_inv << 3000.0, 3000.0, 0.0, 20.0, 20.0, 50.0;
    cfg.bias_min.setConstant(-100.0);
    cfg.bias_max.setConstant(100.0);
  }
  if (state.range(0) >= 3) cfg.ref_rate_max << 0.25, 0.25, 0.25, 0.35, 0.35, 0.35;
  if (state.range(0) == 4) {
    cfg.rmd_enabled = false;
    cfg.integral_max << 0.3, 0.3, 0.4, 0.15, 0.15, 0.15;
  }
  if (state.range(0) == 2) {
    cfg.pid_law = true;
    cfg.pid.ki.setConstant(1.0);
    cfg.pid.kd.setConstant(0.5);
  }
  C c(Model{}, rov::core::AllocationSaturation<double, 8>(&alloc));
  if (c.configure(cfg) != rov::core::ConfigError::kOk) {
    state.SkipWithError("configure");
    return;
  }
  six_dof_step_loop(state, c, alloc);
}
BENCHMARK(BM_SixDofLawStep)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4);

// The whole 6-DOF closed loop (controller, allocation, plant with 8 thruster lags, RK4 at
// 10 substeps per 20 ms), as a multiple of real time: "x_realtime" = simulated s per wall s.
void BM_ScenarioLawnmower(benchmark::State& state) {
  rov::sim::ScenarioSpec spec;
  std::string err;
  if (!rov::sim::load_scenario(std::string(ROV_SCENARIO_DIR) + "/lawnmower.toml", spec, err)) {
    state.SkipWithError(err.c_str());
    return;
  }
  for (auto _ : state) {
    auto res = rov::sim::run_scenario(spec, rov::sim::ScenarioOptions{});
    benchmark::DoNotOptimize(res.summary);
  }
  state.counters["x_realtime"] = benchmark::Counter(spec.duration_s, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ScenarioLawnmower)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
