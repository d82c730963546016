// 6-DOF pieces of the core: kinematics J (eq 2), the Fossen model and its regressor
// (eqs 1, 3, 16, 18), thruster allocation and the thrust curve.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "rov/core/allocation.hpp"
#include "rov/core/fossen_regressor.hpp"
#include "rov/core/kinematics.hpp"
#include "rov/core/mrac.hpp"
#include "rov/core/thrust_curve.hpp"
#include "rov/core/vehicle_model.hpp"

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Kin = rov::core::EulerKinematics<double>;
using Model = rov::core::FossenRegressorModel<double>;
using Alloc = rov::core::ThrusterAllocator<double, 8>;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Vec6 random_vec(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = u(rng);
  return v;
}

Vec6 random_pose(std::mt19937& rng) {
  Vec6 eta = random_vec(rng, -10.0, 10.0);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), pitch(-80.0 * kDeg, 80.0 * kDeg);
  eta(3) = ang(rng);
  eta(4) = pitch(rng);
  eta(5) = ang(rng);
  return eta;
}

TEST(Kinematics, JInverseTimesJIsIdentity) {
  std::mt19937 rng(7);
  for (int t = 0; t < 1000; ++t) {
    const Vec6 eta = random_pose(rng);
    const Kin k(eta, Vec6::Zero(), 0.01);
    ASSERT_TRUE(k.regular());
    EXPECT_LT((k.j_inv() * k.j() - Mat6::Identity()).norm(), 1e-12);
    EXPECT_LT((k.rotation().transpose() * k.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(Kinematics, JDotMatchesFiniteDifference) {
  std::mt19937 rng(8);
  for (int t = 0; t < 200; ++t) {
    const Vec6 eta = random_pose(rng);
    const Vec6 nu = random_vec(rng, -1.0, 1.0);
    const Kin k(eta, nu, 0.01);
    const Vec6 eta_dot = k.to_earth(nu);
    const double h = 1e-6;
    const Mat6 jp = Kin(eta + h * eta_dot, nu, 0.01).j();
    const Mat6 jm = Kin(eta - h * eta_dot, nu, 0.01).j();
    const Mat6 fd = (jp - jm) / (2.0 * h);
    EXPECT_LT((k.j_dot() - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "eta=" << eta.transpose();
    EXPECT_LT((k.jdot_times(nu) - k.j_dot() * nu).norm(), 1e-12);
  }
}

TEST(Kinematics, AccelerationMappingInvertsEquation19) {
  std::mt19937 rng(9);
  for (int t = 0; t < 200; ++t) {
    const Vec6 eta = random_pose(rng), nu = random_vec(rng, -1.0, 1.0), a_x = random_vec(rng, -2.0, 2.0);
    const Kin k(eta, nu, 0.01);
    const Vec6 a_q = k.accel_to_vehicle(a_x, nu);
    EXPECT_LT((k.j_dot() * nu + k.j() * a_q - a_x).norm(), 1e-10);  // eq (19)
    const Vec6 s = random_vec(rng, -1.0, 1.0);
    EXPECT_LT((k.error_to_vehicle(s) - k.j_inv() * s).norm(), 1e-12);
  }
}

TEST(Kinematics, SingularNearPlusMinus90DegreesPitch) {
  Vec6 eta = Vec6::Zero();
  const double min_cos = std::cos(85.0 * kDeg);
  for (double pitch_deg : {85.5, 89.9, 90.0, -90.0, -87.0}) {
    eta(4) = pitch_deg * kDeg;
    const Kin k(eta, Vec6::Constant(0.3), min_cos);
    EXPECT_FALSE(k.regular()) << pitch_deg;
    EXPECT_TRUE(k.to_earth(Vec6::Constant(0.3)).allFinite());
  }
  eta(4) = 84.0 * kDeg;
  EXPECT_TRUE(Kin(eta, Vec6::Zero(), min_cos).regular());
}

rov::core::VehicleParams<double> random_vehicle(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(0.1, 50.0), small(-0.05, 0.05);
  rov::core::VehicleParams<double> v;
  v.mass_kg = pos(rng);
  v.inertia_kg_m2 << pos(rng) / 10, pos(rng) / 10, pos(rng) / 10;
  v.r_g_m.setZero();  // the controller's model family: origin at the CG
  v.r_b_m << small(rng), small(rng), small(rng);
  v.weight_n = v.mass_kg * 9.81;
  v.buoyancy_n = v.weight_n + 10.0 * small(rng) * 100.0;
  for (int i = 0; i < 6; ++i) {
    v.added_mass(i) = pos(rng) / 5;
    v.linear_damping(i) = pos(rng);
    v.quadratic_damping(i) = pos(rng) * 3;
  }
  return v;
}

TEST(FossenRegressor, PhiThetaEqualsModelForRandomStates) {
  std::mt19937 rng(10);
  for (int t = 0; t < 2000; ++t) {
    const auto vp = random_vehicle(rng);
    const rov::core::VehicleModel<double> vm(vp);
    const Vec6 eta = random_pose(rng), nu = random_vec(rng, -2.0, 2.0), a = random_vec(rng, -3.0, 3.0);
    Model::Regressor phi;
    Model::regressor(eta, nu, a, phi);
    const Vec6 via_phi = phi * Model::theta_of(vp);
    const Vec6 direct = vm.mass_matrix() * a + vm.n(eta, nu);  // M a + n(x, q')
    for (int i = 0; i < 6; ++i) {
      ASSERT_NEAR(via_phi(i), direct(i), 1e-9 * std::max(1.0, direct.cwiseAbs().maxCoeff())) << "row " << i;
    }
  }
}

TEST(VehicleModel, CoriolisIsSkewSymmetricAndDoesNoWork) {
  // nu^T C(nu) nu = 0 for the Fossen C_RB and C_A (energy conservation), r_g != 0 too.
  std::mt19937 rng(11);
  for (int t = 0; t < 500; ++t) {
    auto vp = random_vehicle(rng);
    vp.r_g_m << 0.01, -0.02, 0.03;
    const rov::core::VehicleModel<double> vm(vp);
    const Vec6 nu = random_vec(rng, -2.0, 2.0);
    EXPECT_NEAR(nu.dot(vm.coriolis(nu) * nu), 0.0, 1e-9);
    const Mat6 m = vm.mass_matrix();
    EXPECT_LT((m - m.transpose()).norm(), 1e-12);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(m).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(VehicleModel, RestoringForcesOfAHeavyVehicleAtRest) {
  rov::core::VehicleParams<double> v;
  v.weight_n = 132.57;
  v.buoyancy_n = 131.59;
  v.r_b_m << 0, 0, -0.01;
  const rov::core::VehicleModel<double> vm(v);
  Vec6 eta = Vec6::Zero();
  const Vec6 g0 = vm.restoring(eta);
  EXPECT_NEAR(g0(2), -(132.57 - 131.59), 1e-12);  // heavy: g_z = -(W - B), the vehicle sinks
  EXPECT_NEAR(g0.tail<3>().norm(), 0.0, 1e-12);
  eta(3) = 10.0 * kDeg;  // rolled: buoyancy above the CG rights it, K = -z_b B cos(theta) sin(phi) ... sign check
  const Vec6 g = vm.restoring(eta);
  EXPECT_NEAR(g(3), (0.0 - 131.59 * -0.01) * std::sin(10.0 * kDeg), 1e-12);
  EXPECT_GT(g(3), 0.0) << "g enters as +g on the left: a positive g_K opposes positive roll";
}

// BlueROV2 Heavy thruster layout, sim_host/vehicles/BLUEROV2_HEAVY.md 5.2 (beta_3 = 3 pi / 2).
Alloc::ConfigMatrix heavy_b() {
  const double s = std::sqrt(0.5);
  const double pos[8][3] = {{0.156, 0.111, 0.085},   {0.156, -0.111, 0.085}, {-0.156, 0.111, 0.085},
                            {-0.156, -0.111, 0.085}, {0.120, 0.218, 0.0},    {0.120, -0.218, 0.0},
                            {-0.120, 0.218, 0.0},    {-0.120, -0.218, 0.0}};
  const double dir[8][3] = {{s, -s, 0}, {s, s, 0},  {-s, -s, 0}, {-s, s, 0},
                            {0, 0, -1}, {0, 0, -1}, {0, 0, -1},  {0, 0, -1}};
  Alloc::ConfigMatrix b;
  for (int j = 0; j < 8; ++j) {
    b.col(j) = rov::core::thruster_column<double>(Eigen::Vector3d(pos[j][0], pos[j][1], pos[j][2]),
                                                  Eigen::Vector3d(dir[j][0], dir[j][1], dir[j][2]));
  }
  return b;
}

TEST(Allocation, HeavyMatrixMatchesTheVehicleSheet) {
  const auto b = heavy_b();
  // Spot checks against the table in BLUEROV2_HEAVY.md 5.3.
  EXPECT_NEAR(b(3, 0), 0.0601, 1e-4);
  EXPECT_NEAR(b(4, 0), 0.0601, 1e-4);
  EXPECT_NEAR(b(5, 0), -0.1888, 1e-4);
  EXPECT_NEAR(b(3, 4), -0.218, 1e-12);
  EXPECT_NEAR(b(4, 4), 0.120, 1e-12);
  EXPECT_NEAR(b(5, 1), 0.1888, 1e-4);
}

TEST(Allocation, PseudoInverseIsARightInverseForAFullRankLayout) {
  Alloc a;
  ASSERT_EQ(a.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                        Alloc::Thrusts::Ones(), 0x3F),
            rov::core::AllocationError::kOk);
  EXPECT_LT((a.b() * a.pinv() - Mat6::Identity()).norm(), 1e-10);
}

TEST(Allocation, WeightsShiftEffortAndKeepTheRightInverse) {
  Alloc even, weighted;
  Alloc::Thrusts w = Alloc::Thrusts::Ones();
  w(0) = 10.0;  // T1 expensive
  ASSERT_EQ(even.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                           Alloc::Thrusts::Ones(), 0x3F),
            rov::core::AllocationError::kOk);
  ASSERT_EQ(weighted.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4), w, 0x3F),
            rov::core::AllocationError::kOk);
  EXPECT_LT((weighted.b() * weighted.pinv() - Mat6::Identity()).norm(), 1e-10);
  Vec6 tau;
  tau << 10, 5, 0, 0, 0, 1;
  const Alloc::Thrusts fe = even.pinv() * tau, fw = weighted.pinv() * tau;
  EXPECT_LT(std::fabs(fw(0)), 0.5 * std::fabs(fe(0)));
  // The weighted solution minimizes f^T W f among exact solutions: it costs less than the even one.
  EXPECT_LE(fw.dot(w.asDiagonal() * fw), fe.dot(w.asDiagonal() * fe) + 1e-12);
}

TEST(Allocation, FourDofMaskAllocatesOnlyControlledDofs) {
  Alloc a;
  const std::uint32_t mask = 0b100111;  // surge, sway, heave, yaw
  ASSERT_EQ(a.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                        Alloc::Thrusts::Ones(), mask),
            rov::core::AllocationError::kOk);
  const Mat6 bbp = a.b() * a.pinv();
  for (int i : {0, 1, 2, 5}) {
    for (int k : {0, 1, 2, 5}) EXPECT_NEAR(bbp(i, k), i == k ? 1.0 : 0.0, 1e-10) << i << "," << k;
  }
  EXPECT_EQ(a.pinv().col(3).norm(), 0.0);
  EXPECT_EQ(a.pinv().col(4).norm(), 0.0);
}

TEST(Allocation, DesaturationKeepsTheWrenchDirection) {
  Alloc a;
  ASSERT_EQ(a.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                        Alloc::Thrusts::Ones(), 0x3F),
            rov::core::AllocationError::kOk);
  std::mt19937 rng(12);
  int scaled = 0;
  for (int t = 0; t < 1000; ++t) {
    const Vec6 tau = random_vec(rng, -1.0, 1.0).cwiseProduct((Vec6() << 400, 400, 400, 40, 40, 60).finished());
    Alloc::Thrusts f;
    const double k = a.allocate(tau, f);
    ASSERT_GT(k, 0.0);
    ASSERT_LE(k, 1.0);
    for (int j = 0; j < 8; ++j) {
      ASSERT_LE(f(j), 51.4 + 1e-9);
      ASSERT_GE(f(j), -39.9 - 1e-9);
    }
    const Vec6 produced = a.wrench(f);
    EXPECT_LT((produced - k * tau).norm(), 1e-9 * tau.norm()) << "direction changed";
    if (k < 1.0) {
      ++scaled;
      double worst = 0.0;
      for (int j = 0; j < 8; ++j) worst = std::max({worst, f(j) / 51.4, f(j) / -39.9});
      EXPECT_NEAR(worst, 1.0, 1e-9) << "scaled but no thruster at its limit";
    }
  }
  EXPECT_GT(scaled, 100) << "the test must exercise desaturation";
}

TEST(Allocation, RmaFactorsReduceToEquation33WhenBIsIdentity) {
  Alloc a;
  Alloc::ConfigMatrix b = Alloc::ConfigMatrix::Zero();
  b.leftCols<6>() = Mat6::Identity();
  Alloc::Thrusts lim = Alloc::Thrusts::Constant(150.0);
  ASSERT_EQ(a.configure(b, 6, -lim, lim, Alloc::Thrusts::Ones(), 0x3F), rov::core::AllocationError::kOk);
  Vec6 tau;
  tau << 100, -300, 150, 600, -150.0001, 0;
  Vec6 f_a;
  a.rma_factors(tau, f_a);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f_a(i), rov::core::rma_factor(150.0, tau(i)), 1e-15) << i;
}

TEST(Allocation, RmaFactorsTakeTheSmallestRatioOfContributingThrusters) {
  std::mt19937 rng(14);
  for (std::uint32_t mask : {0x3FU, 0b100111U}) {
    Alloc a;
    ASSERT_EQ(a.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                          Alloc::Thrusts::Ones(), mask),
              rov::core::AllocationError::kOk);
    for (int t = 0; t < 200; ++t) {
      const Vec6 tau = random_vec(rng, -300.0, 300.0);
      Vec6 f_a;
      a.rma_factors(tau, f_a);
      // Independent evaluation of the rule.
      const Alloc::Thrusts f = a.pinv() * tau;
      for (int i = 0; i < 6; ++i) {
        double expect = 1.0;
        for (int j = 0; j < 8; ++j) {
          if (std::fabs(a.pinv()(j, i)) <= 1e-9 * a.pinv().col(i).cwiseAbs().maxCoeff()) continue;
          const double lim = f(j) > 0 ? 51.4 : 39.9;
          expect = std::min(expect, std::min(1.0, lim / std::fabs(f(j))));
        }
        EXPECT_DOUBLE_EQ(f_a(i), expect) << "mask " << mask << " dof " << i;
      }
    }
  }
  // With roll and pitch passive, surge does not use the vertical thrusters: a hard heave
  // demand that saturates them leaves surge unadjusted.
  Alloc a4;
  ASSERT_EQ(a4.configure(heavy_b(), 8, Alloc::Thrusts::Constant(-39.9), Alloc::Thrusts::Constant(51.4),
                         Alloc::Thrusts::Ones(), 0b100111U),
            rov::core::AllocationError::kOk);
  Vec6 tau = Vec6::Zero();
  tau(2) = -400.0;
  Vec6 f_a;
  a4.rma_factors(tau, f_a);
  EXPECT_NEAR(f_a(2), 51.4 / 100.0, 1e-9);  // four vertical thrusters share 400 N
  EXPECT_DOUBLE_EQ(f_a(0), 1.0);
  EXPECT_DOUBLE_EQ(f_a(5), 1.0);
}

