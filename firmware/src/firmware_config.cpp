#include "firmware_config.hpp"

#include <toml++/toml.h>

#include "rov/config/toml_reader.hpp"

namespace rov::fw {

bool load_firmware_config(const std::string& path, FirmwareConfig& out, std::string& error) {
  rov::config::TomlReader r(path);
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  const toml::table& root = *r.root();
  r.only_keys(root, "", {"firmware", "can", "mru", "controller"});
  FirmwareConfig c;
  c.file = path;
  if (const toml::table* t = r.table(root, "", "firmware", true)) {
    const std::string p = "firmware";
    r.only_keys(*t, p, {"vehicle", "rate_hz", "realtime_priority", "command_socket", "telemetry_log"});
    const std::string vref = r.string(*t, p, "vehicle", std::nullopt);
    c.rate_hz = r.number(*t, p, "rate_hz", 50.0, 10.0, 400.0);
    c.realtime_priority = static_cast<int>(r.integer(*t, p, "realtime_priority", 80, 0, 99));
    c.command_socket = r.string(*t, p, "command_socket", c.command_socket);
    c.telemetry_log = r.string(*t, p, "telemetry_log", c.telemetry_log);
    if (r.ok()) {
      std::string verr;
      if (!rov::config::load_vehicle(rov::config::resolve_relative(path, vref), c.vehicle, verr)) {
        r.fail(t->get("vehicle"), "firmware.vehicle", "in the vehicle file: " + verr);
      }
    }
  }
  if (const toml::table* t = r.ok() ? r.table(root, "", "can", true) : nullptr) {
    const std::string p = "can";
    r.only_keys(*t, p, {"interface", "node_id", "command_priority", "esc_timeout_ms", "require_escs"});
    c.can_interface = r.string(*t, p, "interface", std::nullopt);
    if (r.ok() && (c.can_interface.empty() || c.can_interface.size() > 15)) {
      r.fail(t->get("interface"), "can.interface", "must be 1 to 15 characters (IFNAMSIZ)");
    }
    c.node_id = static_cast<int>(r.integer(*t, p, "node_id", std::nullopt, 1, 127));
    c.command_priority = static_cast<int>(r.integer(*t, p, "command_priority", 7, 0, 31));
    c.esc_timeout_ns = static_cast<std::int64_t>(r.number(*t, p, "esc_timeout_ms", 300.0, 20.0, 10000.0) * 1e6);
    c.require_escs = r.boolean(*t, p, "require_escs", true);
  }
  if (const toml::table* t = r.ok() ? r.table(root, "", "mru", true) : nullptr) {
    const std::string p = "mru";
    r.only_keys(*t, p, {"device", "baud", "protocol", "rate_frame"});
    c.mru_device = r.string(*t, p, "device", std::nullopt);
    c.mru_baud = static_cast<std::uint32_t>(r.integer(*t, p, "baud", 115200, 1, 10'000'000));
    const std::string proto = r.string(*t, p, "protocol", std::string("psxn"));
    if (r.ok() && proto != "psxn" && proto != "em3000") {
      r.fail(t->get("protocol"), "mru.protocol", "must be \"psxn\" or \"em3000\", not \"" + proto + "\"");
    }
    c.mru_em3000 = proto == "em3000";
    const std::string frame = r.string(*t, p, "rate_frame", std::string("body"));
    if (r.ok() && frame != "body" && frame != "euler") {
      r.fail(t->get("rate_frame"), "mru.rate_frame", "must be \"body\" or \"euler\"");
    }
    c.mru_euler_rates = frame == "euler";
    static constexpr std::uint32_t kBauds[] = {4800,   9600,   19200,  38400,  57600, 115200,
                                               230400, 460800, 500000, 576000, 921600};
    bool baud_ok = false;
    for (auto b : kBauds) baud_ok = baud_ok || b == c.mru_baud;
    if (r.ok() && !baud_ok) r.fail(t->get("baud"), "mru.baud", "not a standard rate (4800 ... 921600)");
  }
  if (const toml::table* t = r.ok() ? r.table(root, "", "controller", true) : nullptr) {
    rov::config::read_controller(r, *t, "controller", path, c.vehicle, c.controller);
    // The MRU gives attitude and angular rates only: no position source for x, y, z.
    if (r.ok() && (c.controller.dof_mask & 0b000111U) != 0U) {
      r.fail(t->get("dofs"), "controller.dofs",
             "x, y and z need a position sensor; this firmware's motion sensor (the MRU) gives attitude only");
    }
    if (r.ok() && c.mru_em3000 && (c.controller.dof_mask & 0b011000U) != 0U) {
      r.fail(t->get("dofs"), "controller.dofs", "roll and pitch control need rates; EM3000 gives attitude only");
    }
  }
  if (r.ok()) {
    rov::config::SixDofAllocator alloc;
    const auto err = rov::config::make_allocator(c.vehicle, c.controller.dof_mask, 0U, alloc);
    if (err != rov::core::AllocationError::kOk) {
      r.fail(nullptr, "firmware.vehicle", std::string("thruster allocation: ") + rov::core::to_string(err));
    }
  }
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = std::move(c);
  return true;
}

}  // namespace rov::fw
