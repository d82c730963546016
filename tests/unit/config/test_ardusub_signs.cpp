// Thruster signs of the shipped BlueROV2 Heavy files against ArduSub's VECTORED_6DOF factor table.
//
// Source of the table: ArduPilot libraries/AP_Motors/AP_Motors6DOF.cpp, SUB_FRAME_VECTORED_6DOF
// (commit 0fd5fbf258e877389665051b1f7c7531ac1db76a), as transcribed in
// sim_host/vehicles/BLUEROV2_HEAVY.md ("the sheet") section 5.4 ([AS]); motor n's factors
// (roll, pitch, yaw, throttle, forward, lateral) say how its output enters each demand.
//
// Frames. Ours: body x forward, y starboard, z down (NED-type); the column of thruster i for a
// positive ESC command is s_i [e_i; r_i x e_i] (rows X, Y, Z [-], K, M, N [m]), e_i = `direction`,
// r_i = `position_m`, s_i = -1 when `reversed`, else +1.
// ArduSub's demands, as its pilot inputs define them: roll positive = right side down (+K),
// pitch positive = nose up (+M), yaw positive = nose right, clockwise seen from above (+N),
// throttle positive = ascend (-Z), forward positive = ahead (+X), lateral positive = to the
// right, starboard (+Y). So factor f of motor n has the sign of the column entry: roll ~ K,
// pitch ~ M, yaw ~ N, throttle ~ -Z, forward ~ X, lateral ~ Y.
// A zero factor: ArduSub leaves that contribution out. Then our entry must be exactly zero, except
// the roll and pitch moments of the horizontal thrusters, which come only from their depth below
// the CG (0.085 m, [VB] sheet 5.2) and which ArduSub neglects: |entry| <= |z_i|.
// Motor n drives ESC index n - 1; the sheet (5.1) numbers ArduSub's motors like our T1..T8.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "rov/config/vehicle.hpp"
#include "rov/core/allocation.hpp"