TEST(Allocation, RejectsBadLayouts) {
  Alloc a;
  auto b = heavy_b();
  const auto lo = Alloc::Thrusts::Constant(-39.9), hi = Alloc::Thrusts::Constant(51.4), w = Alloc::Thrusts::Ones();
  EXPECT_EQ(a.configure(b, 4, lo, hi, w, 0x3F), rov::core::AllocationError::kRankDeficient)
      << "horizontal thrusters alone cannot heave";
  EXPECT_EQ(a.configure(b, 4, lo, hi, w, 0b100011), rov::core::AllocationError::kOk) << "but can surge, sway, yaw";
  EXPECT_EQ(a.configure(b, 0, lo, hi, w, 0x3F), rov::core::AllocationError::kBadCount);
  EXPECT_EQ(a.configure(b, 9, lo, hi, w, 0x3F), rov::core::AllocationError::kBadCount);
  EXPECT_EQ(a.configure(b, 8, -lo, hi, w, 0x3F), rov::core::AllocationError::kBadLimits);
  EXPECT_EQ(a.configure(b, 8, lo, hi, -w, 0x3F), rov::core::AllocationError::kBadWeight);
  b(0, 0) = std::nan("");
  EXPECT_EQ(a.configure(b, 8, lo, hi, w, 0x3F), rov::core::AllocationError::kNonFinite);
}

