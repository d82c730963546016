// Direct model reference adaptive controller (MRAC) of Sections 3 and 5:
// adaptive feedback linearization in the earth-fixed frame (Section 3.1), reference model
// decomposition (RMD, Sections 3.2 and 4.1) and reference model adjustment (RMA, 3.3).
//
// The controller is a pure step: step(measurement, reference, dt) -> command, with all
// state inside the object; fixed-size Eigen types only, no heap, no exceptions, no I/O.
//
// One step, in order (k is this sample):
//   1. guards: dt in (0, dt_max], finite measurement and reference; otherwise a zero
//      command, a fault flag, and no state change;
//   2. reference model per DOF (34): x_d'' = f_a (omega_0^2 (r - x_d) - 2 zeta omega_0 x_d'),
//      first with f_a = 1;
//   3. earth-frame rate x' = J q' (2), errors x~ = x - x_d, x~' = x' - x_d';
//   4. commanded acceleration by pole placement (22): a_x = x_d'' - 2 lambda x~' - lambda^2 x~,
//      and its vehicle-frame form a_q = J^-1 (a_x - J' q') from (19);
//   5. control law (16), (48): tau = M^ a_q + n^ = Phi(x, q', a_q) theta^;
//   6. RMA (33), in the same step: if |tau_i| > tau_max,i then f_a,i = tau_max,i/|tau_i|,
//      the reference acceleration is scaled and steps 4-5 are recomputed before the
//      command leaves the controller;
//   7. tracking measure (23): s = x~' + lambda x~ (= y - y_d with y = x' + lambda x (47));
//      with RMD the adaptation uses s' of (45) instead;
//   8. update law (28)/(44)/(49) with the normalization of Section 5,
//      Phi -> Phi / (1 + |Phi_a|_F^2)   (for N = 1: phi / (1 + phi phi^T)), Phi_a the
//      active part of Phi: rows of controlled DOFs, columns with a nonzero gain,
//      theta^' = -Gamma^-1 Phi_n^T J^-1 s,  integrated over the step (explicit Euler:
//      theta^_{k+1} = theta^_k + dt theta^'), then the optional projection onto
//      [theta_min, theta_max] (component-wise clamp);
//      robust modifications (Ioannou and Sun, Robust Adaptive Control, 1996, sec. 8.5;
//      Narendra and Annaswamy 1987), each off by default and combinable:
//        dead-zone (continuous form): per DOF, s_i -> sign(s_i) max(0, |s_i| - d_i) before
//          the law, so an error inside the noise band does not adapt;
//        sigma-modification: theta^' += -sigma_j (theta^_j - theta0_j);
//        e-modification:     theta^' += -nu |s_v| (theta^_j - theta0_j), s_v = J^-1 s_dz;
//      adaptation gates (Config::gate_*, set_adaptation_enabled): the update is skipped and
//      the estimates held while the vehicle cannot respond as the model says: when some
//      controlled DOF's |s_i| has stayed above gate_s_max_i for gate_window_s (held, resting
//      on the seabed, an MRU misaligned: the error does not come down whatever is commanded),
//      until every |s_i| is back below half of gate_s_max_i or it has been closed for
//      gate_max_hold_s (then it reopens and may close again; estimates that themselves hold the
//      error large would otherwise stay frozen); and while the owner says so
//      (set_adaptation_enabled(false): the firmware's depth and saturation gates);
//      the leakage pulls toward the prior theta0 (Ioannou and Sun's theta* form) and acts
//      on the parameters this step adapts (nonzero gain and nonzero column of the active
//      Phi), as the fraction min(1, dt (sigma_j + nu |s_v|)) of the distance, so a step
//      never overshoots theta0. sigma is a rate [1/s] independent of Gamma (the classic
//      form -sigma Gamma^-1 theta^ is sigma_j = sigma gamma_j here): the gains of one
//      vehicle span 0.1 .. 2000 and one leakage time constant 1/sigma is what an operator
//      can reason about;
//   9. the reference model is propagated exactly to k+1 with the f_a of this step.
// The command of sample k uses theta^_k (the estimate before this step's update).
//
// Disturbance bias (issue 21; off unless Config::bias_gamma_inv has a nonzero entry): the
// paper's Phi has no column for a persistent force, so a current is explained by whatever
// column correlates with the error. N bias parameters b^ extend the regressor, in the same
// linear-in-the-parameters form: tau = Phi theta^ + B(x) b^ with B the model's bias
// regressor (Model::bias_regressor; for the 6-DOF model an earth-fixed force through R^T into
// the body force rows and a body moment, core/fossen_regressor.hpp). The augmented regressor
// [Phi B] and parameter vector [theta; b] satisfy every step above unchanged: the update law
// (28) on the augmented vector is theta^' as before and b^' = -Gamma_b^-1 B^T J^-1 s, with the
// normalization over the active part of [Phi B], so the Lyapunov function (24)-(29) with the
// augmented Gamma holds as in the paper. b^ has its own bounds (projection as theta^'s) and is
// not leaked by sigma/e-modification (its prior is zero, a current is not a model error); it
// is part of one dive, not of the vehicle: reset() zeroes it, set_estimate() leaves it alone.
//
// Integral action (issue 21; off unless Config::integral_max has a nonzero entry), Slotine and
// Li's form (Applied Nonlinear Control, 1991, ch. 7: s = (d/dt + lambda)^2 int e)
// fitted to the paper's structure: for a DOF with it, with I = int x~ dt,
//   a_x = x_d'' - 3 lambda x~' - 3 lambda^2 x~ - lambda^3 I     (22 with a third pole at -lambda)
//   s   = x~' + 2 lambda x~ + lambda^2 I  = (p + lambda)^2 I     (23's counterpart)
// so that x'' - a_x = (p + lambda)^3 I = (p + lambda) s, the identity (22)-(23) give the paper's
// error model: s is the same first-order filter of the model error, and the update law and its
// Lyapunov function (24)-(29) hold with this s. Anti-wind-up: I integrates only while the DOF's
// command is not cut by RMA (f_a = 1) or while it unwinds, and |I_i| <= integral_max_i.
// RMD's filter is built for (23)'s s and is refused with it (kIntegralWithRmd).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "rov/core/faults.hpp"
#include "rov/core/reference_model.hpp"
#include "rov/core/rma.hpp"
#include "rov/core/rmd_filter.hpp"

