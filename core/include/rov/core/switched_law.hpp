// One controller seam for every law the firmware and the simulator can fly ([controller] law,
// hal/config): the adaptive law (MracController: the paper's, or with the disturbance bias)
// or the cascaded PID baseline (PidLaw), chosen at configure() time, not at build time. The
// interface is MracController's, so the control cycle, the pilot modes and the estimate store
// see one type; what only the adaptive law has (theta^, b^, adaptation) is the MRAC's and is
// held, untouched, while the PID flies. One branch per call; no heap.
#pragma once

#include <cstdint>

#include "rov/core/mrac.hpp"
#include "rov/core/pid_law.hpp"

namespace rov::core {

template <class Model, class Saturation = BoxSaturation<typename Model::Scalar, Model::kDof>>
class SwitchedLaw {
 public:
  using Mrac = MracController<Model, Saturation>;
  using Pid = PidLaw<Model, Saturation>;
  using S = typename Mrac::S;
  static constexpr int N = Mrac::N;
  static constexpr int P = Mrac::P;
  using Vec = typename Mrac::Vec;
  using ParamVec = typename Mrac::ParamVec;
  using Measurement = typename Mrac::Measurement;
  using Reference = typename Mrac::Reference;
  using Command = typename Mrac::Command;

  /// The MRAC's configuration (its reference model, mask and dt limit also serve the PID),
  /// plus the PID's own gains when pid_law is set.
  struct Config : Mrac::Config {
    bool pid_law = false;
    typename Pid::Config pid{};
  };

  explicit SwitchedLaw(const Model& model = Model{}, const Saturation& saturation = Saturation{})
      : mrac_(model, saturation), pid_(model, saturation) {}

  ConfigError configure(const Config& cfg) {
    const ConfigError err = mrac_.configure(cfg);
    if (err != ConfigError::kOk) return err;
    if (cfg.pid_law) {
      typename Pid::Config pc = cfg.pid;
      pc.omega0_rad_s = cfg.omega0_rad_s;
      pc.zeta = cfg.zeta;
      pc.ref_rate_max = cfg.ref_rate_max;
      pc.controlled_mask = cfg.controlled_mask;
      pc.dt_max_s = cfg.dt_max_s;
      const ConfigError perr = pid_.configure(pc);
      if (perr != ConfigError::kOk) return perr;
    }
    cfg_ = cfg;
    return ConfigError::kOk;
  }

  Command step(const Measurement& m, const Reference& ref, S dt_s) {
    if (!cfg_.pid_law) return mrac_.step(m, ref, dt_s);
    const auto c = pid_.step(m, ref, dt_s);
    Command out;
    out.tau = c.tau;
    out.faults = c.faults;
    out.valid = c.valid;
    return out;
  }

  [[nodiscard]] bool pid_law() const { return cfg_.pid_law; }
  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const Mrac& mrac() const { return mrac_; }
  [[nodiscard]] const Pid& pid() const { return pid_; }

  void set_saturation(const Saturation& s) {
    mrac_.set_saturation(s);
    pid_.set_saturation(s);
  }
  void set_active_mask(std::uint32_t mask) {
    mrac_.set_active_mask(mask);
    pid_.set_active_mask(mask);
  }
  [[nodiscard]] std::uint32_t active_mask() const { return mrac_.active_mask(); }
  [[nodiscard]] bool controlled(int i) const { return mrac_.controlled(i); }
  void reset() {
    mrac_.reset();
    pid_.reset();
  }
  /// Re-armed: the reference restarts; the MRAC keeps its estimates and bias, the PID clears
  /// its integrators (ArduSub resets its PIDs' integrators on arming).
  void restart_reference() {
    mrac_.restart_reference();
    pid_.reset();
  }
  void set_adaptation_enabled(bool on) { mrac_.set_adaptation_enabled(on); }
  bool set_estimate(const ParamVec& theta) { return mrac_.set_estimate(theta); }
  [[nodiscard]] const ParamVec& theta_hat() const { return mrac_.theta_hat(); }
  [[nodiscard]] const Vec& bias_hat() const { return mrac_.bias_hat(); }
  [[nodiscard]] bool adapted() const { return !cfg_.pid_law && mrac_.adapted(); }
  [[nodiscard]] const Vec& x_d() const { return cfg_.pid_law ? pid_.x_d() : mrac_.x_d(); }
  [[nodiscard]] const Vec& xdot_d() const { return cfg_.pid_law ? pid_.xdot_d() : mrac_.xdot_d(); }
  [[nodiscard]] const Vec& f_a() const { return cfg_.pid_law ? pid_.f_a() : mrac_.f_a(); }
  [[nodiscard]] const Vec& s() const { return mrac_.s(); }
  [[nodiscard]] bool error_gate_closed() const { return mrac_.error_gate_closed(); }
  [[nodiscard]] FaultSet latched_faults() const {
    FaultSet f = mrac_.latched_faults();
    f.merge(pid_.latched_faults());
    return f;
  }
  void clear_faults() {
    mrac_.clear_faults();
    pid_.clear_faults();
  }
  [[nodiscard]] const Model& model() const { return mrac_.model(); }

 private:
  Mrac mrac_;
  Pid pid_;
  Config cfg_{};
};

}  // namespace rov::core
