// Rotation of the DVL's axes into the vehicle's body axes (x forward, y starboard, z down).
//
// The mounting is given as the DVL's orientation in the body frame, zyx Euler angles
// [deg] (Fossen, as everywhere in this firmware): R = Rz(yaw) Ry(pitch) Rx(roll), and
//   v_body = R v_dvl,   C_body = R C_dvl R^T.
// Yaw is the A50's own `mounting_rotation_offset` convention: a rotation about the DVL's z
// (down), positive clockwise seen from above, i.e. yaw 90 means the DVL's x points to
// starboard, so a DVL-frame (1, 0, 0) is the body-frame (0, 1, 0)
// (PROTOCOL.md, "Axes and mounting", [axes.md]: the offset defines the vehicle frame).
// If the A50 itself is configured with a non-zero mounting_rotation_offset its reports are
// already in the vehicle frame: then the yaw here must be 0 (do not rotate twice).
//
// The lever arm (DVL position relative to the body origin) is NOT applied here: the
// navigation filter applies v_body_origin = v_dvl_point - omega x r with the body rates.
#pragma once

#include <array>

namespace rov::dvl {

struct MountingRpyDeg {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
};

class MountingRotation {
 public:
  MountingRotation() = default;
  /// False (and identity kept) when an angle is not finite or beyond +-360 deg.
  bool configure(const MountingRpyDeg& rpy);
  /// out = R v (out may alias v).
  void rotate_vector(const std::array<double, 3>& v, std::array<double, 3>& out) const;
  /// out = R C R^T, row-major 3x3 (out may alias c).
  void rotate_covariance(const std::array<double, 9>& c, std::array<double, 9>& out) const;
  /// Row-major R.
  [[nodiscard]] const std::array<double, 9>& matrix() const { return r_; }
  [[nodiscard]] bool is_identity() const { return identity_; }

 private:
  std::array<double, 9> r_{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  bool identity_ = true;
};

}  // namespace rov::dvl