TEST(ThrustCurve, T200DeadbandMaximaAndRoundTrip) {
  const rov::core::ThrustCurve<double> c;
  EXPECT_EQ(c.thrust(0.0), 0.0);
  EXPECT_EQ(c.thrust(0.069), 0.0);
  EXPECT_EQ(c.thrust(-0.069), 0.0);
  EXPECT_NEAR(c.thrust(1.0), 51.4, 1e-12);
  EXPECT_NEAR(c.thrust(-1.0), -39.9, 1e-12);
  EXPECT_NEAR(c.thrust(2.0), 51.4, 1e-12);
  EXPECT_EQ(c.thrust(std::nan("")), 0.0);
  EXPECT_EQ(c.command(0.0), 0.0);
  EXPECT_NEAR(c.command(1e-9), 0.07, 1e-4) << "smallest thrust jumps the deadband";
  EXPECT_EQ(c.command(100.0), 1.0);
  EXPECT_EQ(c.command(-100.0), -1.0);
  double prev = -1e9;
  for (double f = -39.9; f <= 51.4; f += 0.1) {
    const double u = c.command(f);
    EXPECT_NEAR(c.thrust(u), f, 1e-9) << f;
    EXPECT_GE(u, prev);
    prev = u;
  }
}

// The 6-DOF controller with the Fossen regressor: singular pitch and bad input give a
// zero command and a fault, never NaN.
TEST(SixDofController, SingularKinematicsGiveASafeCommand) {
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  C c;
  C::Config cfg;
  cfg.gamma_inv.setConstant(1.0);
  cfg.theta0.setConstant(1.0);
  ASSERT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  C::Measurement m;
  m.x(4) = 89.99 * kDeg;
  m.qdot.setConstant(0.1);
  C::Reference r;
  const auto cmd = c.step(m, r, 0.02);
  EXPECT_FALSE(cmd.valid);
  EXPECT_TRUE(cmd.faults.has(rov::core::Fault::kKinematicsSingular));
  EXPECT_TRUE(cmd.tau.allFinite());
  EXPECT_EQ(cmd.tau.norm(), 0.0);
  m.x(4) = 10.0 * kDeg;
  EXPECT_TRUE(c.step(m, r, 0.02).valid);
}

