// Operator parameters over MAVLink's parameter protocol (PARAM_REQUEST_LIST,
// PARAM_REQUEST_READ, PARAM_SET -> PARAM_VALUE).
//
// Names: ArduSub's where ArduSub has the parameter (hal/mavlink/README.md, [PAR]), so QGroundControl's
// Sub pages and a pilot's habits carry over; ours otherwise:
//
//   index name               type   range        unit   armed  OperatorParams field
//   0     JS_GAIN_DEFAULT    REAL32 0.1 .. 1.0   -      yes    pilot_gain
//   1     JS_GAIN_MIN        REAL32 0.1 .. 0.8   -      yes    pilot_gain_min
//   2     JS_GAIN_MAX        REAL32 0.2 .. 1.0   -      yes    pilot_gain_max
//   3     JS_GAIN_STEPS      INT32  1 .. 10      -      yes    pilot_gain_steps
//   4     PILOT_WRENCH_FRC  REAL32 0.05 .. 1.0  -      yes    pilot_wrench_fraction
//   5     PILOT_YAW_RATE     REAL32 1 .. 180     deg/s  yes    max_yaw_rate_deg_s
//   6     FS_PILOT_INPUT     INT32  0 .. 2       -      no     fs_pilot_input (0 disabled, 1 warn, 2 disarm)
//   7     FS_PILOT_TIMEOUT   REAL32 0.1 .. 3.0   s      no     fs_pilot_timeout_s
//   8     FS_GCS_ENABLE      INT32  0 .. 2       -      no     fs_gcs (0 disabled, 1 warn, 2 disarm)
//   9     FS_GCS_TIMEOUT     REAL32 1 .. 30      s      no     fs_gcs_timeout_s
//   10    MOT_TEST_MAX_PCT   REAL32 0 .. 100     %      no     motor_test_max_throttle_pct
//   11    MOT_TEST_MAX_S     REAL32 0.1 .. 60    s      no     motor_test_max_s
//   12    SYSID_MYGCS        INT32  1 .. 255     -      never  [mavlink] gcs_sysid (read-only)
//   13    PILOT_SPEED_UP     REAL32 10 .. 500    cm/s   yes    pilot_speed_up_m_s (ALT_HOLD/POSHOLD climb)
//   14    PILOT_SPEED_DN     REAL32 0 .. 500     cm/s   yes    pilot_speed_dn_m_s (0: as PILOT_SPEED_UP)
//   15    PILOT_SPEED        REAL32 10 .. 200    cm/s   yes    pilot_speed_m_s (POSHOLD horizontal)
//   16    EST_RESET          INT32  0 .. 1       -      no     estimate_reset: 1 resets the learned
//                                                              estimates to theta0 (and saves them);
//                                                              an action, it reads back 0
//
// The PILOT_SPEED* parameters travel in ArduSub's unit, cm/s ([ALT], [PH]; ranges: ArduSub's
// upper 500 cm/s for the vertical, ours for the rest); the [pilot] table takes m/s.
// (PILOT_WRENCH_FRC, not _FRAC: param_id holds 16 characters.)
//
// Armed rule: the failsafe settings and the motor-test limits change only while disarmed
// (a pilot must not be able to switch a failsafe off, or widen a motor test, in the water);
// the stick scales (gains, wrench fraction, yaw rate) change any time, as ArduSub's gain
// buttons do. SYSID_MYGCS is read-only: changing who is obeyed over the link itself is a
// configuration-file matter. FS_*_ENABLE 3 (depth hold) and 4 (surface) need a depth source
// and are refused. The ranges are ArduSub's where it has the parameter (FS_GCS_TIMEOUT: ours);
// the [pilot] table of the configuration file is checked against the same ranges.
//
// Types: integers are MAV_PARAM_TYPE_INT32 and travel C-cast to the float field, as
// ArduPilot does (AUTOPILOT_VERSION announces MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST);
// the rest REAL32. A PARAM_SET must carry the parameter's type or REAL32 (and an integral value
// for an integer parameter); range checks are made in float, so the limits themselves can be
// set. A refused PARAM_SET is answered with PARAM_VALUE carrying the unchanged value, and the
// link sends a STATUSTEXT saying why.
//
// Persistence: none. Values set over the link last until the firmware restarts; the
// configuration file's [pilot] table is the persistent source. (The controller's learned
// estimates persist in the state file, estimate_store.hpp; EST_RESET resets them.)
#include "params.hpp"

