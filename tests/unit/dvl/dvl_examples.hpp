// A50 messages for the tests, written from the field tables of hal/dvl/PROTOCOL.md ([WLJ]
// dvl-json-protocol.md, [WLS] dvl-serial-protocol.md): JSON velocity reports
// (valid, and velocity_valid false with the zeros / altitude -1 the DVL sends then), a
// position_local report, a command response, and the five serial sentences of its "Golden sentences" whose
// checksums were checked against the stated CRC-8 (0x50, 0x9c, 0xde, 0xd2, 0x6e).
// Test code: std::string is fine here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rov::dvl::test {

/// time_of_validity / time_of_transmission of kVelocityValid [us] (2021-11-29, Unix).
inline constexpr std::int64_t kTov = 1638191471563017;
inline constexpr std::int64_t kTot = 1638191471752336;

inline const std::string kVelocityValid =
    R"({"time": 106.32, "vx": 0.12, "vy": -0.4, "vz": 0.05, "fom": 0.002,)"
    R"( "covariance": [[2.5e-05, 1e-06, 0], [1e-06, 3.5e-05, -2e-06], [0, -2e-06, 4.5e-05]],)"
    R"( "altitude": 1.3, "transducers": [)"
    R"({"id": 0, "velocity": 0.07, "distance": 1.1, "rssi": -40.5, "nsd": -95.1, "beam_valid": true},)"
    R"( {"id": 1, "velocity": -0.05, "distance": 1.2, "rssi": -41.0, "nsd": -94.8, "beam_valid": true},)"
    R"( {"id": 2, "velocity": 0.02, "distance": 1.3, "rssi": -39.9, "nsd": -96.0, "beam_valid": true},)"
    R"( {"id": 3, "velocity": 0.01, "distance": 1.25, "rssi": -40.2, "nsd": -95.5, "beam_valid": true}],)"
    R"( "velocity_valid": true, "status": 0, "time_of_validity": 1638191471563017,)"
    R"( "time_of_transmission": 1638191471752336, "format": "json_v3.3", "type": "velocity"})";

inline const std::string kVelocityInvalid =
    R"({"time": 393.43, "vx": 0, "vy": 0, "vz": 0, "fom": 2.66,)"
    R"( "covariance": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "altitude": -1, "transducers": [)"
    R"({"id": 0, "velocity": 0, "distance": -1, "rssi": -119.5, "nsd": -95.9, "beam_valid": false},)"
    R"( {"id": 1, "velocity": 0, "distance": -1, "rssi": -119.9, "nsd": -94.6, "beam_valid": false},)"
    R"( {"id": 2, "velocity": 0, "distance": -1, "rssi": -120.9, "nsd": -96.8, "beam_valid": false},)"
    R"( {"id": 3, "velocity": 0, "distance": -1, "rssi": -116.9, "nsd": -91.9, "beam_valid": false}],)"
    R"( "velocity_valid": false, "status": 1, "time_of_validity": 1638191472063017,)"
    R"( "time_of_transmission": 1638191472250000, "format": "json_v3.3", "type": "velocity"})";

inline const std::string kPositionLocal =
    R"({"ts": 1638191471.5, "x": 10.25, "y": -3.5, "z": 1.75, "std": 0.4, "roll": 1.5, "pitch": -2.25,)"
    R"( "yaw": 90.5, "type": "position_local", "status": 0, "format": "json_v3.3"})";

inline const std::string kResponse =
    R"({"response_to": "calibrate_gyro", "success": true, "error_message": "", "result": null,)"
    R"( "format": "json_v3.3", "type": "response"})";

inline const std::string kWrz = "wrz,0.120,-0.400,2.000,y,1.30,1.855,1e-07;0;1.4;0;1.2;0;0.2;0;1e+09,7,14,123.00,1*50";
inline const std::string kWru = "wru,0,0.070,1.10,-40,-95*9c";
inline const std::string kWrp = "wrp,49056.809,0.41,0.15,1.23,0.4,53.9,13.0,19.3,0*de";
inline const std::string kWrx = "wrx,112.83,0.007,0.017,0.006,0.000,0.93,y,0*d2";
inline const std::string kWrxPython = "wrx,125,0.05,0.01,0.001,0.5,0.1,y*6e";  // dvl-python test vector [WLPY]

/// Replaces the first occurrence of `from` (which must exist) by `to`.
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at != std::string::npos) {
    s.replace(at, from.size(), to);
  }
  return s;
}

/// CRC-8 (poly 0x07, init 0), bitwise, written here independently of the library.
inline unsigned crc8_reference(const std::string& s) {
  unsigned c = 0;
  for (const unsigned char b : s) {
    c ^= b;
    for (int i = 0; i < 8; ++i) {
      c = (c & 0x80U) != 0U ? ((c << 1U) ^ 0x07U) & 0xFFU : (c << 1U) & 0xFFU;
    }
  }
  return c;
}

/// body + "*xx" with the reference CRC.
inline std::string with_crc(const std::string& body) {
  static const char* hex = "0123456789abcdef";
  const unsigned c = crc8_reference(body);
  return body + "*" + hex[c >> 4U] + hex[c & 15U];
}

inline std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

}  // namespace rov::dvl::test
