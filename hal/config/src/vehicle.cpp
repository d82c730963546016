#include "rov/config/vehicle.hpp"

#include <toml++/toml.h>
#include <cmath>

#include "rov/config/toml_reader.hpp"

namespace rov::config {

namespace {
constexpr double kBig = 1e6;
}

bool load_vehicle(const std::string& path, VehicleDescription& out, std::string& error) {
  TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  r.only_keys(root, "", {"vehicle", "thruster_defaults", "thruster"});
  VehicleDescription v;
  v.file = path;
  if (const toml::table* t = r.table(root, "", "vehicle", true)) {
    r.only_keys(
        *t, "vehicle",
        {"name", "mass_kg", "inertia_kg_m2", "center_of_gravity_m", "center_of_buoyancy_m", "displaced_volume_m3",
         "water_density_kg_m3", "gravity_m_s2", "added_mass", "linear_damping", "quadratic_damping"});
    v.name = r.string(*t, "vehicle", "name", std::string("vehicle"));
    auto& p = v.params;
    p.mass_kg = r.number(*t, "vehicle", "mass_kg", std::nullopt, 1e-3, kBig);
    const auto inertia = r.numbers(*t, "vehicle", "inertia_kg_m2", 3, std::nullopt, 1e-6, kBig);
    const auto rg = r.numbers(*t, "vehicle", "center_of_gravity_m", 3, std::vector<double>{0, 0, 0}, -10, 10);
    const auto rb = r.numbers(*t, "vehicle", "center_of_buoyancy_m", 3, std::vector<double>{0, 0, 0}, -10, 10);
    v.displaced_volume_m3 = r.number(*t, "vehicle", "displaced_volume_m3", std::nullopt, 0.0, kBig);
    v.water_density_kg_m3 = r.number(*t, "vehicle", "water_density_kg_m3", 1000.0, 900.0, 1100.0);
    v.gravity_m_s2 = r.number(*t, "vehicle", "gravity_m_s2", 9.81, 9.7, 9.9);
    const auto am = r.numbers(*t, "vehicle", "added_mass", 6, std::nullopt, 0.0, kBig);
    const auto dl = r.numbers(*t, "vehicle", "linear_damping", 6, std::nullopt, 0.0, kBig);
    const auto dq = r.numbers(*t, "vehicle", "quadratic_damping", 6, std::nullopt, 0.0, kBig);
    for (int i = 0; i < 3; ++i) {
      p.inertia_kg_m2(i) = inertia[static_cast<std::size_t>(i)];
      p.r_g_m(i) = rg[static_cast<std::size_t>(i)];
      p.r_b_m(i) = rb[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < 6; ++i) {
      p.added_mass(i) = am[static_cast<std::size_t>(i)];
      p.linear_damping(i) = dl[static_cast<std::size_t>(i)];
      p.quadratic_damping(i) = dq[static_cast<std::size_t>(i)];
    }
    p.weight_n = p.mass_kg * v.gravity_m_s2;
    p.buoyancy_n = v.water_density_kg_m3 * v.gravity_m_s2 * v.displaced_volume_m3;
  }
  ThrusterSpec defaults;
  defaults.max_forward_n = 0.0;
  bool have_defaults = false;
  double d_fwd = 0, d_rev = 0, d_db = 0, d_tc = 0;
  if (const toml::table* t = r.table(root, "", "thruster_defaults", false)) {
    r.only_keys(*t, "thruster_defaults", {"max_forward_n", "max_reverse_n", "deadband_us", "time_constant_s"});
    d_fwd = r.number(*t, "thruster_defaults", "max_forward_n", std::nullopt, 1e-3, 1e5);
    d_rev = r.number(*t, "thruster_defaults", "max_reverse_n", std::nullopt, 1e-3, 1e5);
    d_db = r.number(*t, "thruster_defaults", "deadband_us", 0.0, 0.0, 399.0);
    d_tc = r.number(*t, "thruster_defaults", "time_constant_s", 0.0, 0.0, 10.0);
    have_defaults = true;
  }
  const auto thr = r.tables(root, "", "thruster", true);
  if (r.ok() && (thr.empty() || thr.size() > 8)) {
    r.fail(root.get("thruster"), "thruster", "need 1 to 8 thrusters, found " + std::to_string(thr.size()));
  }
  for (std::size_t i = 0; i < thr.size() && r.ok(); ++i) {
    const toml::table& t = *thr[i];
    const std::string pre = "thruster[" + std::to_string(i) + "]";
    r.only_keys(t, pre,
                {"name", "position_m", "direction", "max_forward_n", "max_reverse_n", "deadband_us", "time_constant_s",
                 "esc_index", "allocation_weight", "reversed"});
    ThrusterSpec s;
    s.name = r.string(t, pre, "name", "T" + std::to_string(i + 1));
    const auto pos = r.numbers(t, pre, "position_m", 3, std::nullopt, -10, 10);
    const auto dir = r.numbers(t, pre, "direction", 3, std::nullopt, -1.5, 1.5);
    auto opt = [&](double d) { return have_defaults ? std::optional<double>(d) : std::nullopt; };
    s.max_forward_n = r.number(t, pre, "max_forward_n", opt(d_fwd), 1e-3, 1e5);
    s.max_reverse_n = r.number(t, pre, "max_reverse_n", opt(d_rev), 1e-3, 1e5);
    s.deadband = r.number(t, pre, "deadband_us", have_defaults ? d_db : 0.0, 0.0, 399.0) / 400.0;
    s.time_constant_s = r.number(t, pre, "time_constant_s", have_defaults ? d_tc : 0.0, 0.0, 10.0);
    s.esc_index = static_cast<int>(r.integer(t, pre, "esc_index", static_cast<std::int64_t>(i), 0, 19));
    s.allocation_weight = r.number(t, pre, "allocation_weight", 1.0, 1e-3, 1e3);
    s.reversed = r.boolean(t, pre, "reversed", false);
    const double norm = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (r.ok() && std::fabs(norm - 1.0) > 0.01) {
      r.fail(t.get("direction"), pre + ".direction", "must be a unit vector (length " + std::to_string(norm) + ")");
    }
    for (int k = 0; k < 3; ++k) {
      s.position_m[static_cast<std::size_t>(k)] = pos[static_cast<std::size_t>(k)];
      s.direction[static_cast<std::size_t>(k)] = norm > 0 ? dir[static_cast<std::size_t>(k)] / norm : 0.0;
    }
    for (const auto& other : v.thrusters) {
      if (r.ok() && other.esc_index == s.esc_index) {
        r.fail(t.get("esc_index") != nullptr ? t.get("esc_index") : &t, pre + ".esc_index",
               "ESC index " + std::to_string(s.esc_index) + " already used by " + other.name);
      }
    }
    v.thrusters.push_back(s);
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = std::move(v);
  return true;
}

}  // namespace rov::config
