#include "campaign.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "atomic_file.hpp"
#include "csv_writer.hpp"
#include "rov/config/six_dof.hpp"
#include "rov/config/toml_reader.hpp"
#include "run_plot.hpp"
#include "scenario.hpp"

namespace rov::sim {

namespace {

constexpr const char* kUsage =
    "usage: rov_sim campaign FILE --out DIR [--run K] [--shard K/N] [--jobs J] [--no-plot]\n"
    "       rov_sim campaign FILE --out DIR --merge [--no-plot]\n"
    "  Monte-Carlo campaign (sim_host/src/campaign.hpp): N runs of a scenario, each with every variant of the\n"
    "  update law; runs K = 0..N-1. --run K: that run alone, and its scenario CSV at every step "
    "(DIR/run-K-VARIANT.csv); --shard K/N: the runs with index = K mod N\n"
    "  (K = 0..N-1); --merge: the summary of every runs*.csv in DIR. --jobs: parallel runs (default: cores).\n";

/// A drawn quantity: fixed, uniform [lo, hi] or normal (mean, std).
struct Dist {
  enum class Kind { kNone, kFixed, kUniform, kNormal } kind = Kind::kNone;
  double a = 0.0, b = 0.0;
};

struct Variant {
  std::string name;
  double sigma_1_s = 0.0, e_mod_nu = 0.0;
  std::array<double, 6> dead_zone{};
  bool has_robust = false;  ///< one of sigma_1_s, e_mod_nu, dead_zone given
  std::optional<bool> projection;
  /// `controller = FILE`: that file's [controller] table (law, gains, bias, pid, robust) replaces
  /// the scenario's; the scenario's dofs and the drawn initial-estimate scales stay.
  std::string controller_file;
  std::optional<config::ControllerSettings> controller;
};

struct Campaign {
  std::string file, name, scenario;
  long runs = 1;
  std::uint64_t seed = 1;
  std::optional<double> duration_s;
  double repeat_setpoints_s = 0.0, split_s = -1.0;
  Dist current_speed, current_direction, plant_mass_scale, est_added_mass_scale, est_damping_scale;
  Dist esc_stuck_at, esc_stuck_thrust;  ///< both given: each run has one stuck ESC (thruster drawn uniformly)
  std::vector<Variant> variants;
};

/// splitmix64 (Steele, Lea and Flood 2014): run seeds from the campaign seed and the index.
std::uint64_t mix(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (index + 1U);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

/// Portable draws (the same numbers on every standard library): uniform from the top 53 bits
/// of splitmix64, normal by Box-Muller.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    state_ = mix(state_, 0U);
    return static_cast<double>(state_ >> 11U) * (1.0 / 9007199254740992.0);
  }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  double draw(const Dist& d, double fallback) {
    // Every quantity consumes two numbers whatever its kind, so adding one to a file does not
    // shift the draws of the others.
    const double u = uniform(), n = normal();
    switch (d.kind) {
      case Dist::Kind::kNone:
        return fallback;
      case Dist::Kind::kFixed:
        return d.a;
      case Dist::Kind::kUniform:
        return d.a + (d.b - d.a) * u;
      case Dist::Kind::kNormal:
        return d.a + d.b * n;
    }
    return fallback;
  }

 private:
  std::uint64_t state_;
};

Dist read_dist(config::TomlReader& r, const toml::table& t, const std::string& key, double lo, double hi) {
  Dist d;
  const toml::node* n = t.get(key);
  if (n == nullptr || !r.ok()) return d;
  const std::string k = "draw." + key;
  auto in_range = [&](double v) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream m;
      m << "out of range [" << lo << ", " << hi << "]: " << v;
      r.fail(n, k, m.str());
    }
  };
  if (const auto v = n->value<double>()) {
    d = {Dist::Kind::kFixed, *v, 0.0};
    in_range(*v);
  } else if (const toml::array* a = n->as_array()) {
    if (a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>()) {
      r.fail(n, k, "a uniform range is [lo, hi]");
      return d;
    }
    d = {Dist::Kind::kUniform, *(*a)[0].value<double>(), *(*a)[1].value<double>()};
    in_range(d.a);
    in_range(d.b);
    if (r.ok() && d.a > d.b) r.fail(n, k, "needs lo <= hi");
  } else if (const toml::table* nt = n->as_table()) {
    r.only_keys(*nt, k, {"mean", "std"});
    d = {Dist::Kind::kNormal, r.number(*nt, k, "mean", std::nullopt, lo, hi),
         r.number(*nt, k, "std", std::nullopt, 0.0, (hi - lo) / 4.0)};
  } else {
    r.fail(n, k, "a number, [lo, hi] or {mean = m, std = s}");
  }
  return d;
}

