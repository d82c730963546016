// Thruster allocation: from the generalized force tau (6) to p thruster forces f, tau = B f.
//
// B (6 x p) is the thrust configuration matrix: column j = [e_j; r_j x e_j] for a thruster
// at r_j [m] (body frame) pushing along the unit vector e_j for positive thrust.
//
// Allocation uses the weighted pseudo-inverse restricted to the controlled DOFs,
//   B_c = S B (rows of uncontrolled DOFs zeroed),  B^+ = W^-1 B_c^T (B_c W^-1 B_c^T)^-1,
// computed once in configure() (W = diag of per-thruster weights, a larger weight makes a
// thruster work less). Uncontrolled DOFs get no share, so B^+ has zero columns for them.
//
// Desaturation is direction-preserving: when any f_j = (B^+ tau)_j lies outside
// [f_min_j, f_max_j], the whole vector is scaled by the largest k <= 1 that brings every
// thruster inside its limits. The wrench keeps its direction; thrusters are never clipped
// one by one.
//
// RMA through the thrusters (eq 33 per thruster, then per DOF): with f = B^+ tau,
//   rho_j = min(f_lim_j / |f_j|, 1), f_lim_j = f_max_j for f_j > 0, -f_min_j for f_j < 0,
//   f_a,i = min over the thrusters j with B^+(j, i) != 0 (above rounding) of rho_j,
// i.e. a DOF takes the smallest ratio among the thrusters its demand is spread over. With
// B = I this is eq (33) exactly: rho_i = min(tau_max,i / |tau_c,i|, 1) = f_a,i.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

namespace rov::core {

enum class AllocationError : std::uint8_t {
  kOk = 0,
  kBadCount,       ///< thruster count outside 1..P
  kNonFinite,      ///< a NaN/inf in B, limits or weights
  kBadLimits,      ///< f_min >= 0 or f_max <= 0 for some thruster
  kBadWeight,      ///< a weight <= 0
  kRankDeficient,  ///< the thrusters cannot produce every controlled DOF
};

constexpr const char* to_string(AllocationError e) {
  switch (e) {
    case AllocationError::kOk:
      return "ok";
    case AllocationError::kBadCount:
      return "thruster count out of range";
    case AllocationError::kNonFinite:
      return "a value is not finite";
    case AllocationError::kBadLimits:
      return "thruster limits must satisfy f_min < 0 < f_max";
    case AllocationError::kBadWeight:
      return "thruster weights must be > 0";
    case AllocationError::kRankDeficient:
      return "the thrusters cannot produce every controlled DOF";
  }
  return "unknown";
}

/// One thruster column [e; r x e] of B.
template <typename S>
Eigen::Matrix<S, 6, 1> thruster_column(const Eigen::Matrix<S, 3, 1>& position_m,
                                       const Eigen::Matrix<S, 3, 1>& direction) {
  Eigen::Matrix<S, 6, 1> c;
  c.template head<3>() = direction;
  c.template tail<3>() = position_m.cross(direction);
  return c;
}

template <typename S, int P>
class ThrusterAllocator {
 public:
  using Wrench = Eigen::Matrix<S, 6, 1>;
  using Thrusts = Eigen::Matrix<S, P, 1>;
  using ConfigMatrix = Eigen::Matrix<S, 6, P>;
  using PseudoInverse = Eigen::Matrix<S, P, 6>;
  static constexpr int kMaxThrusters = P;

  /// B: columns 0..count-1 used. Limits [N]: f_min < 0 < f_max. dof_mask: bit i = DOF i
  /// controlled. Computes B^+ once; nothing is allocated.
  AllocationError configure(const ConfigMatrix& b, int count, const Thrusts& f_min, const Thrusts& f_max,
                            const Thrusts& weights, std::uint32_t dof_mask) {
    if (count < 1 || count > P) return AllocationError::kBadCount;
    if (!b.allFinite() || !f_min.allFinite() || !f_max.allFinite() || !weights.allFinite()) {
      return AllocationError::kNonFinite;
    }
    for (int j = 0; j < count; ++j) {
      if (!(f_min(j) < S(0)) || !(f_max(j) > S(0))) return AllocationError::kBadLimits;
      if (!(weights(j) > S(0))) return AllocationError::kBadWeight;
    }
    ConfigMatrix bc = b;
    for (int j = count; j < P; ++j) bc.col(j).setZero();
    for (int i = 0; i < 6; ++i) {
      if (((dof_mask >> i) & 1U) == 0U) bc.row(i).setZero();
    }
    Thrusts w_inv = Thrusts::Zero();
    for (int j = 0; j < count; ++j) w_inv(j) = S(1) / weights(j);
    Eigen::Matrix<S, 6, 6> g = bc * w_inv.asDiagonal() * bc.transpose();
    const S scale = g.diagonal().maxCoeff();
    if (!(scale > S(0))) return AllocationError::kRankDeficient;
    for (int i = 0; i < 6; ++i) {
      if (((dof_mask >> i) & 1U) == 0U) g(i, i) = scale;  // keeps G invertible; B^+ column stays 0
    }
    const Eigen::LDLT<Eigen::Matrix<S, 6, 6>> ldlt(g);
    const auto d = ldlt.vectorD();
    // Rank check: every pivot of G must be a reasonable fraction of the largest.
    if (ldlt.info() != Eigen::Success || !(d.minCoeff() > scale * S(1e-9))) return AllocationError::kRankDeficient;
    // Column by column: a fixed-size vector right-hand side takes Eigen's unrolled triangular
    // solve; a matrix one takes the blocked solver, whose (never taken) heap fallback would link
    // malloc into a bare-metal image (core/baremetal checks the image for it).
    Eigen::Matrix<S, 6, 6> g_inv;
    for (int i = 0; i < 6; ++i) g_inv.col(i) = ldlt.solve(Eigen::Matrix<S, 6, 1>::Unit(i));
    b_ = b;
    count_ = count;
    f_min_ = f_min;
    f_max_ = f_max;
    dof_mask_ = dof_mask;
    pinv_ = w_inv.asDiagonal() * bc.transpose() * g_inv;
    for (int i = 0; i < 6; ++i) {
      if (((dof_mask >> i) & 1U) == 0U) pinv_.col(i).setZero();
    }
    for (int j = count; j < P; ++j) pinv_.row(j).setZero();
    configured_ = true;
    return AllocationError::kOk;
  }