namespace rov::core {

template <class Model, class Saturation = BoxSaturation<typename Model::Scalar, Model::kDof>>
class MracController {
 public:
  using S = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  static constexpr int P = Model::kParams;
  using Vec = Eigen::Matrix<S, N, 1>;
  using ParamVec = Eigen::Matrix<S, P, 1>;
  using Regressor = Eigen::Matrix<S, N, P>;
  static constexpr std::uint32_t kAllDofs = (1U << N) - 1U;
  using BiasRegressor = Eigen::Matrix<S, N, N>;

  struct Config {
    Vec omega0_rad_s = Vec::Constant(S(0.25));  ///< reference-model natural frequency, eq (34)
    Vec zeta = Vec::Constant(S(1));             ///< reference-model relative damping, eq (34)
    /// Rate limit of the input r of (34) [m/s for x, y, z; rad/s for roll, pitch, yaw]; 0: none
    /// (the paper's model). See ReferenceModel2::shape().
    Vec ref_rate_max = Vec::Zero();
    Vec lambda_rad_s = Vec::Constant(S(0.25));  ///< pole of (22)-(23); lambda <= omega_0 keeps (36) SPR
    ParamVec gamma_inv = ParamVec::Ones();      ///< diagonal of Gamma^-1, eq (28)
    ParamVec theta0 = ParamVec::Ones();         ///< initial estimate theta^(0)
    bool normalize = true;                      ///< Section 5 normalization of the regressor

    bool rmd_enabled = false;                ///< use s' (45) in the update law (44)
    Vec rmd_t_m_s = Vec::Constant(S(1));     ///< T_m, estimate of the thruster time constant [s]
    Vec rmd_t_n_s = Vec::Constant(S(0.05));  ///< T_n of A(s) = T_n s + 1, eq (38) [s]

    bool rma_enabled = false;               ///< reference model adjustment, eq (33)
    Vec rma_tau_max = Vec::Constant(S(1));  ///< per-DOF limit [N or N m]