TEST(SixDofController, UncontrolledDofsAreNotCommandedNorAdapted) {
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  C c;
  C::Config cfg;
  cfg.gamma_inv.setConstant(10.0);
  cfg.theta0.setConstant(5.0);
  cfg.controlled_mask = 0b100111;  // roll and pitch passive
  ASSERT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  std::mt19937 rng(13);
  for (int k = 0; k < 200; ++k) {
    C::Measurement m;
    m.x = random_vec(rng, -0.3, 0.3);
    m.qdot = random_vec(rng, -0.3, 0.3);
    C::Reference r;
    r.r = random_vec(rng, -1.0, 1.0);
    const auto cmd = c.step(m, r, 0.02);
    ASSERT_TRUE(cmd.valid);
    EXPECT_EQ(cmd.tau(3), 0.0);
    EXPECT_EQ(cmd.tau(4), 0.0);
    EXPECT_NE(cmd.tau(5), 0.0);
  }
  // Parameters that appear only in the roll and pitch rows never move (M_44 and M_55 also
  // enter the yaw row through the Coriolis terms, so they may).
  for (int j : {Model::kLinearDamping + 3, Model::kLinearDamping + 4, Model::kQuadraticDamping + 3,
                Model::kQuadraticDamping + 4}) {
    EXPECT_EQ(c.theta_hat()(j), 5.0) << j;
  }
  EXPECT_NE(c.theta_hat()(Model::kMass + 5), 5.0);
  cfg.controlled_mask = 0;
  EXPECT_EQ(C::validate(cfg), rov::core::ConfigError::kDofMask);
  cfg.controlled_mask = 0x40;
  EXPECT_EQ(C::validate(cfg), rov::core::ConfigError::kDofMask);
}