namespace {

const std::string kPlain = std::string(ROV_SOURCE_DIR) + "/sim_host/vehicles/bluerov2_heavy.toml";
const std::string kArduSub = std::string(ROV_SOURCE_DIR) + "/sim_host/vehicles/bluerov2_heavy_ardusub.toml";

/// Factors (roll, pitch, yaw, throttle, forward, lateral) of motors 1..8, sheet 5.4 [AS].
constexpr double kFactors[8][6] = {{0, 0, +1, 0, -1, +1},   // motor 1
                                   {0, 0, -1, 0, -1, -1},   // motor 2
                                   {0, 0, -1, 0, +1, +1},   // motor 3
                                   {0, 0, +1, 0, +1, -1},   // motor 4
                                   {+1, -1, 0, -1, 0, 0},   // motor 5
                                   {-1, -1, 0, -1, 0, 0},   // motor 6
                                   {+1, +1, 0, -1, 0, 0},   // motor 7
                                   {-1, +1, 0, -1, 0, 0}};  // motor 8

/// Our column entry that each factor has the sign of: row index into [X Y Z K M N] and a sign.
struct Axis {
  int row;
  double sign;
  const char* name;
};
constexpr Axis kAxes[6] = {{3, +1.0, "roll"},     {4, +1.0, "pitch"},   {5, +1.0, "yaw"},
                           {2, -1.0, "throttle"}, {0, +1.0, "forward"}, {1, +1.0, "lateral"}};

using Column = Eigen::Matrix<double, 6, 1>;

/// The wrench column of a positive ESC command of thruster t.
Column command_column(const rov::config::ThrusterSpec& t) {
  const Eigen::Vector3d r(t.position_m[0], t.position_m[1], t.position_m[2]);
  const Eigen::Vector3d e(t.direction[0], t.direction[1], t.direction[2]);
  return t.command_sign() * rov::core::thruster_column<double>(r, e);
}

/// Whether column c has the factor signs of motor m (0-based), with the zero-factor rule above.
bool matches_motor(const Column& c, double depth_m, int m, std::string* why) {
  for (int a = 0; a < 6; ++a) {
    const double f = kFactors[m][a];
    const double v = kAxes[a].sign * c(kAxes[a].row);
    bool ok = true;
    if (f != 0.0) {
      ok = v * f > 1e-3;  // same sign, not a vanishing entry
    } else if (kAxes[a].row == 3 || kAxes[a].row == 4) {
      ok = std::fabs(v) <= std::fabs(depth_m) + 1e-9;
    } else {
      ok = std::fabs(v) < 1e-9;
    }
    if (!ok) {
      if (why != nullptr) {
        *why = std::string(kAxes[a].name) + ": factor " + std::to_string(f) + ", column entry " + std::to_string(v);
      }
      return false;
    }
  }
  return true;
}

rov::config::VehicleDescription load(const std::string& path) {
  rov::config::VehicleDescription v;
  std::string err;
  EXPECT_TRUE(rov::config::load_vehicle(path, v, err)) << err;
  return v;
}

TEST(ArduSubSigns, ArduSubFileMatchesTheFactorTableForEveryThruster) {
  const auto v = load(kArduSub);
  ASSERT_EQ(v.thrusters.size(), 8U);
  for (int m = 0; m < 8; ++m) {
    // The thruster on ESC index m is ArduSub's motor m + 1 ...
    int found = -1;
    for (std::size_t j = 0; j < v.thrusters.size(); ++j) {
      if (v.thrusters[j].esc_index == m) found = static_cast<int>(j);
    }
    ASSERT_GE(found, 0) << "no thruster on ESC index " << m;
    const auto& t = v.thrusters[static_cast<std::size_t>(found)];
    EXPECT_TRUE(t.reversed) << t.name;
    std::string why;
    EXPECT_TRUE(matches_motor(command_column(t), t.position_m[2], m, &why))
        << t.name << " (ESC " << m << ") vs ArduSub motor " << m + 1 << ": " << why;
    // ... and no other thruster of the vehicle has motor m + 1's signs (the corner is unambiguous).
    for (std::size_t j = 0; j < v.thrusters.size(); ++j) {
      if (static_cast<int>(j) == found) continue;
      const auto& o = v.thrusters[j];
      EXPECT_FALSE(matches_motor(command_column(o), o.position_m[2], m, nullptr))
          << o.name << " also has the signs of ArduSub motor " << m + 1;
    }
  }
}

TEST(ArduSubSigns, PlainFileIsTheExactNegative) {
  const auto plain = load(kPlain);
  const auto as = load(kArduSub);
  ASSERT_EQ(plain.thrusters.size(), 8U);
  ASSERT_EQ(as.thrusters.size(), 8U);
  for (std::size_t j = 0; j < 8; ++j) {
    const auto& p = plain.thrusters[j];
    const auto& a = as.thrusters[j];
    // Same vehicle: geometry, ESC index and curve are identical; only the command sign differs.
    EXPECT_EQ(p.name, a.name);
    EXPECT_EQ(p.position_m, a.position_m) << p.name;
    EXPECT_EQ(p.direction, a.direction) << p.name;
    EXPECT_EQ(p.esc_index, a.esc_index) << p.name;
    EXPECT_EQ(p.max_forward_n, a.max_forward_n) << p.name;
    EXPECT_EQ(p.max_reverse_n, a.max_reverse_n) << p.name;
    EXPECT_EQ(p.deadband, a.deadband) << p.name;
    EXPECT_FALSE(p.reversed) << p.name;
    EXPECT_TRUE(a.reversed) << p.name;
    const Column cp = command_column(p);
    const Column ca = command_column(a);
    EXPECT_TRUE(cp == -ca) << p.name << ": " << cp.transpose() << " vs " << ca.transpose();
    // The plain file's positive command is the opposite of motor n's positive output, in every DOF.
    std::string why;
    EXPECT_TRUE(matches_motor(-cp, p.position_m[2], p.esc_index, &why)) << p.name << ": " << why;
    EXPECT_FALSE(matches_motor(cp, p.position_m[2], p.esc_index, nullptr)) << p.name;
  }
  // The rigid body and hydrodynamics are the same too.
  EXPECT_EQ(plain.params.mass_kg, as.params.mass_kg);
  EXPECT_EQ(plain.params.added_mass, as.params.added_mass);
  EXPECT_EQ(plain.params.linear_damping, as.params.linear_damping);
  EXPECT_EQ(plain.params.quadratic_damping, as.params.quadratic_damping);
  EXPECT_EQ(plain.params.buoyancy_n, as.params.buoyancy_n);
}

TEST(ArduSubSigns, SignConventionCheckOnOneHandComputedColumn) {
  // T1 of the ArduSub file, by hand: r = (0.156, 0.111, 0.085), e = (1, -1, 0)/sqrt 2, s = -1:
  // s e = (-0.7071, 0.7071, 0); r x (s e) = (-0.0601, -0.0601, 0.1888): motor 1 pushes aft and to
  // starboard and yaws the nose right (factors yaw +1, forward -1, lateral +1); the small roll and
  // pitch moments come from its 0.085 m below the CG (factors 0).
  const auto v = load(kArduSub);
  ASSERT_FALSE(v.thrusters.empty());
  const Column c = command_column(v.thrusters[0]);
  const double k = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(c(0), -k, 1e-6);
  EXPECT_NEAR(c(1), k, 1e-6);
  EXPECT_NEAR(c(2), 0.0, 1e-12);
  EXPECT_NEAR(c(3), -0.085 * k, 1e-6);
  EXPECT_NEAR(c(4), -0.085 * k, 1e-6);
  EXPECT_NEAR(c(5), (0.156 + 0.111) * k, 1e-6);
}

}  // namespace
