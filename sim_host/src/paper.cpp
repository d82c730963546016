#include "paper.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "atomic_file.hpp"
#include "csv_writer.hpp"
#include "rov/core/decoupled_model.hpp"
#include "rov/core/mrac.hpp"
#include "rov/hal/control_cycle.hpp"
#include "rov/hal/yaw_io.hpp"
#include "sim_backend.hpp"
#include "yaw_plant.hpp"

namespace rov::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using YawController = core::MracController<core::DecoupledModel<double, 1>>;
}  // namespace

const char* const kCaseCsvHeader = "t,r,psi_d,psi,tau_c,tau,m_hat,d_hat,f_a";

const std::array<PaperCase, 6>& paper_cases() {
  static const std::array<PaperCase, 6> cases{{
      {1, "I", "No thruster dynamics nor saturation", 0.0, kInf, false, false},
      {2, "II", "Thruster dynamics, no compensation", 1.0, kInf, false, false},
      {3, "III", "Thruster dynamics, compensation by RMD", 1.0, kInf, true, false},
      {4, "IV", "Thruster saturation, no compensation", 0.0, 150.0, false, false},
      {5, "V", "Thruster saturation, compensation by RMA", 0.0, 150.0, false, true},
      {6, "VI", "Thruster dynamics and saturation, RMD and RMA", 1.0, 150.0, true, true},
  }};
  return cases;
}

double square_wave(const PaperSettings& s, double t_s) {
  const double phase = std::fmod(t_s, s.ref_period_s);
  return phase < 0.5 * s.ref_period_s ? s.ref_amplitude_rad : -s.ref_amplitude_rad;
}

CaseResult run_paper_case(const PaperCase& c, const PaperSettings& s) {
  YawPlantParams pp;
  pp.inertia_kg_m2 = s.m_kg_m2;
  pp.damping_kg_m2_s = s.d_kg_m2_s;
  pp.thruster.time_constant_s = c.t_a_s;
  pp.thruster.max_force = c.tau_max_n_m;
  YawPlant plant(pp);

  YawController::Config cfg;
  cfg.omega0_rad_s.setConstant(s.omega0_rad_s);
  cfg.zeta.setConstant(s.zeta);
  cfg.lambda_rad_s.setConstant(s.lambda_rad_s);
  cfg.gamma_inv << s.gamma_inv_m, s.gamma_inv_d;
  cfg.theta0 << s.m_hat0, s.d_hat0;
  cfg.normalize = true;
  cfg.rmd_enabled = c.rmd;
  cfg.rmd_t_m_s.setConstant(s.t_m_s);
  cfg.rmd_t_n_s.setConstant(s.t_n_s);
  cfg.rma_enabled = c.rma;
  cfg.rma_tau_max.setConstant(std::isfinite(c.tau_max_n_m) ? c.tau_max_n_m : 1.0);
  cfg.dt_nominal_s = s.dt_s;
  YawController ctrl;
  CaseResult res;
  if (ctrl.configure(cfg) != core::ConfigError::kOk) {
    return res;  // the constants above are valid; an invalid set yields no rows
  }

  hal::sim::SimClock clock;
  hal::sim::SimYawSensor sensor(plant, clock);
  hal::sim::SimYawActuator actuator;
  hal::YawIo<YawController> io;
  hal::ControlCycle<YawController, hal::YawIo<YawController>> cycle(ctrl, io, sensor, actuator, 3);

  const auto steps = static_cast<long>(std::llround(s.duration_s / s.dt_s));
  const auto dt_ns = static_cast<std::int64_t>(std::llround(s.dt_s * 1e9));
  res.rows.reserve(static_cast<std::size_t>(steps));
  double sum_e2 = 0.0;
  double sum_tau2 = 0.0;
  long saturated = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * s.dt_s;
    YawController::Reference ref;
    ref.r(0) = square_wave(s, t);
    const auto theta = ctrl.theta_hat();
    cycle.run_once(ref, s.dt_s);
    const double tau_c = actuator.commanded();
    CaseRow row{t,        ref.r(0), ctrl.x_d()(0), plant.state().psi_rad, tau_c, plant.actual_torque(),
                theta(0), theta(1), ctrl.f_a()(0)};
    res.rows.push_back(row);
    const double e = row.psi - row.psi_d;
    sum_e2 += e * e;
    sum_tau2 += tau_c * tau_c;
    if (std::fabs(tau_c) > c.tau_max_n_m) ++saturated;
    if (std::fabs(tau_c) > res.summary.max_abs_tau_c) res.summary.max_abs_tau_c = std::fabs(tau_c);
    plant.advance(tau_c, s.dt_s, s.substeps);
    clock.advance_ns(dt_ns);
  }
  const double n = static_cast<double>(steps > 0 ? steps : 1);
  res.summary.m_hat_final = ctrl.theta_hat()(0);
  res.summary.d_hat_final = ctrl.theta_hat()(1);
  res.summary.rms_error_rad = std::sqrt(sum_e2 / n);
  res.summary.rms_tau_c = std::sqrt(sum_tau2 / n);
  res.summary.saturated_share = static_cast<double>(saturated) / n;
  return res;
}

std::string write_case_csv(const std::string& path, const std::vector<CaseRow>& rows) {
  AtomicFile f(path);
  if (!f.ok()) return f.error();
  CsvWriter w(f.get());
  w.text(kCaseCsvHeader).end_row();
  for (const auto& r : rows) {
    w.num(r.t).num(r.r).num(r.psi_d).num(r.psi).num(r.tau_c).num(r.tau).num(r.m_hat).num(r.d_hat).num(r.f_a).end_row();
  }
  (void)w.flush();  // a short write stays in ferror(), which commit() reports
  return f.commit();
}

}  // namespace rov::sim
