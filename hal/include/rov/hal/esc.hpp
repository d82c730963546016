// ESC telemetry as the firmware's supervisor sees it, whatever the bus.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rov::hal {

struct EscTelemetry {
  bool ever_seen = false;         ///< any esc.Status from this ESC since start
  std::int64_t last_seen_ns = 0;  ///< CLOCK_MONOTONIC time of the last esc.Status [ns]
  std::uint32_t error_count = 0;  ///< as reported by the ESC
  float voltage_v = 0.0F;
  float current_a = 0.0F;
  float temperature_k = 0.0F;
  std::int32_t rpm = 0;
  std::uint8_t power_rating_pct = 0;
  std::uint8_t node_id = 0;  ///< source node of the last esc.Status
};

/// Read side of a thruster bus: per-thruster ESC telemetry and liveness.
class EscMonitor {
 public:
  virtual ~EscMonitor() = default;
  [[nodiscard]] virtual std::size_t esc_count() const = 0;
  /// Telemetry of the ESC driving thruster i (0-based, thruster order of the vehicle file).
  [[nodiscard]] virtual EscTelemetry esc(std::size_t thruster) const = 0;
};

}  // namespace rov::hal