    bool projection_enabled = false;  ///< clamp theta^ to the bounds after each update
    ParamVec theta_min = ParamVec::Zero();
    ParamVec theta_max = ParamVec::Constant(S(1e6));

    // Robust modifications of the update law (step 8), zero = off.
    ParamVec sigma_1_s = ParamVec::Zero();  ///< sigma-modification leakage rate per parameter [1/s]
    S e_mod_nu = S(0);                      ///< e-modification gain nu [1/s per unit of |s_v|]
    Vec dead_zone = Vec::Zero();            ///< dead-zone half-width on s per DOF [m/s, rad/s]
    /// Adaptation gate: |s_i| above this for gate_window_s holds the estimates [m/s, rad/s]; 0 = off.
    Vec gate_s_max = Vec::Zero();
    S gate_window_s = S(1);  ///< [s]
    /// A gate closed this long reopens (its timers restart), so estimates that themselves hold the
    /// error large are not frozen for good; 0 = only when every |s_i| < gate_s_max_i / 2 [s].
    S gate_max_hold_s = S(0);

    // Disturbance bias (file comment), zero gain = off.
    Vec bias_gamma_inv = Vec::Zero();       ///< diagonal of Gamma_b^-1 [N or N m per unit of B^T J^-1 s, per s]
    Vec bias_min = Vec::Constant(S(-1e6));  ///< projection bounds of b^ [N, N m]
    Vec bias_max = Vec::Constant(S(1e6));

    /// Integral action (file comment): bound of |int x~ dt| per DOF [m s, rad s]; 0 = none.
    Vec integral_max = Vec::Zero();

    /// Bit i set: DOF i is controlled. An uncontrolled DOF gets no reference model, no
    /// command (tau_i = 0) and its row of Phi takes no part in the adaptation.
    std::uint32_t controlled_mask = kAllDofs;

    S dt_nominal_s = S(0.02);  ///< loop period the RMD lags are built for [s]
    S dt_max_s = S(0.1);       ///< a larger dt is refused (fault, zero command) [s]
  };

  struct Measurement {
    Vec x = Vec::Zero();     ///< earth-fixed position/attitude x (eta) [m, rad]
    Vec qdot = Vec::Zero();  ///< vehicle-fixed velocity q' (nu) [m/s, rad/s]
  };

  struct Reference {
    Vec r = Vec::Zero();  ///< reference input r of eq (34) [m, rad]
  };

  struct Command {
    Vec tau = Vec::Zero();  ///< generalized force tau [N, N m]; zero when !valid
    FaultSet faults{};      ///< faults seen in this step
    bool valid = false;     ///< false: the step was refused and tau is the safe zero
  };

  explicit MracController(const Model& model = Model{}, const Saturation& saturation = Saturation{})
      : model_(model), sat_(saturation) {}

  /// Replaces the RMA saturation rule (for example after the thruster allocation changed).
  void set_saturation(const Saturation& saturation) { sat_ = saturation; }
  [[nodiscard]] const Saturation& saturation() const { return sat_; }

  /// DOF i is closed-loop in this step: configured (Config::controlled_mask) and active.
  [[nodiscard]] bool controlled(int i) const { return ((active_mask_ >> i) & 1U) != 0U; }

  /// The DOFs closed-loop from the next step on, a subset of Config::controlled_mask (other bits
  /// are ignored); configure() makes all configured DOFs active. A pilot mode uses it to hand a
  /// DOF to the controller (depth hold) or take it back (the vehicle then gets no command in it
  /// from the controller). An inactive DOF's reference model follows the measurement, so
  /// activating it is bumpless; its RMD filter restarts and its row of Phi does not adapt.
  void set_active_mask(std::uint32_t mask) { active_mask_ = mask & cfg_.controlled_mask; }
  [[nodiscard]] std::uint32_t active_mask() const { return active_mask_; }

