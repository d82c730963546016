// The baseline a user would fly instead of the adaptive law: ArduSub's cascaded PID structure
// (ArduPilot's AC_PosControl and AC_AttitudeControl_Sub), behind the same seam as
// MracController: step(measurement, reference, dt) -> command, all state inside, no heap.
//
// Structure, per DOF (eta order x, y, z, roll, pitch, yaw; README "In a current"):
//   0. the same reference model (34) as the adaptive law, with its omega_0 and zeta, gives the
//      target x_d, x_d' (ArduSub shapes its targets too, with jerk-limited kinematics; the same
//      model here makes the two laws fly the same trajectory);
//   1. outer loop, P on the earth-frame error (AC_PosControl's position P, AC_AttitudeControl's
//      angle P): v_t = x_d' + kp_outer (x_d - x), |v_t - x_d'| <= outer_limit
//      [m/s for x, y, z; rad/s of Euler rate for roll, pitch, yaw];
//   2. the targets in the vehicle frame: nu_t = J^-1 v_t (eq 2); the velocity loop of x, y, z
//      runs in the earth frame (AC_PosControl's velocity PID, so its integrator holds an
//      earth-fixed force such as a current's drag), the rate loop of roll, pitch, yaw in the
//      body frame (AC_AttitudeControl's rate PIDs on p, q, r);
//   3. inner PID (AC_PID): u = kp e + i + kd e_f', e the velocity (earth) or rate (body) error,
//      e_f the error through a first-order low-pass of d_filter_hz (AC_PID's FLTD), the
//      integrator i += ki e dt clamped to +-imax (AC_PID's IMAX) and frozen while the allocation
//      saturates in the direction it would grow (AC_PID's limit flag: ArduPilot's motors report
//      limit_*, the allocation's RMA factors here);
//   4. tau = [R^T F_earth; M_body], F_earth = u of x, y, z [N], M_body = u of roll, pitch, yaw [N m].
// Gains are forces per error (N per m/s, N m per rad/s), not ArduSub's normalized throttle
// units: the thrust curve and motor mixing that ArduSub's PIDs feed are the allocation here.
// Guards as MracController: dt in (0, dt_max], finite inputs and output, regular kinematics;
// otherwise a zero command and a fault, no state change.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "rov/core/faults.hpp"
#include "rov/core/reference_model.hpp"
#include "rov/core/rma.hpp"

namespace rov::core {

template <class Model, class Saturation = BoxSaturation<typename Model::Scalar, Model::kDof>>
class PidLaw {
 public:
  using S = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  static_assert(N == 6, "the cascaded PID is the 6-DOF baseline (positions 0..2, attitude 3..5)");
  using Vec = Eigen::Matrix<S, N, 1>;
  static constexpr std::uint32_t kAllDofs = (1U << N) - 1U;

  struct Config {
    Vec omega0_rad_s = Vec::Constant(S(0.3));  ///< reference model (34), as the adaptive law's
    Vec zeta = Vec::Constant(S(1));
    Vec ref_rate_max = Vec::Zero();            ///< rate limit of r [m/s, rad/s]; 0: none (ReferenceModel2::shape)
    Vec kp_outer = Vec::Constant(S(1));        ///< position/angle P [1/s]
    Vec outer_limit = Vec::Constant(S(1));     ///< |correction of the velocity/rate target| [m/s, rad/s]
    Vec kp = Vec::Constant(S(10));             ///< inner P [N s/m, N m s/rad]
    Vec ki = Vec::Zero();                      ///< inner I [N/m, N m/rad]
    Vec kd = Vec::Zero();                      ///< inner D [N s^2/m, N m s^2/rad]
    Vec imax = Vec::Constant(S(20));           ///< |integrator| [N, N m]
    S d_filter_hz = S(5);                      ///< low-pass of the D term's error [Hz]
    std::uint32_t controlled_mask = kAllDofs;  ///< as MracController::Config::controlled_mask
    S dt_max_s = S(0.1);                       ///< a larger dt is refused [s]
  };

  explicit PidLaw(const Model& model = Model{}, const Saturation& saturation = Saturation{})
      : model_(model), sat_(saturation) {}

  void set_saturation(const Saturation& saturation) { sat_ = saturation; }
  void set_active_mask(std::uint32_t mask) { active_mask_ = mask & cfg_.controlled_mask; }
  [[nodiscard]] std::uint32_t active_mask() const { return active_mask_; }
  [[nodiscard]] bool controlled(int i) const { return ((active_mask_ >> i) & 1U) != 0U; }