bool load_campaign(const std::string& path, Campaign& out, std::string& error) {
  config::TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  r.only_keys(root, "", {"campaign", "draw", "variant"});
  Campaign c;
  c.file = path;
  if (const toml::table* t = r.table(root, "", "campaign", true)) {
    r.only_keys(*t, "campaign", {"name", "scenario", "runs", "seed", "duration_s", "repeat_setpoints_s", "split_s"});
    c.name = r.string(*t, "campaign", "name", std::nullopt);
    c.scenario = config::resolve_relative(path, r.string(*t, "campaign", "scenario", std::nullopt));
    c.runs = static_cast<long>(r.integer(*t, "campaign", "runs", std::nullopt, 1, 1000000));
    c.seed = static_cast<std::uint64_t>(r.integer(*t, "campaign", "seed", 1, 0, INT64_MAX));
    if (t->contains("duration_s")) c.duration_s = r.number(*t, "campaign", "duration_s", std::nullopt, 1.0, 1e6);
    c.repeat_setpoints_s = r.number(*t, "campaign", "repeat_setpoints_s", 0.0, 0.0, 1e6);
    c.split_s = r.number(*t, "campaign", "split_s", -1.0, -1.0, 1e6);
  }
  if (const toml::table* d = r.ok() ? r.table(root, "", "draw", false) : nullptr) {
    r.only_keys(*d, "draw",
                {"current_speed_m_s", "current_direction_deg", "plant_mass_scale", "estimate_added_mass_scale",
                 "estimate_damping_scale", "esc_stuck_at_s", "esc_stuck_thrust_n"});
    c.current_speed = read_dist(r, *d, "current_speed_m_s", 0.0, 5.0);
    c.current_direction = read_dist(r, *d, "current_direction_deg", -360.0, 360.0);
    c.plant_mass_scale = read_dist(r, *d, "plant_mass_scale", 0.1, 10.0);
    c.est_added_mass_scale = read_dist(r, *d, "estimate_added_mass_scale", 0.0, 20.0);
    c.est_damping_scale = read_dist(r, *d, "estimate_damping_scale", 0.0, 20.0);
    c.esc_stuck_at = read_dist(r, *d, "esc_stuck_at_s", 0.0, 1e6);
    c.esc_stuck_thrust = read_dist(r, *d, "esc_stuck_thrust_n", -1e3, 1e3);
    if (r.ok() && (c.esc_stuck_at.kind == Dist::Kind::kNone) != (c.esc_stuck_thrust.kind == Dist::Kind::kNone)) {
      r.fail(d->get(c.esc_stuck_at.kind == Dist::Kind::kNone ? "esc_stuck_thrust_n" : "esc_stuck_at_s"), "draw",
             "esc_stuck_at_s and esc_stuck_thrust_n go together");
    }
  }
  const auto vs = r.ok() ? r.tables(root, "", "variant", true) : std::vector<const toml::table*>{};
  for (std::size_t i = 0; i < vs.size() && r.ok(); ++i) {
    const std::string pre = "variant[" + std::to_string(i) + "]";
    r.only_keys(*vs[i], pre, {"name", "controller", "sigma_1_s", "e_mod_nu", "dead_zone", "projection"});
    Variant v;
    v.has_robust = vs[i]->contains("sigma_1_s") || vs[i]->contains("e_mod_nu") || vs[i]->contains("dead_zone");
    if (vs[i]->contains("controller")) {
      v.controller_file = config::resolve_relative(path, r.string(*vs[i], pre, "controller", std::nullopt));
    }
    v.name = r.string(*vs[i], pre, "name", std::nullopt);
    v.sigma_1_s = r.number(*vs[i], pre, "sigma_1_s", 0.0, 0.0, 10.0);
    v.e_mod_nu = r.number(*vs[i], pre, "e_mod_nu", 0.0, 0.0, 100.0);
    const auto dz = r.numbers(*vs[i], pre, "dead_zone", 6, std::vector<double>(6, 0.0), 0.0, 10.0);
    for (std::size_t k = 0; k < 6 && k < dz.size(); ++k) v.dead_zone[k] = dz[k];
    if (vs[i]->contains("projection")) v.projection = r.boolean(*vs[i], pre, "projection", std::nullopt);
    const bool bad_name =
        v.name.empty() || v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos;
    if (r.ok() && bad_name) r.fail(vs[i]->get("name"), pre + ".name", "use a-z, 0-9, _ and - only");
    for (const auto& o : c.variants) {
      if (r.ok() && o.name == v.name) r.fail(vs[i]->get("name"), pre + ".name", "'" + v.name + "' twice");
    }
    c.variants.push_back(v);
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = std::move(c);
  return true;
}

/// What one run drew.
struct RunDraw {
  long run = 0;
  std::uint64_t seed = 0;
  double current_speed = 0, current_direction = 0, plant_mass_scale = 1, est_added_mass_scale = 1,
         est_damping_scale = 1;
  long stuck_thruster = -1;  ///< 0-based; -1: no stuck ESC in this run
  double stuck_at_s = 0, stuck_thrust_n = 0;
};

RunDraw draw_run(const Campaign& c, const ScenarioSpec& base, long k) {
  RunDraw d;
  d.run = k;
  d.seed = mix(c.seed, static_cast<std::uint64_t>(k));
  Draws g(mix(d.seed, 100U));
  d.current_speed = std::clamp(g.draw(c.current_speed, base.current.speed_m_s), 0.0, 5.0);
  d.current_direction = g.draw(c.current_direction, base.current.direction_deg);
  d.plant_mass_scale = std::clamp(g.draw(c.plant_mass_scale, base.plant_mass_scale), 0.1, 10.0);
  d.est_added_mass_scale = std::clamp(g.draw(c.est_added_mass_scale, base.controller.est_added_mass_scale), 0.0, 20.0);
  d.est_damping_scale = std::clamp(g.draw(c.est_damping_scale, base.controller.est_damping_scale), 0.0, 20.0);
  // Drawn after the others (which do not move when a file adds these).
  const double which = g.draw(Dist{Dist::Kind::kUniform, 0.0, 1.0}, 0.0);
  d.stuck_at_s = g.draw(c.esc_stuck_at, 0.0);
  d.stuck_thrust_n = g.draw(c.esc_stuck_thrust, 0.0);
  const auto p = static_cast<long>(base.vehicle.thrusters.size());
  if (c.esc_stuck_at.kind != Dist::Kind::kNone && p > 0) {
    d.stuck_thruster = std::min(p - 1, static_cast<long>(which * static_cast<double>(p)));
  }
  return d;
}

ScenarioSpec spec_for(const Campaign& c, const ScenarioSpec& base, const RunDraw& d, const Variant& v) {
  ScenarioSpec s = base;
  s.environment_seed = mix(d.seed, 1U);
  s.sensors.seed = mix(d.seed, 2U);
  s.current.speed_m_s = d.current_speed;
  s.current.direction_deg = d.current_direction;
  s.plant_mass_scale = d.plant_mass_scale;
  if (v.controller) {
    const config::ControllerSettings keep = s.controller;
    s.controller = *v.controller;
    s.controller.dof_mask = keep.dof_mask;
    s.controller.estimate = keep.estimate;
    s.controller.est_mass_scale = keep.est_mass_scale;
    s.controller.gate_min_depth_m = keep.gate_min_depth_m;  // the scenario's owner-side gates
    s.controller.gate_min_desat_scale = keep.gate_min_desat_scale;
  }
  s.controller.est_added_mass_scale = d.est_added_mass_scale;
  s.controller.est_damping_scale = d.est_damping_scale;
  if (!v.controller || v.has_robust) {
    s.controller.sigma_1_s = v.sigma_1_s;
    s.controller.e_mod_nu = v.e_mod_nu;
    s.controller.dead_zone = v.dead_zone;
  }
  if (v.projection) s.controller.projection = *v.projection;
  if (d.stuck_thruster >= 0) {
    EscStuckFault f;
    f.thruster = static_cast<std::size_t>(d.stuck_thruster);
    f.t_s = std::max(0.0, d.stuck_at_s);
    f.thrust_n = d.stuck_thrust_n;
    s.esc.stuck.insert(s.esc.stuck.begin(), f);  // the first fault: its detection is reported
  }
  if (c.duration_s) s.duration_s = *c.duration_s;
  if (c.repeat_setpoints_s > 0.0 && !base.setpoints.empty()) {
    s.setpoints.clear();
    for (int rep = 0; static_cast<double>(rep) * c.repeat_setpoints_s < s.duration_s; ++rep) {
      for (auto sp : base.setpoints) {
        if (sp.t_s >= c.repeat_setpoints_s) break;
        sp.t_s += static_cast<double>(rep) * c.repeat_setpoints_s;
        s.setpoints.push_back(sp);
      }
    }
  }
  return s;
}

/// The parameters reported by name (index into theta, Fossen regressor order).
struct NamedParam {
  const char* name;
  std::size_t index;
};
constexpr NamedParam kNamed[] = {{"M11", 0},   {"M22", 1},   {"M33", 2}, {"M66", 5},
                                 {"DQ11", 12}, {"DQ22", 13}, {"WmB", 18}};
constexpr const char* kDofs[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/// One row of runs.csv.
struct RunRow {
  RunDraw draw;
  std::string variant;
  bool completed = false;
  std::string failure;
  std::array<double, 6> rms{}, late_rms{}, late_max{}, early_max{};
  double sat_share = 0.0, late_sat_share = 0.0;
  double drift_rel_max = 0.0;
  long at_bound = 0;      ///< adapted parameters that reached a projection bound
  long end_at_bound = 0;  ///< ... that end at a bound their simulated value is not on (bias: any bound)
  std::array<double, 7> final_named{}, drift_named{}, true_named{}, peak_named{};
  bool burst = false;
  std::uint32_t dofs = 0;
  long esc_false_trips = 0;
  double esc_detect_s = -1.0;
  double esc_max_healthy_score_s = 0.0;
};

std::vector<std::string> run_header() {
  std::vector<std::string> h{"run",
                             "variant",
                             "seed",
                             "current_speed_m_s",
                             "current_direction_deg",
                             "plant_mass_scale",
                             "estimate_added_mass_scale",
                             "estimate_damping_scale",
                             "completed",
                             "dofs"};
  for (const char* d : kDofs) h.push_back(std::string("rms_") + d);
  for (const char* d : kDofs) h.push_back(std::string("late_rms_") + d);
  for (const char* d : kDofs) h.push_back(std::string("late_max_") + d);
  for (const char* d : kDofs) h.push_back(std::string("early_max_") + d);
  for (const char* s : {"sat_share", "late_sat_share", "drift_range_max", "at_bound", "burst"}) h.emplace_back(s);
  for (const auto& p : kNamed) h.push_back(std::string("final_") + p.name);
  for (const auto& p : kNamed) h.push_back(std::string("drift_") + p.name);
  for (const auto& p : kNamed) h.push_back(std::string("true_") + p.name);
  for (const auto& p : kNamed) h.push_back(std::string("peak_") + p.name);
  for (const char* e : {"esc_false_trips", "esc_max_healthy_score_s", "esc_stuck_thruster", "esc_stuck_at_s",
                        "esc_stuck_thrust_n", "esc_detect_s"})
    h.emplace_back(e);
  h.emplace_back("end_at_bound");
  h.emplace_back("failure");
  return h;
}

RunRow evaluate(const RunDraw& d, const Variant& v, const ScenarioSpec& spec, const ScenarioResult& res) {
  RunRow row;
  row.draw = d;
  row.variant = v.name;
  row.completed = res.summary.completed;
  row.failure = res.summary.failure;
  std::replace(row.failure.begin(), row.failure.end(), ',', ';');
  const auto& s = res.summary;
  row.rms = s.rms_error;
  row.late_rms = s.late_rms_error;
  row.late_max = s.late_max_error;
  row.early_max = s.early_max_error;
  row.sat_share = s.saturated_share;
  row.late_sat_share = s.late_saturated_share;
  row.dofs = spec.controller.dof_mask;
  row.esc_false_trips = s.esc_false_trips;
  row.esc_detect_s = s.esc_detect_s;
  row.esc_max_healthy_score_s = s.esc_max_healthy_score_s;
  // Drift as a share of each parameter's projection range [theta_min, theta_max]
  // (config::make_controller_config), so parameters whose simulated value is 0 compare too.
  const auto cfg = config::make_controller_config(spec.controller, spec.dt_s);
  for (std::size_t j = 0; j < 22; ++j) {
    if (!(spec.controller.gamma_inv[j] > 0.0)) continue;  // not adapted
    const auto jj = static_cast<Eigen::Index>(j);
    const double range = cfg.theta_max(jj) - cfg.theta_min(jj);
    if (!(range > 0.0)) continue;
    row.drift_rel_max = std::max(row.drift_rel_max, std::fabs(res.theta_final[j] - s.theta_at_split[j]) / range);
    const double tol = 1e-9 * range;
    if (spec.controller.projection &&
        (s.theta_min[j] <= cfg.theta_min(jj) + tol || s.theta_max[j] >= cfg.theta_max(jj) - tol)) {
      ++row.at_bound;
    }
    const double fin = res.theta_final[j], tru = res.theta_true[j];
    if (spec.controller.projection && ((fin <= cfg.theta_min(jj) + tol && tru > cfg.theta_min(jj) + tol) ||
                                       (fin >= cfg.theta_max(jj) - tol && tru < cfg.theta_max(jj) - tol))) {
      ++row.end_at_bound;
    }
  }
  for (int i = 0; i < 6; ++i) {
    if (!(cfg.bias_gamma_inv(i) > 0.0) || !spec.controller.projection) continue;
    const double tol = 1e-9 * (cfg.bias_max(i) - cfg.bias_min(i));
    const double fin = res.bias_final[static_cast<std::size_t>(i)];
    if (fin <= cfg.bias_min(i) + tol || fin >= cfg.bias_max(i) - tol) ++row.end_at_bound;
  }
  for (std::size_t i = 0; i < std::size(kNamed); ++i) {
    const std::size_t j = kNamed[i].index;
    row.final_named[i] = res.theta_final[j];
    row.drift_named[i] = res.theta_final[j] - s.theta_at_split[j];
    row.true_named[i] = res.theta_true[j];
    row.peak_named[i] = std::fabs(s.theta_max[j]) >= std::fabs(s.theta_min[j]) ? s.theta_max[j] : s.theta_min[j];
  }
  // A burst: after the learning phase the error grows beyond what the learning phase itself
  // showed (its initial transient included), in a controlled DOF.
  for (std::size_t i = 0; i < 6; ++i) {
    if (((row.dofs >> i) & 1U) != 0U && s.late_max_error[i] > s.early_max_error[i] && s.late_max_error[i] > 0.0) {
      row.burst = true;
    }
  }
  return row;
}

void write_row(CsvWriter& w, const RunRow& r) {
  const auto& d = r.draw;
  w.num(d.run).field(r.variant).num(d.seed).num(d.current_speed).num(d.current_direction).num(d.plant_mass_scale);
  w.num(d.est_added_mass_scale).num(d.est_damping_scale).num(r.completed ? 1 : 0).num(r.dofs);
  for (const auto* a : {&r.rms, &r.late_rms, &r.late_max, &r.early_max}) {
    for (const double x : *a) w.num(x);
  }
  w.num(r.sat_share).num(r.late_sat_share).num(r.drift_rel_max).num(r.at_bound).num(r.burst ? 1 : 0);
  for (const auto* a : {&r.final_named, &r.drift_named, &r.true_named, &r.peak_named}) {
    for (const double x : *a) w.num(x);
  }
  w.num(r.esc_false_trips)
      .num(r.esc_max_healthy_score_s)
      .num(d.stuck_thruster >= 0 ? d.stuck_thruster + 1 : 0)
      .num(d.stuck_at_s);
  w.num(d.stuck_thrust_n).num(r.esc_detect_s).num(r.end_at_bound);
  w.field(r.failure).end_row();
}

std::string write_theta_csv(const std::string& path, const ScenarioResult& res, std::size_t stride) {
  AtomicFile f(path);
  if (!f.ok()) return f.error();
  CsvWriter w(f.get());
  std::vector<std::size_t> cols{0};
  w.field("t");
  for (std::size_t c = 0; c < res.columns.size(); ++c) {
    if (res.columns[c].rfind("th_", 0) == 0 || res.columns[c].rfind("b_", 0) == 0) {  // theta^, and b^
      cols.push_back(c);
      w.field(res.columns[c]);
    }
  }
  for (const char* d : {"x", "y", "z", "psi"}) {  // the pose too, for the error plots
    const auto it = std::find(res.columns.begin(), res.columns.end(), d);
    if (it != res.columns.end()) {
      cols.push_back(static_cast<std::size_t>(it - res.columns.begin()));
      w.field(d);
    }
  }
  w.end_row();
  for (std::size_t i = 0; i < res.rows.size(); i += stride) {
    const auto& row = res.rows[i];
    for (const std::size_t c : cols) w.num(row[c]);
    w.end_row();
  }
  (void)w.flush();
  return f.commit();
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (const char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  out.push_back(cur);
  return out;
}

/// Per variant over the merged rows.
struct VariantSummary {
  long runs = 0, completed = 0, bursts = 0;
  std::array<double, 6> mean_late_rms{}, max_late_rms{};
  double mean_drift_rel = 0, max_drift_rel = 0, mean_at_bound = 0, mean_end_at_bound = 0, mean_late_sat = 0,
         max_late_sat = 0;
  std::array<double, 7> mean_abs_drift{}, max_peak{};
  std::uint32_t dofs = 0;
  long esc_false_trips = 0, esc_stuck_runs = 0, esc_detected = 0;
  double esc_max_healthy_score_s = 0.0;
  std::vector<double> esc_detect_s;  ///< of the runs with a stuck ESC that was detected
};

int merge(const Campaign& c, const std::string& dir, bool plot) {
  const auto header = run_header();
  std::map<std::pair<long, std::string>, std::vector<std::string>> rows;
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("runs", 0) == 0 && n.size() > 4 && n.compare(n.size() - 4, 4, ".csv") == 0) files.push_back(e.path());
  }
  if (ec) {
    std::fprintf(stderr, "rov_sim: %s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    if (split_csv(line) != header) {
      std::fprintf(stderr, "rov_sim: %s: not a runs file of this version (header differs)\n", f.c_str());
      return 1;
    }
    long ln = 1;
    while (std::getline(in, line)) {
      ++ln;
      auto fields = split_csv(line);
      if (fields.size() != header.size()) {
        std::fprintf(stderr, "rov_sim: %s:%ld: %zu fields, expected %zu\n", f.c_str(), ln, fields.size(),
                     header.size());
        return 1;
      }
      rows[{std::stol(fields[0]), fields[1]}] = std::move(fields);
    }
  }
  // Completeness: every run with every variant.
  std::vector<std::string> missing;
  for (long k = 0; k < c.runs; ++k) {
    for (const auto& v : c.variants) {
      if (rows.count({k, v.name}) == 0U) missing.push_back(std::to_string(k) + "/" + v.name);
    }
  }
  if (!missing.empty()) {
    std::fprintf(stderr, "rov_sim: %s: %zu of %ld runs x variants missing (first: %s); run the missing shards\n",
                 dir.c_str(), missing.size(), c.runs * static_cast<long>(c.variants.size()), missing.front().c_str());
    return 1;
  }
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::map<std::string, VariantSummary> sum;
  for (const auto& [key, f] : rows) {
    if (key.first >= c.runs) continue;
    auto& s = sum[key.second];
    ++s.runs;
    s.dofs = static_cast<std::uint32_t>(std::stoul(f[col("dofs")]));
    // The follow check over every run, lost or not (a false alarm counts wherever it happened).
    s.esc_false_trips += std::stol(f[col("esc_false_trips")]);
    s.esc_max_healthy_score_s = std::max(s.esc_max_healthy_score_s, std::stod(f[col("esc_max_healthy_score_s")]));
    if (f[col("esc_stuck_thruster")] != "0") {
      ++s.esc_stuck_runs;
      const double det = std::stod(f[col("esc_detect_s")]);
      if (det >= 0.0) {
        ++s.esc_detected;
        s.esc_detect_s.push_back(det);
      }
    }
    if (f[col("completed")] != "1") continue;
    ++s.completed;
    for (std::size_t i = 0; i < 6; ++i) {
      const double x = std::stod(f[col(std::string("late_rms_") + kDofs[i])]);
      s.mean_late_rms[i] += x;
      s.max_late_rms[i] = std::max(s.max_late_rms[i], x);
    }
    const double dr = std::stod(f[col("drift_range_max")]);
    s.mean_drift_rel += dr;
    s.max_drift_rel = std::max(s.max_drift_rel, dr);
    s.mean_at_bound += std::stod(f[col("at_bound")]);
    s.mean_end_at_bound += std::stod(f[col("end_at_bound")]);
    for (std::size_t i = 0; i < std::size(kNamed); ++i) {
      s.mean_abs_drift[i] += std::fabs(std::stod(f[col(std::string("drift_") + kNamed[i].name)]));
      const double pk = std::stod(f[col(std::string("peak_") + kNamed[i].name)]);
      if (std::fabs(pk) > std::fabs(s.max_peak[i])) s.max_peak[i] = pk;
    }
    const double ls = std::stod(f[col("late_sat_share")]);
    s.mean_late_sat += ls;
    s.max_late_sat = std::max(s.max_late_sat, ls);
    s.bursts += f[col("burst")] == "1" ? 1 : 0;
  }
  const std::string path = dir + "/summary.csv";
  AtomicFile out(path);
  if (!out.ok()) {
    std::fprintf(stderr, "rov_sim: %s\n", out.error().c_str());
    return 1;
  }
  CsvWriter w(out.get());
  w.text("variant,runs,completed");
  for (const char* d : kDofs) w.text(std::string(",mean_late_rms_") + d + ",max_late_rms_" + d);
  w.text(",mean_drift_range,max_drift_range,mean_at_bound,mean_late_sat_share,max_late_sat_share,bursts");
  for (const auto& p : kNamed) w.text(std::string(",mean_abs_drift_") + p.name);
  for (const auto& p : kNamed) w.text(std::string(",max_peak_") + p.name);
  w.text(",esc_false_trips,esc_max_healthy_score_s,esc_stuck_runs,esc_detected,esc_detect_median_s,esc_detect_max_s");
  w.text(",mean_end_at_bound");
  w.end_row();
  std::printf("campaign %s: %ld runs x %zu variants; late = after %s\n", c.name.c_str(), c.runs, c.variants.size(),
              c.split_s > 0 ? (std::to_string(static_cast<long>(c.split_s)) + " s").c_str() : "duration/6");
  std::printf("%-12s %5s", "variant", "ok");
  const std::uint32_t dofs = sum.empty() ? 0x3FU : sum.begin()->second.dofs;
  for (std::size_t i = 0; i < 6; ++i) {
    if (((dofs >> i) & 1U) != 0U)
      std::printf(" %14s", (std::string("RMS ") + kDofs[i] + (i < 3 ? " [m]" : " [deg]")).c_str());
  }
  std::printf(" %9s %6s %6s %7s %6s %8s %8s %8s\n", "drift", "bound", "end@b", "sat", "bursts", "dM11", "dM22", "dWmB");
  for (const auto& v : c.variants) {
    auto& s = sum[v.name];
    const double n = static_cast<double>(std::max(1L, s.completed));
    for (auto& x : s.mean_late_rms) x /= n;
    s.mean_drift_rel /= n;
    s.mean_at_bound /= n;
    s.mean_end_at_bound /= n;
    s.mean_late_sat /= n;
    for (auto& x : s.mean_abs_drift) x /= n;
    w.field(v.name).num(s.runs).num(s.completed);
    for (std::size_t i = 0; i < 6; ++i) w.num(s.mean_late_rms[i]).num(s.max_late_rms[i]);
    w.num(s.mean_drift_rel).num(s.max_drift_rel).num(s.mean_at_bound).num(s.mean_late_sat).num(s.max_late_sat);
    w.num(s.bursts);
    for (const double x : s.mean_abs_drift) w.num(x);
    for (const double x : s.max_peak) w.num(x);
    std::sort(s.esc_detect_s.begin(), s.esc_detect_s.end());
    const double det_med = s.esc_detect_s.empty() ? -1.0 : s.esc_detect_s[s.esc_detect_s.size() / 2];
    const double det_max = s.esc_detect_s.empty() ? -1.0 : s.esc_detect_s.back();
    w.num(s.esc_false_trips)
        .num(s.esc_max_healthy_score_s)
        .num(s.esc_stuck_runs)
        .num(s.esc_detected)
        .num(det_med)
        .num(det_max);
    w.num(s.mean_end_at_bound);
    w.end_row();
    std::printf("%-12s %2ld/%-2ld", v.name.c_str(), s.completed, s.runs);
    for (std::size_t i = 0; i < 6; ++i) {
      if (((dofs >> i) & 1U) == 0U) continue;
      const double k = i >= 3 ? 180.0 / M_PI : 1.0;
      std::printf(" %6.3f (%5.3f)", s.mean_late_rms[i] * k, s.max_late_rms[i] * k);
    }
    std::printf(" %8.1f%% %6.1f %6.1f %6.2f%% %6ld %8.2f %8.2f %8.2f\n", 100.0 * s.mean_drift_rel, s.mean_at_bound,
                s.mean_end_at_bound, 100.0 * s.mean_late_sat, s.bursts, s.mean_abs_drift[0], s.mean_abs_drift[1],
                s.mean_abs_drift[6]);
  }
  std::printf(
      "RMS: mean (max) over the completed runs, after the split; drift: mean over runs of max_j "
      "|theta_j(end) - theta_j(split)| / (projection range of j); bound: adapted parameters that reached a "
      "projection bound (mean per run); end@b: adapted parameters (and biases) that end at a bound their simulated "
      "value "
      "is not on (mean per run); sat: saturated share after the split; dM11, dM22, dWmB: mean "
      "|theta(end) - theta(split)| [kg, kg, N]\n");
  for (const auto& v : c.variants) {
    const auto& s = sum[v.name];
    std::printf("ESC follow check, %s: %ld false alarms over %ld runs (largest score of a healthy thruster %.2f s)",
                v.name.c_str(), s.esc_false_trips, s.runs, s.esc_max_healthy_score_s);
    if (s.esc_stuck_runs > 0) {
      std::printf("; stuck ESC detected in %ld of %ld runs, after %.2f s median, %.2f s max", s.esc_detected,
                  s.esc_stuck_runs, s.esc_detect_s.empty() ? -1.0 : s.esc_detect_s[s.esc_detect_s.size() / 2],
                  s.esc_detect_s.empty() ? -1.0 : s.esc_detect_s.back());
    }
    std::printf("\n");
  }
  (void)w.flush();
  if (auto e = out.commit(); !e.empty()) {
    std::fprintf(stderr, "rov_sim: %s\n", e.c_str());
    return 1;
  }
  if (plot) {
    if (auto e = run_plot("plot_campaign.py", {dir, c.name}); !e.empty()) {
      std::fprintf(stderr, "rov_sim: %s\n", e.c_str());
      return 1;
    }
  }
  return 0;
}

bool parse_long(const char* s, long& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0) return false;
  out = v;
  return true;
}

}  // namespace