  /// Validates and takes a configuration; on success the controller is reset.
  ConfigError configure(const Config& cfg) {
    const ConfigError err = validate(cfg);
    if (err != ConfigError::kOk) {
      return err;
    }
    cfg_ = cfg;
    leakage_ = (cfg.sigma_1_s.array() > S(0)).any() || cfg.e_mod_nu > S(0);
    bias_on_ = (cfg.bias_gamma_inv.array() > S(0)).any();
    active_mask_ = cfg.controlled_mask;
    for (int i = 0; i < N; ++i) {
      ref_[i].set_parameters(cfg.omega0_rad_s(i), cfg.zeta(i));
      ref_[i].set_rate_limit(cfg.ref_rate_max(i));
      rmd_[i].configure(cfg.rmd_t_m_s(i), cfg.rmd_t_n_s(i), cfg.dt_nominal_s);
    }
    configured_ = true;
    reset();
    return ConfigError::kOk;
  }

  /// Forgets the trajectory: estimates back to theta0, the reference model restarts from
  /// the next measurement. Latched faults are kept (clear_faults() clears them).
  void reset() {
    theta_hat_ = cfg_.theta0;
    bias_hat_.setZero();
    started_ = false;
    for (int i = 0; i < N; ++i) {
      rmd_[i].reset();
    }
    f_a_.setOnes();
    s_.setZero();
    s_adapt_.setZero();
    integ_e_.setZero();
    tau_first_.setZero();
    over_s_.setZero();
    gate_closed_ = false;
    closed_s_ = S(0);
  }

  /// External adaptation gate (the owner's: depth, saturation). false: estimates held.
  void set_adaptation_enabled(bool on) { adapt_external_ = on; }
  /// The update law ran in the last step (no gate closed, the step was valid).
  [[nodiscard]] bool adapted() const { return adapted_; }
  /// The error gate is closed (|s| stayed too large for too long).
  [[nodiscard]] bool error_gate_closed() const { return gate_closed_; }

  /// Replaces the parameter estimates (learned ones loaded at start, or theta0 again to forget
  /// what was learned) without touching the reference model. Refused (false, nothing changes)
  /// when not finite or, with projection on, outside [theta_min, theta_max].
  bool set_estimate(const ParamVec& theta) {
    if (!theta.allFinite()) return false;
    if (cfg_.projection_enabled &&
        ((theta.array() < cfg_.theta_min.array()).any() || (theta.array() > cfg_.theta_max.array()).any())) {
      return false;
    }
    theta_hat_ = theta;
    return true;
  }

  /// Replaces the bias estimate b^ (tests, or a current known at the start of a dive). Refused
  /// (false) when not finite or, with projection on, outside [bias_min, bias_max].
  bool set_bias(const Vec& b) {
    if (!b.allFinite()) return false;
    if (cfg_.projection_enabled &&
        ((b.array() < cfg_.bias_min.array()).any() || (b.array() > cfg_.bias_max.array()).any())) {
      return false;
    }
    bias_hat_ = b;
    return true;
  }

  /// Restarts the reference model (from the next measurement) and the RMD filters but keeps
  /// the parameter estimates: what a vehicle does when it is re-armed.
  void restart_reference() {
    started_ = false;
    integ_e_.setZero();
    for (int i = 0; i < N; ++i) {
      rmd_[i].reset();
    }
    f_a_.setOnes();
    over_s_.setZero();
    gate_closed_ = false;
    closed_s_ = S(0);
  }

