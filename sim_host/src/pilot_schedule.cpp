#include "pilot_schedule.hpp"

#include <toml++/toml.h>

#include <optional>

#include "rov/config/toml_reader.hpp"

namespace rov::sim::hil {

namespace {

const struct {
  const char* name;
  std::uint32_t number;
} kModes[] = {{"STABILIZE", 0}, {"ACRO", 1},     {"ALT_HOLD", 2}, {"AUTO", 3},          {"GUIDED", 4},   {"CIRCLE", 7},
              {"SURFACE", 9},   {"POSHOLD", 16}, {"MANUAL", 19},  {"MOTOR_DETECT", 20}, {"SURFTRAK", 21}};

}  // namespace

bool ardusub_mode(const std::string& name, std::uint32_t& out) {
  for (const auto& m : kModes) {
    if (name == m.name) {
      out = m.number;
      return true;
    }
  }
  return false;
}

bool load_pilot_spec(const std::string& path, PilotSpec& out, std::string& error) {
  config::TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  PilotSpec s;
  const auto ps = r.tables(root, "", "pilot", false);
  bool stop_sticks = false, stop_heartbeat = false;
  for (std::size_t i = 0; i < ps.size() && r.ok(); ++i) {
    const toml::table& t = *ps[i];
    const std::string pre = "pilot[" + std::to_string(i) + "]";
    r.only_keys(t, pre, {"t_s", "mode", "arm", "x", "y", "z", "r", "buttons", "stop_sticks", "stop_heartbeat"});
    PilotRow row;
    row.t_s = r.number(t, pre, "t_s", std::nullopt, 0.0, 1e5);
    if (r.ok() && !s.rows.empty() && !(row.t_s > s.rows.back().t_s)) {
      r.fail(t.get("t_s"), pre + ".t_s", "pilot rows must be in increasing time order");
    }
    if (r.ok() && t.contains("mode")) {
      row.mode_name = r.string(t, pre, "mode", std::nullopt);
      if (r.ok() && !ardusub_mode(row.mode_name, row.mode)) {
        r.fail(t.get("mode"), pre + ".mode",
               "unknown mode '" + row.mode_name +
                   "' (MANUAL, STABILIZE, ACRO, ALT_HOLD, AUTO, GUIDED, CIRCLE, SURFACE, POSHOLD, MOTOR_DETECT, "
                   "SURFTRAK)");
      }
      row.has_mode = true;
    }
    if (r.ok() && t.contains("arm")) row.arm = r.boolean(t, pre, "arm", std::nullopt) ? 1 : 0;
    row.x = static_cast<std::int16_t>(r.integer(t, pre, "x", 0, -1000, 1000));
    row.y = static_cast<std::int16_t>(r.integer(t, pre, "y", 0, -1000, 1000));
    row.z = static_cast<std::int16_t>(r.integer(t, pre, "z", 500, 0, 1000));
    row.r = static_cast<std::int16_t>(r.integer(t, pre, "r", 0, -1000, 1000));
    row.buttons = static_cast<std::uint32_t>(r.integer(t, pre, "buttons", 0, 0, 0xFFFFFFFFLL));
    stop_sticks = r.boolean(t, pre, "stop_sticks", stop_sticks);
    stop_heartbeat = r.boolean(t, pre, "stop_heartbeat", stop_heartbeat);
    row.stop_sticks = stop_sticks;
    row.stop_heartbeat = stop_heartbeat;
    s.rows.push_back(row);
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = std::move(s);
  return true;
}

PilotInput pilot_input_at(const PilotSpec& spec, double t) {
  PilotInput in;
  if (t < 0.0) return in;
  const PilotRow* cur = nullptr;
  for (const auto& row : spec.rows) {
    if (row.t_s > t) break;
    cur = &row;
  }
  if (cur == nullptr) return in;
  in.x = cur->x;
  in.y = cur->y;
  in.z = cur->z;
  in.r = cur->r;
  in.buttons = cur->buttons;
  in.send_sticks = !cur->stop_sticks;
  in.send_heartbeat = !cur->stop_heartbeat;
  return in;
}

std::size_t PilotSchedule::tick(std::int64_t k, double t, PilotDatagram* out, std::size_t cap) {
  const PilotInput in = pilot_input_at(spec_, t);
  std::size_t n = 0;
  while (t >= 0.0 && next_row_ < spec_.rows.size() && spec_.rows[next_row_].t_s <= t && n + 2 <= cap) {
    const PilotRow& row = spec_.rows[next_row_++];
    if (row.has_mode) {
      // MAV_CMD_DO_SET_MODE: param1 MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 the custom mode.
      out[n++] = PilotDatagram{PilotDatagram::kCommandLong, in, 176, 1.0F, static_cast<float>(row.mode), &row};
    }
    if (row.arm >= 0) {
      out[n++] = PilotDatagram{PilotDatagram::kCommandLong, in, 400, row.arm == 1 ? 1.0F : 0.0F, 0.0F, &row};
    }
  }
  if (k % kTicksPerHeartbeat == 0 && in.send_heartbeat && n < cap) {
    out[n++] = PilotDatagram{PilotDatagram::kHeartbeat, in, 0, 0.0F, 0.0F, nullptr};
  }
  if (in.send_sticks && n < cap) out[n++] = PilotDatagram{PilotDatagram::kManualControl, in, 0, 0.0F, 0.0F, nullptr};
  return n;
}

}  // namespace rov::sim::hil