#include <cmath>
#include <cstring>

namespace rov::fw {
namespace {

constexpr ParamSpec kSpecs[kParamCount] = {
    {"JS_GAIN_DEFAULT", ParamType::kReal32, 0.1, 1.0, true, false, ""},
    {"JS_GAIN_MIN", ParamType::kReal32, 0.1, 0.8, true, false, ""},
    {"JS_GAIN_MAX", ParamType::kReal32, 0.2, 1.0, true, false, ""},
    {"JS_GAIN_STEPS", ParamType::kInt32, 1.0, 10.0, true, false, ""},
    {"PILOT_WRENCH_FRC", ParamType::kReal32, 0.05, 1.0, true, false, ""},
    {"PILOT_YAW_RATE", ParamType::kReal32, 1.0, 180.0, true, false, "deg/s"},
    {"FS_PILOT_INPUT", ParamType::kInt32, 0.0, 2.0, false, false, ""},
    {"FS_PILOT_TIMEOUT", ParamType::kReal32, 0.1, 3.0, false, false, "s"},
    {"FS_GCS_ENABLE", ParamType::kInt32, 0.0, 2.0, false, false, ""},
    {"FS_GCS_TIMEOUT", ParamType::kReal32, 1.0, 30.0, false, false, "s"},
    {"MOT_TEST_MAX_PCT", ParamType::kReal32, 0.0, 100.0, false, false, "%"},
    {"MOT_TEST_MAX_S", ParamType::kReal32, 0.1, 60.0, false, false, "s"},
    {"SYSID_MYGCS", ParamType::kInt32, 1.0, 255.0, false, true, ""},
    {"PILOT_SPEED_UP", ParamType::kReal32, 10.0, 500.0, true, false, "cm/s"},
    {"PILOT_SPEED_DN", ParamType::kReal32, 0.0, 500.0, true, false, "cm/s"},
    {"PILOT_SPEED", ParamType::kReal32, 10.0, 200.0, true, false, "cm/s"},
    {"EST_RESET", ParamType::kInt32, 0.0, 1.0, false, false, ""},
};

enum Index : std::size_t {
  kGain,
  kGainMin,
  kGainMax,
  kGainSteps,
  kWrenchFrac,
  kYawRate,
  kFsPilotInput,
  kFsPilotTimeout,
  kFsGcs,
  kFsGcsTimeout,
  kMotTestPct,
  kMotTestS,
  kSysidMygcs,
  kSpeedUp,
  kSpeedDn,
  kSpeedXy,
  kEstReset,
};

double get(const OperatorParams& p, std::size_t i, std::uint8_t gcs_sysid) {
  switch (i) {
    case kGain:
      return p.pilot_gain;
    case kGainMin:
      return p.pilot_gain_min;
    case kGainMax:
      return p.pilot_gain_max;
    case kGainSteps:
      return p.pilot_gain_steps;
    case kWrenchFrac:
      return p.pilot_wrench_fraction;
    case kYawRate:
      return p.max_yaw_rate_deg_s;
    case kFsPilotInput:
      return static_cast<double>(p.fs_pilot_input);
    case kFsPilotTimeout:
      return p.fs_pilot_timeout_s;
    case kFsGcs:
      return static_cast<double>(p.fs_gcs);
    case kFsGcsTimeout:
      return p.fs_gcs_timeout_s;
    case kMotTestPct:
      return p.motor_test_max_throttle_pct;
    case kMotTestS:
      return p.motor_test_max_s;
    case kSysidMygcs:
      return gcs_sysid;
    case kSpeedUp:
      return p.pilot_speed_up_m_s * 100.0;
    case kSpeedDn:
      return p.pilot_speed_dn_m_s * 100.0;
    case kSpeedXy:
      return p.pilot_speed_m_s * 100.0;
    case kEstReset:
      return p.estimate_reset;
    default:
      return 0.0;
  }
}

void put(OperatorParams& p, std::size_t i, double v) {
  switch (i) {
    case kGain:
      p.pilot_gain = v;
      break;
    case kGainMin:
      p.pilot_gain_min = v;
      break;
    case kGainMax:
      p.pilot_gain_max = v;
      break;
    case kGainSteps:
      p.pilot_gain_steps = static_cast<int>(v);
      break;
    case kWrenchFrac:
      p.pilot_wrench_fraction = v;
      break;
    case kYawRate:
      p.max_yaw_rate_deg_s = v;
      break;
    case kFsPilotInput:
      p.fs_pilot_input = static_cast<FailsafeAction>(static_cast<std::uint8_t>(v));
      break;
    case kFsPilotTimeout:
      p.fs_pilot_timeout_s = v;
      break;
    case kFsGcs:
      p.fs_gcs = static_cast<FailsafeAction>(static_cast<std::uint8_t>(v));
      break;
    case kFsGcsTimeout:
      p.fs_gcs_timeout_s = v;
      break;
    case kMotTestPct:
      p.motor_test_max_throttle_pct = v;
      break;
    case kMotTestS:
      p.motor_test_max_s = v;
      break;
    case kSpeedUp:
      p.pilot_speed_up_m_s = v / 100.0;
      break;
    case kSpeedDn:
      p.pilot_speed_dn_m_s = v / 100.0;
      break;
    case kSpeedXy:
      p.pilot_speed_m_s = v / 100.0;
      break;
    case kEstReset:
      p.estimate_reset = static_cast<int>(v);
      break;
    default:
      break;
  }
}

}  // namespace

const ParamSpec& param_spec(std::size_t i) { return kSpecs[i < kParamCount ? i : 0]; }

int find_param(const char* name) {
  if (name == nullptr) return -1;
  for (std::size_t i = 0; i < kParamCount; ++i) {
    if (std::strncmp(kSpecs[i].name, name, 16) == 0) return static_cast<int>(i);
  }
  return -1;
}

float ParamTable::value(const OperatorParams& p, std::size_t i) const {
  return static_cast<float>(get(p, i, gcs_sysid_));
}

ParamSetResult ParamTable::set(OperatorParams& p, std::size_t i, float value, std::uint8_t mav_type, bool armed) const {
  if (i >= kParamCount) return {false, "no such parameter"};
  const ParamSpec& s = kSpecs[i];
  if (s.read_only) return {false, "read-only parameter"};
  if (mav_type != static_cast<std::uint8_t>(s.type) && mav_type != static_cast<std::uint8_t>(ParamType::kReal32)) {
    return {false, "wrong parameter type"};
  }
  if (!std::isfinite(value)) return {false, "value not finite"};
  if (s.type == ParamType::kInt32 && std::nearbyint(value) != value) return {false, "value must be an integer"};
  // In float: the wire's precision (0.8 arrives as 0.800000011920929).
  if (value < static_cast<float>(s.min) || value > static_cast<float>(s.max)) return {false, "value out of range"};
  if (armed && !s.settable_armed) return {false, "can only be set while disarmed"};
  OperatorParams next = p;
  put(next, i, s.type == ParamType::kReal32 ? static_cast<double>(value) : std::nearbyint(static_cast<double>(value)));
  // Compared in float too: a value that came over the wire equals its float image only.
  const auto gmin = static_cast<float>(next.pilot_gain_min);
  const auto gain = static_cast<float>(next.pilot_gain);
  const auto gmax = static_cast<float>(next.pilot_gain_max);
  if (!(gmin <= gain && gain <= gmax && gmin < gmax)) return {false, "needs gain MIN <= DEFAULT <= MAX"};
  p = next;
  return {true, ""};
}

}  // namespace rov::fw