  Command step(const Measurement& m, const Reference& ref, S dt_s) {
    Command out;
    if (!configured_) {
      out.faults.set(Fault::kNotConfigured);
      return refuse(out);
    }
    // 1. Guards. Nothing below runs on garbage.
    check_step_inputs(dt_s, cfg_.dt_max_s, m.x, m.qdot, ref.r, out.faults);
    const auto kin = model_.kinematics(m.x, m.qdot);
    if (!kin.regular()) {
      out.faults.set(Fault::kKinematicsSingular);
    }
    if (out.faults.any()) {
      return refuse(out);
    }

    const Vec& xdot = kin.to_earth(m.qdot);  // eq (2)
    const std::uint32_t newly_active = active_mask_ & ~stepped_mask_;
    for (int i = 0; i < N; ++i) {
      // Bumpless start: the reference model begins at the measured state. An uncontrolled
      // DOF's model follows the measurement, and a DOF activated since the last step starts
      // from this step's measurement, so enabling it later is bumpless too.
      if (!started_ || !controlled(i) || ((newly_active >> i) & 1U) != 0U) {
        ref_state_[i].x_d = m.x(i);
        ref_state_[i].xdot_d = xdot(i);
        ref_state_[i].r_s = m.x(i);
        integ_e_(i) = S(0);
      }
    }
    started_ = true;
    stepped_mask_ = active_mask_;
    // The input this step's model sees: r, or r rate limited (ref_rate_max).
    Reference shaped;
    for (int i = 0; i < N; ++i) shaped.r(i) = ref_[i].shape(ref_state_[i], ref.r(i), dt_s);

    Vec& x_d = x_d_step_;
    Vec& xdot_d = xdot_d_step_;
    for (int i = 0; i < N; ++i) {
      x_d(i) = ref_state_[i].x_d;
      xdot_d(i) = ref_state_[i].xdot_d;
    }
    const Vec e = m.x - x_d;         // x~
    const Vec edot = xdot - xdot_d;  // x~'
    const Vec& lambda = cfg_.lambda_rad_s;
    // eq (22) without the feed-forward: -2 lambda x~' - lambda^2 x~; with integral action
    // -3 lambda x~' - 3 lambda^2 x~ - lambda^3 I (file comment)
    Vec feedback = -(S(2) * lambda.cwiseProduct(edot) + lambda.cwiseProduct(lambda).cwiseProduct(e));
    for (int i = 0; i < N; ++i) {
      if (cfg_.integral_max(i) > S(0)) {
        const S l = lambda(i);
        feedback(i) = -(S(3) * l * edot(i) + S(3) * l * l * e(i) + l * l * l * integ_e_(i));
      }
    }

    // 2.-5. First pass with f_a = 1.
    f_a_.setOnes();
    Regressor phi;
    BiasRegressor bias_phi;
    if (bias_on_) model_.bias_regressor(kin, bias_phi);
    Vec tau = command_for(m, kin, shaped, feedback, bias_phi, phi);
    tau_first_ = tau;

    // 6. RMA, eq (33), acting in this step.
    if (cfg_.rma_enabled) {
      sat_.factors(tau, cfg_.rma_tau_max, f_a_);
      bool adjusted = false;
      for (int i = 0; i < N; ++i) {
        if (!controlled(i) || !(f_a_(i) <= S(1)) || !(f_a_(i) > S(0))) {
          f_a_(i) = S(1);  // a factor only ever reduces; garbage from the rule is ignored
        }
        adjusted = adjusted || f_a_(i) < S(1);
      }
      if (adjusted) {
        tau = command_for(m, kin, shaped, feedback, bias_phi, phi);
      }
    }
    if (!tau.allFinite()) {
      out.faults.set(Fault::kCommandNonFinite);
      return refuse(out);
    }

    // 7. Tracking measure, eq (23), and the RMD error s', eq (45).
    s_ = edot + lambda.cwiseProduct(e);
    for (int i = 0; i < N; ++i) {
      if (cfg_.integral_max(i) > S(0)) {
        const S l = lambda(i);
        s_(i) = edot(i) + S(2) * l * e(i) + l * l * integ_e_(i);
      }
    }
    if (cfg_.rmd_enabled) {
      for (int i = 0; i < N; ++i) {
        if (!controlled(i)) {
          rmd_[i].reset();
          s_adapt_(i) = S(0);
          continue;
        }
        const S y = xdot(i) + lambda(i) * m.x(i);      // eq (47)
        const S y_d = xdot_d(i) + lambda(i) * x_d(i);  // eq (35)
        s_adapt_(i) = rmd_[i].update(y, y_d, dt_s);
      }
    } else {
      s_adapt_ = s_;
    }

    // Adaptation gates (see the file comment).
    bool gate_configured = false;
    bool any_over = false, all_below_half = true;
    for (int i = 0; i < N; ++i) {
      const S lim = cfg_.gate_s_max(i);
      if (!(lim > S(0)) || !controlled(i)) {
        over_s_(i) = S(0);
        continue;
      }
      gate_configured = true;
      const S mag = std::fabs(s_adapt_(i));
      over_s_(i) = mag > lim ? over_s_(i) + dt_s : S(0);
      any_over = any_over || over_s_(i) >= cfg_.gate_window_s;
      all_below_half = all_below_half && mag < S(0.5) * lim;
    }
    if (!gate_configured) {
      gate_closed_ = false;
    } else if (gate_closed_ && cfg_.gate_max_hold_s > S(0) && closed_s_ >= cfg_.gate_max_hold_s) {
      gate_closed_ = false;  // retry: adapt for gate_window_s at least before it can close again
      over_s_.setZero();
    } else if (any_over) {
      gate_closed_ = true;
    } else if (gate_closed_ && all_below_half) {
      gate_closed_ = false;
    }
    closed_s_ = gate_closed_ ? closed_s_ + dt_s : S(0);
    adapted_ = adapt_external_ && !gate_closed_;

    // 8. Update law (28) / (44) / (49) with the Section 5 normalization. Only the active
    // part of Phi takes part: rows of controlled DOFs, columns with a nonzero gain.
    for (int i = 0; i < N; ++i) {
      if (!controlled(i)) phi.row(i).setZero();
    }
    for (int j = 0; j < P; ++j) {
      if (!(cfg_.gamma_inv(j) > S(0))) phi.col(j).setZero();
    }
    Vec s_dz = s_adapt_;
    for (int i = 0; i < N; ++i) {
      const S d = cfg_.dead_zone(i);
      if (d > S(0)) {
        const S mag = std::fabs(s_dz(i)) - d;
        s_dz(i) = mag > S(0) ? std::copysign(mag, s_dz(i)) : S(0);
      }
    }
    const Vec& s_vehicle = kin.error_to_vehicle(s_dz);
    ParamVec theta_dot = -cfg_.gamma_inv.cwiseProduct(phi.transpose() * s_vehicle);
    Vec bias_dot = Vec::Zero();
    if (bias_on_) {
      // The active part of B: rows of controlled DOFs, components with a nonzero gain.
      for (int i = 0; i < N; ++i) {
        if (!controlled(i)) bias_phi.row(i).setZero();
        if (!(cfg_.bias_gamma_inv(i) > S(0))) bias_phi.col(i).setZero();
      }
      bias_dot = -cfg_.bias_gamma_inv.cwiseProduct(bias_phi.transpose() * s_vehicle);
    }
    if (cfg_.normalize) {
      const S norm = S(1) + phi.squaredNorm() + (bias_on_ ? bias_phi.squaredNorm() : S(0));
      theta_dot /= norm;
      bias_dot /= norm;
    }
    if (!adapted_) {
      theta_dot.setZero();
      bias_dot.setZero();
    }
    ParamVec next = theta_hat_ + dt_s * theta_dot;
    if (leakage_ && adapted_) {
      const S s_norm = cfg_.e_mod_nu > S(0) ? s_vehicle.norm() : S(0);
      for (int j = 0; j < P; ++j) {
        if (!(cfg_.gamma_inv(j) > S(0)) || phi.col(j).squaredNorm() == S(0)) continue;
        const S rate = cfg_.sigma_1_s(j) + cfg_.e_mod_nu * s_norm;
        const S frac = dt_s * rate < S(1) ? dt_s * rate : S(1);
        next(j) -= frac * (theta_hat_(j) - cfg_.theta0(j));
      }
    }
    if (cfg_.projection_enabled) {
      next = next.cwiseMax(cfg_.theta_min).cwiseMin(cfg_.theta_max);
    }
    Vec bias_next = bias_hat_;
    if (bias_on_) {
      bias_next += dt_s * bias_dot;
      if (cfg_.projection_enabled) bias_next = bias_next.cwiseMax(cfg_.bias_min).cwiseMin(cfg_.bias_max);
    }
    if (next.allFinite() && bias_next.allFinite()) {
      theta_hat_ = next;
      bias_hat_ = bias_next;
    } else {
      out.faults.set(Fault::kEstimateNonFinite);  // keep the last finite estimate
      latched_.merge(out.faults);
    }

    // Integral of x~ to k+1: held while RMA cuts the DOF's command, unless it unwinds.
    for (int i = 0; i < N; ++i) {
      const S lim = cfg_.integral_max(i);
      if (!(lim > S(0)) || !controlled(i)) continue;
      const S grow = e(i) * dt_s;
      if (f_a_(i) < S(1) && grow * integ_e_(i) > S(0)) continue;
      const S integ = integ_e_(i) + grow;
      integ_e_(i) = integ > lim ? lim : (integ < -lim ? -lim : integ);
    }

    // 9. Reference model to k+1 with this step's f_a.
    for (int i = 0; i < N; ++i) {
      ref_[i].propagate(ref_state_[i], shaped.r(i), f_a_(i), dt_s);
    }

    out.tau = tau;
    out.valid = true;
    return out;
  }

  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const ParamVec& theta_hat() const { return theta_hat_; }
  /// Disturbance bias estimate b^ (zero while the bias is off) [N, N m; see Model::bias_regressor].
  [[nodiscard]] const Vec& bias_hat() const { return bias_hat_; }
  /// Reference-model state x_d, x_d' that the last step tracked [m, rad; m/s, rad/s].
  [[nodiscard]] const Vec& x_d() const { return x_d_step_; }
  [[nodiscard]] const Vec& xdot_d() const { return xdot_d_step_; }
  /// Reference-model state propagated for the next sample.
  [[nodiscard]] ReferenceModelState<S> next_reference_state(int i) const { return ref_state_[i]; }
  /// RMA factors used in the last step (1 where RMA is off or idle).
  [[nodiscard]] const Vec& f_a() const { return f_a_; }
  /// Integral of x~ the next step uses [m s, rad s] (zero without integral action).
  [[nodiscard]] const Vec& error_integral() const { return integ_e_; }
  /// Tracking measure s (23) of the last step.
  [[nodiscard]] const Vec& s() const { return s_; }
  /// Error that drove the last update: s, or s' (45) with RMD on.
  [[nodiscard]] const Vec& s_adapt() const { return s_adapt_; }
  /// Command of the first pass of the last step, before RMA.
  [[nodiscard]] const Vec& tau_unadjusted() const { return tau_first_; }
  [[nodiscard]] FaultSet latched_faults() const { return latched_; }
  void clear_faults() { latched_.clear(); }
  [[nodiscard]] const Model& model() const { return model_; }

