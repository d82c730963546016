// FlightMode names (operator_port.hpp): ArduSub's mode names, as QGroundControl shows them.
#include <cstddef>

#include "operator_port.hpp"

namespace rov::fw {

namespace {

struct ModeName {
  FlightMode mode;
  const char* name;
};

constexpr ModeName kModes[] = {
    {FlightMode::kStabilize, "STABILIZE"}, {FlightMode::kAcro, "ACRO"},
    {FlightMode::kAltHold, "ALT_HOLD"},    {FlightMode::kAuto, "AUTO"},
    {FlightMode::kGuided, "GUIDED"},       {FlightMode::kCircle, "CIRCLE"},
    {FlightMode::kSurface, "SURFACE"},     {FlightMode::kPosHold, "POSHOLD"},
    {FlightMode::kManual, "MANUAL"},       {FlightMode::kMotorDetect, "MOTOR_DETECT"},
    {FlightMode::kSurftrak, "SURFTRAK"},
};

char upper(char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; }

}  // namespace

const char* to_string(FlightMode m) {
  for (const auto& e : kModes) {
    if (e.mode == m) return e.name;
  }
  return "UNKNOWN";
}

bool parse_flight_mode(const char* name, FlightMode& out) {
  if (name == nullptr) return false;
  for (const auto& e : kModes) {
    std::size_t i = 0;
    while (e.name[i] != '\0' && upper(name[i]) == e.name[i]) ++i;
    if (e.name[i] == '\0' && name[i] == '\0') {
      out = e.mode;
      return true;
    }
  }
  return false;
}

}  // namespace rov::fw