int campaign_main(int argc, char** argv) {
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  auto usage = [](const std::string& m) {
    std::fprintf(stderr, "rov_sim: %s (rov_sim campaign --help for usage)\n", m.c_str());
    return 2;
  };
  if (argc < 3 || argv[2][0] == '-') return usage("campaign needs a FILE");
  const std::string file = argv[2];
  std::string out_dir;
  std::optional<long> only_run;
  long shard_k = 0, shard_n = 1;
  long jobs = static_cast<long>(std::max(1U, std::thread::hardware_concurrency()));
  bool plot = true, do_merge = false, sharded = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--out") {
      if (v == nullptr || *v == '\0') return usage("--out needs a directory");
      out_dir = v;
      ++i;
    } else if (a == "--run") {
      long k = 0;
      if (v == nullptr || !parse_long(v, k) || k < 0) return usage("--run needs a run index K >= 0");
      only_run = k;
      ++i;
    } else if (a == "--shard") {
      const char* slash = v != nullptr ? std::strchr(v, '/') : nullptr;
      if (slash == nullptr) return usage("--shard needs K/N");
      const std::string ks(v, static_cast<std::size_t>(slash - v));
      if (!parse_long(ks.c_str(), shard_k) || !parse_long(slash + 1, shard_n) || shard_n < 1 || shard_k < 0 ||
          shard_k >= shard_n) {
        return usage(std::string("--shard '") + v + "': needs K/N with 0 <= K < N");
      }
      sharded = true;
      ++i;
    } else if (a == "--jobs") {
      if (v == nullptr || !parse_long(v, jobs) || jobs < 1 || jobs > 1024) return usage("--jobs needs 1..1024");
      ++i;
    } else if (a == "--no-plot") {
      plot = false;
    } else if (a == "--merge") {
      do_merge = true;
    } else {
      return usage("unknown option '" + a + "' for campaign");
    }
  }
  if (out_dir.empty()) return usage("--out DIR is required");
  if (do_merge && (only_run || sharded)) return usage("--merge takes no --run or --shard");
  if (only_run && sharded) return usage("--run and --shard exclude each other");
  Campaign c;
  std::string err;
  if (!load_campaign(file, c, err)) {
    std::fprintf(stderr, "rov_sim: %s\n", err.c_str());
    return 2;
  }
  if (only_run && *only_run >= c.runs)
    return usage("--run " + std::to_string(*only_run) + ": the campaign has runs 0.." + std::to_string(c.runs - 1));
  ScenarioSpec base;
  if (!load_scenario(c.scenario, base, err)) {
    std::fprintf(stderr, "rov_sim: %s: scenario: %s\n", file.c_str(), err.c_str());
    return 2;
  }
  for (auto& v : c.variants) {
    if (v.controller_file.empty()) continue;
    config::TomlReader r(v.controller_file);
    config::ControllerSettings cs;
    if (r.ok()) {
      if (const toml::table* t = r.table(*r.root(), "", "controller", true)) {
        read_controller(r, *t, "controller", v.controller_file, base.vehicle, cs);
      }
    }
    if (!r.ok()) {
      std::fprintf(stderr, "rov_sim: %s: variant %s: %s\n", file.c_str(), v.name.c_str(), r.error().c_str());
      return 2;
    }
    v.controller = cs;
  }
  if (c.esc_stuck_at.kind != Dist::Kind::kNone && !base.esc.enabled) {
    std::fprintf(stderr, "rov_sim: %s: draw.esc_stuck_at_s: the scenario has no [sensors.esc]\n", file.c_str());
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir + "/theta", ec);
  if (ec) {
    std::fprintf(stderr, "rov_sim: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 1;
  }
  if (do_merge) return merge(c, out_dir, plot);

  struct Job {
    long run;
    std::size_t variant;
  };
  std::vector<Job> todo;
  for (long k = 0; k < c.runs; ++k) {
    if (only_run && k != *only_run) continue;
    if (sharded && k % shard_n != shard_k) continue;
    for (std::size_t v = 0; v < c.variants.size(); ++v) todo.push_back({k, v});
  }
  const double duration = c.duration_s.value_or(base.duration_s);
  ScenarioOptions opt;
  // --run K keeps every step: the run's scenario CSV is written too (run-K-VARIANT.csv); the
  // estimates file stays at 1 Hz, as a whole campaign writes it.
  const int per_second = std::max(1, static_cast<int>(std::lround(1.0 / base.dt_s)));
  opt.row_stride = only_run ? 1 : per_second;
  const auto theta_stride = static_cast<std::size_t>(only_run ? per_second : 1);
  opt.split_s = c.split_s > 0.0 ? c.split_s : duration / 6.0;
  c.split_s = opt.split_s;
  std::vector<RunRow> done(todo.size());
  std::vector<std::string> errors(todo.size());
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex m;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      const Variant& v = c.variants[todo[i].variant];
      const RunDraw d = draw_run(c, base, todo[i].run);
      const ScenarioSpec spec = spec_for(c, base, d, v);
      const ScenarioResult res = run_scenario(spec, opt);
      done[i] = evaluate(d, v, spec, res);
      errors[i] =
          write_theta_csv(out_dir + "/theta/run-" + std::to_string(d.run) + "-" + v.name + ".csv", res, theta_stride);
      if (only_run && errors[i].empty()) {
        errors[i] = write_scenario_csv(out_dir + "/run-" + std::to_string(d.run) + "-" + v.name + ".csv", res);
      }
      const std::size_t n = finished.fetch_add(1) + 1;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::lock_guard<std::mutex> lk(m);
      std::fprintf(stderr, "campaign %s: %zu/%zu runs done (run %ld %s%s), %.0f s elapsed, ~%.0f s left\n",
                   c.name.c_str(), n, todo.size(), d.run, v.name.c_str(), res.summary.completed ? "" : ", FAILED", el,
                   el / static_cast<double>(n) * static_cast<double>(todo.size() - n));
    }
  };
  std::vector<std::thread> threads;
  const long n_threads = std::min<long>(jobs, static_cast<long>(todo.size()));
  for (long t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  for (const auto& e : errors) {
    if (!e.empty()) {
      std::fprintf(stderr, "rov_sim: %s\n", e.c_str());
      return 1;
    }
  }
  const std::string runs_name =
      only_run  ? "/runs.run-" + std::to_string(*only_run) + ".csv"
      : sharded ? "/runs.shard-" + std::to_string(shard_k) + "-of-" + std::to_string(shard_n) + ".csv"
                : "/runs.csv";
  {
    AtomicFile f(out_dir + runs_name);
    if (!f.ok()) {
      std::fprintf(stderr, "rov_sim: %s\n", f.error().c_str());
      return 1;
    }
    CsvWriter w(f.get());
    for (const auto& h : run_header()) w.field(h);
    w.end_row();
    for (const auto& r : done) write_row(w, r);
    (void)w.flush();
    if (auto e = f.commit(); !e.empty()) {
      std::fprintf(stderr, "rov_sim: %s\n", e.c_str());
      return 1;
    }
  }
  std::printf("wrote %s%s (%zu rows)\n", out_dir.c_str(), runs_name.c_str(), done.size());
  if (only_run || sharded) return 0;  // the summary needs every run: --merge once all shards are in
  return merge(c, out_dir, plot);
}

}  // namespace rov::sim