  static ConfigError validate(const Config& c) {
    if (!c.omega0_rad_s.allFinite() || !c.zeta.allFinite() || !c.lambda_rad_s.allFinite() || !c.gamma_inv.allFinite() ||
        !c.theta0.allFinite() || !c.rmd_t_m_s.allFinite() || !c.rmd_t_n_s.allFinite() || !c.rma_tau_max.allFinite() ||
        !c.theta_min.allFinite() || !c.theta_max.allFinite() || !std::isfinite(c.dt_max_s) ||
        !std::isfinite(c.dt_nominal_s) || !c.sigma_1_s.allFinite() || !std::isfinite(c.e_mod_nu) ||
        !c.dead_zone.allFinite() || !c.gate_s_max.allFinite() || !std::isfinite(c.gate_window_s) ||
        !c.bias_gamma_inv.allFinite() || !c.bias_min.allFinite() || !c.bias_max.allFinite() ||
        !std::isfinite(c.gate_max_hold_s) || !c.ref_rate_max.allFinite() || !c.integral_max.allFinite()) {
      return ConfigError::kNonFinite;
    }
    if ((c.sigma_1_s.array() < S(0)).any() || c.e_mod_nu < S(0) || (c.dead_zone.array() < S(0)).any() ||
        (c.gate_s_max.array() < S(0)).any() || !(c.gate_window_s > S(0)) || c.gate_max_hold_s < S(0)) {
      return ConfigError::kRobustNegative;
    }
    if ((c.ref_rate_max.array() < S(0)).any()) return ConfigError::kRateLimitNegative;
    if ((c.integral_max.array() < S(0)).any()) return ConfigError::kRobustNegative;
    if (c.rmd_enabled && (c.integral_max.array() > S(0)).any()) return ConfigError::kIntegralWithRmd;
    if ((c.omega0_rad_s.array() <= S(0)).any()) return ConfigError::kOmegaNotPositive;
    if ((c.zeta.array() <= S(0)).any()) return ConfigError::kZetaNotPositive;
    if ((c.lambda_rad_s.array() <= S(0)).any()) return ConfigError::kLambdaNotPositive;
    if ((c.gamma_inv.array() < S(0)).any() || (c.bias_gamma_inv.array() < S(0)).any()) {
      return ConfigError::kGammaNotPositive;
    }
    if (!(c.dt_max_s > S(0)) || !(c.dt_nominal_s > S(0))) return ConfigError::kDtMaxNotPositive;
    if (c.controlled_mask == 0U || (c.controlled_mask & ~kAllDofs) != 0U) return ConfigError::kDofMask;
    if (c.rmd_enabled && ((c.rmd_t_m_s.array() < S(0)).any() || (c.rmd_t_n_s.array() <= S(0)).any())) {
      return ConfigError::kRmdTimeConstant;
    }
    if (c.rma_enabled && (c.rma_tau_max.array() <= S(0)).any()) return ConfigError::kRmaLimitNotPositive;
    if (c.projection_enabled &&
        ((c.theta_min.array() > c.theta_max.array()).any() || (c.theta0.array() < c.theta_min.array()).any() ||
         (c.theta0.array() > c.theta_max.array()).any() || (c.bias_min.array() > S(0)).any() ||
         (c.bias_max.array() < S(0)).any())) {
      return ConfigError::kProjectionBounds;
    }
    return ConfigError::kOk;
  }