  static ConfigError validate(const Config& c) {
    if (!c.omega0_rad_s.allFinite() || !c.zeta.allFinite() || !c.kp_outer.allFinite() || !c.outer_limit.allFinite() ||
        !c.kp.allFinite() || !c.ki.allFinite() || !c.kd.allFinite() || !c.imax.allFinite() ||
        !std::isfinite(c.d_filter_hz) || !std::isfinite(c.dt_max_s) || !c.ref_rate_max.allFinite()) {
      return ConfigError::kNonFinite;
    }
    if ((c.ref_rate_max.array() < S(0)).any()) return ConfigError::kRateLimitNegative;
    if ((c.omega0_rad_s.array() <= S(0)).any()) return ConfigError::kOmegaNotPositive;
    if ((c.zeta.array() <= S(0)).any()) return ConfigError::kZetaNotPositive;
    if ((c.kp_outer.array() < S(0)).any() || (c.outer_limit.array() < S(0)).any() || (c.kp.array() < S(0)).any() ||
        (c.ki.array() < S(0)).any() || (c.kd.array() < S(0)).any() || (c.imax.array() < S(0)).any() ||
        !(c.d_filter_hz > S(0))) {
      return ConfigError::kPidGainNegative;
    }
    if (!(c.dt_max_s > S(0))) return ConfigError::kDtMaxNotPositive;
    if (c.controlled_mask == 0U || (c.controlled_mask & ~kAllDofs) != 0U) return ConfigError::kDofMask;
    return ConfigError::kOk;
  }

  ConfigError configure(const Config& cfg) {
    const ConfigError err = validate(cfg);
    if (err != ConfigError::kOk) return err;
    cfg_ = cfg;
    for (int i = 0; i < N; ++i) {
      ref_[i].set_parameters(cfg.omega0_rad_s(i), cfg.zeta(i));
      ref_[i].set_rate_limit(cfg.ref_rate_max(i));
    }
    active_mask_ = cfg.controlled_mask;
    configured_ = true;
    reset();
    return ConfigError::kOk;
  }

  /// Integrators and filters cleared; the reference model restarts from the next measurement.
  void reset() {
    integ_.setZero();
    restart_reference();
  }

  /// The reference model restarts from the next measurement, the D filters too; the
  /// integrators are kept (what a re-armed vehicle keeps of ArduSub's: nothing, it resets
  /// them on arming; the caller decides by calling reset() instead).
  void restart_reference() {
    started_ = false;
    d_started_ = false;
    f_a_.setOnes();
  }

  struct Command {
    Vec tau = Vec::Zero();
    FaultSet faults{};
    bool valid = false;
  };

