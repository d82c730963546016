#include "mru_out.hpp"

#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>

namespace rov::sim::hil {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

/// Rounds to the two decimals the sentence carries, so "-0.00" never appears.
double two_decimals(double v) {
  const double r = std::round(v * 100.0) / 100.0;
  return r == 0.0 ? 0.0 : r;
}
}  // namespace

MruValues mru_values(const Eigen::Matrix<double, 6, 1>& eta, const Eigen::Matrix<double, 6, 1>& nu, double z0_m) {
  MruValues v;
  v.roll_deg = eta(3) * kRadToDeg;
  v.pitch_deg = eta(4) * kRadToDeg;
  double h = std::fmod(eta(5) * kRadToDeg, 360.0);
  if (h < 0.0) h += 360.0;
  if (two_decimals(h) >= 360.0) h = 0.0;  // 359.996 would print as 360.00, outside [0, 360)
  v.heading_deg = h;
  v.heave_m = eta(2) - z0_m;
  v.roll_rate_deg_s = nu(3) * kRadToDeg;
  v.pitch_rate_deg_s = nu(4) * kRadToDeg;
  v.yaw_rate_deg_s = nu(5) * kRadToDeg;
  const double sphi = std::sin(eta(3)), cphi = std::cos(eta(3));
  const double sth = std::sin(eta(4)), cth = std::cos(eta(4));
  v.vertical_velocity_m_s = -sth * nu(0) + cth * sphi * nu(1) + cth * cphi * nu(2);
  return v;
}

std::uint8_t nmea_checksum(const char* body, std::size_t n) {
  unsigned cs = 0;
  for (std::size_t i = 0; i < n; ++i) cs ^= static_cast<unsigned char>(body[i]);
  return static_cast<std::uint8_t>(cs);
}

namespace {
/// Appends "$<body>*hh\r\n"; returns the new length or 0 on overflow.
std::size_t sentence(char* buf, std::size_t cap, std::size_t at, const char* fmt, double a, double b, double c,
                     double d) {
  if (at + 1 >= cap) return 0;
  buf[at] = '$';
  const int n = std::snprintf(buf + at + 1, cap - at - 1, fmt, two_decimals(a), two_decimals(b), two_decimals(c),
                              two_decimals(d));
  if (n < 0 || at + 1 + static_cast<std::size_t>(n) + 5 >= cap) return 0;
  const std::size_t body_end = at + 1 + static_cast<std::size_t>(n);
  const std::uint8_t cs = nmea_checksum(buf + at + 1, static_cast<std::size_t>(n));
  const int m = std::snprintf(buf + body_end, cap - body_end, "*%02X\r\n", static_cast<unsigned>(cs));
  if (m != 5) return 0;
  return body_end + 5;
}
}  // namespace

std::size_t format_psxn_pair(const MruValues& v, char* buf, std::size_t cap) {
  std::size_t n = sentence(buf, cap, 0, "PSXN,24,%.2f,%.2f,%.2f,%.2f", v.roll_rate_deg_s, v.pitch_rate_deg_s,
                           v.yaw_rate_deg_s, v.vertical_velocity_m_s);
  if (n == 0) return 0;
  n = sentence(buf, cap, n, "PSXN,23,%.2f,%.2f,%.2f,%.2f", v.roll_deg, v.pitch_deg, v.heading_deg, v.heave_m);
  return n;
}

std::string MruOut::open(const std::string& link_path) {
  rov::hal::linux_serial::PtyOptions opt;
  opt.symlink_path = link_path;
  if (!pty_.open(opt)) return pty_.last_error();
  return {};
}

bool MruOut::write(const char* data, std::size_t n) {
  std::size_t done = 0;
  bool flushed = false;
  while (done < n) {
    const ssize_t w = ::write(pty_.master_fd(), data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && !flushed && pty_.slave_fd() >= 0) {
      (void)::tcflush(pty_.slave_fd(), TCIFLUSH);
      ++flushes_;
      flushed = true;
      continue;
    }
    return false;
  }
  return true;
}

}  // namespace rov::sim::hil