 private:
  /// Steps 2, 4 and 5 for the current f_a_: reference acceleration, a_x (22), a_q (19),
  /// the regressor and tau = Phi theta^ (16), plus B b^ with the bias on. Fills phi.
  template <class Kin>
  Vec command_for(const Measurement& m, const Kin& kin, const Reference& ref, const Vec& feedback,
                  const BiasRegressor& bias_phi, Regressor& phi) const {
    Vec a_x;
    for (int i = 0; i < N; ++i) {
      // eq (22); an uncontrolled DOF asks for no earth-frame acceleration
      a_x(i) = controlled(i) ? ref_[i].acceleration(ref_state_[i], ref.r(i), f_a_(i)) + feedback(i) : S(0);
    }
    const Vec& a_q = kin.accel_to_vehicle(a_x, m.qdot);  // eq (19)
    model_.regressor(m.x, m.qdot, a_q, phi);
    Vec tau = phi * theta_hat_;  // eq (16) / (48)
    if (bias_on_) tau += bias_phi * bias_hat_;
    for (int i = 0; i < N; ++i) {
      if (!controlled(i)) tau(i) = S(0);
    }
    return tau;
  }

  Command refuse(Command& out) {
    latched_.merge(out.faults);
    out.tau.setZero();
    out.valid = false;
    return out;
  }