  /// m: .x (eta [m, rad]) and .qdot (nu [m/s, rad/s]); ref: .r (the reference input of (34)).
  template <class Measurement, class Reference>
  Command step(const Measurement& m, const Reference& ref, S dt_s) {
    Command out;
    if (!configured_) {
      out.faults.set(Fault::kNotConfigured);
      return refuse(out);
    }
    check_step_inputs(dt_s, cfg_.dt_max_s, m.x, m.qdot, ref.r, out.faults);
    const auto kin = model_.kinematics(m.x, m.qdot);
    if (!kin.regular()) out.faults.set(Fault::kKinematicsSingular);
    if (out.faults.any()) return refuse(out);

    const Vec xdot = kin.to_earth(m.qdot);  // eq (2)
    const std::uint32_t newly_active = active_mask_ & ~stepped_mask_;
    for (int i = 0; i < N; ++i) {
      if (!started_ || !controlled(i) || ((newly_active >> i) & 1U) != 0U) {
        ref_state_[i].x_d = m.x(i);
        ref_state_[i].xdot_d = xdot(i);
        ref_state_[i].r_s = m.x(i);
        if (!controlled(i)) integ_(i) = S(0);
      }
    }
    started_ = true;
    stepped_mask_ = active_mask_;
    Vec r_shaped;  // the input this step's model sees (ref_rate_max)
    for (int i = 0; i < N; ++i) r_shaped(i) = ref_[i].shape(ref_state_[i], ref.r(i), dt_s);

    // 1. Outer P on the earth-frame error, the target rate v_t.
    Vec v_t;
    for (int i = 0; i < N; ++i) {
      x_d_(i) = ref_state_[i].x_d;
      xdot_d_(i) = ref_state_[i].xdot_d;
      S corr = cfg_.kp_outer(i) * (x_d_(i) - m.x(i));
      const S lim = cfg_.outer_limit(i);
      corr = corr > lim ? lim : (corr < -lim ? -lim : corr);
      v_t(i) = xdot_d_(i) + corr;
    }
    // 2. Errors: earth-frame velocity for x, y, z; body rates for roll, pitch, yaw.
    const Vec nu_t = kin.error_to_vehicle(v_t);  // J^-1 v_t
    Vec err;
    for (int i = 0; i < 3; ++i) err(i) = v_t(i) - xdot(i);
    for (int i = 3; i < 6; ++i) err(i) = nu_t(i) - m.qdot(i);
    // 3. Inner PID; the D term on the filtered error.
    const S two_pi = S(6.283185307179586);
    const S alpha = (two_pi * cfg_.d_filter_hz * dt_s) / (S(1) + two_pi * cfg_.d_filter_hz * dt_s);
    Vec derr = Vec::Zero();
    if (!d_started_) {
      err_f_ = err;
      d_started_ = true;
    } else {
      const Vec next = err_f_ + alpha * (err - err_f_);
      derr = (next - err_f_) / dt_s;
      err_f_ = next;
    }
    Vec u;
    for (int i = 0; i < N; ++i) {
      u(i) = controlled(i) ? cfg_.kp(i) * err(i) + integ_(i) + cfg_.kd(i) * derr(i) : S(0);
    }
    // 4. tau: the earth-frame force into the body frame, the moments as they are.
    Vec earth = Vec::Zero();
    for (int i = 0; i < 3; ++i) earth(i) = u(i);
    const Vec body_force = kin.error_to_vehicle(earth);  // [R^T F; 0]
    Vec tau;
    for (int i = 0; i < 3; ++i) tau(i) = body_force(i);
    for (int i = 3; i < 6; ++i) tau(i) = u(i);
    for (int i = 0; i < N; ++i) {
      if (!controlled(i)) tau(i) = S(0);
    }
    if (!tau.allFinite()) {
      out.faults.set(Fault::kCommandNonFinite);
      return refuse(out);
    }
    // Anti-wind-up: the allocation's factors say which DOFs saturate (tau_max unused by it).
    sat_.factors(tau, Vec::Constant(S(1e9)), f_a_);
    for (int i = 0; i < N; ++i) {
      if (!controlled(i)) continue;
      const S grow = cfg_.ki(i) * err(i) * dt_s;
      const bool saturated = f_a_(i) < S(1);
      // A saturated DOF's integrator does not grow in the direction of its output (AC_PID's
      // limit flag): it may still unwind.
      if (saturated && grow * u(i) > S(0)) continue;
      S next = integ_(i) + grow;
      const S lim = cfg_.imax(i);
      next = next > lim ? lim : (next < -lim ? -lim : next);
      integ_(i) = next;
    }
    // 0. Reference model to k+1.
    for (int i = 0; i < N; ++i) ref_[i].propagate(ref_state_[i], r_shaped(i), S(1), dt_s);

    out.tau = tau;
    out.valid = true;
    return out;
  }

  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const Vec& x_d() const { return x_d_; }
  [[nodiscard]] const Vec& xdot_d() const { return xdot_d_; }
  /// The allocation's factors of the last step (1: not saturated); the PID does not adjust
  /// its reference with them.
  [[nodiscard]] const Vec& f_a() const { return f_a_; }
  /// Integrators [N (earth frame) for x, y, z; N m for roll, pitch, yaw].
  [[nodiscard]] const Vec& integrators() const { return integ_; }
  [[nodiscard]] FaultSet latched_faults() const { return latched_; }
  void clear_faults() { latched_.clear(); }

 private:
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
  bool started_ = false;
  bool d_started_ = false;
  std::uint32_t active_mask_ = 0U;
  std::uint32_t stepped_mask_ = 0U;
  ReferenceModel2<S> ref_[N];
  ReferenceModelState<S> ref_state_[N];
  Vec x_d_ = Vec::Zero();
  Vec xdot_d_ = Vec::Zero();
  Vec integ_ = Vec::Zero();
  Vec err_f_ = Vec::Zero();
  Vec f_a_ = Vec::Ones();
  FaultSet latched_{};
};

}  // namespace rov::core
