#include "faults.hpp"

#include <toml++/toml.h>

#include "rov/config/toml_reader.hpp"

namespace rov::sim::hil {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kMruSilent:
      return "mru_silent";
    case FaultKind::kMruGarbage:
      return "mru_garbage";
    case FaultKind::kMruFrozen:
      return "mru_frozen";
    case FaultKind::kEscSilent:
      return "esc_silent";
    case FaultKind::kEscStuck:
      return "esc_stuck";
    case FaultKind::kBusFlood:
      return "bus_flood";
    case FaultKind::kDvlLostLock:
      return "dvl_lost_lock";
    case FaultKind::kDvlDisconnect:
      return "dvl_disconnect";
    case FaultKind::kDepthSilent:
      return "depth_silent";
  }
  return "unknown";
}

bool load_hil_spec(const std::string& path, std::size_t esc_count, HilSpec& out, std::string& error) {
  config::TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  HilSpec s;
  if (const toml::table* h = r.table(root, "", "hil", false)) {
    r.only_keys(*h, "hil", {"arm_at_s", "esc_node_base", "esc_rate_hz", "esc_timeout_s", "operator_mode"});
    s.operator_mode = r.string(*h, "hil", "operator_mode", std::string());
    if (r.ok() && !s.operator_mode.empty() && s.operator_mode != "MANUAL" && s.operator_mode != "STABILIZE" &&
        s.operator_mode != "ALT_HOLD" && s.operator_mode != "POSHOLD") {
      r.fail(h->get("operator_mode"), "hil.operator_mode",
             "must be MANUAL, STABILIZE, ALT_HOLD or POSHOLD, not \"" + s.operator_mode + "\"");
    }
    s.arm_at_s = r.number(*h, "hil", "arm_at_s", 1.0, 0.0, 600.0);
    s.esc_node_base = static_cast<int>(r.integer(*h, "hil", "esc_node_base", 30, 1, 127));
    s.esc_rate_hz = r.number(*h, "hil", "esc_rate_hz", 20.0, 1.0, 1000.0);
    s.esc_timeout_s = r.number(*h, "hil", "esc_timeout_s", 0.5, 0.01, 60.0);
    if (r.ok() && s.esc_node_base + static_cast<int>(esc_count) - 1 > 127) {
      r.fail(h->get("esc_node_base"), "hil.esc_node_base",
             "node ids base .. base + " + std::to_string(esc_count - 1) + " must stay within 1..127");
    }
  }
  const auto fs = r.ok() ? r.tables(root, "", "fault", false) : std::vector<const toml::table*>{};
  for (std::size_t i = 0; i < fs.size() && r.ok(); ++i) {
    const toml::table& t = *fs[i];
    const std::string pre = "fault[" + std::to_string(i) + "]";
    r.only_keys(t, pre, {"t_s", "duration_s", "kind", "esc", "thrust_n", "rate_hz", "priority"});
    Fault f;
    f.t_s = r.number(t, pre, "t_s", std::nullopt, 0.0, 1e5);
    f.duration_s = r.number(t, pre, "duration_s", 0.0, 0.0, 1e5);
    const std::string kind = r.string(t, pre, "kind", std::nullopt);
    if (!r.ok()) break;
    const struct {
      const char* name;
      FaultKind kind;
    } kinds[] = {{"mru_silent", FaultKind::kMruSilent},      {"mru_garbage", FaultKind::kMruGarbage},
                 {"mru_frozen", FaultKind::kMruFrozen},      {"esc_silent", FaultKind::kEscSilent},
                 {"esc_stuck", FaultKind::kEscStuck},        {"bus_flood", FaultKind::kBusFlood},
                 {"dvl_lost_lock", FaultKind::kDvlLostLock}, {"dvl_disconnect", FaultKind::kDvlDisconnect},
                 {"depth_silent", FaultKind::kDepthSilent}};
    bool found = false;
    for (const auto& k : kinds) {
      if (kind == k.name) {
        f.kind = k.kind;
        found = true;
      }
    }
    if (!found) {
      r.fail(t.get("kind"), pre + ".kind",
             "unknown fault '" + kind +
                 "' (mru_silent, mru_garbage, mru_frozen, esc_silent, esc_stuck, bus_flood, dvl_lost_lock, "
                 "dvl_disconnect, depth_silent)");
      break;
    }
    const bool esc_fault = f.kind == FaultKind::kEscSilent || f.kind == FaultKind::kEscStuck;
    // Keys that belong to another kind are errors too: a misplaced key must not pass silently.
    auto refuse = [&](const char* key, bool allowed) {
      if (!allowed && t.contains(key) && r.ok()) {
        r.fail(t.get(key), pre + "." + key, std::string("not a key of a ") + kind + " fault");
      }
    };
    refuse("esc", esc_fault);
    refuse("thrust_n", f.kind == FaultKind::kEscStuck);
    refuse("rate_hz", f.kind == FaultKind::kBusFlood);
    refuse("priority", f.kind == FaultKind::kBusFlood);
    if (esc_fault && r.ok()) {
      const auto max_index = static_cast<std::int64_t>(esc_count == 0 ? 0 : esc_count - 1);
      f.esc = static_cast<int>(r.integer(t, pre, "esc", std::nullopt, 0, max_index));
    }
    if (f.kind == FaultKind::kEscStuck && r.ok()) f.thrust_n = r.number(t, pre, "thrust_n", std::nullopt, -1e3, 1e3);
    if (f.kind == FaultKind::kBusFlood && r.ok()) {
      f.rate_hz = r.number(t, pre, "rate_hz", 2000.0, 1.0, 20000.0);
      f.priority = static_cast<int>(r.integer(t, pre, "priority", 0, 0, 31));
    }
    s.faults.push_back(f);
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = std::move(s);
  return true;
}

}  // namespace rov::sim::hil
