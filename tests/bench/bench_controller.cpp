// Google Benchmark: one controller step (N = 1 and N = 6, same template, RMD + RMA +
// projection on) and one whole 600 s paper case without plotting.
#include <benchmark/benchmark.h>

#include <cmath>

#include "paper.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/mrac.hpp"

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

}  // namespace

BENCHMARK_MAIN();