// A pilot mode hands heave to the controller and takes it back at run time: while inactive
// the DOF gets no command and adapts nothing; activating it is bumpless (the reference
// model starts at the measured depth and rate, so the first command has no error term).
TEST(SixDofController, ActiveMaskHandsADofOverAtRunTime) {
  using C = rov::core::MracController<Model, rov::core::AllocationSaturation<double, 8>>;
  C c;
  C::Config cfg;
  cfg.gamma_inv.setConstant(10.0);
  cfg.theta0.setConstant(5.0);
  cfg.controlled_mask = 0b100100;  // heave and yaw may be controlled
  ASSERT_EQ(c.configure(cfg), rov::core::ConfigError::kOk);
  EXPECT_EQ(c.active_mask(), 0b100100U);
  c.set_active_mask(0b100000U | 0b000001U);  // yaw only; surge is not configured: ignored
  EXPECT_EQ(c.active_mask(), 0b100000U);
  EXPECT_FALSE(c.controlled(2));
  C::Measurement m;
  m.x << 0.0, 0.0, 4.0, 0.0, 0.0, 0.3;
  m.qdot << 0.0, 0.0, 0.2, 0.0, 0.0, 0.0;
  C::Reference r;
  r.r = m.x;
  r.r(2) = 6.0;  // a depth reference that would drive a heave command if heave were active
  const double w_minus_b0 = c.theta_hat()(Model::kNetWeight);
  for (int k = 0; k < 50; ++k) {
    const auto cmd = c.step(m, r, 0.02);
    ASSERT_TRUE(cmd.valid);
    EXPECT_EQ(cmd.tau(2), 0.0) << k;
    EXPECT_EQ(c.x_d()(2), m.x(2)) << "inactive: the reference model follows the measurement";
    m.x(2) += 0.2 * 0.02;
  }
  // W - B appears in the heave row only (level attitude): no adaptation while heave is off.
  EXPECT_EQ(c.theta_hat()(Model::kNetWeight), w_minus_b0);
  c.set_active_mask(0b100100U);
  const auto first = c.step(m, r, 0.02);
  ASSERT_TRUE(first.valid);
  EXPECT_EQ(c.x_d()(2), m.x(2)) << "bumpless: starts at the measured depth";
  EXPECT_DOUBLE_EQ(c.xdot_d()(2), 0.2) << "and at the measured rate";
  EXPECT_NE(first.tau(2), 0.0);
  m.x(2) += 0.2 * 0.02;
  (void)c.step(m, r, 0.02);
  EXPECT_NE(c.theta_hat()(Model::kNetWeight), w_minus_b0) << "adapts once active";
}

}  // namespace
