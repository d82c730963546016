// The simulated Kongsberg Seatex MRU of the host-in-the-loop simulator: the plant's motion
// converted to the sensor's conventions (hal/mru/PROTOCOL.md, "Units and signs") and written as
// $PSXN,24 then $PSXN,23 on the master side of a pseudo-terminal.
//
// Conversion from the plant (NED earth frame, body x forward / y starboard / z down, zyx
// Euler angles phi, theta, psi; body rates p, q, r):
//   roll    [deg] = phi     (Seatex "positive port side up" = starboard down = +phi)
//   pitch   [deg] = theta   (Seatex "positive bow up" = +theta in NED, z down)
//   heading [deg] = psi wrapped to [0, 360)
//   heave   [m]   = z - z0, positive down (z0: depth at the start; the MRU's heave is a
//                   displacement about a mean, and the firmware does not use it)
//   rates   [deg/s] = p, q, r: body rates, what the firmware's default rate_frame "body"
//                   expects ($PSXN,24 fields 1-3)
//   vertical velocity [m/s] = z_dot = (J(eta) nu)_z, positive down
// Order: $PSXN,24 before $PSXN,23, so the firmware attaches the rates of the same instant
// to the attitude sample it makes on the 23 (serial_mru.hpp). Two decimals, like the
// sensor (0.01 deg, 0.01 deg/s, 0.01 m).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

#include "rov/hal/linux_serial/pty_pair.hpp"

namespace rov::sim::hil {

/// One MRU output set in the sensor's units and signs.
struct MruValues {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double heading_deg = 0.0;  ///< [0, 360)
  double heave_m = 0.0;      ///< positive down
  double roll_rate_deg_s = 0.0;
  double pitch_rate_deg_s = 0.0;
  double yaw_rate_deg_s = 0.0;
  double vertical_velocity_m_s = 0.0;  ///< positive down
};

/// Converts the plant state (eta: x, y, z [m], phi, theta, psi [rad]; nu: u, v, w [m/s],
/// p, q, r [rad/s]) to MRU values; z0_m is the heave reference depth.
MruValues mru_values(const Eigen::Matrix<double, 6, 1>& eta, const Eigen::Matrix<double, 6, 1>& nu, double z0_m);

/// XOR of the characters between '$' and '*' of `body` (the text without '$' and '*hh').
std::uint8_t nmea_checksum(const char* body, std::size_t n);

/// Writes "$PSXN,24,...*hh\r\n$PSXN,23,...*hh\r\n" into buf; returns its length (0 if the
/// buffer is too small).
std::size_t format_psxn_pair(const MruValues& v, char* buf, std::size_t cap);

/// The pty side of the simulated MRU.
class MruOut {
 public:
  /// Creates the pty, raw, with a symlink at link_path (empty: none). Empty string or an error.
  std::string open(const std::string& link_path);
  /// Writes n bytes without blocking. If the line is full (nobody reads), the pending input
  /// on the slave side is flushed first, as bytes a real serial line nobody reads are lost.
  /// False on a write error.
  bool write(const char* data, std::size_t n);
  [[nodiscard]] const std::string& slave_path() const { return pty_.slave_path(); }
  [[nodiscard]] std::uint64_t flushes() const { return flushes_; }
  void close() { pty_.close(); }

 private:
  rov::hal::linux_serial::PtyPair pty_;
  std::uint64_t flushes_ = 0;
};

}  // namespace rov::sim::hil
