#include "rov/config/six_dof.hpp"

#include <toml++/toml.h>

#include "rov/config/toml_reader.hpp"

namespace rov::config {

namespace {
constexpr double kDegToRad = 0.017453292519943295;

template <std::size_t N>
void copy_to(const std::vector<double>& v, std::array<double, N>& a) {
  for (std::size_t i = 0; i < N && i < v.size(); ++i) a[i] = v[i];
}
}  // namespace

void read_controller(TomlReader& r, const toml::table& c, const std::string& prefix, const std::string& file,
                     const VehicleDescription& vehicle, ControllerSettings& s) {
  r.only_keys(c, prefix,
              {"law",
               "bias",
               "pid",
               "dofs",
               "omega0_rad_s",
               "zeta",
               "reference_speed_max_m_s",
               "reference_rate_max_deg_s",
               "lambda_rad_s",
               "rmd",
               "rmd_t_m_s",
               "rmd_t_n_s",
               "rma",
               "normalize",
               "projection",
               "gamma_inv",
               "initial_estimate",
               "robust",
               "gate",
               "integral"});
  const std::string law = r.string(c, prefix, "law", std::string("paper"));
  if (law == "paper") {
    s.law = Law::kPaper;
  } else if (law == "disturbance") {
    s.law = Law::kDisturbance;
  } else if (law == "pid") {
    s.law = Law::kPid;
  } else if (r.ok()) {
    r.fail(c.get("law"), prefix + ".law", "unknown law '" + law + "' (paper, disturbance, pid)");
  }
  const auto dofs = r.strings(c, prefix, "dofs", std::nullopt);
  s.dof_mask = 0;
  for (const auto& d : dofs) {
    bool found = false;
    for (std::uint32_t i = 0; i < 6; ++i) {
      if (d == kDofNames[i]) {
        s.dof_mask |= 1U << i;
        found = true;
      }
    }
    if (!found && r.ok())
      r.fail(c.get("dofs"), prefix + ".dofs", "unknown DOF '" + d + "' (x, y, z, roll, pitch, yaw)");
  }
  if (r.ok() && s.dof_mask == 0) r.fail(c.get("dofs"), prefix + ".dofs", "no DOF to control");
  copy_to(r.numbers(c, prefix, "omega0_rad_s", 6, std::nullopt, 1e-3, 100.0), s.omega0);
  copy_to(r.numbers(c, prefix, "zeta", 6, std::vector<double>(6, 1.0), 0.05, 10.0), s.zeta);
  copy_to(r.numbers(c, prefix, "lambda_rad_s", 6, std::nullopt, 1e-3, 100.0), s.lambda);
  copy_to(r.numbers(c, prefix, "reference_speed_max_m_s", 3, std::vector<double>(3, 0.0), 0.0, 10.0),
          s.reference_speed_max_m_s);
  copy_to(r.numbers(c, prefix, "reference_rate_max_deg_s", 3, std::vector<double>(3, 0.0), 0.0, 1000.0),
          s.reference_rate_max_deg_s);
  s.rmd = r.boolean(c, prefix, "rmd", false);
  s.rmd_t_m_s = r.number(c, prefix, "rmd_t_m_s", 0.05, 0.0, 10.0);
  s.rmd_t_n_s = r.number(c, prefix, "rmd_t_n_s", 0.05, 1e-3, 10.0);
  s.rma = r.boolean(c, prefix, "rma", false);
  s.normalize = r.boolean(c, prefix, "normalize", true);
  s.projection = r.boolean(c, prefix, "projection", false);
  if (const toml::table* g = r.table(c, prefix, "gamma_inv", s.law != Law::kPid)) {
    const std::string pre = prefix + ".gamma_inv";
    r.only_keys(*g, pre, {"mass", "linear_damping", "quadratic_damping", "net_weight", "restoring_moment"});
    const auto m = r.numbers(*g, pre, "mass", 6, std::nullopt, 0.0, 1e9);
    const auto dl = r.numbers(*g, pre, "linear_damping", 6, std::nullopt, 0.0, 1e9);
    const auto dq = r.numbers(*g, pre, "quadratic_damping", 6, std::nullopt, 0.0, 1e9);
    const double nw = r.number(*g, pre, "net_weight", std::nullopt, 0.0, 1e9);
    const auto rm = r.numbers(*g, pre, "restoring_moment", 3, std::nullopt, 0.0, 1e9);
    for (std::size_t i = 0; i < 6; ++i) {
      s.gamma_inv[i] = m[i];
      s.gamma_inv[6 + i] = dl[i];
      s.gamma_inv[12 + i] = dq[i];
    }
    s.gamma_inv[18] = nw;
    for (std::size_t i = 0; i < 3; ++i) s.gamma_inv[19 + i] = rm[i];
  }
  if (const toml::table* rb = r.table(c, prefix, "robust", false)) {
    const std::string pre = prefix + ".robust";
    r.only_keys(*rb, pre, {"sigma_1_s", "e_mod_nu", "dead_zone"});
    s.sigma_1_s = r.number(*rb, pre, "sigma_1_s", 0.0, 0.0, 10.0);
    s.e_mod_nu = r.number(*rb, pre, "e_mod_nu", 0.0, 0.0, 100.0);
    copy_to(r.numbers(*rb, pre, "dead_zone", 6, std::vector<double>(6, 0.0), 0.0, 10.0), s.dead_zone);
  }
  if (const toml::table* g = r.ok() ? r.table(c, prefix, "gate", false) : nullptr) {
    const std::string pre = prefix + ".gate";
    r.only_keys(*g, pre, {"s_max", "window_s", "max_hold_s", "min_depth_m", "min_desat_scale"});
    copy_to(r.numbers(*g, pre, "s_max", 6, std::vector<double>(6, 0.0), 0.0, 100.0), s.gate_s_max);
    s.gate_window_s = r.number(*g, pre, "window_s", s.gate_window_s, 0.02, 60.0);
    s.gate_max_hold_s = r.number(*g, pre, "max_hold_s", 0.0, 0.0, 3600.0);
    s.gate_min_depth_m = r.number(*g, pre, "min_depth_m", 0.0, 0.0, 1000.0);
    s.gate_min_desat_scale = r.number(*g, pre, "min_desat_scale", 0.0, 0.0, 1.0);
  }
  if (const toml::table* b = r.ok() ? r.table(c, prefix, "bias", false) : nullptr) {
    const std::string pre = prefix + ".bias";
    if (s.law != Law::kDisturbance) r.fail(c.get("bias"), pre, "needs law = \"disturbance\"");
    r.only_keys(*b, pre, {"gamma_force", "gamma_moment", "force_max_n", "moment_max_n_m"});
    const auto f = r.numbers(*b, pre, "gamma_force", 3, std::nullopt, 0.0, 1e9);
    const auto m = r.numbers(*b, pre, "gamma_moment", 3, std::nullopt, 0.0, 1e9);
    for (std::size_t i = 0; i < 3 && i < f.size() && i < m.size(); ++i) {
      s.bias_gamma_inv[i] = f[i];
      s.bias_gamma_inv[3 + i] = m[i];
    }
    s.bias_force_max_n = r.number(*b, pre, "force_max_n", s.bias_force_max_n, 0.0, 1e4);
    s.bias_moment_max_n_m = r.number(*b, pre, "moment_max_n_m", s.bias_moment_max_n_m, 0.0, 1e3);
  } else if (r.ok() && s.law == Law::kDisturbance) {
    r.fail(nullptr, prefix + ".bias", "law = \"disturbance\" needs a [" + prefix + ".bias] table");
  }
  if (const toml::table* g = r.ok() ? r.table(c, prefix, "integral", false) : nullptr) {
    const std::string pre = prefix + ".integral";
    if (s.law == Law::kPid) r.fail(c.get("integral"), pre, "needs law = \"paper\" or \"disturbance\"");
    r.only_keys(*g, pre, {"force_max_n", "moment_max_n_m"});
    s.integral_force_max_n = r.number(*g, pre, "force_max_n", std::nullopt, 0.0, 1e4);
    s.integral_moment_max_n_m = r.number(*g, pre, "moment_max_n_m", std::nullopt, 0.0, 1e3);
    if (r.ok() && s.rmd) r.fail(c.get("integral"), pre, "needs rmd = false (RMD's filter is built for s of (23))");
  }
  if (const toml::table* p = r.ok() ? r.table(c, prefix, "pid", s.law == Law::kPid) : nullptr) {
    const std::string pre = prefix + ".pid";
    if (s.law != Law::kPid) r.fail(c.get("pid"), pre, "needs law = \"pid\"");
    r.only_keys(*p, pre, {"kp_outer", "outer_limit", "kp", "ki", "kd", "imax", "d_filter_hz"});
    copy_to(r.numbers(*p, pre, "kp_outer", 6, std::nullopt, 0.0, 1e3), s.pid_kp_outer);
    copy_to(r.numbers(*p, pre, "outer_limit", 6, std::nullopt, 0.0, 1e3), s.pid_outer_limit);
    copy_to(r.numbers(*p, pre, "kp", 6, std::nullopt, 0.0, 1e6), s.pid_kp);
    copy_to(r.numbers(*p, pre, "ki", 6, std::nullopt, 0.0, 1e6), s.pid_ki);
    copy_to(r.numbers(*p, pre, "kd", 6, std::nullopt, 0.0, 1e6), s.pid_kd);
    copy_to(r.numbers(*p, pre, "imax", 6, std::nullopt, 0.0, 1e4), s.pid_imax);
    s.pid_d_filter_hz = r.number(*p, pre, "d_filter_hz", 5.0, 0.1, 100.0);
  }
  s.estimate = vehicle;
  if (const toml::table* e = r.table(c, prefix, "initial_estimate", false)) {
    const std::string pre = prefix + ".initial_estimate";
    r.only_keys(*e, pre, {"vehicle", "mass_scale", "added_mass_scale", "damping_scale"});
    const std::string ref = r.string(*e, pre, "vehicle", std::string());
    s.est_mass_scale = r.number(*e, pre, "mass_scale", 1.0, 0.05, 20.0);
    s.est_added_mass_scale = r.number(*e, pre, "added_mass_scale", 1.0, 0.0, 20.0);
    s.est_damping_scale = r.number(*e, pre, "damping_scale", 1.0, 0.0, 20.0);
    if (r.ok() && !ref.empty()) {
      std::string verr;
      if (!load_vehicle(resolve_relative(file, ref), s.estimate, verr)) {
        r.fail(e->get("vehicle"), pre + ".vehicle", "in the vehicle file: " + verr);
      }
    }
  }
}

SixDofController::Config make_controller_config(const ControllerSettings& s, double dt_s) {
  rov::core::VehicleParams<double> est = s.estimate.params;
  est.mass_kg *= s.est_mass_scale;
  est.weight_n *= s.est_mass_scale;
  est.added_mass *= s.est_added_mass_scale;
  est.linear_damping *= s.est_damping_scale;
  est.quadratic_damping *= s.est_damping_scale;
  SixDofController::Config cfg;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    cfg.omega0_rad_s(i) = s.omega0[k];
    cfg.zeta(i) = s.zeta[k];
    cfg.lambda_rad_s(i) = s.lambda[k];
    cfg.ref_rate_max(i) = i < 3 ? s.reference_speed_max_m_s[k] : s.reference_rate_max_deg_s[k - 3] * kDegToRad;
    cfg.rmd_t_m_s(i) = s.rmd_t_m_s;
    cfg.rmd_t_n_s(i) = s.rmd_t_n_s;
  }
  for (int j = 0; j < SixDofModel::kParams; ++j) cfg.gamma_inv(j) = s.gamma_inv[static_cast<std::size_t>(j)];
  cfg.theta0 = SixDofModel::theta_of(est);
  cfg.controlled_mask = s.dof_mask;
  cfg.rmd_enabled = s.rmd;
  cfg.rma_enabled = s.rma;
  cfg.normalize = s.normalize;
  cfg.dt_nominal_s = dt_s;
  cfg.projection_enabled = s.projection;
  cfg.sigma_1_s.setConstant(s.sigma_1_s);
  cfg.e_mod_nu = s.e_mod_nu;
  for (int i = 0; i < 6; ++i) cfg.dead_zone(i) = s.dead_zone[static_cast<std::size_t>(i)];
  for (int i = 0; i < 6; ++i) cfg.gate_s_max(i) = s.gate_s_max[static_cast<std::size_t>(i)];
  cfg.gate_window_s = s.gate_window_s;
  cfg.gate_max_hold_s = s.gate_max_hold_s;
  cfg.pid_law = s.law == Law::kPid;
  // The integral's bound in the units of its force: M0_ii lambda_i^3 |I_i| <= force_max (x, y, z)
  // or moment_max (roll, pitch, yaw), M0 the prior's inertia (theta0's mass column).
  for (int i = 0; i < 6; ++i) {
    const double f = i < 3 ? s.integral_force_max_n : s.integral_moment_max_n_m;
    const double l = cfg.lambda_rad_s(i);
    const double m0 = cfg.theta0(SixDofModel::kMass + i);
    cfg.integral_max(i) = f > 0.0 && m0 > 0.0 ? f / (m0 * l * l * l) : 0.0;
  }
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    cfg.pid.kp_outer(i) = s.pid_kp_outer[k];
    cfg.pid.outer_limit(i) = s.pid_outer_limit[k];
    cfg.pid.kp(i) = s.pid_kp[k];
    cfg.pid.ki(i) = s.pid_ki[k];
    cfg.pid.kd(i) = s.pid_kd[k];
    cfg.pid.imax(i) = s.pid_imax[k];
  }
  cfg.pid.d_filter_hz = s.pid_d_filter_hz;
  if (s.law == Law::kDisturbance) {
    for (int i = 0; i < 6; ++i) {
      const double lim = i < 3 ? s.bias_force_max_n : s.bias_moment_max_n_m;
      cfg.bias_gamma_inv(i) = s.bias_gamma_inv[static_cast<std::size_t>(i)];
      cfg.bias_min(i) = -lim;
      cfg.bias_max(i) = lim;
    }
  }
  for (int j = 0; j < 6; ++j) {
    cfg.theta_min(j) = 0.25 * cfg.theta0(j);
    cfg.theta_max(j) = 4.0 * cfg.theta0(j);
  }
  for (int j = 6; j < 18; ++j) {
    cfg.theta_min(j) = 0.0;
    cfg.theta_max(j) = 4.0 * cfg.theta0(j) + 50.0;
  }
  cfg.theta_min(18) = -200.0;
  cfg.theta_max(18) = 200.0;
  for (int j = 19; j < 22; ++j) {
    cfg.theta_min(j) = -20.0;
    cfg.theta_max(j) = 20.0;
  }
  return cfg;
}