  Model model_;
  Saturation sat_;
  Config cfg_{};
  bool configured_ = false;
  bool leakage_ = false;  ///< sigma- or e-modification configured
  bool bias_on_ = false;  ///< a bias gain is nonzero
  bool adapt_external_ = true;
  bool adapted_ = false;
  bool gate_closed_ = false;
  S closed_s_ = S(0);         ///< how long the error gate has been closed [s]
  Vec over_s_ = Vec::Zero();  ///< how long |s_i| has been above gate_s_max_i [s]
  bool started_ = false;
  std::uint32_t active_mask_ = 0U;
  std::uint32_t stepped_mask_ = 0U;  ///< the active mask of the last step that ran
  ParamVec theta_hat_ = ParamVec::Zero();
  Vec bias_hat_ = Vec::Zero();
  ReferenceModel2<S> ref_[N];
  ReferenceModelState<S> ref_state_[N];
  RmdFilter<S> rmd_[N];
  Vec x_d_step_ = Vec::Zero();
  Vec xdot_d_step_ = Vec::Zero();
  Vec f_a_ = Vec::Ones();
  Vec s_ = Vec::Zero();
  Vec integ_e_ = Vec::Zero();
  Vec s_adapt_ = Vec::Zero();
  Vec tau_first_ = Vec::Zero();
  FaultSet latched_{};
};

}  // namespace rov::core
