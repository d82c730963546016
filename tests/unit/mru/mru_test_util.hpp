// Helpers shared by the MRU parser tests (test code: std::vector and std::string are fine).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "rov/mru/mru_parser.hpp"

namespace rov::mru::test {

inline std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

inline std::vector<std::uint8_t> concat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> out;
  for (const auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

/// Pushes all of data (respecting the queue back-pressure) and returns every sample.
inline std::vector<MruSample> push_all(MruParser& p, const std::uint8_t* data, std::size_t n, std::int64_t stamp_ns) {
  std::vector<MruSample> out;
  std::size_t done = 0;
  int guard = 0;
  while (done < n && guard++ < 1000000) {
    done += p.push(data + done, n - done, stamp_ns);
    MruSample s;
    while (p.pop(&s)) {
      out.push_back(s);
    }
  }
  MruSample s;
  while (p.pop(&s)) {
    out.push_back(s);
  }
  return out;
}

inline std::vector<MruSample> push_all(MruParser& p, const std::vector<std::uint8_t>& data, std::int64_t stamp_ns = 0) {
  return push_all(p, data.data(), data.size(), stamp_ns);
}

inline std::vector<MruSample> push_all(MruParser& p, const std::string& s, std::int64_t stamp_ns = 0) {
  return push_all(p, bytes(s), stamp_ns);
}

/// XOR checksum of everything between '$' and '*' (independent of the parser under test).
inline std::string with_checksum(const std::string& body) {
  unsigned x = 0;
  for (const char c : body) {
    x ^= static_cast<unsigned char>(c);
  }
  static const char* kHex = "0123456789ABCDEF";
  return "$" + body + "*" + kHex[(x >> 4U) & 0xFU] + kHex[x & 0xFU];
}

/// Builds an EM3000 telegram from wire values.
inline std::vector<std::uint8_t> em3000(std::uint8_t status, std::int16_t roll_cdeg, std::int16_t pitch_cdeg,
                                        std::int16_t heave_up_cm, std::uint16_t heading_cdeg) {
  auto lo = [](int v) { return static_cast<std::uint8_t>(static_cast<unsigned>(v) & 0xFFU); };
  auto hi = [](int v) { return static_cast<std::uint8_t>((static_cast<unsigned>(v) >> 8U) & 0xFFU); };
  return {status,           0x90,
          lo(roll_cdeg),    hi(roll_cdeg),
          lo(pitch_cdeg),   hi(pitch_cdeg),
          lo(heave_up_cm),  hi(heave_up_cm),
          lo(heading_cdeg), hi(heading_cdeg)};
}

inline double deg(double d) { return d * kDegToRad; }

/// Heading [deg] -> yaw [rad] in [-pi, pi), written independently of the library.
inline double expected_yaw(double heading_deg) {
  double w = std::fmod(heading_deg + 180.0, 360.0);
  if (w < 0) {
    w += 360.0;
  }
  return (w - 180.0) * (kPi / 180.0);
}

}  // namespace rov::mru::test