rov::core::AllocationError make_allocator(const VehicleDescription& v, std::uint32_t dof_mask,
                                          std::uint32_t failed_mask, SixDofAllocator& out) {
  const std::size_t p = v.thrusters.size();
  SixDofAllocator::ConfigMatrix b = SixDofAllocator::ConfigMatrix::Zero();
  SixDofAllocator::Thrusts f_min = SixDofAllocator::Thrusts::Constant(-1.0);
  SixDofAllocator::Thrusts f_max = SixDofAllocator::Thrusts::Constant(1.0);
  SixDofAllocator::Thrusts weights = SixDofAllocator::Thrusts::Ones();
  for (std::size_t j = 0; j < p && j < 8; ++j) {
    const auto& t = v.thrusters[j];
    const int c = static_cast<int>(j);
    if (((failed_mask >> j) & 1U) == 0U) {
      b.col(c) = rov::core::thruster_column<double>(Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]),
                                                    Eigen::Vector3d(t.direction[0], t.direction[1], t.direction[2]));
    }
    f_min(c) = -t.max_reverse_n;
    f_max(c) = t.max_forward_n;
    weights(c) = t.allocation_weight;
  }
  auto err = out.configure(b, static_cast<int>(p), f_min, f_max, weights, 0x3FU);
  if (err == rov::core::AllocationError::kRankDeficient) {
    err = out.configure(b, static_cast<int>(p), f_min, f_max, weights, dof_mask);
  }
  return err;
}

rov::core::ThrustCurve<double> thrust_curve(const ThrusterSpec& t) {
  rov::core::ThrustCurve<double> c;
  c.deadband = t.deadband;
  c.max_forward_n = t.max_forward_n;
  c.max_reverse_n = t.max_reverse_n;
  return c;
}

}  // namespace rov::config