  /// f = B^+ tau, then direction-preserving desaturation. Returns the scale k in (0, 1]
  /// that was applied (1: no thruster at its limit).
  S allocate(const Wrench& tau, Thrusts& f) const {
    f = pinv_ * tau;
    S k = S(1);
    for (int j = 0; j < count_; ++j) {
      if (f(j) > f_max_(j)) {
        k = std::fmin(k, f_max_(j) / f(j));
      } else if (f(j) < f_min_(j)) {
        k = std::fmin(k, f_min_(j) / f(j));
      }
    }
    if (k < S(1)) f *= k;
    return k;
  }

  /// RMA factors per DOF from the per-thruster ratios (see the header comment).
  void rma_factors(const Wrench& tau, Wrench& f_a) const {
    const Thrusts f = pinv_ * tau;
    Thrusts rho = Thrusts::Ones();
    for (int j = 0; j < count_; ++j) {
      if (f(j) > f_max_(j)) {
        rho(j) = f_max_(j) / f(j);
      } else if (f(j) < f_min_(j)) {
        rho(j) = f_min_(j) / f(j);
      }
    }
    for (int i = 0; i < 6; ++i) {
      // Thruster j contributes to DOF i when |B^+(j, i)| is above rounding noise.
      const S floor = S(1e-9) * pinv_.col(i).cwiseAbs().maxCoeff();
      S m = S(1);
      for (int j = 0; j < count_; ++j) {
        if (std::fabs(pinv_(j, i)) > floor) m = std::fmin(m, rho(j));
      }
      f_a(i) = m;
    }
  }

  /// Largest wrench the thrusters can produce along each DOF alone, [N] or [N m]: for the
  /// unit wrench e_i, the largest k with every thruster of k B^+ e_i inside its limits in
  /// both directions (the smaller of the two). 0 for a DOF the allocation does not serve.
  [[nodiscard]] Wrench deliverable() const {
    Wrench out = Wrench::Zero();
    for (int i = 0; i < 6; ++i) {
      S k = S(0);
      bool any = false;
      for (int j = 0; j < count_; ++j) {
        const S f = pinv_(j, i);
        if (!(std::fabs(f) > S(0))) continue;
        // +e_i needs f, -e_i needs -f: both must fit.
        const S kp = f > S(0) ? f_max_(j) / f : f_min_(j) / f;
        const S kn = f > S(0) ? -f_min_(j) / f : -f_max_(j) / f;
        const S kj = std::fmin(kp, kn);
        k = any ? std::fmin(k, kj) : kj;
        any = true;
      }
      out(i) = any ? k : S(0);
    }
    return out;
  }

  /// tau = B f (what the thrusters actually produce).
  [[nodiscard]] Wrench wrench(const Thrusts& f) const { return b_ * f; }

  [[nodiscard]] const ConfigMatrix& b() const { return b_; }
  [[nodiscard]] const PseudoInverse& pinv() const { return pinv_; }
  [[nodiscard]] int count() const { return count_; }
  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] const Thrusts& f_min() const { return f_min_; }
  [[nodiscard]] const Thrusts& f_max() const { return f_max_; }

 private:
  ConfigMatrix b_ = ConfigMatrix::Zero();
  PseudoInverse pinv_ = PseudoInverse::Zero();
  Thrusts f_min_ = Thrusts::Constant(S(-1));
  Thrusts f_max_ = Thrusts::Constant(S(1));
  int count_ = 0;
  std::uint32_t dof_mask_ = 0x3FU;
  bool configured_ = false;
};

/// RMA rule for MracController that goes through the thruster allocation.
template <typename S, int P>
class AllocationSaturation {
 public:
  using Vec = Eigen::Matrix<S, 6, 1>;
  AllocationSaturation() = default;
  /// offset: a wrench added to the controller's command before allocation (the pilot's
  /// open-loop force in STABILIZE), so that RMA judges the sum the thrusters must produce.
  explicit AllocationSaturation(const ThrusterAllocator<S, P>* alloc, const Vec* offset = nullptr)
      : alloc_(alloc), offset_(offset) {}
  /// tau_max is unused: the limits are the thrusters'.
  void factors(const Vec& tau, const Vec& /*tau_max*/, Vec& f_a) const {
    if (alloc_ == nullptr || !alloc_->configured()) {
      f_a.setOnes();
      return;
    }
    if (offset_ != nullptr) {
      const Vec sum = tau + *offset_;
      alloc_->rma_factors(sum, f_a);
      return;
    }
    alloc_->rma_factors(tau, f_a);
  }

 private:
  const ThrusterAllocator<S, P>* alloc_ = nullptr;
  const Vec* offset_ = nullptr;
};

}  // namespace rov::core
